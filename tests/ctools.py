"""Helpers for tests that compile and run generated C."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import numpy as np

from mmgen.codegen import Tree


def write_tree(tree: Tree, folder: Path) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    for rel, text in tree.all_files().items():
        (folder / rel).write_text(text)
    return folder


def run(argv, cwd=None, timeout=300, env=None) -> subprocess.CompletedProcess:
    out = subprocess.run(argv, cwd=cwd, capture_output=True, text=True, timeout=timeout, env=env)
    assert out.returncode == 0, (f"{' '.join(map(str, argv))} failed ({out.returncode}):\n"
                                 f"{out.stdout[-3000:]}\n{out.stderr[-3000:]}")
    return out


def need(tool: str):
    import pytest
    if shutil.which(tool) is None:
        pytest.skip(f"{tool} is not installed (.ci/run installs it with apt-get)")


def parse_outputs(text: str) -> dict[tuple[str, str], np.ndarray]:
    """Lines '<function> <output> v1 v2 ...' of the example program."""
    out = {}
    for line in text.splitlines():
        parts = line.split()
        if len(parts) >= 3 and parts[0] != "status":
            out[(parts[0], parts[1])] = np.array([float(x) for x in parts[2:]])
    return out


def parse_harness(text: str):
    """Trials of 'in|out <function> <port> values' lines, grouped per call."""
    calls, cur = [], None
    for line in text.splitlines():
        tag, fn, port, *vals = line.split()
        v = np.array([float(x) for x in vals])
        if tag == "in":
            if cur is None or cur["fn"] != fn or cur["out"]:
                cur = {"fn": fn, "in": {}, "out": {}}
                calls.append(cur)
            cur["in"][port] = v
        else:
            cur["out"][port] = v
    return calls


def evaluate(function, inputs: dict) -> dict:
    """A casadi.Function on named numpy inputs -> named flat outputs (column-major)."""
    res = function(**{k: v for k, v in inputs.items()})
    return {k: np.array(v).ravel(order="F") for k, v in res.items()}
