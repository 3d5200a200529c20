"""Generated C: deterministic, current, warning-free, malloc- and stdio-free,
sanitizer-clean, and numerically identical to CasADi's virtual machine."""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import numpy as np
import pytest
from ctools import parse_harness, run, write_tree

from mmgen import codegen
from mmgen.codegen import render

REPO = Path(__file__).resolve().parents[1]
STRICT = ["-std=c99", "-O2", "-Wall", "-Wextra", "-Wpedantic", "-Werror"]
FORBIDDEN = {"malloc", "calloc", "realloc", "free", "printf", "fprintf", "sprintf", "snprintf",
             "puts", "putchar", "fopen", "fwrite", "fputs", "stdout", "stderr", "abort", "exit"}
MODES = [("inputs", "double"), ("baked", "double"), ("inputs", "float"), ("baked", "float")]


@pytest.fixture(scope="module", params=MODES, ids=[f"{a}-{b}" for a, b in MODES])
def tree(request, mm_robot):
    params, precision = request.param
    return codegen.emit(mm_robot.info, mm_robot.registry(params, controllers=True), params, precision)


def test_generation_is_byte_identical(mm_robot):
    for params, precision in MODES[:2]:
        a = codegen.emit(mm_robot.info, mm_robot.registry(params), params, precision).all_files()
        b = codegen.emit(mm_robot.info, mm_robot.registry(params), params, precision).all_files()
        assert a == b
        text = "".join(a.values())
        assert not re.search(r"20\d\d-\d\d-\d\d|\d\d:\d\d:\d\d", text), "timestamp in generated files"


def test_every_symbol_is_prefixed(tree, mm_robot, tmp_path):
    folder = write_tree(tree, tmp_path / "src")
    for c in folder.glob("*.c"):
        run(["gcc", *STRICT, "-c", str(c), "-o", str(c.with_suffix(".o"))])
        out = run(["nm", "-g", "--defined-only", str(c.with_suffix(".o"))]).stdout
        for line in out.splitlines():
            sym = line.split()[-1]
            assert sym.startswith(f"{mm_robot.name}_"), f"{c.name} exports unprefixed {sym}"


def test_committed_tree_is_current(mm_robot):
    folder = REPO / "generated" / mm_robot.name
    if not folder.is_dir():
        pytest.skip("no generated/ folder (tests run outside the repository)")
    # What `mmgen generate` writes: dynamics and controllers, inputs mode, double.
    tree = codegen.emit(mm_robot.info, mm_robot.registry("inputs", controllers=True), "inputs", "double")
    res = codegen.check(tree, folder)
    assert not res.stale, res.report()


def test_check_names_stale_files_and_why(mm_robot, tmp_path):
    tree = codegen.emit(mm_robot.info, mm_robot.registry("inputs"), "inputs", "double")
    codegen.write(tree, tmp_path)
    assert not codegen.check(tree, tmp_path).stale
    g = tmp_path / f"{mm_robot.name}_g.c"
    g.write_text(g.read_text() + "/* edited */\n")
    (tmp_path / f"{mm_robot.name}_fk.c").unlink()
    res = codegen.check(tree, tmp_path)
    assert res.stale
    report = res.report()
    assert f"{mm_robot.name}_g.c: content differs" in report
    assert f"{mm_robot.name}_fk.c: missing" in report
    # A description edit is explained field by field.
    p = mm_robot.params
    p[mm_robot.layout.index("link.forearm.mass")] = 1.7
    edited = mm_robot.with_params(p)
    res = codegen.check(codegen.emit(edited.info, edited.registry("baked"), "baked", "double"), tmp_path)
    assert "joints[6].link.mass: 1.5 -> 1.7" in res.report()
    assert "options: mode: 'inputs' -> 'baked'" in res.report()


def test_baked_edit_rewrites_only_what_changed(mm_robot, tmp_path):
    codegen.write(codegen.emit(mm_robot.info, mm_robot.registry("baked"), "baked", "double"), tmp_path)
    p = mm_robot.params
    p[mm_robot.layout.index("joint.theta4.viscous")] = 0.2
    edited = mm_robot.with_params(p)
    status = codegen.write(codegen.emit(edited.info, edited.registry("baked"), "baked", "double"), tmp_path)
    changed = sorted(k for k, v in status.items() if v != "unchanged")
    assert changed == ["manifest.json", f"{mm_robot.name}.h", f"{mm_robot.name}_friction.c"]


def _compilers():
    out = ["gcc"]
    if shutil.which("clang"):
        out.append("clang")
    return out


@pytest.mark.parametrize("cc", _compilers())
def test_compiles_without_warnings(tree, cc, tmp_path):
    folder = write_tree(tree, tmp_path / "src")
    for c in sorted(folder.glob("*.c")):
        run([cc, *STRICT, "-c", str(c), "-o", str(c.with_suffix(".o"))])


def test_library_imports_no_malloc_or_stdio(tree, tmp_path):
    folder = write_tree(tree, tmp_path / "src")
    undefined = set()
    for c in folder.glob("*.c"):
        obj = c.with_suffix(".o")
        run(["gcc", *STRICT, "-c", str(c), "-o", str(obj)])
        undefined |= {ln.split()[-1] for ln in run(["nm", "-u", str(obj)]).stdout.splitlines() if ln.strip()}
        assert "#include <stdio.h>" not in c.read_text() and "#include <stdlib.h>" not in c.read_text()
    bad = undefined & FORBIDDEN
    assert not bad, f"library objects import {sorted(bad)}"
    # Nothing else but libm and the library's own functions.
    others = {s for s in undefined if not s.startswith(tree.robot + "_")}
    libm = {"sin", "cos", "sincos", "exp", "tanh", "sqrt", "pow", "fmin", "fmax", "fabs"}
    assert others <= libm | {f + "f" for f in libm}, sorted(others)




def test_sanitizer_harness_runs_clean_and_matches_the_vm(mm_robot, tmp_path):
    """Every C function on 20 random inputs under ASan+UBSan; outputs equal the VM's to 1e-12.

    The VM's side is :func:`mmgen.codegen.evaluate_c_api`: the registry's functions, with NTSMC's
    q/p appended to the C gains and fd_with_friction as fd of tau minus friction."""
    for params in ("inputs", "baked"):
        reg = mm_robot.registry(params, controllers=True)
        tree = codegen.emit(mm_robot.info, reg, params, "double")
        folder = write_tree(tree, tmp_path / params)
        (folder / "harness.c").write_text(render("c/harness_random.in.c", {**tree.context, "trials": 20}))
        exe = folder / "harness"
        srcs = [str(c) for c in folder.glob("*.c")]
        run(["gcc", "-std=c99", "-O1", "-g", "-fsanitize=address,undefined", "-fno-sanitize-recover=all",
             "-fno-omit-frame-pointer", *srcs, "-lm", "-o", str(exe)])
        out = run([str(exe)])
        assert out.stderr == "", out.stderr[-3000:]
        calls = parse_harness(out.stdout)
        assert [h["name"] for h in tree.context["helpers"]] == ["fd_with_friction"]
        assert len(calls) == 20 * (len(reg) + 1)
        for call in calls:
            want = codegen.evaluate_c_api(reg, call["fn"], call["in"])
            for k, v in call["out"].items():
                scale = max(1.0, float(np.max(np.abs(want[k])))) if want[k].size else 1.0
                np.testing.assert_allclose(v, want[k], rtol=0, atol=1e-12 * scale,
                                           err_msg=f"{call['fn']}.{k}")


def test_float_export_flushes_constants_that_would_underflow(caplog):
    """A constant below FLT_MIN (round-off like 1e-48) would fail -Werror in float; it becomes 0, logged."""
    import logging

    from mmgen.codegen.emit import to_single_precision
    code = "  a0=1.0000000000000001e-48;\n  a1=(2.5000000000000000e-01*a0);\n  a2=sin(a1);\n"
    with caplog.at_level(logging.WARNING, logger="mmgen.codegen.emit"):
        out = to_single_precision(code)
    assert out == "  a0=0.f;\n  a1=(2.5000000000000000e-01f*a0);\n  a2=sinf(a1);\n"
    assert "1 constants below the smallest normal float became 0" in caplog.text
    # ... and the smallest normal float itself stays.
    assert to_single_precision("x=1.2e-38;") == "x=1.2e-38f;"
