"""Exported folders build without Python and give the Python numbers on
the host, a Cortex-M4F under qemu-system-arm and ARM Linux under qemu-arm."""

from __future__ import annotations

import shutil
import subprocess

import numpy as np
import pytest
from ctools import evaluate, need, parse_outputs, run

from mmgen.codegen import TARGETS, evaluate_c_api, example_inputs, export

ALLOWED_FLOAT_LIBM = {"sinf", "cosf", "sincosf", "expf", "tanhf", "sqrtf", "fabsf", "fmaxf", "fminf",
                      "tanf", "atan2f", "logf", "powf"}  # single precision only
#: What GCC may call in any freestanding build (a plain copy loop becomes memcpy at -O2): it requires them of
#: every environment, bare metal included ("GCC requires the freestanding environment provide memcpy, memmove,
#: memset and memcmp"; newlib has them). No other libc function, no stdio, no malloc.
FREESTANDING = {"memcpy", "memmove", "memset", "memcmp"}
#: Agreement with the Python (double, CasADi VM) evaluation.
TOL_DOUBLE_ABS = 1e-12
TOL_FLOAT_REL = 1e-4  # relative to the largest entry of each output


def _expected(robot, params, controllers=True, derivatives=False, steps=False):
    reg = robot.registry(params, controllers=controllers, derivatives=derivatives, steps=steps)
    defaults = robot.params if params == "inputs" else np.zeros(0)
    out = {}
    for name, entry in reg.items():
        ins = example_inputs(entry, defaults, robot.info.normalize_q)
        for k, v in evaluate(entry.function, ins).items():
            out[(name, k)] = v
    # The example calls fd_with_friction on fd's inputs.
    qdd = evaluate_c_api(reg, "fd_with_friction", example_inputs(reg["fd"], defaults, robot.info.normalize_q))["qdd"]
    out[("fd_with_friction", "qdd")] = qdd
    return out


def _build_and_run(robot, tmp_path, target, precision, params="baked", controllers=True, derivatives=False,
                   steps=False):
    t = TARGETS[target]
    need(t.cc)
    need(t.run.split()[0] if t.run.split()[0] != "./example.elf" else t.cc)
    folder = tmp_path / f"{target}-{precision}-{params}"
    export(robot.info, robot.registry(params, controllers=controllers, derivatives=derivatives, steps=steps), target,
           folder, precision, params)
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


@pytest.fixture(scope="module")
def floating_robot():
    import sysconfig
    from pathlib import Path

    import mmgen
    path = (Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix" / "share" / "example-robot-data" / "robots"
            / "solo_description" / "robots" / "solo12.urdf")
    if not path.is_file():
        pytest.skip("example-robot-data (a test dependency) is missing")
    return mmgen.load_robot(path, root_joint="free-flyer", frames=["FL_FOOT", "HR_FOOT"])


@pytest.mark.parametrize("target, precision", [("host", "double"), ("host", "float"), ("cortex-m4", "float"),
                                               ("arm-linux", "double")])
def test_floating_base_export_matches_python(floating_robot, tmp_path, target, precision):
    """nq = 19, nv = 18: the header's NQ and NV, the example at a valid configuration (unit quaternion).

    The host's double build carries the controllers too (their reference q_d has NQ entries).
    """
    controllers = (target, precision) == ("host", "double")
    folder, stdout = _build_and_run(floating_robot, tmp_path, target, precision, controllers=controllers)
    header = (folder / f"{floating_robot.name}.h").read_text()
    assert "#define SOLO_NQ 19" in header and "#define SOLO_NV 18" in header
    assert "status 0" in stdout
    _compare(parse_outputs(stdout), _expected(floating_robot, "baked", controllers=controllers), precision)


@pytest.mark.parametrize("target, precision", [("host", "double"), ("cortex-m4", "float")])
def test_export_with_derivatives_matches_python(mm_robot, tmp_path, target, precision):
    """``mmgen export --derivatives --steps``: the derivatives and the MPC steps in the library, run on the target."""
    folder, stdout = _build_and_run(mm_robot, tmp_path, target, precision, controllers=False, derivatives=True,
                                    steps=True)
    header = (folder / f"{mm_robot.name}.h").read_text()
    assert "rnea_derivatives" in header and "step_rk4_jacobians" in header
    _compare(parse_outputs(stdout), _expected(mm_robot, "baked", controllers=False, derivatives=True, steps=True),
             precision)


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
    allowed = ALLOWED_FLOAT_LIBM | FREESTANDING
    assert external <= allowed, f"double-precision or other imports: {sorted(external - allowed)}"
    assert external & ALLOWED_FLOAT_LIBM, "expected single-precision libm imports"
    assert not any(s.startswith("__aeabi_d") for s in undefined)


def test_cmake_builds_the_host_export(mm_robot, tmp_path):
    need("cmake")
    folder = tmp_path / "cm"
    export(mm_robot.info, mm_robot.registry("baked", controllers=True), "host", folder, "double", "baked")
    run(["cmake", "-S", str(folder), "-B", str(folder / "build"), "-DCMAKE_BUILD_TYPE=Release"])
    run(["cmake", "--build", str(folder / "build")])
    out = run([str(folder / "build" / "example")])
    _compare(parse_outputs(out.stdout), _expected(mm_robot, "baked"), "double")


@pytest.fixture(scope="module")
def exported(mm_robot, tmp_path_factory):
    """Every target exported once (baked, dynamics only: the build files do not depend on the functions)."""
    reg = mm_robot.registry("baked")
    root = tmp_path_factory.mktemp("targets")
    for target in TARGETS:
        export(mm_robot.info, reg, target, root / target, "double", "baked")
    return root


def _make_fails_in_one_line(folder, *args):
    out = subprocess.run(["make", "-C", str(folder), "--no-print-directory", *args], capture_output=True,
                         text=True, timeout=120)
    assert out.returncode != 0
    lines = [ln for ln in out.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, out.stderr
    assert not list(folder.glob("*.o")), "built something before stopping"
    return lines[0]


@pytest.mark.parametrize("target, packages", [
    ("cortex-m4", "sudo apt-get install gcc-arm-none-eabi libnewlib-arm-none-eabi"),
    ("arm-linux", "sudo apt-get install gcc-arm-linux-gnueabihf"),
    ("host", "sudo apt-get install gcc")])
def test_make_without_the_compiler_names_the_packages(exported, target, packages):
    """No cross compiler: one line naming the packages and a non-zero exit, before anything is built."""
    line = _make_fails_in_one_line(exported / target, "CC=mmgen-test-no-such-gcc")
    assert "mmgen-test-no-such-gcc not found" in line and packages in line, line


def test_make_without_newlib_or_the_emulator_names_the_packages(exported):
    # The host's gcc has no newlib for the Cortex-M4 (rdimon.specs).
    line = _make_fails_in_one_line(exported / "cortex-m4", "CC=gcc")
    assert "finds no newlib (rdimon.specs)" in line and "libnewlib-arm-none-eabi" in line, line
    line = _make_fails_in_one_line(exported / "arm-linux", "CC=gcc", "RUNNER=mmgen-test-no-such-qemu", "run")
    assert "mmgen-test-no-such-qemu not found, needed by make run" in line and "apt-get install qemu-user" in line
    assert "RUNNER = qemu-system-arm" in (exported / "cortex-m4" / "Makefile").read_text()


def test_cmake_without_the_cross_compiler_names_the_packages(exported):
    need("cmake")
    folder = exported / "cortex-m4"
    # The toolchain file is CMakeLists.txt's default; an empty PATH hides any installed cross compiler.
    out = subprocess.run([shutil.which("cmake"), "-S", str(folder), "-B", str(folder / "build")], capture_output=True,
                         text=True, timeout=120, env={"PATH": str(folder)})
    assert out.returncode != 0
    text = " ".join(out.stderr.split())
    assert "arm-none-eabi-gcc not found: install it (Debian/Ubuntu: sudo apt-get install gcc-arm-none-eabi " \
           "libnewlib-arm-none-eabi)" in text, out.stderr


def test_export_warns_of_missing_tools(mm_robot, tmp_path, caplog, monkeypatch):
    import logging
    monkeypatch.setenv("PATH", str(tmp_path))
    with caplog.at_level(logging.WARNING, logger="mmgen.codegen.export"):
        export(mm_robot.info, mm_robot.registry("baked"), "cortex-m4", tmp_path / "m4", "float", "baked")
    assert "arm-none-eabi-gcc not found: install it (Debian/Ubuntu: sudo apt-get install gcc-arm-none-eabi " \
           "libnewlib-arm-none-eabi)" in caplog.text
    assert "qemu-system-arm not found, needed by `make run`" in caplog.text
