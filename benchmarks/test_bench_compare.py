"""mmgen beside the tools users would otherwise pick (same robot, same work).

Each benchmark checks agreement with mmgen's compiled result before timing.
`mmgen bench` runs the same comparisons and prints them as one table.
"""

from __future__ import annotations

import numpy as np
import pytest
from mmgen.baselines import NumpyNE, PinocchioModel, pinocchio_step
from mmgen.simulate import Simulator

import mmgen
from mmgen.controllers import CTCGains, ctc_gain_vector

RTOL = 1e-9
RNG = np.random.default_rng(11)
N = 7
Q, QD, QDD = (RNG.uniform(-1, 1, N) for _ in range(3))


@pytest.fixture(scope="module")
def robot():
    return mmgen.load_robot("mobile_manipulator")


@pytest.fixture(scope="module")
def impls(robot):
    c = robot.dynamics(backend="c")
    out = {"mmgen C": c, "CasADi VM": robot.dynamics(backend="casadi"), "numpy NE": NumpyNE(robot)}
    try:
        out["Pinocchio"] = PinocchioModel(robot)
    except ImportError:
        pass
    return out


def _call(impl, name):
    if name == "M":
        return lambda: impl.M(Q)
    if name == "fd":
        return lambda: impl.forward(Q, QD, QDD)
    return lambda: impl.rnea(Q, QD, QDD)


@pytest.mark.parametrize("impl", ["mmgen C", "CasADi VM", "numpy NE", "Pinocchio"])
@pytest.mark.parametrize("fn", ["M", "rnea", "fd"])
def test_per_call(benchmark, impls, impl, fn):
    if impl not in impls:
        pytest.skip("Pinocchio (pin) is not installed")
    benchmark.group = f"per call: {fn}"
    f = _call(impls[impl], fn)
    want = _call(impls["mmgen C"], fn)()
    np.testing.assert_allclose(f(), want, rtol=0, atol=RTOL * max(1.0, np.abs(want).max()))
    benchmark(f)


@pytest.fixture(scope="module")
def loop(robot):
    n, p = robot.n, robot.params
    q0 = np.array([0.0, 0.0, 0.0, 0.2, 0.0, 0.6, 0.9])
    ref = np.concatenate([q0, np.zeros(2 * n)])
    x0 = np.concatenate([q0 + 0.01, np.zeros(2 * n)])
    return dict(n=n, p=p, ref=ref, x0=x0, gains=ctc_gain_vector(CTCGains(), n), env=[1.0, 5.0, 1.0])


def test_closed_loop_step_python_pinocchio(benchmark, robot, loop):
    try:
        pm = PinocchioModel(robot)
    except ImportError:
        pytest.skip("Pinocchio (pin) is not installed")
    benchmark.group = "closed-loop step (CTC + RK4)"
    sim = Simulator(robot, 1e-3, 1, 1)
    fr = NumpyNE(robot).friction
    sim.run("ctc", loop["x0"], loop["ref"][None, :], np.zeros((1, 14)), np.zeros(1), loop["p"], loop["p"],
            loop["gains"], loop["env"])
    x1 = np.array(sim._outs["ctc"][0][0, :14])
    got, _ = pinocchio_step(pm, pm, fr, loop["x0"], loop["ref"], loop["gains"], 1e-3, loop["env"], 0.0)
    np.testing.assert_allclose(got[:14], x1, atol=1e-9)
    benchmark(pinocchio_step, pm, pm, fr, loop["x0"], loop["ref"], loop["gains"], 1e-3, loop["env"], 0.0)


def test_rollout_20s_compiled(benchmark, robot, loop):
    """20 s at 1 kHz from Python (goal: under 20 ms; see BENCHMARKS.md)."""
    benchmark.group = "20 s rollout"
    steps = 20000
    sim = Simulator(robot, 1e-3, 1, steps)
    R = np.tile(loop["ref"], (steps, 1))
    args = (loop["x0"], R, np.zeros((steps, 14)), np.zeros(steps), loop["p"], loop["p"], loop["gains"], loop["env"])
    roll = sim.run("ctc", *args)
    # Compiled C agrees with CasADi's virtual machine on the first 1000 steps.
    vm = Simulator(robot, 1e-3, 1, 1000, backend="casadi")
    short = vm.run("ctc", loop["x0"], R[:1000], np.zeros((1000, 14)), np.zeros(1000), *args[4:])
    np.testing.assert_allclose(roll.q[:1000], short.q, rtol=0, atol=1e-9)
    benchmark.pedantic(sim.run, args=("ctc", *args), rounds=5, iterations=1)
