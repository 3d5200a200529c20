"""Exported folders build without Python and give the Python numbers on
the host, a Cortex-M4F under qemu-system-arm and ARM Linux under qemu-arm."""

from __future__ import annotations

import numpy as np
import pytest
from ctools import evaluate, need, parse_outputs, run

from mmgen.codegen import TARGETS, example_inputs, export

ALLOWED_FLOAT_LIBM = {"sinf", "cosf", "sincosf", "expf", "tanhf", "sqrtf", "fabsf", "fmaxf", "fminf",
                      "tanf", "atan2f", "logf", "powf"}  # single precision only
#: Agreement with the Python (double, CasADi VM) evaluation.
TOL_DOUBLE_ABS = 1e-12
TOL_FLOAT_REL = 1e-4  # relative to the largest entry of each output


def _expected(robot, params):
    reg = robot.registry(params, controllers=True)
    defaults = robot.params if params == "inputs" else np.zeros(0)
    out = {}
    for name, entry in reg.items():
        ins = example_inputs(entry, defaults)
        for k, v in evaluate(entry.function, ins).items():
            out[(name, k)] = v
    return out


def _build_and_run(robot, tmp_path, target, precision, params="baked"):
    t = TARGETS[target]
    need(t.cc)
    need(t.run.split()[0] if t.run.split()[0] != "./example.elf" else t.cc)
    folder = tmp_path / f"{target}-{precision}-{params}"
    export(robot.info, robot.registry(params, controllers=True), target, folder, precision, params)
    run(["make", "-s", "-C", str(folder), "example.elf"])
    out = run(["bash", "-c", t.run], cwd=folder, timeout=120)
    return folder, out.stdout


def _compare(got, want, precision):
    assert set(want) <= set(got), sorted(set(want) - set(got))
    for key, w in want.items():
        g = got[key]
        if precision == "double":
            np.testing.assert_allclose(g, w, rtol=0, atol=TOL_DOUBLE_ABS, err_msg=str(key))
        else:
            np.testing.assert_allclose(g, w, rtol=0, atol=TOL_FLOAT_REL * max(np.abs(w).max(), 1e-30),
                                       err_msg=str(key))


@pytest.mark.parametrize("target", ["host", "cortex-m4", "arm-linux"])
@pytest.mark.parametrize("precision", ["double", "float"])
def test_target_output_matches_python(mm_robot, tmp_path, target, precision):
    _, stdout = _build_and_run(mm_robot, tmp_path, target, precision)
    assert "status 0" in stdout
    _compare(parse_outputs(stdout), _expected(mm_robot, "baked"), precision)


def test_inputs_mode_export_runs_with_default_parameters(mm_robot, tmp_path):
    _, stdout = _build_and_run(mm_robot, tmp_path, "host", "double", "inputs")
    _compare(parse_outputs(stdout), _expected(mm_robot, "inputs"), "double")


def test_float_build_calls_only_single_precision_math(mm_robot, tmp_path):
    """nm -u of the Cortex-M4F library objects: float libm only, no double helpers."""
    need("arm-none-eabi-gcc")
    folder = tmp_path / "m4f"
    export(mm_robot.info, mm_robot.registry("baked", controllers=True), "cortex-m4", folder, "float", "baked")
    run(["make", "-s", "-C", str(folder), f"lib{mm_robot.name}.a"])
    undefined = set()
    for obj in folder.glob("*.o"):
        out = run(["arm-none-eabi-nm", "-u", str(obj)]).stdout
        undefined |= {ln.split()[-1] for ln in out.splitlines() if ln.strip()}
    external = {s for s in undefined if not s.startswith(mm_robot.name + "_")}
    assert external, "expected some libm imports"
    assert external <= ALLOWED_FLOAT_LIBM, f"double-precision or other imports: {sorted(external - ALLOWED_FLOAT_LIBM)}"
    assert not any(s.startswith("__aeabi_d") for s in undefined)


def test_cmake_builds_the_host_export(mm_robot, tmp_path):
    need("cmake")
    folder = tmp_path / "cm"
    export(mm_robot.info, mm_robot.registry("baked", controllers=True), "host", folder, "double", "baked")
    run(["cmake", "-S", str(folder), "-B", str(folder / "build"), "-DCMAKE_BUILD_TYPE=Release"])
    run(["cmake", "--build", str(folder / "build")])
    out = run([str(folder / "build" / "example")])
    _compare(parse_outputs(out.stdout), _expected(mm_robot, "baked"), "double")
