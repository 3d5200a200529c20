"""The README's snippets run, and its tables say what the code says.

The Python example runs through pytest-examples; the C example is compiled
with the committed generated tree under the strict flags and run; the exit
code table must equal the CLI's. (The result tables are checked against a
fresh run in test_experiment.py, which runs the study anyway.)
"""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import numpy as np
import pytest
from ctools import run
from pytest_examples import CodeExample, EvalExample, find_examples

import mmgen
from mmgen.cli import EXIT_CODES

REPO = Path(__file__).resolve().parents[1]
README = REPO / "README.md"
STRICT = ["-std=c99", "-O2", "-Wall", "-Wextra", "-Wpedantic", "-Werror"]


@pytest.mark.parametrize("example", list(find_examples(str(README))), ids=str)
def test_readme_python_examples_run(example: CodeExample, eval_example: EvalExample):
    eval_example.run(example)


def _c_blocks() -> list[str]:
    return re.findall(r"```c\n(.*?)```", README.read_text(), re.S)


def test_readme_c_example_compiles_strictly_and_prints_the_python_value(tmp_path):
    folder = REPO / "generated" / "mobile_manipulator"
    if not folder.is_dir():
        pytest.skip("no generated/ folder (tests run outside the repository)")
    if shutil.which("gcc") is None:
        pytest.skip("gcc is not installed")
    (block,) = _c_blocks()
    src = tmp_path / "example.c"
    src.write_text(block)
    lib = [str(c) for c in folder.glob("*.c")]
    exe = tmp_path / "example"
    run(["gcc", *STRICT, "-I", str(folder), str(src), *lib, "-lm", "-o", str(exe)])
    printed = float(run([str(exe)]).stdout)
    robot = mmgen.load_robot("mobile_manipulator")
    want = robot.dynamics(backend="casadi").M(np.zeros(robot.n))[0, 0]
    assert printed == pytest.approx(want, abs=1e-6)


def test_readme_exit_code_table_is_the_cli_table():
    text = README.read_text()
    block = text.split("<!-- exit-codes -->")[1].split("<!-- /exit-codes -->")[0]
    rows = dict(re.findall(r"^\| (\d+) \| (.+?) \|$", block, re.M))
    assert {int(k): v for k, v in rows.items()} == EXIT_CODES
