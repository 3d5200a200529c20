"""Gain tuning: sensitivities against finite differences, the tuner against an analytic optimum, the gains file.

The known optimum: a 1 kg slider under computed torque with an exact model,
started 0.1 m off its set point, no noise or disturbance. Its error obeys
``e'' + K1 e' + K2 e = 0``, so the integral of e^2 is
``x0' P x0`` with ``A' P + P A = -diag(1, 0)`` (scipy's Lyapunov solver),
which decreases with K2 for every damping ratio: the peak-force constraint
``m K2 e0 <= effort`` (the force peaks at t = 0) binds, and the best K1 at
that K2 follows from minimising the Lyapunov integral over K1.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
from scipy.linalg import solve_continuous_lyapunov
from scipy.optimize import minimize_scalar

from mmgen import SpecError
from mmgen.controllers import CTCGains
from mmgen.errors import OutputError
from mmgen.model import Environment, PlantLimits
from mmgen.robot import load_robot
from mmgen.study.scenario import PAPER
from mmgen.study.tune import (
    FEASIBILITY_TOL,
    Condition,
    TuneOptions,
    TuneReport,
    check_tuned_fit,
    load_tuned,
    tune_controller,
    tuned_text,
    write_tuned,
)

SLIDER = """
name = "slider"
gravity = [0.0, 0.0, -9.81]
base = "world"

[[joints]]
name = "x"
type = "prismatic"
axis = [1.0, 0.0, 0.0]
limits = { lower = -1.0, upper = 1.0, effort = 10.0, velocity = 5.0 }

[joints.link]
name = "cart"
mass = 1.0
inertia = { ixx = 0.01, iyy = 0.01, izz = 0.01 }
"""

E0, EFFORT, MASS, DT, STEPS = 0.1, 10.0, 1.0, 1e-3, 3000
QUIET = Environment(friction=False, disturbance_amplitude=0.0, disturbance_frequency=0.0)


def _ise(k1: float, k2: float) -> float:
    """Integral of e^2 over [0, inf) for e'' + k1 e' + k2 e = 0 from (E0, 0) (Lyapunov equation)."""
    A = np.array([[0.0, 1.0], [-k2, -k1]])
    P = solve_continuous_lyapunov(A.T, -np.diag([1.0, 0.0]))
    x0 = np.array([E0, 0.0])
    return float(x0 @ P @ x0)


@pytest.fixture(scope="module")
def slider(tmp_path_factory):
    path = tmp_path_factory.mktemp("slider") / "slider.toml"
    path.write_text(SLIDER)
    robot = load_robot(path)
    sim = robot.simulator(dt=DT, substeps=1, steps=STEPS, backend="c")
    t = np.arange(STEPS) * DT
    ee0 = np.asarray(robot.dynamics(backend="casadi").fk(np.zeros(1))).ravel()
    lim = PlantLimits(effort=(EFFORT,), lower=(-1.0,), upper=(1.0,), stop_inertia=(MASS,), saturation=True,
                      end_stops=True)
    cond = Condition({"factor": "1"}, np.array([-E0, 0.0]), np.zeros((STEPS, 3)), np.zeros((STEPS, 2)),
                     np.zeros(STEPS), robot.params, QUIET, lim, np.tile(ee0, (STEPS, 1)), t)
    return robot, sim, cond


@pytest.mark.parametrize("method", ["derivative-free", "gradient"])
def test_the_tuner_finds_the_known_optimum_of_a_quadratic_cost(slider, method):
    robot, sim, cond = slider
    k2_star = EFFORT / (MASS * E0)  # the force m K2 e0 at t = 0 is the largest of the run
    k1_star = minimize_scalar(lambda k1: _ise(k1, k2_star), bounds=(0.1, 100), method="bounded").x
    start = CTCGains(k1=4.0, k2=20.0)
    # settle 0: the analytic problem is the whole run, its torque peak at t = 0 the active constraint.
    opts = TuneOptions(cost="rms", method=method, budget=80, chattering_budget=1e9, settle=0.0)
    res = tune_controller(robot, sim, "ctc", start, [cond], opts, chattering_budget=1e9)
    k1, k2 = res.gains.k1[0], res.gains.k2[0]
    assert res.feasible and res.constraints["torque"] >= -FEASIBILITY_TOL
    assert k2 == pytest.approx(k2_star, rel=0.03)
    assert k1 == pytest.approx(k1_star, rel=0.15)  # the integral is flat in K1 near its minimum
    # The cost reached: RMS over the run, against the analytic optimum's (the run is long enough to settle).
    T = (STEPS - 1) * DT
    rms = res.cost * res.start_cost_raw
    assert rms == pytest.approx(np.sqrt(_ise(k1_star, k2_star) / T), rel=0.02)
    assert res.cost < 0.7  # and it is well below the start's
    assert res.evaluations <= opts.budget


def test_sensitivities_match_finite_differences_of_the_compiled_rollout(mm_robot):
    n, N = mm_robot.n, 400
    sim = mm_robot.simulator(dt=1e-3, substeps=1, steps=N, backend="c")
    rng = np.random.default_rng(3)
    q0 = np.asarray(PAPER.path.q_rest, float)
    R = np.tile(np.concatenate([q0 + 0.05, np.zeros(2 * n)]), (N, 1))
    kw = dict(x0=np.concatenate([q0, np.zeros(n)]), ref=R, noise=rng.normal(0, 1e-4, (N, 2 * n)),
              payload=np.full(N, 1.0), p_true=mm_robot.params * 1.0, p_nom=mm_robot.params,
              env=Environment(True, 5.0, 1.0), limits=None)
    g = CTCGains(k1=tuple(rng.uniform(10, 30, n)), k2=tuple(rng.uniform(100, 400, n))).to_vector(n)
    free = tuple(range(2 * n))
    sens = sim.sensitivities("ctc", free, gains=g, **kw)
    base = sim.run("ctc", gains=g, **kw)
    for j in (0, 5, 2 * n - 1):
        h = 1e-6
        g1 = g.copy()
        g1[j] *= np.exp(h)
        g0 = g.copy()
        g0[j] *= np.exp(-h)
        r1, r0 = sim.run("ctc", gains=g1, **kw), sim.run("ctc", gains=g0, **kw)
        for ad, a, b in ((sens.dq[:, :, j], r1.q, r0.q), (sens.dee[:, :, j], r1.ee, r0.ee),
                         (sens.dtau[:, :, j], r1.tau, r0.tau)):
            fd = (a - b) / (2 * h)
            assert np.abs(fd).max() > 0
            np.testing.assert_allclose(ad, fd, rtol=1e-4, atol=1e-6 * np.abs(fd).max())
    assert base.q.shape == (N, n)


def _report(robot, sc):
    from mmgen.study.tune import ControllerTuning
    n = robot.n
    gains = {"ntsmc": dataclasses.replace(sc.ntsmc, zeta=tuple(np.linspace(1, 7, n))),
             "ctc": CTCGains(k1=tuple(np.linspace(10, 20, n)), k2=tuple(np.linspace(100, 300, n))),
             "pid": dataclasses.replace(sc.pid, kp=tuple(np.linspace(5, 9, n)), ki=(1.5,) * n, kd=(2.0,) * n)}
    res = {c: ControllerTuning(c, "derivative-free", g, g, 0.5, 1.0, 2.0, {"torque": 0.1, "chattering": 0.2,
                                                                             "limits": 0.3}, True, 10, 0, 9, 1.0,
                               0.1, None, "done") for c, g in gains.items()}
    return TuneReport(sc, TuneOptions(), 1e5, [], res, 1.0), gains


def test_the_tuned_gains_file_reads_back_exactly(tmp_path, mm_robot):
    rep, gains = _report(mm_robot, PAPER)
    path = write_tuned(rep, tmp_path / "g.toml")
    back = load_tuned(path, PAPER)
    for c, g in gains.items():
        np.testing.assert_array_equal(back[c].to_vector(mm_robot.n), g.to_vector(mm_robot.n))
    assert back["result"]["ctc"]["cost"] == 0.5
    write_tuned(rep, path)  # its own file may be replaced


def test_the_gains_file_refuses_foreign_files_and_bad_fields(tmp_path, mm_robot):
    rep, _ = _report(mm_robot, PAPER)
    foreign = tmp_path / "notes.toml"
    foreign.write_text('title = "mine"\n')
    with pytest.raises(OutputError, match="not an mmgen tuned-gains file"):
        write_tuned(rep, foreign)
    assert foreign.read_text() == 'title = "mine"\n'
    bad = tmp_path / "bad.toml"
    bad.write_text(tuned_text(rep).replace("[ctc]\nk1 =", "[ctc]\nkone ="))
    with pytest.raises(SpecError, match=r"bad.toml.*ctc\.kone"):
        load_tuned(bad, PAPER)
    bad.write_text(tuned_text(rep).replace('format = "mmgen-tuned/1"', 'format = "other"'))
    with pytest.raises(SpecError, match="format"):
        load_tuned(bad, PAPER)
    # [starts.*] tables: a controller the file holds, its gains' fields, one row per start, rows that fit.
    n = mm_robot.n
    row = "[" + ", ".join(["1.0"] * n) + "]"
    good = tuned_text(rep) + f"\n[starts.ctc]\nk1 = [{row}, {row}]\nk2 = [{row}, {row}]\n"
    bad.write_text(good)
    assert len(load_tuned(bad, PAPER)["starts"]["ctc"]) == 2
    for text, where in ((good.replace("k2 = [" + row + ", ", "k2 = ["), "starts.ctc.k2"),
                        (good.replace("[starts.ctc]\n", "[starts.ctc]\nkone = [[1.0]]\n"), "starts.ctc.kone"),
                        (good.replace("[starts.ctc]", "[starts.tune]"), "starts.tune")):
        bad.write_text(text)
        with pytest.raises(SpecError, match=rf"bad.toml.*{where}"):
            load_tuned(bad, PAPER)
    bad.write_text(good.replace(f"k1 = [{row}, {row}]", f"k1 = [{row}, [1.0, 2.0]]"))
    with pytest.raises(SpecError, match=r"starts\.ctc\.k1.*2 entries"):
        check_tuned_fit(load_tuned(bad, PAPER), n)


def test_tune_options_are_checked():
    with pytest.raises(ValueError, match="budget"):
        TuneOptions(budget=1).check()
    with pytest.raises(ValueError, match="cost"):
        TuneOptions(cost="ise").check()
    with pytest.raises(ValueError, match="weights"):
        TuneOptions(weights=(0.0, 0.0, 0.0)).check()


def _shipped_setup(robot):
    """The shipped tuned file, the paper scenario's prepared run and the file's tuning conditions."""
    from mmgen.study.conditions import prepare
    from mmgen.study.rules import builtin_tuned
    from mmgen.study.tune import start_gains, tuning_conditions
    shipped = load_tuned(builtin_tuned("paper"), PAPER)
    P = prepare(PAPER, robot)
    conds = tuning_conditions(PAPER, robot, P, shipped["tune"]["conditions"], shipped["tune"]["seed"])
    return shipped, P, start_gains(PAPER, robot, P), conds


#: Relative tolerance of what a tuned file states about single rollouts (start cost, cost and margins of its gains),
#: and absolute tolerance of its margins (dimensionless). Across CPUs whose libm takes other code paths these
#: records move at round-off amplified by the closed loop (NTSMC's sig(edot)^(1/3) near edot = 0 most): an earlier
#: file came back to 2.9e-14 between an Intel Xeon and an AMD EPYC; the shipped one (AMD EPYC) to 1.8e-9 in
#: NTSMC's condition costs and 4.8e-9 in its chattering margin on an Intel Xeon at 2.0 GHz (AVX-512). A change of
#: behaviour (another search path, a law or model change) moves them by 1e-3 or more.
ROLLOUT_RTOL = 1e-6


def test_the_shipped_tuned_file_states_what_its_gains_do_on_its_own_conditions(mm_robot):
    """The tuned file's records (chattering budget, start cost, cost and constraint margins of the shipped gains,
    feasibility) come back from its seed: single rollouts reproduce to round-off on any CPU.

    The search that found the gains does not (a derivative-free search over a flat cost amplifies round-off: the
    same options end at gains up to 50 % apart on another CPU or BLAS kernel), so the gains themselves are checked
    by what they do, not against a rerun of the search.
    """
    from mmgen.study.conditions import DESIGNED
    from mmgen.study.metrics import chattering
    from mmgen.study.tune import FREE, GAIN_TYPES, Objective, _rollout_kw, transient_terms
    shipped, P, starts, conds = _shipped_setup(mm_robot)
    t, n = shipped["tune"], mm_robot.n
    designed = starts["ntsmc"].to_vector(n)
    k0 = int(np.searchsorted(conds[0].t, t["settle"] - 1e-12))
    chats = [chattering(P.sim.run("ntsmc", x0=c.x0, ref=c.R, noise=c.noise, payload=c.payload, p_true=c.p_true,
                                  p_nom=mm_robot.params, gains=designed, env=c.env, limits=c.limits,
                                  label=DESIGNED).tau[k0:]) for c in conds]
    assert max(chats) == pytest.approx(t["chattering_budget"], rel=ROLLOUT_RTOL)
    opts = TuneOptions(cost=t["cost"], weights=tuple(t["weights"]), aggregate=t["aggregate"], budget=10_000,
                       settle=t["settle"], torque_window=t["torque_window"])
    for c in FREE:
        v0 = starts[c].to_vector(n)
        names = GAIN_TYPES[c].unpack(np.arange(len(v0)), n)
        free = [int(i) for name in FREE[c] for i in np.asarray(getattr(names, name))]
        obj = Objective(mm_robot, P.sim, c, v0, free, conds, opts, t["chattering_budget"])
        assert not obj.evaluate(np.log(v0[free])).diverged
        rec = shipped["result"][c]
        assert obj.scale == pytest.approx(rec["start_cost"], rel=ROLLOUT_RTOL), c
        vs = shipped[c].to_vector(n)
        ev = obj.evaluate(np.log(vs[free]))
        assert ev.cost == pytest.approx(rec["cost"], rel=ROLLOUT_RTOL), c
        margins = [rec["torque_margin"], rec["chattering_margin"], rec["limit_margin"]]
        np.testing.assert_allclose(ev.cons, margins, rtol=ROLLOUT_RTOL, atol=ROLLOUT_RTOL, err_msg=c)
        np.testing.assert_allclose(ev.costs, rec["condition_costs"], rtol=ROLLOUT_RTOL, err_msg=c)
        assert rec["evaluations"] <= rec["budget"] == t["budget_per_gain"] * len(free), c
        # Every start's gains ([starts.c], in order) give the cost and feasibility recorded for that start.
        for k, g in enumerate(shipped["starts"][c]):
            ek = obj.evaluate(np.log(g.to_vector(n)[free]))
            assert ek.cost == pytest.approx(rec["start_costs"][k], rel=ROLLOUT_RTOL), (c, k)
            assert bool(np.all(ek.cons >= -FEASIBILITY_TOL)) == rec["start_feasible"][k], (c, k)
        # The transient records: rollouts of the tuned gains on the conditions, before the window.
        trs = [transient_terms(P.sim.run(c, **_rollout_kw(cd, mm_robot.params, vs)), cd, opts) for cd in conds]
        assert rec["transient_iae"] == pytest.approx(np.mean([x["iae"] for x in trs]), rel=ROLLOUT_RTOL), c
        assert rec["transient_peak_torque"] == pytest.approx(max(x["peak_torque"] for x in trs), rel=ROLLOUT_RTOL)
        # What the file claims of its gains holds: feasible, and well below the start's cost.
        assert rec["feasible"] and np.all(ev.cons >= -FEASIBILITY_TOL), c
        assert ev.cost < 0.9, c
        # The gains left the start: the search moved every controller (not a file of start gains).
        assert np.abs(np.log(vs[free]) - np.log(v0[free])).max() > 0.1, c


def test_the_cost_and_the_force_constraints_start_at_the_settling_window_and_the_transient_is_apart(mm_robot):
    """Against scipy's trapezoid over the window: ITAE, RMS and (``torque_window = "tracking"``) the peak-torque
    margin from ``settle`` on. The CTC start saturates only in its first milliseconds (five times the paper's
    initial offset): over the whole run its torque margin is negative, from 0.5 s positive, and
    :func:`transient_terms` reports the saturation."""
    from scipy.integrate import trapezoid

    from mmgen.study.conditions import prepare
    from mmgen.study.tune import _condition_terms, _rollout_kw, start_gains, transient_terms, tuning_conditions
    # Five times the paper's initial offset: the start-up transient saturates the actuators for certain.
    sc = dataclasses.replace(PAPER, initial_offset=tuple(5 * v for v in PAPER.initial_offset))
    P = prepare(sc, mm_robot)
    c = tuning_conditions(sc, mm_robot, P, 1, 0)[0]
    roll = P.sim.run("ctc", **_rollout_kw(c, mm_robot.params, start_gains(sc, mm_robot, P)["ctc"].to_vector(7)))
    t, e, eff = c.t, c.ee_ref - roll.ee, np.asarray(roll.effort)
    margins = {}
    for settle in (0.0, 0.5, 2.0):
        k = np.flatnonzero(t >= settle - 1e-12)[0]
        itae, cons, _ = _condition_terms(roll, c, TuneOptions(settle=settle, torque_window="tracking"), 1e9)
        rms, whole, _ = _condition_terms(roll, c, TuneOptions(settle=settle, cost="rms"), 1e9)
        assert itae == pytest.approx(sum(trapezoid(t[k:] * np.abs(e[k:, a]), t[k:]) for a in range(3)), rel=1e-12)
        ise = sum(trapezoid(e[k:, a] ** 2, t[k:]) for a in range(3))
        assert rms == pytest.approx(np.sqrt(ise / (t[-1] - t[k])), rel=1e-12)
        assert cons[0] == pytest.approx(1 - np.max(np.abs(roll.tau[k:]) / eff), rel=1e-12)
        # torque_window "run" (the default): the whole run's peak, whatever the window of the cost.
        assert whole[0] == pytest.approx(1 - np.max(np.abs(roll.tau) / eff), rel=1e-12)
        margins[settle] = cons[0]
    assert margins[0.0] < 0 < margins[0.5]
    tr = transient_terms(roll, c, TuneOptions(settle=0.5))
    assert tr["peak_torque"] == pytest.approx(1 - margins[0.0], rel=1e-12) and tr["saturated_seconds"] > 0
    k = np.flatnonzero(t >= 0.5 - 1e-12)[0]
    assert tr["iae"] == pytest.approx(sum(trapezoid(np.abs(e[:k + 1, a]), t[:k + 1]) for a in range(3)), rel=1e-12)
    with pytest.raises(ValueError, match="settle"):
        _condition_terms(roll, c, TuneOptions(settle=t[-1]), 1e9)


def test_the_tuning_conditions_cover_the_corners_of_the_envelope(mm_robot):
    """The factor's two ends (lightest plant without payload, heaviest with the design payload), per-link factors
    inside the range, and initial offsets of the scenario's magnitude with both signs."""
    from mmgen.controllers import Uniform, scaled_params
    from mmgen.study.conditions import prepare
    from mmgen.study.tune import tuning_conditions
    P = prepare(PAPER, mm_robot)
    conds = tuning_conditions(PAPER, mm_robot, P, 5, 0)
    r, lay = PAPER.uncertainty_range, mm_robot.layout
    np.testing.assert_array_equal(conds[0].p_true, scaled_params(lay, Uniform(1 - r)))
    np.testing.assert_array_equal(conds[1].p_true, scaled_params(lay, Uniform(1 + r)))
    assert conds[0].payload.max() == 0 and conds[1].payload.max() == PAPER.payload_design_mass
    lo, hi = PAPER.disturbance_frequency_range
    assert conds[0].env.disturbance_frequency == hi and conds[1].env.disturbance_frequency == lo
    nz = np.abs(lay.values) > 1e-12
    for c in conds[2:]:
        ratio = c.p_true[nz] / lay.values[nz]
        assert np.all((ratio >= 1 - r - 1e-12) & (ratio <= 1 + r + 1e-12))
        assert np.ptp(ratio) > 0.1  # not one factor for every link
        assert 0 <= c.payload.max() <= PAPER.payload_design_mass and lo <= c.env.disturbance_frequency <= hi
    offsets = np.array([c.x0[:7] - P.ref.q[0] for c in conds])
    np.testing.assert_allclose(np.abs(offsets), np.tile(np.abs(PAPER.initial_offset), (5, 1)), atol=1e-15)
    assert np.all(np.ptp(np.sign(offsets), axis=0) == 2)  # both signs of every joint's offset


def _short_tune_digest(seed: int) -> str:
    """Every number a short tuning of all three controllers produces (gains, costs, margins, iteration history),
    as exact float reprs: equal digests mean bitwise-equal tunings."""
    import json

    from mmgen.robot import load_robot as load
    from mmgen.study.tune import FREE, tune
    robot = load("mobile_manipulator")
    sc = dataclasses.replace(PAPER, duration=1.5)
    rep = tune(sc, robot, options=TuneOptions(budget=18, conditions=2, seed=seed))
    out = {"budget": repr(rep.chattering_budget)}
    for c, r in rep.results.items():
        out[c] = {"gains": [repr(float(x)) for x in r.gains.to_vector(robot.n)], "cost": repr(r.cost),
                  "cons": {k: repr(v) for k, v in r.constraints.items()}, "evaluations": r.evaluations,
                  "history": [[h["evaluations"], repr(h["cost"]), repr(h["violation"])] for h in r.history]}
    assert set(out) == {"budget", *FREE}
    return json.dumps(out, sort_keys=True)


def test_tuning_is_deterministic_given_its_seed_in_one_process_and_across_processes():
    """Same seed and options: the same tuning, bitwise, whatever ran before in the process and in a fresh process
    with another hash seed and one BLAS thread (on one machine; across CPUs see the test above)."""
    import os
    import subprocess
    import sys
    first = _short_tune_digest(0)
    other = _short_tune_digest(1)  # another tuning in between must leave no state behind
    assert other != first  # the seed is used: the conditions differ
    assert _short_tune_digest(0) == first
    env = dict(os.environ, PYTHONHASHSEED="12345", OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1")
    code = ("import sys; sys.path.insert(0, sys.argv[1]); import test_tune; "
            "sys.stdout.write(test_tune._short_tune_digest(0))")
    out = subprocess.run([sys.executable, "-c", code, str(Path(__file__).parent)], capture_output=True, text=True,
                         env=env, timeout=600)
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout == first


def test_cost_and_constraint_gradients_match_finite_differences_with_limits_on(mm_robot):
    """Objective.evaluate(grad=True) against central differences of Objective.evaluate: PID (its integral state
    in the sensitivities), limits on, the paper scenario's payload, disturbance and noise, a 0.6 s run."""
    from mmgen.study.conditions import prepare
    from mmgen.study.tune import Objective, start_gains, tuning_conditions
    sc = dataclasses.replace(PAPER, duration=0.6)
    P = prepare(sc, mm_robot)
    conds = tuning_conditions(sc, mm_robot, P, 2, 0)
    start = start_gains(sc, mm_robot, P)["pid"]
    v0 = start.to_vector(mm_robot.n)
    free = tuple(range(3 * mm_robot.n))
    # torque_window "tracking": the peak-torque margin's gradient then lands on a tick of the window.
    for cost, window in (("itae", "run"), ("rms", "run"), ("itae", "tracking")):
        opts = TuneOptions(cost=cost, budget=10_000, settle=0.3, torque_window=window)
        obj = Objective(mm_robot, P.sim, "pid", v0, free, conds, opts, 1e6)
        theta = np.log(v0[list(free)]) + np.random.default_rng(4).normal(0, 0.1, len(free))
        ev = obj.evaluate(theta, grad=True)
        assert not ev.diverged
        for j in (0, 8, 20):
            h = 1e-5
            up, dn = theta.copy(), theta.copy()
            up[j] += h
            dn[j] -= h
            eu, ed = obj.evaluate(up), obj.evaluate(dn)
            assert ev.dcost[j] == pytest.approx((eu.cost - ed.cost) / (2 * h), rel=2e-3, abs=1e-9)
            fd = (eu.cons - ed.cons) / (2 * h)
            np.testing.assert_allclose(ev.dcons[:, j], fd, rtol=2e-3, atol=1e-8)


def test_a_diverging_point_gives_zero_gradients_not_a_crash(slider):
    """A point whose rollout diverges is cached without gradients first; a gradient request there must not fail."""
    from mmgen.study.tune import DIVERGED_COST, Objective
    robot, sim, cond = slider
    v0 = CTCGains(k1=4.0, k2=20.0).to_vector(1)
    free = dataclasses.replace(cond, limits=PlantLimits.none(1))  # no saturation to keep it bounded
    obj = Objective(robot, sim, "ctc", v0, (0, 1), [free], TuneOptions(budget=10), 1e9)
    obj.evaluate(np.log(v0))
    bad = np.log([1e-3, 1e9])  # a K2 of 1e9 s^-2 at 1 kHz: the discrete loop is unstable
    ev = obj.evaluate(bad)
    assert ev.diverged and ev.cost == DIVERGED_COST
    ev = obj.evaluate(bad, grad=True)
    assert np.all(ev.dcost == 0) and ev.dcons.shape == (3, 2)


def test_several_starts_keep_the_best_report_the_spread_and_do_not_depend_on_the_workers(mm_robot):
    """K starts: each is the single search from its offset; the best is kept; workers change nothing."""
    from mmgen.study.conditions import prepare
    from mmgen.study.tune import start_offsets, start_summary, tune, tune_controller, tuning_conditions
    sc = dataclasses.replace(PAPER, duration=1.0)
    opts = TuneOptions(budget=12, conditions=2, seed=3, starts=3)
    offsets = start_offsets("ctc", 2 * mm_robot.n, 3, 3, opts.span)
    assert np.array_equal(offsets[0], np.zeros(2 * mm_robot.n)) and np.abs(offsets[1]).max() > 0.05
    assert np.array_equal(start_offsets("ctc", 2 * mm_robot.n, 3, 3, opts.span)[2], offsets[2])
    here = tune(sc, mm_robot, controllers=("ctc",), options=opts)
    forked = tune(sc, mm_robot, controllers=("ctc",), options=opts, workers=2)
    # Written and read back: every start's gains, in order, the best start's as the file's [ctc] table.
    import tempfile
    with tempfile.TemporaryDirectory() as d:
        back = load_tuned(write_tuned(here, Path(d) / "t.toml"), sc)
    rows = [r.to_vector(mm_robot.n) for r in back["starts"]["ctc"]]
    assert len(rows) == 3 and np.array_equal(rows[here.results["ctc"].starts["best_start"]],
                                             here.results["ctc"].gains.to_vector(mm_robot.n))
    assert [list(g["k1"]) for g in here.results["ctc"].starts["gains"]] == [list(v[:mm_robot.n]) for v in rows]
    r, f = here.results["ctc"], forked.results["ctc"]
    assert r.starts["costs"] == f.starts["costs"] and r.gains == f.gains
    st = r.starts
    assert len(st["costs"]) == 3 and st["best"] == min(c for c, ok in zip(st["costs"], st["feasible"]) if ok)
    assert r.cost == st["costs"][st["best_start"]] and st["gain_spread"] >= 1.0
    # Each start is the plain search from its offset: rerun the worst one alone.
    P = prepare(sc, mm_robot)
    from mmgen.study.tune import start_gains
    conds = tuning_conditions(sc, mm_robot, P, opts.conditions, opts.seed)
    k = int(np.argmax(st["costs"]))
    one = tune_controller(mm_robot, P.sim, "ctc", start_gains(sc, mm_robot, P)["ctc"], conds, opts,
                          here.chattering_budget, offset=offsets[k])
    assert one.cost == st["costs"][k]
    # One start each, the controllers side by side on two processes: the same tunings, in the order asked for.
    one = dataclasses.replace(opts, starts=1)
    seq = tune(sc, mm_robot, controllers=("pid", "ctc"), options=one)
    par = tune(sc, mm_robot, controllers=("pid", "ctc"), options=one, workers=2)
    assert list(par.results) == ["pid", "ctc"]
    for c in ("pid", "ctc"):
        assert par.results[c].gains == seq.results[c].gains and par.results[c].cost == seq.results[c].cost
    # The file records the spread.
    text = tuned_text(here)
    assert "starts = 3" in text and "start_costs = [" in text and "gain_spread = " in text
    assert start_summary([r])["gain_spread"] == 1.0


def test_compare_runs_every_start_of_the_shipped_file_on_the_same_run(mm_robot):
    """The shipped file (a multi-start tuning) holds every start's gains; compare rolls each out on the held-out
    run (the feasible ones), and the summary says which results hold across them."""
    from mmgen.study.compare import compare
    from mmgen.study.report import markdown_tables
    from mmgen.study.rules import builtin_tuned
    tuned = load_tuned(builtin_tuned("paper"), PAPER)
    K = tuned["tune"]["starts"]
    assert K >= 2 and set(tuned["starts"]) == set(tuned["result"])
    res = compare(PAPER, mm_robot, rules=("tuned",), tuned=tuned)
    for c, rows in tuned["starts"].items():
        rec = tuned["result"][c]
        assert len(rows) == len(rec["start_costs"]) == K
        assert rows[rec["best_start"]] == tuned[c]  # the file's table is its best start
        # Only the feasible starts are compared (a search could not have kept the others).
        assert len(res.start_indices[c]) == sum(rec["start_feasible"])
    summary = next(v for k, v in markdown_tables(res).items() if k.endswith("summary"))
    assert "Across the feasible starts of each tuned controller's search" in summary


def test_tuning_on_a_dask_cluster_gives_the_local_result(mm_robot, tmp_path):
    """The searches sent to Dask workers (which build the robot themselves) end where local ones do."""
    from dasktools import local_cluster

    from mmgen.study.tune import tune
    sc = dataclasses.replace(PAPER, duration=1.0)
    opts = TuneOptions(budget=12, conditions=2, seed=3, starts=2)
    here = tune(sc, mm_robot, controllers=("pid", "ctc"), options=opts, workers=1)
    with local_cluster(tmp_path / "dask") as (addr, _):
        there = tune(sc, mm_robot, controllers=("pid", "ctc"), options=opts, scheduler=addr)
        from distributed import Client
        with Client(addr, timeout=30) as c:  # the workers themselves built what the searches ran on
            built = c.run(lambda: [k[0] for k in __import__("mmgen.study.cluster", fromlist=["_"])._STATE])
    assert len(built) == 2 and any("tune" in keys for keys in built.values()), built
    assert list(there.results) == ["pid", "ctc"]
    for c in ("pid", "ctc"):
        a, b = here.results[c], there.results[c]
        assert b.gains == a.gains and b.cost == a.cost and b.evaluations == a.evaluations
        assert b.starts["costs"] == a.starts["costs"] and b.starts["best_start"] == a.starts["best_start"]


def test_a_scheduler_that_does_not_answer_fails_before_any_tuning_work(mm_robot, monkeypatch):
    import importlib
    import time

    from dasktools import free_port

    from mmgen.study.cluster import SchedulerError
    T = importlib.import_module("mmgen.study.tune")  # the module (mmgen.study.tune is also the function's name)
    monkeypatch.setattr(T, "prepare", lambda *a, **k: pytest.fail("prepared before the scheduler was reached"))
    addr = f"tcp://127.0.0.1:{free_port()}"
    t0 = time.perf_counter()
    with pytest.raises(SchedulerError, match=f"--scheduler {addr}: cannot connect"):
        T.tune(PAPER, mm_robot, controllers=("ctc",), options=TuneOptions(budget=4), scheduler=addr)
    assert time.perf_counter() - t0 < 10  # a refused connection: no timeout waited for


def test_cli_tune_with_no_scheduler_at_the_address_exits_2_in_one_line(tmp_path):
    import subprocess
    import sys

    from dasktools import free_port
    addr = f"tcp://127.0.0.1:{free_port()}"
    r = subprocess.run([sys.executable, "-m", "mmgen", "tune", "--scheduler", addr, "--controller", "ctc", "--out",
                        str(tmp_path / "t.toml")], capture_output=True, text=True, timeout=120)
    errors = [ln for ln in r.stderr.splitlines() if ln.startswith("mmgen: error:")]
    assert r.returncode == 2 and len(errors) == 1 and f"--scheduler {addr}: cannot connect" in errors[0], r.stderr
    assert "Traceback" not in r.stderr and not (tmp_path / "t.toml").exists()
    r = subprocess.run([sys.executable, "-m", "mmgen", "tune", "--scheduler", addr, "--workers", "2"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and "--workers and --scheduler exclude each other" in r.stderr, r.stderr
