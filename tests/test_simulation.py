"""The simulation engine against scipy's solve_ivp, RK4's order, the
reference trajectory, metrics with known integrals, divergence detection."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from mmgen.controllers import CTCGains, PIDGains
from mmgen.model import Environment
from mmgen.sim import PathSpec, SimulationDiverged, resolve
from mmgen.study.metrics import chattering, continuous_indices, paper_indices

DT = 1e-3


@pytest.fixture(scope="module")
def reference(mm_robot):
    return resolve(mm_robot.registry(), mm_robot.params, PathSpec(), DT)


def test_reference_follows_the_path_and_rests_at_both_ends(reference):
    r = reference
    assert r.fk_error < 1e-6
    np.testing.assert_allclose(r.p[-1], r.p[0], atol=1e-12)            # closed path
    assert np.abs(r.pd[[0, -1]]).max() < 1e-12 and np.abs(r.pdd[[0, -1]]).max() < 1e-12
    assert np.abs(r.qd[0]).max() == 0.0 and np.abs(r.qd[-1]).max() < 1e-3
    assert np.ptp(r.q[:, 0]) > 0.5, "the base should travel"
    # q_d, qd_d, qdd_d are mutually consistent (central differences, O(dt^2)).
    np.testing.assert_allclose(np.gradient(r.q, r.t, axis=0)[2:-2], r.qd[2:-2], atol=1e-6)
    np.testing.assert_allclose(np.gradient(r.qd, r.t, axis=0)[2:-2], r.qdd[2:-2], atol=1e-6)


def _setup(mm_robot, reference, steps, substeps, backend="casadi"):
    sim = mm_robot.simulator(dt=DT, substeps=substeps, steps=steps, backend=backend)
    n = mm_robot.n
    R = np.hstack([reference.q[:steps], reference.qd[:steps], reference.qdd[:steps]])
    noise = np.zeros((steps, 2 * n))
    payload = np.full(steps, 1.5)
    x0 = np.concatenate([reference.q[0] + 0.01, np.zeros(n)])
    return sim, R, noise, payload, x0


ENV = Environment(friction=True, disturbance_amplitude=5.0, disturbance_frequency=1.0)


def test_rollout_matches_solve_ivp(mm_robot, reference):
    """2 s of CTC carrying a payload under the eq. 23 force; ZOH control.

    Each period is integrated by solve_ivp (rtol 1e-10) from the rollout's
    state, and the whole 2 s once more without resets. Friction is off
    here: its stick band near zero velocity is stiff, and its accuracy is
    shown by the convergence test below instead.
    """
    steps = 2000
    env = Environment(friction=False, disturbance_amplitude=5.0, disturbance_frequency=1.0)
    sim, R, noise, payload, x0 = _setup(mm_robot, reference, steps, 2, backend="c")
    gains = CTCGains().to_vector(mm_robot.n)
    p = mm_robot.params
    roll = sim.run("ctc", x0=x0, ref=R, noise=noise, payload=payload, p_true=p, p_nom=p, gains=gains, env=env)
    n = mm_robot.n
    dyn = mm_robot.dynamics(backend="casadi")
    pt = p.copy()
    pt[mm_robot.layout.index("payload.mass")] = 1.5

    def rhs(t, x, tau):
        q, v = x[:n], x[n:]
        a, w = env.disturbance_amplitude, env.disturbance_frequency
        d = a * np.array([np.cos(w * t), np.sin(w * t), np.cos(w * t)])
        return np.concatenate([v, dyn.fd(q, v, tau + dyn.jacobian(q, pt).T @ d, pt)])

    per_period, x = 0.0, x0.copy()
    for k in range(steps - 1):
        xk = np.concatenate([roll.q[k], roll.qd[k]])
        y = solve_ivp(rhs, (k * DT, (k + 1) * DT), xk, args=(roll.tau[k],), rtol=1e-10, atol=1e-12,
                      method="DOP853").y[:, -1]
        per_period = max(per_period, np.abs(y - np.concatenate([roll.q[k + 1], roll.qd[k + 1]])).max())
        x = solve_ivp(rhs, (k * DT, (k + 1) * DT), x, args=(roll.tau[k],), rtol=1e-10, atol=1e-12,
                      method="DOP853").y[:, -1]
    assert per_period < 1e-10, f"RK4 vs solve_ivp over one period: {per_period:.2e}"
    whole = np.abs(x - np.concatenate([roll.q[-1], roll.qd[-1]])).max()
    assert whole < 1e-8, f"after 2 s: {whole:.2e}"


def test_rk4_is_fourth_order(mm_robot, reference):
    """Halving the plant step divides the error by about 16 (friction on)."""
    steps = 300
    gains = CTCGains().to_vector(mm_robot.n)
    p = mm_robot.params
    finals = {}
    for sub in (2, 4, 8, 32):
        sim, R, noise, payload, x0 = _setup(mm_robot, reference, steps, sub)
        roll = sim.run("ctc", x0=x0, ref=R, noise=noise, payload=payload, p_true=p, p_nom=p, gains=gains, env=ENV)
        finals[sub] = np.concatenate([roll.q[-1], roll.qd[-1]])
    e1 = np.abs(finals[2] - finals[32]).max()
    e2 = np.abs(finals[4] - finals[32]).max()
    e4 = np.abs(finals[8] - finals[32]).max()
    assert e4 > 1e-12, "errors at round-off level: the test would not see the order"
    order1, order2 = np.log2(e1 / e2), np.log2(e2 / e4)
    assert 3.5 < order1 < 4.6 and 3.5 < order2 < 4.6, (e1, e2, e4, order1, order2)


def test_divergence_names_controller_step_and_time(mm_robot, reference):
    steps = 3000
    sim, R, noise, payload, x0 = _setup(mm_robot, reference, steps, 1)
    # The gain classes refuse negative gains; an unstable loop is built as a raw vector, which the simulator
    # takes as given (kp, ki, kd per joint, then the form flag: 0 is literal).
    n = mm_robot.n
    bad = np.concatenate([np.full(n, -5e4), np.zeros(n), np.full(n, -10.0), [0.0]])
    assert bad.size == PIDGains(kp=1.0, ki=0.0, kd=1.0, form="literal").to_vector(n).size
    p = mm_robot.params
    with pytest.raises(SimulationDiverged, match=r"PID-test diverged at step \d+ \(t = \d+\.\d+ s\)"):
        sim.run("pid", x0=x0, ref=R, noise=noise, payload=payload, p_true=p, p_nom=p, gains=bad, env=ENV,
                label="PID-test")


def test_metrics_on_signals_with_known_integrals():
    t = np.linspace(0, np.pi, 200001)
    m = continuous_indices(t, np.sin(t))
    assert m["IAE"] == pytest.approx(2.0, rel=1e-9)
    assert m["ITAE"] == pytest.approx(np.pi, rel=1e-9)       # int t sin t = pi
    assert m["RMS"] == pytest.approx(np.sqrt(0.5), rel=1e-9)
    c = paper_indices(np.full(5000, -0.25), samples=1000)
    assert c["IAE"] == pytest.approx(250.0) and c["RMS"] == pytest.approx(0.25)
    assert c["ITAE"] == pytest.approx(0.25 * 1000 * 1001 / 2)
    tau = np.array([[0.0, 1.0], [2.0, -1.0], [1.0, -1.0]])
    assert chattering(tau) == pytest.approx(2 + 1 + 2 + 0)


@pytest.mark.parametrize("ctrl", ["ntsmc", "ctc", "pid"])
def test_the_c_loop_and_casadis_mapaccum_give_the_same_run(mm_robot, reference, ctrl):
    """The compiled C loop (constants passed once) and the mapaccum in CasADi's VM, limits on, noise and payload."""
    import dataclasses

    from mmgen.controllers import NTSMCGains, PIDGains
    steps, n = 300, mm_robot.n
    gains = {"ntsmc": NTSMCGains(), "ctc": CTCGains(k1=20.0, k2=100.0), "pid": PIDGains()}[ctrl].to_vector(n)
    from mmgen.study.conditions import plant_limits
    from mmgen.study.scenario import PAPER
    lim = plant_limits(PAPER, mm_robot, reference.q[0], mm_robot.params)  # the robot's limits, on
    lim = dataclasses.replace(lim, effort=tuple(0.2 * e for e in lim.effort))  # low enough to saturate
    logs = []
    for backend in ("c", "casadi"):
        sim, R, _, payload, x0 = _setup(mm_robot, reference, steps, 1, backend=backend)
        noise = np.random.default_rng(2).normal(0, 1e-4, (steps, 2 * n))
        p = mm_robot.params
        roll = sim.run(ctrl, x0=x0, ref=R, noise=noise, payload=payload, p_true=p * 1.0, p_nom=p, gains=gains,
                       env=ENV, limits=lim)
        logs.append(roll)
    a, b = logs
    assert np.any(np.abs(a.tau) > np.asarray(lim.effort)), "the run must saturate"
    for k in ("q", "qd", "tau", "tau_applied", "s", "e", "ee"):
        np.testing.assert_allclose(getattr(a, k), getattr(b, k), rtol=1e-12, atol=1e-12, err_msg=k)


def test_a_batched_call_gives_each_run_as_its_own_call_does(mm_robot, reference):
    """Three CTC runs of different gains, payloads and noise in one compiled call, each against run();
    a diverging member is reported as such without spoiling the others."""
    steps, n = 300, mm_robot.n
    sim, R, _, payload, x0 = _setup(mm_robot, reference, steps, 1, backend="c")
    rng = np.random.default_rng(7)
    p = mm_robot.params
    runs = [dict(x0=x0, ref=R, noise=rng.normal(0, 1e-4, (steps, 2 * n)), payload=payload * f, p_true=p * f,
                 p_nom=p, gains=CTCGains(k1=k, k2=k * k / 4).to_vector(n), env=ENV, label=f"run {i}")
            for i, (f, k) in enumerate([(1.0, 10.0), (0.8, 30.0), (1.2, 20.0)])]
    runs.append(dict(runs[0], gains=-CTCGains(k1=50.0, k2=500.0).to_vector(n), label="unstable"))
    batch = sim.run_batch("ctc", runs)
    for r, b in zip(runs[:3], batch[:3]):
        one = sim.run("ctc", **r)
        for k in ("q", "qd", "tau", "tau_applied", "ee"):
            np.testing.assert_array_equal(getattr(b, k), getattr(one, k), err_msg=k)
        assert b.controller == r["label"]
    from mmgen.sim import SimulationDiverged
    assert isinstance(batch[3], SimulationDiverged) and "unstable" in str(batch[3])
