"""The README's trajectory optimisation, as a problem to time and to test: ipopt on compiled against SX functions.

:func:`reach_problem` builds the README's example (the built-in robot reaches an
end-effector goal from rest and stops there; direct multiple shooting in
``casadi.Opti``, ``step_rk4`` substeps in each interval, torque and velocity limits
from the robot file) on the functions of any :class:`~mmgen.functions.numeric.Dynamics`;
:func:`ipopt_timing` solves it with the compiled functions (``backend="c"``, whose
derivatives are compiled C) and with the SX functions (``backend="casadi"``) under
the same ipopt options, with the exact Hessian and with ipopt's limited-memory
(L-BFGS) approximation, and reports the time per iteration side by side and how
far the iterates of the two are apart.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass

import casadi as ca
import numpy as np

__all__ = ["ReachProblem", "reach_problem", "ipopt_timing", "receding_horizon", "HESSIANS"]

log = logging.getLogger(__name__)

#: ipopt's ``hessian_approximation`` options measured.
HESSIANS = ("exact", "limited-memory")


@dataclass
class ReachProblem:
    """A reach-and-stop trajectory optimisation in ``casadi.Opti``.

    Attributes
    ----------
    opti : casadi.Opti
        The problem, solver not yet chosen.
    X : casadi.MX, (2 nv, N + 1)
        States (q, qd) at the interval boundaries, m or rad and m/s or rad/s.
    U : casadi.MX, (nv, N)
        Joint forces held over each interval, N or N m.
    goal : (3,) array
        End-effector position to reach, m.
    dt : float
        Interval length, s.
    tau_max, v_max : (nv,) arrays
        The robot file's effort (N or N m) and velocity (m/s or rad/s) limits.
    """

    opti: ca.Opti
    X: ca.MX
    U: ca.MX
    goal: np.ndarray
    dt: float
    tau_max: np.ndarray
    v_max: np.ndarray


def _interval(step, p, h: float, substeps: int) -> ca.Function:
    """``x_next = interval(x, u)``: ``substeps`` calls of ``step`` (``step_rk4``) of h (s), u held."""
    x, u = ca.MX.sym("x", step.numel_in(0)), ca.MX.sym("u", step.numel_in(1))
    xk = x
    for _ in range(substeps):
        xk = step(xk, u, h, p)
    return ca.Function("interval", [x, u], [xk])


def _step_of(dyn):
    if "step_rk4" not in dyn.functions:
        raise ValueError("the MPC problems need the discrete-time steps: pass robot.dynamics(steps=True)")
    return dyn.functions["step_rk4"]


def reach_problem(robot, dyn, N: int = 30, T: float = 1.5, substeps: int = 2) -> ReachProblem:
    """The README's example problem on the functions of ``dyn``.

    Parameters
    ----------
    robot : mmgen.Robot
        A robot whose joints have one coordinate each, with effort and velocity limits.
    dyn : mmgen.functions.numeric.Dynamics
        Its dynamics with the steps (``robot.dynamics(steps=True)``: ``dyn.functions["step_rk4"]``
        and ``["fk"]`` go into the graph).
    N : int
        Shooting intervals.
    T : float
        Horizon, s.
    substeps : int
        RK4 steps per interval.

    Returns
    -------
    ReachProblem
    """
    step, fk, p = _step_of(dyn), dyn.functions["fk"], dyn.params
    n = robot.n
    h = T / N / substeps
    tau_max = np.array([j.limits.effort for j in robot.spec.joints], dtype=float)
    v_max = np.array([j.limits.velocity for j in robot.spec.joints], dtype=float)
    goal = np.array(fk(np.full(n, 0.3), p)).ravel()
    interval = _interval(step, p, h, substeps)
    opti = ca.Opti()
    X, U = opti.variable(2 * n, N + 1), opti.variable(n, N)
    opti.subject_to(X[:, 0] == 0)
    opti.subject_to(X[:, 1:] == interval.map(N)(X[:, :-1], U))
    opti.subject_to(opti.bounded(-tau_max, U, tau_max))
    opti.subject_to(opti.bounded(-v_max, X[n:, :], v_max))
    opti.subject_to(fk(X[:n, N], p) == goal)
    opti.subject_to(X[n:, N] == 0)
    opti.minimize(T / N * ca.sumsqr(U / tau_max))
    return ReachProblem(opti, X, U, goal, T / N, tau_max, v_max)


def _solve(robot, dyn, hessian: str, max_iter: int) -> dict:
    pb = reach_problem(robot, dyn)
    opts = {"print_level": 0, "sb": "yes", "max_iter": max_iter}
    if hessian != "exact":
        opts["hessian_approximation"] = hessian
    pb.opti.solver("ipopt", {"print_time": False}, opts)
    t0 = time.perf_counter()
    try:
        sol = pb.opti.solve()
        value, stats = sol.value, sol.stats()
    except RuntimeError:  # max_iter reached: the iterate is still there
        value, stats = pb.opti.debug.value, pb.opti.stats()
    wall = time.perf_counter() - t0
    return {"x": np.r_[np.ravel(value(pb.X)), np.ravel(value(pb.U))], "iterations": int(stats["iter_count"]),
            "seconds": wall, "status": stats["return_status"],
            "evaluation_seconds": {k[len("t_wall_"):]: float(stats[k]) for k in stats
                                   if k.startswith("t_wall_nlp_")}}


def ipopt_timing(repeats: int = 2, compare_at: int = 10) -> list[dict]:
    """Time per ipopt iteration of the README's problem, compiled against SX functions.

    Parameters
    ----------
    repeats : int
        Solves per backend and Hessian option, the backends taking turns; the fastest is
        reported (the first of each warms up and is not counted when ``repeats`` > 1).
    compare_at : int
        The iterates of the two backends are compared after this many iterations (a run
        stopped there) and at the solution.

    Returns
    -------
    list of dict
        One per Hessian option: ``hessian``, per backend (``c``, ``casadi``) ``iterations``,
        ``seconds``, ``per_iteration`` (s), ``status`` and ``evaluation_seconds`` (ipopt's
        callbacks), ``ratio`` (c / casadi per iteration), ``iterate_diff`` (max abs difference at
        iteration ``compare_at``), ``iterate_scale`` (the SX iterate's largest entry there) and
        ``solution_diff``.
    """
    import mmgen
    robot = mmgen.load_robot("mobile_manipulator")
    dyns = {"c": robot.dynamics(backend="c", steps=True), "casadi": robot.dynamics(backend="casadi", steps=True)}
    rows = []
    for hessian in HESSIANS:
        row = {"hessian": hessian}
        runs: dict = {backend: [] for backend in dyns}
        # The backends take turns, so that a slow spell of a shared machine falls on both.
        for _ in range(max(1, repeats)):
            for backend, dyn in dyns.items():
                log.info("ipopt (%s Hessian) on the %s functions", hessian, backend)
                runs[backend].append(_solve(robot, dyn, hessian, 3000))
        for backend in dyns:
            best = min(runs[backend][1:] or runs[backend], key=lambda r: r["seconds"])
            best["per_iteration"] = best["seconds"] / max(1, best["iterations"])
            row[backend] = best
        early = [_solve(robot, dyn, hessian, compare_at)["x"] for dyn in dyns.values()]
        row["compare_at"] = compare_at
        row["iterate_diff"] = float(np.max(np.abs(early[0] - early[1])))
        row["iterate_scale"] = float(max(1e-300, np.max(np.abs(early[1]))))
        row["solution_diff"] = float(np.max(np.abs(row["c"]["x"] - row["casadi"]["x"])))
        row["ratio"] = row["c"]["per_iteration"] / row["casadi"]["per_iteration"]
        for backend in dyns:
            del row[backend]["x"]
        rows.append(row)
    return rows


def receding_horizon(seconds: float = 3.0, period: float = 0.05, horizon: int = 20, substeps: int = 2,
                     friction: bool = True) -> dict:
    """A receding-horizon MPC of the built-in robot closed around mmgen's compiled plant.

    Every ``period`` the controller solves, from the plant's measured state, a
    ``horizon``-interval problem on the compiled ``step_rk4`` (multiple shooting, ``substeps``
    RK4 steps per interval, the robot file's torque and velocity limits; cost: squared
    end-effector distance to the goal of :func:`reach_problem` and velocities at every
    interval, normalised torques), warm-started from the previous solution shifted by one
    interval, and applies its first torque over the period. The plant is
    ``robot.plant(dt=period, substeps=4 * substeps, friction=friction)``: with friction
    (which the controller's model lacks) it is the mismatch a real robot would show.

    Parameters
    ----------
    seconds : float
        Simulated time, s.
    period : float
        Control period and shooting interval, s.
    horizon : int
        Shooting intervals.
    substeps : int
        RK4 steps per interval in the controller's model.
    friction : bool
        Whether the plant has the robot file's joint friction.

    Returns
    -------
    dict
        ``solve_s`` (list, wall time of each solve, s), ``iterations`` (list), ``distance`` (list,
        end-effector distance to the goal at each period's start, m), ``final_distance`` (m),
        ``final_speed`` (largest joint speed at the end), ``peak_effort`` (largest |tau| / limit), and
        the settings.
    """
    import mmgen
    robot = mmgen.load_robot("mobile_manipulator")
    dyn = robot.dynamics(backend="c", steps=True)
    fk, p = dyn.functions["fk"], dyn.params
    n, h = robot.n, period / substeps
    tau_max = np.array([j.limits.effort for j in robot.spec.joints], dtype=float)
    v_max = np.array([j.limits.velocity for j in robot.spec.joints], dtype=float)
    goal = np.array(fk(np.full(n, 0.3), p)).ravel()
    interval = _interval(_step_of(dyn), p, h, substeps)
    opti = ca.Opti()
    X, U, x0 = opti.variable(2 * n, horizon + 1), opti.variable(n, horizon), opti.parameter(2 * n)
    opti.subject_to(X[:, 0] == x0)
    opti.subject_to(X[:, 1:] == interval.map(horizon)(X[:, :-1], U))
    opti.subject_to(opti.bounded(-tau_max, U, tau_max))
    opti.subject_to(opti.bounded(-v_max, X[n:, 1:], v_max))
    dist = ca.vertcat(*[ca.sumsqr(fk(X[:n, k], p) - goal) for k in range(1, horizon + 1)])
    opti.minimize(period * (100.0 * ca.sum1(dist) + 0.1 * ca.sumsqr(X[n:, 1:]) + ca.sumsqr(U / tau_max)))
    # Warm-started solves start near the optimum: a small initial barrier parameter keeps ipopt there.
    opti.solver("ipopt", {"print_time": False}, {"print_level": 0, "sb": "yes", "max_iter": 200,
                                                 "mu_init": 1e-3, "warm_start_init_point": "yes"})
    plant = robot.plant(dt=period, substeps=4 * substeps, friction=friction)
    q, v = np.zeros(n), np.zeros(n)
    solve_s, iters, distance, taus = [], [], [], []
    Xg, Ug, lam = np.zeros((2 * n, horizon + 1)), np.zeros((n, horizon)), None
    for k in range(int(round(seconds / period))):
        opti.set_value(x0, np.r_[q, v])
        opti.set_initial(X, Xg)
        opti.set_initial(U, Ug)
        if lam is not None:
            opti.set_initial(opti.lam_g, lam)
        t0 = time.perf_counter()
        sol = opti.solve()
        solve_s.append(time.perf_counter() - t0)
        iters.append(int(sol.stats()["iter_count"]))
        Xs, Us = np.asarray(sol.value(X)).reshape(2 * n, -1), np.asarray(sol.value(U)).reshape(n, -1)
        lam = sol.value(opti.lam_g)
        tau = Us[:, 0]
        distance.append(float(np.linalg.norm(dyn.fk(q) - goal)))
        run = plant.run(q, v, tau[None, :])
        q, v = run.q[-1], run.v[-1]
        taus.append(tau)
        # Warm start: the solution shifted by one interval, its last interval repeated.
        Xg, Ug = np.c_[Xs[:, 1:], Xs[:, -1:]], np.c_[Us[:, 1:], Us[:, -1:]]
        if k % 10 == 0:
            log.info("MPC t = %.2f s: %.1f ms, %d iterations, distance %.3g m", k * period, 1e3 * solve_s[-1],
                     iters[-1], distance[-1])
    return {"seconds": seconds, "period": period, "horizon": horizon, "substeps": substeps, "friction": friction,
            "solve_s": solve_s, "iterations": iters, "distance": distance,
            "final_distance": float(np.linalg.norm(dyn.fk(q) - goal)), "final_speed": float(np.max(np.abs(v))),
            "peak_effort": float(np.max(np.abs(np.array(taus)) / tau_max))}
