"""Derivation, cold and warm builds, and the edit-then-evaluate round trips."""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import pytest

import mmgen

TOML = (Path(mmgen.__file__).parent / "model" / "robots" / "mobile_manipulator.toml").read_text()
Q = np.linspace(-1.0, 1.0, 7)
M00 = 50.0  # chassis + carriage + arm + turret mass: the (x, x) entry of M


@pytest.fixture
def fresh_cache(tmp_path, monkeypatch):
    counter = itertools.count()

    def new():
        monkeypatch.setenv("MMGEN_CACHE_DIR", str(tmp_path / f"cache{next(counter)}"))
    new()
    return new


def test_derive_builtin_robot(benchmark):
    """sympy Newton-Euler + translation to CasADi (goal: under 10 s)."""
    def derive():
        return mmgen.load_robot("mobile_manipulator").registry("inputs")
    reg = benchmark.pedantic(derive, rounds=3, iterations=1)
    assert reg["M"].function(Q, mmgen.load_robot("mobile_manipulator").params)[0, 0] == pytest.approx(M00)


def test_cold_derive_generate_compile(benchmark, fresh_cache):
    """Empty cache: derive, generate C and compile (goal: under 10 s)."""
    def cold():
        fresh_cache()
        return mmgen.load_robot("mobile_manipulator").dynamics(backend="c")
    dyn = benchmark.pedantic(cold, rounds=2, iterations=1)
    assert dyn.M(Q)[0, 0] == pytest.approx(M00)


def test_warm_cache_hit(benchmark, fresh_cache):
    """Library already built: load the description and the library (goal: under 0.1 s)."""
    mmgen.load_robot("mobile_manipulator").dynamics(backend="c")
    dyn = benchmark(lambda: mmgen.load_robot("mobile_manipulator").dynamics(backend="c"))
    assert dyn.M(Q)[0, 0] == pytest.approx(M00)


def test_edit_then_evaluate_inputs_mode(benchmark, fresh_cache, tmp_path):
    """Edit a mass in the TOML, load, evaluate: the compiled artifact is reused."""
    mmgen.load_robot("mobile_manipulator").dynamics(backend="c")
    masses = itertools.count()

    def edit_and_eval():
        path = tmp_path / "edited.toml"
        path.write_text(TOML.replace("mass = 1.5", f"mass = {1.5 + 0.01 * next(masses)}"))
        robot = mmgen.load_robot(path)
        return robot, robot.dynamics(backend="c").M(Q)
    robot, M = benchmark.pedantic(edit_and_eval, rounds=5, iterations=1)
    assert M[0, 0] == pytest.approx(M00 + robot.params[robot.layout.index("forearm.mass")] - 1.5)


def test_edit_then_evaluate_baked_mode(benchmark, fresh_cache, tmp_path):
    """Edit a friction coefficient: re-derive, regenerate, recompile only what changed."""
    mmgen.load_robot("mobile_manipulator").dynamics("baked", backend="c")
    values = itertools.count(1)

    def edit_and_eval():
        path = tmp_path / "edited.toml"
        v = 0.15 + 0.01 * next(values)
        path.write_text(TOML.replace("viscous = 0.15", f"viscous = {v}"))
        return v, mmgen.load_robot(path).dynamics("baked", backend="c").friction(np.full(7, 1.0))
    v, tau_f = benchmark.pedantic(edit_and_eval, rounds=3, iterations=1)
    assert tau_f[6] == pytest.approx(v * 1.0 + 0.2 * np.tanh(1.0 / 1e-2), rel=1e-9)
