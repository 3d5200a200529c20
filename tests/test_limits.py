"""The plant's limits: actuator saturation and end stops, against scipy's solve_ivp.

A commanded force beyond a joint's effort limit never reaches the plant,
and a joint pushed into its position limit is held there within the
overshoot the end-stop model documents (mmgen.model.environment); a reference
that leaves the position limits is refused before any rollout.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from mmgen.controllers import CTCGains
from mmgen.model import Environment, PlantLimits
from mmgen.model.environment import STOP_DAMPING, STOP_FREQUENCY
from mmgen.sim import PathSpec, resolve
from mmgen.study.metrics import limit_indices

DT = 1e-3
QUIET = Environment(friction=False, disturbance_amplitude=0.0, disturbance_frequency=0.0)


@pytest.fixture(scope="module")
def rest(mm_robot):
    return np.asarray(PathSpec().q_rest, dtype=float)


def _limits(mm_robot, rest, saturation, end_stops, effort=None):
    lims = [j.limits for j in mm_robot.spec.joints]
    M = mm_robot.dynamics(backend="casadi").M(rest)
    return PlantLimits(effort=tuple(effort if effort is not None else [lim.effort or np.inf for lim in lims]),
                       lower=tuple(-np.inf if lim.lower is None else lim.lower for lim in lims),
                       upper=tuple(np.inf if lim.upper is None else lim.upper for lim in lims),
                       stop_inertia=tuple(np.diag(M)), saturation=saturation, end_stops=end_stops)


def _hold(mm_robot, target, steps, gains, limits, x0):
    sim = mm_robot.simulator(dt=DT, substeps=1, steps=steps, backend="c")
    n, p = mm_robot.n, mm_robot.params
    R = np.tile(np.concatenate([target, np.zeros(2 * n)]), (steps, 1))
    return sim.run("ctc", x0=x0, ref=R, noise=np.zeros((steps, 2 * n)), payload=np.zeros(steps), p_true=p,
                   p_nom=p, gains=gains, env=QUIET, limits=limits)


def test_a_command_beyond_the_effort_limit_never_reaches_the_plant(mm_robot, rest):
    """Stiff CTC asked to jump 0.3 rad: it commands far more than the (lowered) limits;
    the plant gets the clipped force, and solve_ivp driven by the clipped force agrees."""
    n = mm_robot.n
    effort = np.full(n, 5.0)
    effort[3] = 80.0  # the lift must still carry its weight
    limits = _limits(mm_robot, rest, saturation=True, end_stops=False, effort=effort)
    gains = CTCGains(k1=60.0, k2=900.0).to_vector(n)
    x0 = np.concatenate([rest, np.zeros(n)])
    roll = _hold(mm_robot, rest + 0.3, 300, gains, limits, x0)
    assert np.any(np.abs(roll.tau) > 3 * effort), "the test must command beyond the limits"
    assert np.all(np.abs(roll.tau_applied) <= effort + 1e-12)
    np.testing.assert_array_equal(roll.tau_applied, np.clip(roll.tau, -effort, effort))
    dyn = mm_robot.dynamics(backend="casadi")
    worst = 0.0
    for k in range(roll.t.size - 1):
        xk = np.concatenate([roll.q[k], roll.qd[k]])
        applied = np.clip(roll.tau[k], -effort, effort)
        y = solve_ivp(lambda t, x, u: np.concatenate([x[n:], dyn.fd(x[:n], x[n:], u)]), (0, DT), xk,
                      args=(applied,), rtol=1e-11, atol=1e-12, method="DOP853").y[:, -1]
        worst = max(worst, np.abs(y - np.concatenate([roll.q[k + 1], roll.qd[k + 1]])).max())
    assert worst < 1e-8, worst  # RK4's truncation error at these stiff gains
    ind = limit_indices(roll, DT)
    assert ind["max_peak_tau_over_limit"] > 3 and ind["max_saturated_percent"] > 1


def test_an_end_stop_holds_a_joint_within_the_documented_overshoot(mm_robot, rest):
    """theta4 is driven at its full effort limit towards 3.5 rad; its upper limit is 2.5 rad.

    A critically damped stop pressed by a force F settles at F / (I omega^2)
    beyond the limit; entering at speed v it overshoots at most v / (e omega)
    more. Both, with the joint's effort limit and its fastest speed, bound q.
    """
    n, j = mm_robot.n, 6
    limits = _limits(mm_robot, rest, saturation=True, end_stops=True)
    target = rest.copy()
    target[j] = 3.5
    gains = CTCGains(k1=20.0, k2=100.0).to_vector(n)
    roll = _hold(mm_robot, target, 3000, gains, limits, np.concatenate([rest, np.zeros(n)]))
    upper, effort_j, inertia = limits.upper[j], limits.effort[j], limits.stop_inertia[j]
    v_in = np.abs(roll.qd[:, j]).max()
    bound = effort_j / (inertia * STOP_FREQUENCY ** 2) + v_in / (np.e * STOP_FREQUENCY)
    assert roll.q[:, j].max() > upper, "the joint must reach its stop"
    assert roll.q[:, j].max() <= upper + 1.2 * bound, (roll.q[:, j].max() - upper, bound)
    assert abs(roll.q[-1, j] - upper) < 1.2 * effort_j / (inertia * STOP_FREQUENCY ** 2)  # pressed, at rest
    assert limit_indices(roll, DT)["limit_contacts"][j] >= 1


def test_end_stops_under_rk4_agree_with_solve_ivp(mm_robot, rest):
    """The stop force written out in numpy here, integrated per period by solve_ivp,
    against the rollout while the joint is pressed into its stop (RK4 at 1 kHz).

    In the period a joint enters or leaves the stop the force is non-smooth
    and any fixed-step integrator is only first-order accurate there; those
    periods are left out (the overshoot test above bounds their effect).
    """
    n, j = mm_robot.n, 6
    limits = _limits(mm_robot, rest, saturation=True, end_stops=True)
    target = rest.copy()
    target[j] = 3.5
    roll = _hold(mm_robot, target, 1500, CTCGains(k1=20.0, k2=100.0).to_vector(n), limits,
                 np.concatenate([rest, np.zeros(n)]))
    dyn = mm_robot.dynamics(backend="casadi")
    lo, hi, inertia = np.array(limits.lower), np.array(limits.upper), np.array(limits.stop_inertia)
    w, zeta = STOP_FREQUENCY, STOP_DAMPING

    def rhs(t, x, tau):
        q, v = x[:n], x[n:]
        above, below = np.maximum(q - hi, 0), np.minimum(q - lo, 0)
        push = -inertia * (w * w * (above + below) + 2 * zeta * w * v)
        stop = np.where(above > 0, np.minimum(push, 0), 0.0) + np.where(below < 0, np.maximum(push, 0), 0.0)
        return np.concatenate([v, dyn.fd(q, v, tau + stop)])

    inside = roll.q[:, j] > hi[j]
    pressed = np.flatnonzero(inside[:-1] & inside[1:])
    assert pressed.size > 500
    worst = {"arriving": 0.0, "settled": 0.0}
    for k in pressed[:: max(1, pressed.size // 300)]:
        xk = np.concatenate([roll.q[k], roll.qd[k]])
        y = solve_ivp(rhs, (0, DT), xk, args=(roll.tau_applied[k],), rtol=1e-10, atol=1e-12, method="DOP853",
                      max_step=DT / 20).y[:, -1]
        phase = "settled" if abs(roll.qd[k, j]) < 1e-3 else "arriving"
        worst[phase] = max(worst[phase], np.abs(y - np.concatenate([roll.q[k + 1], roll.qd[k + 1]])).max())
    # Arriving at several rad/s, RK4's truncation at omega dt = 0.3 is about 1e-3 rad/s per period;
    # once the joint rests on its stop the two integrators agree to round-off.
    assert worst["arriving"] < 5e-3 and worst["settled"] < 1e-8, worst


def test_the_paper_scenario_has_both_limits_on_and_a_file_can_turn_them_off(tmp_path):
    from mmgen.study.scenario import PAPER, load_scenario
    assert PAPER.saturation and PAPER.end_stops
    f = tmp_path / "off.toml"
    f.write_text("[limits]\neffort = false\nposition = false\n")
    sc = load_scenario(f)
    assert not sc.saturation and not sc.end_stops


def test_limit_indices_count_entries_and_runs():
    class Roll:
        q = np.array([[0.0], [1.2], [1.3], [0.5], [1.1], [0.0]])
        tau = np.array([[0.0], [3.0], [3.0], [0.0], [3.0], [-3.0]])
        effort, lower, upper = np.array([2.0]), np.array([-1.0]), np.array([1.0])
    ind = limit_indices(Roll(), 0.5)
    assert ind["limit_contacts"] == [2] and ind["longest_saturation_s"] == [1.0]
    assert ind["saturated_percent"] == [pytest.approx(100 * 4 / 6)] and ind["peak_tau_over_limit"] == [1.5]
    assert ind["max_overshoot"] == [pytest.approx(0.3)]


def test_reference_for_limits_tests_stays_on_the_robot(mm_robot):
    """The paper path itself stays inside the position limits (limits bind the baselines, not the path)."""
    ref = resolve(mm_robot.registry(), mm_robot.params, PathSpec(), 1e-2)
    for i, jt in enumerate(mm_robot.spec.joints):
        lim = jt.limits
        if lim.lower is not None:
            assert lim.lower <= ref.q[:, i].min() and ref.q[:, i].max() <= lim.upper, jt.name


# -- the reference must respect the joint limits -----------------------------------------------------------------

def _synthetic_reference(q):
    from mmgen.sim import Reference
    k = len(q)
    t = np.arange(k) * 0.1
    z = np.zeros((k, 3))
    return Reference(t=t, q=np.asarray(q, dtype=float), qd=np.zeros_like(q), qdd=np.zeros_like(q), p=z, pd=z, pdd=z,
                     fk_error=0.0)


def _path_check_message(mm_robot, edit) -> str | None:
    from mmgen import SpecError
    from mmgen.study.conditions import check_reference
    from mmgen.study.scenario import PAPER
    q = np.tile(np.asarray(PathSpec().q_rest, dtype=float), (11, 1))
    edit(q)
    try:
        check_reference(PAPER, mm_robot, _synthetic_reference(q))
    except SpecError as exc:
        return str(exc)
    return None


def _set(q, rows, j, values):
    q[rows, j] = values


@pytest.mark.parametrize("edit,expect", [
    (lambda q: _set(q, slice(3, 8), 3, [0.45, 0.6, 0.7, 0.6, 0.45]),
     r"<builtin>: path: q_d of joint d1 reaches 0\.7 m at t = 0\.5 s, beyond its upper limit 0\.4 m \(robot .*"
     r"mobile_manipulator\.toml\) from t = 0\.3 s on"),
    (lambda q: _set(q, slice(8, 10), 5, [-2.2, -2.3]),
     r"path: q_d of joint theta3 reaches -2\.3 rad at t = 0\.9 s, beyond its lower limit -2 rad .* from t = 0\.8 s on"),
    (lambda q: _set(q, slice(0, 11), 6, 2.6),
     r"path\.q_rest: q_d of joint theta4 reaches 2\.6 rad .*upper limit 2\.5 rad.*it starts beyond it, at "
     r"path\.q_rest = 2\.6 rad: .*move path\.q_rest"),
    (lambda q: (_set(q, slice(2, 4), 0, 25.0), _set(q, slice(5, 6), 3, -0.1)),
     r"joint x reaches 25 m at t = 0\.2 s, beyond its upper limit 20 m .*; d1 also leave"),
], ids=["upper-d1", "lower-theta3", "at-the-start", "two-joints"])
def test_a_reference_beyond_a_joint_limit_is_refused_naming_joint_limit_value_and_time(mm_robot, edit, expect):
    msg = _path_check_message(mm_robot, edit)
    assert msg is not None and re.search(expect, msg), msg


@pytest.mark.parametrize("edit", [
    lambda q: _set(q, slice(0, 11), 2, 100.0),            # psi is continuous: no position limits
    lambda q: _set(q, slice(4, 5), 3, 0.4 + 1e-12),       # on the limit, to round-off
    lambda q: _set(q, slice(4, 5), 5, -2.0),
], ids=["unlimited-psi", "round-off", "exactly-on-the-limit"])
def test_a_reference_within_the_limits_passes(mm_robot, edit):
    assert _path_check_message(mm_robot, edit) is None


@pytest.mark.parametrize("text,field,joint,side", [
    ("[path]\namplitude = [0.8, 0.4, 10.0]\n", "path", "d1", "upper"),   # the issue's case: 8.93 m on 0.4 m
    ("[path]\namplitude = [0.8, 0.4, 0.5]\n", "path", "d1", "upper"),
    ("[path]\namplitude = [3.0, 0.4, 0.1]\n", "path", "d1", "lower"),    # a wider base sweep lowers the lift
    ("[path]\nq_rest = [0, 0, 0, 0.5, 0, 0.6, 0.9]\n", "path.q_rest", "d1", "upper"),
    ("[path]\nq_rest = [0, 0, 0, 0.2, 0, 2.1, 0.9]\n", "path.q_rest", "theta3", "upper"),
], ids=["amplitude-z-10", "amplitude-z-0.5", "amplitude-x-3", "q_rest-d1", "q_rest-theta3"])
def test_scenarios_whose_path_leaves_the_joint_limits_are_refused_before_any_rollout(mm_robot, tmp_path, text, field,
                                                                                      joint, side):
    from mmgen import SpecError
    from mmgen.study import prepare
    from mmgen.study.scenario import load_scenario
    f = tmp_path / "far.toml"
    f.write_text(text)
    with pytest.raises(SpecError) as exc:
        prepare(load_scenario(f), mm_robot, backend="casadi")
    msg = str(exc.value)
    assert msg.startswith(f"{f}: {field}: q_d of joint {joint} reaches ") and f"beyond its {side} limit" in msg, msg
    assert " at t = " in msg, msg


def test_the_cli_refuses_the_issues_path_with_one_line_and_exit_3(tmp_path, capsys):
    from mmgen.cli import main
    f = tmp_path / "tall.toml"
    f.write_text("[path]\namplitude = [0.8, 0.4, 10.0]\n")
    code = main(["compare", "--scenario", str(f), "--out", str(tmp_path / "out"), "--backend", "casadi"])
    err = capsys.readouterr().err
    errors = [ln for ln in err.splitlines() if ln.startswith("mmgen: error:")]
    assert code == 3 and len(errors) == 1 and "Traceback" not in err, err
    assert "path: q_d of joint d1 reaches 8.9" in errors[0] and "upper limit 0.4 m" in errors[0], errors[0]
    assert "mmgen: running" not in err and not (tmp_path / "out").exists()


def test_the_paper_and_nominal_references_stay_within_the_limits(mm_robot):
    from mmgen.study.conditions import check_reference
    from mmgen.study.scenario import NOMINAL, PAPER
    ref = resolve(mm_robot.registry(), mm_robot.params, PAPER.path, PAPER.dt)
    for sc in (PAPER, NOMINAL):  # the same path; nominal changes the plant only
        assert sc.path == PAPER.path
        check_reference(sc, mm_robot, ref)


@pytest.mark.parametrize("amplitude", [(0.05, 0.05, 0.02), (0.3, 0.2, 0.1), (0.8, 0.4, 0.1)])
def test_a_path_beyond_the_arms_reach_is_refused_naming_the_singularity(amplitude):
    """A 3-joint arm of 0.4 m reach (two 0.2 m links from a shoulder at z = 0.1 m) on paths that leave its
    reach: the elbow straightens, the Jacobian loses rank and the resolution runs away. Geometry says when the
    path first leaves the reach; the breakdown is reported there (not as a NaN distance), naming the elbow."""
    import types

    from mmgen import SpecError, load_robot
    from mmgen.sim.trajectory import path_position
    from mmgen.study.conditions import check_reference
    robot = load_robot(Path(__file__).parent / "data" / "arm3.toml")
    spec = PathSpec(duration=20.0, amplitude=amplitude, q_rest=(0.0, 0.5, 0.8))
    ref = resolve(robot.registry("inputs"), robot.params, spec, DT)
    t = np.arange(0, 20.0, 1e-3)
    p0 = np.asarray(robot.dynamics(backend="casadi").fk(np.asarray(spec.q_rest))).ravel()
    p = path_position(t, spec, p0)[0].T
    reach = np.linalg.norm(p - [0.0, 0.0, 0.1], axis=1)
    t_out = t[np.argmax(reach > 0.4)]  # first time the path is beyond the arm's reach
    assert reach.max() > 0.4
    bd = ref.breakdown
    assert bd is not None and robot.joint_names[bd["joint"]] == "elbow"
    assert t_out - 0.05 <= bd["t"] <= t_out + 0.5, (t_out, bd)
    assert bd["sigma_min"] < 0.01  # m/rad: rank lost (it is about 0.2 at the start posture)
    with pytest.raises(SpecError, match=r"s\.toml: path: .*breaks down at t = [\d.]+ s: joint elbow runs away"):
        check_reference(types.SimpleNamespace(source="s.toml"), robot, ref)


def test_a_reachable_path_of_the_same_arm_has_no_breakdown():
    from mmgen import load_robot
    robot = load_robot(Path(__file__).parent / "data" / "arm3.toml")
    ref = resolve(robot.registry("inputs"), robot.params, PathSpec(20.0, (0.02, 0.02, 0.01), (0.0, 0.5, 0.8)), DT)
    assert ref.breakdown is None and ref.fk_error < 1e-6
