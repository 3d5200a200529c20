"""The compiled backend: same numbers as the VM, and a cache that is safe."""

from __future__ import annotations

import ctypes
import json
import os
import shlex
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from pinref import random_params

import mmgen
from mmgen.codegen import build as mcompile


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("MMGEN_CACHE_DIR", str(tmp_path / "cache"))
    return tmp_path / "cache"


def _no_build(*a, **k):
    raise AssertionError("the library was rebuilt although the cache should have served it")


def test_c_backend_matches_vm(mm_robot, cache, rng):
    c = mm_robot.dynamics(backend="c")
    vm = mm_robot.dynamics(backend="casadi")
    assert c.backend == "c" and vm.backend == "casadi"
    n = mm_robot.n
    for _ in range(50):
        q, qd, qdd = rng.uniform(-np.pi, np.pi, n), rng.uniform(-2, 2, n), rng.uniform(-5, 5, n)
        p = random_params(mm_robot, rng)
        for name, a, b in [("M", c.M(q, p), vm.M(q, p)), ("C", c.C(q, qd, p), vm.C(q, qd, p)),
                           ("g", c.g(q, p), vm.g(q, p)), ("rnea", c.rnea(q, qd, qdd, p), vm.rnea(q, qd, qdd, p)),
                           ("fd", c.fd(q, qd, qdd, p), vm.fd(q, qd, qdd, p)),
                           ("fk", c.fk(q, p), vm.fk(q, p)), ("J", c.jacobian(q, p), vm.jacobian(q, p)),
                           ("energy", np.array(c.energy(q, qd, p)), np.array(vm.energy(q, qd, p)))]:
            np.testing.assert_allclose(a, b, rtol=0, atol=1e-12 * max(1.0, np.abs(b).max()), err_msg=name)


def test_warm_cache_needs_no_build_and_no_derivation(cache, monkeypatch):
    mmgen.load_robot("mobile_manipulator").dynamics(backend="c")
    monkeypatch.setattr(mcompile, "build_shared_library", _no_build)
    fresh = mmgen.load_robot("mobile_manipulator")
    dyn = fresh.dynamics(backend="c")
    assert fresh._symbolic == {}, "a warm cache hit derived the model"
    assert dyn.M(np.zeros(7)).shape == (7, 7)


def test_inputs_mode_edit_reuses_the_artifact(cache, tmp_path, monkeypatch):
    base = mmgen.load_robot("mobile_manipulator")
    base.dynamics(backend="c")
    toml = (Path(mmgen.__file__).parent / "model" / "robots" / "mobile_manipulator.toml").read_text()
    edited = tmp_path / "edited.toml"
    edited.write_text(toml.replace("mass = 1.5", "mass = 2.1").replace("viscous = 0.15", "viscous = 0.3"))
    monkeypatch.setattr(mcompile, "build_shared_library", _no_build)
    robot = mmgen.load_robot(edited)
    dyn = robot.dynamics(backend="c")
    q = np.linspace(-1, 1, 7)
    assert robot.params[robot.layout.index("link.forearm.mass")] == 2.1
    np.testing.assert_allclose(dyn.M(q), base.dynamics(backend="casadi").M(q, robot.params), rtol=1e-12)


def test_baked_mode_edit_recompiles_only_changed_functions(cache, tmp_path, caplog):
    import logging
    base = mmgen.load_robot("mobile_manipulator")
    base.dynamics("baked", backend="c")
    p = base.params
    p[base.layout.index("joint.theta4.viscous")] = 0.3
    edited = base.with_params(p)
    with caplog.at_level(logging.INFO, logger="mmgen"):
        dyn = edited.dynamics("baked", backend="c")
    msg = "\n".join(r.getMessage() for r in caplog.records)
    from mmgen.functions import DYNAMICS
    assert f"compiled mobile_manipulator_friction.c; reused {len(DYNAMICS) - 1} cached objects" in msg, msg
    qd = np.full(7, 0.5)
    np.testing.assert_allclose(dyn.friction(qd), base.dynamics(backend="casadi").friction(qd, p), rtol=1e-12)


def test_corrupted_library_is_rebuilt(cache, caplog):
    mmgen.load_robot("mobile_manipulator").dynamics(backend="c")
    (lib,) = cache.glob("libs/*/lib-*.so")
    data = lib.read_bytes()
    lib.write_bytes(data[: len(data) // 3])  # truncated, as by a crash mid-copy
    dyn = mmgen.load_robot("mobile_manipulator").dynamics(backend="c")
    assert "corrupted" in caplog.text
    meta = json.loads((lib.parent / "meta.json").read_text())
    assert meta["library"] != lib.name  # the rebuild is a new file
    assert (lib.parent / meta["library"]).stat().st_size == len(data)
    assert dyn.M(np.zeros(7))[0, 0] == pytest.approx(50.0)


def test_concurrent_builds_are_safe(cache):
    code = ("import mmgen, numpy as np; d = mmgen.load_robot('mobile_manipulator').dynamics(backend='c'); "
            "print(repr(float(d.M(np.linspace(-1, 1, 7))[2, 2])))")
    env = dict(os.environ, MMGEN_CACHE_DIR=str(cache))
    procs = [subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                              text=True, env=env) for _ in range(3)]
    outs = [p.communicate(timeout=300) for p in procs]
    assert all(p.returncode == 0 for p in procs), [o[1][-2000:] for o in outs]
    assert len({o[0] for o in outs}) == 1
    (folder,) = cache.glob("libs/*")
    assert [p.name for p in folder.glob("lib-*.so")] == [json.loads((folder / "meta.json").read_text())["library"]]
    assert not list(cache.glob("libs/*/*.tmp")), "temporary files left behind"


def test_missing_compiler_is_explained_and_default_falls_back(tmp_path):
    code = (
        "import warnings, mmgen, numpy as np\n"
        "r = mmgen.load_robot('mobile_manipulator')\n"
        "try:\n    r.dynamics(backend='c')\nexcept mmgen.errors.CompilerNotFound as e:\n    print('ERR', e)\n"
        "with warnings.catch_warnings(record=True) as w:\n"
        "    warnings.simplefilter('always')\n"
        "    d1 = r.dynamics(); d2 = r.dynamics()\n"
        "print('BACKEND', d1.backend, d2.backend, 'WARNINGS', len(w))\n"
        "print('M', d1.M(np.zeros(7))[0, 0])\n")
    env = dict(os.environ, CC=str(tmp_path / "no-such-cc"), MMGEN_CACHE_DIR=str(tmp_path / "c"))
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=300)
    assert out.returncode == 0, out.stderr
    assert "ERR no C compiler: $CC=" in out.stdout and "no-such-cc" in out.stdout
    assert "BACKEND casadi casadi WARNINGS 1" in out.stdout
    assert "M 50.0" in out.stdout


def test_compiler_error_is_shown_whole(cache, tmp_path):
    with pytest.raises(mcompile.CompileError) as exc:
        mcompile.build_shared_library({"broken.c": "int f(void) { return ; }\nint g( {\n"}, tmp_path / "x.so")
    msg = str(exc.value)
    assert "compiling broken.c failed" in msg and "broken.c:2" in msg and "error" in msg


def test_a_compiler_refusing_a_speed_flag_builds_without_it_and_says_so_once(cache, tmp_path, monkeypatch, caplog):
    # The compiler mmgen would use, wrapped: it refuses -fno-semantic-interposition (as some compilers do)
    # and logs every command line it runs.
    real = shlex.join(mcompile.find_compiler())
    cc, log = tmp_path / "picky cc", tmp_path / "argv.log"
    cc.write_text("#!/bin/sh\n"
                  f"printf '%s\\n' \"$*\" >> {shlex.quote(str(log))}\n"
                  "for a in \"$@\"; do\n  if [ \"$a\" = -fno-semantic-interposition ]; then\n"
                  "    echo \"picky-cc: unknown option $a\" >&2; exit 1\n  fi\ndone\n"
                  f"exec {real} \"$@\"\n")
    cc.chmod(0o755)
    monkeypatch.setenv("CC", shlex.quote(str(cc)))
    # A short source counted as large, so that both flag sets are used.
    monkeypatch.setattr(mcompile, "LARGE_SOURCE_BYTES", 100)
    code = "double sq(double x);\ndouble f(double x);\ndouble sq(double x) { return x * x; }\n" \
           "double f(double x) { return sq(x) + 1.0; }\n"
    big = code + "/*" + "x" * 200 + "*/\n"
    try:
        with caplog.at_level("WARNING", logger="mmgen.codegen.build"):
            mcompile.build_shared_library({"a.c": code}, tmp_path / "a.so")
            mcompile.build_shared_library({"b.c": code + "\n", "big.c": big.replace("sq", "sq2").replace(" f(", " g(")},
                                          tmp_path / "b.so", large_flags=mcompile.LARGE_CFLAGS)
    finally:
        mcompile._refused_flags.cache_clear()
    said = [r.getMessage() for r in caplog.records if "does not take" in r.getMessage()]
    # Its group goes whole (inlined fmin calls need -fno-builtin-fmin); the other group stays.
    group = ("-fno-semantic-interposition", "-fno-builtin-fmin", "-fno-builtin-fmax")
    assert len(said) == 1 and all(f in said[0] for f in group) and "-fno-math-errno" not in said[0]
    builds = [line.split() for line in log.read_text().splitlines() if "probe.c" not in line]
    compiles = [a for a in builds if "-c" in a]
    assert len(compiles) == 3 and any("-O1" in a for a in compiles) and any("-O2" in a for a in compiles)
    assert not any(f in a for a in builds for f in group)
    assert all("-fno-math-errno" in a for a in compiles)
    lib = ctypes.CDLL(str(tmp_path / "b.so"))
    lib.f.restype, lib.f.argtypes = ctypes.c_double, [ctypes.c_double]
    assert lib.f(3.0) == 10.0
