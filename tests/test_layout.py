"""The layout's rules hold: stages import forward only, and the code is ruff-clean."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]


def _tool(name: str) -> str:
    exe = Path(sys.executable).parent / name
    if exe.exists():
        return str(exe)
    found = shutil.which(name)
    if found is None:
        pytest.skip(f"{name} is not installed (pip install '.[test]')")
    return found


def test_stages_import_forward_only():
    """import-linter's layers contract of pyproject.toml (model -> symbolic -> ... -> cli)."""
    if not (REPO / "pyproject.toml").exists():
        pytest.skip("not in the repository")
    out = subprocess.run([_tool("lint-imports"), "--no-cache"], cwd=REPO, capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr
    # The stages' layers, the command line's subcommands over its shared modules, and compare, tune and
    # sweep independent of each other.
    assert "3 kept, 0 broken" in out.stdout, out.stdout


def test_ruff_is_clean():
    if not (REPO / "pyproject.toml").exists():
        pytest.skip("not in the repository")
    out = subprocess.run([_tool("ruff"), "check", "--no-cache", "."], cwd=REPO, capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr


def test_a_back_edge_breaks_the_contract(tmp_path):
    """The contract can fail: a model module that imports the CLI is reported."""
    if not (REPO / "pyproject.toml").exists():
        pytest.skip("not in the repository")
    pkg = tmp_path / "mmgen"
    shutil.copytree(REPO / "mmgen", pkg, ignore=shutil.ignore_patterns("__pycache__"))
    (pkg / "model" / "spec.py").write_text((pkg / "model" / "spec.py").read_text() + "\nfrom ..cli import main\n")
    shutil.copy(REPO / "pyproject.toml", tmp_path / "pyproject.toml")
    env = {"PYTHONPATH": str(tmp_path), "PATH": "/usr/bin:/bin"}
    out = subprocess.run([_tool("lint-imports"), "--no-cache"], cwd=tmp_path, capture_output=True, text=True, env=env)
    assert out.returncode != 0 and "mmgen.model.spec -> mmgen.cli" in out.stdout, out.stdout
