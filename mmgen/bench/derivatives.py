"""The derivatives section of the benchmarks: mmgen's analytic derivatives against Pinocchio's, and AD.

For each robot (the built-in one, seeded random chains and a tree of the
scaling set, and floating trees and solo12 under a free-flyer):

1. agreement first: mmgen's ``rnea_derivatives`` and ``fd_derivatives``, and
   the cpin anchor's ``computeRNEADerivatives`` and ``computeABADerivatives``
   on CasADi SX, against Pinocchio's from Python on the same model, at a seeded
   random state (every count below is of functions that passed);
2. operation counts after ``casadi.cse`` (:func:`mmgen.functions.op_count`),
   ``inputs`` mode, beside CasADi's automatic differentiation of mmgen's own
   ``fd`` and ``rnea`` (``casadi.jacobian`` with respect to (q, qd, tau) and
   (q, qd, qdd));
3. per call from Python: ``dyn.rnea_derivatives`` and ``dyn.fd_derivatives``
   of ``robot.dynamics(derivatives=True)`` (compiled C) beside
   ``pin.computeRNEADerivatives`` and ``pin.computeABADerivatives``, interleaved
   (:func:`mmgen.bench.floating.time_interleaved`);
4. ipopt on the README's trajectory optimisation with the compiled functions
   (compiled derivatives) against the SX functions (:mod:`mmgen.bench.mpc`).

``python -m mmgen.bench.report --section derivatives --markdown BENCHMARKS.md``
measures and writes this section alone; ``mmgen bench`` measures it with the rest.
"""

from __future__ import annotations

import logging
import time

import casadi as ca
import numpy as np

from ..functions.registry import op_count
from .cases import AGREE_RTOL, Case, agree
from .markdown import section_head
from .scaling import SCALING_NS

__all__ = ["SECTION_TITLE", "derivatives_section", "derivatives_markdown"]

log = logging.getLogger(__name__)

SECTION_TITLE = "Analytic derivatives against Pinocchio's"
#: The scaling set's chains (``random_chain(n, 1)``, every n of :data:`mmgen.bench.scaling.SCALING_NS`) and tree
#: measured here; ``quick`` (CI) measures :data:`QUICK_CHAIN_NS` only.
CHAIN_NS = SCALING_NS
QUICK_CHAIN_NS = (4, 7)
TREE_N = 12
PAIRS = (("rnea_derivatives", "rnea_derivatives", "rnea"), ("fd_derivatives", "fd_derivatives", "fd"))


def _subjects(quick: bool) -> list[dict]:
    """(name, robot, Pinocchio model, q mapping) of every robot of the section."""
    import mmgen
    from mmgen.robot import Robot

    from .chains import random_chain
    from .floating import floating_tree_robot, pinocchio_tree_model, random_floating_tree, robots_dir, subjects
    from .pinocchio import PinRef
    out = []
    robots = [("mobile_manipulator", mmgen.load_robot("mobile_manipulator"))]
    robots += [(f"chain{n}", Robot(random_chain(n, 1))) for n in (QUICK_CHAIN_NS if quick else CHAIN_NS)]
    robots += [(f"tree{TREE_N}", Robot(random_chain(TREE_N, 1, tree=True)))]
    for name, robot in robots:
        out.append({"name": name, "robot": robot, "ref": PinRef(robot, p=robot.params), "floating": False})
    tree = floating_tree_robot(12)
    out.append({"name": "ftree12", "robot": tree, "model": pinocchio_tree_model(random_floating_tree(12)),
                "floating": True})
    if robots_dir() is not None and not quick:
        (s,) = subjects(names=["solo12"])
        out.append({"name": "solo12", "robot": s.robot, "model": s.model, "floating": True, "subject": s})
    return out


def _cpin(sub: dict):
    from .cpin import cpin_functions, cpin_functions_for_model
    from .floating import payload_of
    if sub["floating"]:
        return cpin_functions_for_model(sub["model"], "inputs", payload=payload_of(sub["robot"], sub["model"]))
    return cpin_functions(sub["robot"], "inputs")


def _pin_derivatives(sub: dict, q, v, x, which: str):
    """Pinocchio's derivatives from Python in mmgen's order."""
    import pinocchio as pin
    if not sub["floating"]:
        ref = sub["ref"]
        return ref.rnea_derivatives(q, v, x) if which == "rnea" else ref.fd_derivatives(q, v, x)
    from .floating import _pin_q
    model = sub["model"]
    data = model.createData()
    qp = _pin_q(sub["robot"], model, q)
    if which == "rnea":
        # Copies: the returned arrays are views into data, which dies with this call.
        dq, dv, da = (np.array(m) for m in pin.computeRNEADerivatives(model, data, qp, v, x))
        return dq, dv, np.triu(da) + np.triu(da, 1).T
    pin.computeABADerivatives(model, data, qp, v, x)
    return data.ddq_dq.copy(), data.ddq_dv.copy(), np.triu(data.Minv) + np.triu(data.Minv, 1).T


def _cpin_derivatives(sub: dict, cm, q, v, x, which: str):
    """The anchor's derivatives at mmgen's state, in mmgen's order."""
    f = cm.functions[f"{which}_derivatives"]
    order = np.asarray(cm.order)
    if sub["floating"]:
        from .floating import _pin_q
        qp = _pin_q(sub["robot"], sub["model"], q)
        return [np.asarray(o) for o in f(qp, v, x, cm.params)]

    def perm(y):  # mmgen's joint order -> Pinocchio's velocity order
        out = np.empty_like(y)
        out[order] = y
        return out

    outs = f(perm(q), perm(v), perm(x), cm.params)
    return [np.asarray(o)[np.ix_(order, order)] for o in outs]


def _ad_counts(reg, nv: int) -> dict:
    """Operations of CasADi's AD of mmgen's fd (w.r.t. q, qd, tau) and rnea (w.r.t. q, qd, qdd)."""
    out = {}
    for name in ("fd", "rnea"):
        f = reg[name].function
        q, v, x = ca.SX.sym("q", f.size1_in(0)), ca.SX.sym("v", nv), ca.SX.sym("x", nv)
        p = ca.SX.sym("p", f.size1_in(3))
        y = f(q, v, x, p)
        out[name] = op_count(ca.Function(f"ad_{name}", [q, v, x, p], [ca.jacobian(y, ca.vertcat(q, v, x))]))
    return out


def measure(sub: dict, seed: int = 7) -> tuple[dict, str | None]:
    """Agreement, then operation counts, of one robot.

    Parameters
    ----------
    sub : dict
        One robot of the section (``name``, ``robot``, and its Pinocchio reference).
    seed : int
        Of the random state of the agreement check.

    Returns
    -------
    (dict, str or None)
        The row, and why the cpin anchor is missing (None where it ran).
    """
    from .cpin import AnchorUnavailable
    robot = sub["robot"]
    t0 = time.perf_counter()
    reg = robot.registry("inputs", derivatives=True)
    derive_s = time.perf_counter() - t0
    try:
        cm, why = _cpin(sub), None
    except AnchorUnavailable as exc:
        cm, why = None, str(exc)
    rng = np.random.default_rng([seed, robot.nv])
    q = robot.random_configuration(rng)
    v, a, tau = rng.uniform(-2, 2, robot.nv), rng.uniform(-5, 5, robot.nv), rng.uniform(-20, 20, robot.nv)
    err = {}
    for mine, _, which in PAIRS:
        x = a if which == "rnea" else tau
        want = _pin_derivatives(sub, q, v, x, which)
        got = reg[mine].function(q, v, x, robot.params)
        for g, w, part in zip(got, want, ("dq", "dv", "last")):
            agree(f"{sub['name']} {mine} {part}", np.asarray(g), w)
        err[f"mmgen {which}"] = max(float(np.max(np.abs(np.asarray(g) - w)) / max(1.0, np.max(np.abs(w))))
                                    for g, w in zip(got, want))
        if cm is not None:
            theirs = _cpin_derivatives(sub, cm, q, v, x, which)
            for g, w, part in zip(theirs, want, ("dq", "dv", "last")):
                agree(f"{sub['name']} cpin {which} {part}", g, w)
            err[f"cpin {which}"] = max(float(np.max(np.abs(g - w)) / max(1.0, np.max(np.abs(w))))
                                       for g, w in zip(theirs, want))
    row = {"robot": sub["name"], "nq": robot.nq, "nv": robot.nv, "floating": sub["floating"], "agreement": err,
           "derive_s": derive_s,
           "mmgen": {k: op_count(reg[k].function) for k in ("rnea_derivatives", "fd_derivatives", "rnea", "fd")},
           "cpin": None if cm is None else {k: op_count(cm.functions[k])
                                            for k in ("rnea_derivatives", "fd_derivatives")},
           "ad": _ad_counts(reg, robot.nv)}
    return row, why


def call_cases(sub: dict, seed: int = 9) -> list[Case]:
    """Per-call cases: mmgen's compiled derivatives and Pinocchio's from Python, each checked first.

    Parameters
    ----------
    sub : dict
        One robot of the section.
    seed : int
        Of the random state.

    Returns
    -------
    list of Case
    """
    import pinocchio as pin
    robot = sub["robot"]
    rng = np.random.default_rng([seed, robot.nv])
    q = robot.random_configuration(rng)
    v, a, tau = rng.uniform(-2, 2, robot.nv), rng.uniform(-5, 5, robot.nv), rng.uniform(-20, 20, robot.nv)
    dyn = robot.dynamics(backend="c", derivatives=True)
    if sub["floating"]:
        from .floating import _pin_q
        model, qp, iv = sub["model"], _pin_q(robot, sub["model"], q), np.arange(robot.nv)
    else:
        ref = sub["ref"]
        model, qp, iv = ref.model, ref.config(q), ref.iv
    data = model.createData()

    def pv(x):
        out = np.empty(model.nv)
        out[iv] = x
        return out

    va, aa, ta = pv(v), pv(a), pv(tau)
    cases = []
    calls = (("rnea", lambda: dyn.rnea_derivatives(q, v, a),
              lambda: pin.computeRNEADerivatives(model, data, qp, va, aa)),
             ("fd", lambda: dyn.fd_derivatives(q, v, tau),
              lambda: pin.computeABADerivatives(model, data, qp, va, ta)))
    for which, mine, call_pin in calls:
        x = a if which == "rnea" else tau
        want = _pin_derivatives(sub, q, v, x, which)
        group = f"{sub['name']} per call: {which}_derivatives"
        cases.append(Case(group, "mmgen C (Python)", mine,
                          lambda mine=mine, want=want, w=group: [agree(w, g, ww) for g, ww in zip(mine(), want)],
                          note="inputs mode, default p"))
        cases.append(Case(group, "Pinocchio (Python)", call_pin, lambda: None,
                          note="pre-created Data, configuration converted once (the reference of the check)"))
    return cases


def derivatives_section(quick: bool = False, per_call: bool = True, repeats: int = 15, ipopt: bool = True) -> dict:
    """Measure the section (see the module docstring).

    Parameters
    ----------
    quick : bool
        Chains of 4 and 7 joints, the tree and ftree12 only, fewer timing rounds.
    per_call : bool
        Time the calls from Python (else counts only).
    repeats : int
        Timing rounds.
    ipopt : bool
        Time ipopt on the README's trajectory optimisation (:func:`mmgen.bench.mpc.ipopt_timing`).

    Returns
    -------
    dict
        ``rows`` (per robot), ``messages`` (why the anchor is missing), ``per_call`` (timing rows),
        ``ipopt`` (rows of :func:`mmgen.bench.mpc.ipopt_timing`, or empty).
    """
    from .floating import time_interleaved
    subs = _subjects(quick)
    rows, msgs = [], {}
    for k, sub in enumerate(subs, 1):
        log.info("derivatives: %s (nv %d), %d of %d", sub["name"], sub["robot"].nv, k, len(subs))
        row, why = measure(sub)
        rows.append(row)
        if why:
            msgs[sub["name"]] = why
    timing = []
    if per_call:
        cases = [c for sub in subs if sub["name"] in ("mobile_manipulator", "chain7", "solo12", "ftree12")
                 for c in call_cases(sub)]
        timing = [dict(r.__dict__) for r in time_interleaved(cases, 5 if quick else repeats)]
    solves, loop = [], None
    if ipopt:
        from .mpc import ipopt_timing, receding_horizon
        log.info("derivatives: ipopt on the README's trajectory optimisation, compiled and SX functions")
        solves = ipopt_timing(repeats=2 if quick else 3)
        log.info("derivatives: receding-horizon MPC around the compiled plant")
        loop = receding_horizon(1.0 if quick else 3.0)
    return {"quick": quick, "rows": rows, "messages": msgs, "per_call": timing, "ipopt": solves, "mpc": loop}


def _ratio(mine: int, theirs: int | None) -> str:
    return "-" if not theirs else f"{mine} / {theirs} ({mine / theirs:.2f})"


def _t(s: float) -> str:
    return f"{s * 1e6:.3g} us"


def derivatives_markdown(rep: dict, command: str | None = None) -> list[str]:
    """The section's markdown from a measured report.

    Parameters
    ----------
    rep : dict
        A report holding ``derivatives`` (from :func:`derivatives_section`) and the machine
        (``date``, ``commit``, ``cpu``, ``cores``).
    command : str or None
        The command that measured this section alone, quoted in it.

    Returns
    -------
    list of str
        Markdown lines, starting with an empty line and the section's heading.
    """
    sec = rep["derivatives"]
    cmd = command or "python -m mmgen.bench.report --section derivatives --markdown BENCHMARKS.md"
    L = section_head(rep, SECTION_TITLE, cmd) + [
         "`rnea_derivatives(q, qd, qdd)` (dtau/dq, dtau/dqd, M) and `fd_derivatives(q, qd, tau)` (dqdd/dq, "
         "dqdd/dqd, M^-1) of `robot.registry('inputs', derivatives=True)`, derived by recursion over the tree "
         "(mmgen.symbolic.derivatives), against cpin: Pinocchio's `computeRNEADerivatives` and "
         "`computeABADerivatives` on CasADi SX (`mmgen.bench.cpin`), and against CasADi's automatic "
         "differentiation of mmgen's own `rnea` and `fd` (`casadi.jacobian` with respect to (q, qd, qdd) and "
         "(q, qd, tau)). `inputs` mode: inertias, gravity and the payload are inputs of all. Robots: the "
         "built-in one, seeded random chains `random_chain(n, 1)` and a tree `random_chain(12, 1, tree=True)` "
         "of the scaling set, the floating tree `ftree12` and solo12 with a free-flyer. Every count is "
         "`casadi.Function.n_instructions` after `casadi.cse`, arithmetic only, of functions that agreed with "
         "Pinocchio's from Python at a seeded random state first (largest error relative to max(1, |Pinocchio|) "
         f"in the table; tolerance {AGREE_RTOL:g}).", "",
         "| robot | nq / nv | rnea_derivatives: mmgen / cpin | fd_derivatives: mmgen / cpin | "
         "fd_derivatives / AD of fd | rnea_derivatives / AD of rnea | mmgen fd, rnea | "
         "agreement: mmgen rnea, cpin rnea, mmgen fd, cpin fd |",
         "|---|---|---|---|---|---|---|---|"]
    over, ad_over = [], []
    for r in sec["rows"]:
        m, c, ad = r["mmgen"], r["cpin"], r["ad"]
        cr = None if c is None else c["rnea_derivatives"]
        cf = None if c is None else c["fd_derivatives"]
        agreement = ", ".join(f"{v:.1e}" for v in r["agreement"].values())
        L.append(f"| {r['robot']} | {r['nq']} / {r['nv']} | {_ratio(m['rnea_derivatives'], cr)} | "
                 f"{_ratio(m['fd_derivatives'], cf)} | {m['fd_derivatives']} / {ad['fd']} "
                 f"({m['fd_derivatives'] / ad['fd']:.2f}) | {m['rnea_derivatives']} / {ad['rnea']} "
                 f"({m['rnea_derivatives'] / ad['rnea']:.2f}) | {m['fd']}, {m['rnea']} | {agreement} |")
        for k, theirs in (("rnea_derivatives", cr), ("fd_derivatives", cf)):
            if theirs and m[k] > theirs:
                over.append(f"{k} on {r['robot']} {m[k]} against {theirs} ({m[k] / theirs:.2f}x)")
        if m["fd_derivatives"] > 0.5 * ad["fd"]:
            ad_over.append(f"{r['robot']} {m['fd_derivatives'] / ad['fd']:.2f}x")
    for name, why in sec["messages"].items():
        L += ["", f"cpin is missing on {name}: {why}"]
    if sec["per_call"]:
        L += ["", "Per call from Python, median (min - max) over rounds in which every implementation runs a "
              "batch in turn; mmgen's compiled C (`robot.dynamics(derivatives=True)`, inputs mode) checked "
              "against Pinocchio first; Pinocchio's functions with a pre-created `Data`:", "",
              "| function | mmgen C (Python) | Pinocchio (Python) | mmgen / Pinocchio |", "|---|---|---|---|"]
        by = {}
        for t in sec["per_call"]:
            by.setdefault(t["group"], {})[t["name"]] = t
        for group, impls in by.items():
            mm, pp = impls.get("mmgen C (Python)"), impls.get("Pinocchio (Python)")
            if mm and pp:
                L.append(f"| {group} | {_t(mm['median_s'])} ({_t(mm['min_s'])} - {_t(mm['max_s'])}) | "
                         f"{_t(pp['median_s'])} ({_t(pp['min_s'])} - {_t(pp['max_s'])}) | "
                         f"{mm['median_s'] / pp['median_s']:.2f} |")
    ipopt_over = []
    if sec.get("ipopt"):
        L += ["", "ipopt on the README's trajectory optimisation (the built-in robot reaches an end-effector goal "
              "and stops, 30 shooting intervals of 2 `step_rk4` steps, torque and velocity limits; "
              "`mmgen.bench.mpc.reach_problem`): the same problem built on `robot.dynamics(steps=True).functions` "
              "(compiled C with compiled derivatives) and on `robot.dynamics(backend='casadi', steps=True)"
              ".functions` (SX, CasADi's virtual machine), both with mmgen's routing options "
              "(`mmgen.functions.routing`), the same ipopt options; wall time per iteration of the fastest of "
              "several solves (the backends taking turns; the first of each, a warm-up, not counted), "
              "of which ipopt's callbacks (`t_wall_nlp_*`: constraints, their Jacobian, the Lagrangian's "
              "Hessian); the rest is ipopt's own work (linear algebra), the same for both. Iterates: largest "
              "difference of the two after the given number of iterations (absolute, and relative to the "
              "iterate's largest entry, a torque in N m) and at the solution.", "",
              "| Hessian | iterations: C, SX | per iteration: C | per iteration: SX | C / SX | "
              "callbacks per iteration: C, SX | iterates apart (iteration): absolute, relative | solutions apart |",
              "|---|---|---|---|---|---|---|---|"]
        for r in sec["ipopt"]:
            c, x = r["c"], r["casadi"]
            cb = [sum(b["evaluation_seconds"].values()) / max(1, b["iterations"]) for b in (c, x)]
            L.append(f"| {r['hessian']} | {c['iterations']}, {x['iterations']} | {c['per_iteration'] * 1e3:.1f} ms "
                     f"| {x['per_iteration'] * 1e3:.1f} ms | {r['ratio']:.2f} | {cb[0] * 1e3:.1f}, "
                     f"{cb[1] * 1e3:.1f} ms | ({r['compare_at']}) {r['iterate_diff']:.1e}, "
                     f"{r['iterate_diff'] / r['iterate_scale']:.1e} | {r['solution_diff']:.1e} |")
            if r["ratio"] > 0.3:
                ipopt_over.append(f"{r['hessian']} {r['ratio']:.2f}x")
            if r["iterate_diff"] > 1e-8 * r["iterate_scale"]:
                ipopt_over.append(f"{r['hessian']}: iterates {r['iterate_diff'] / r['iterate_scale']:.1e} apart")
    loop = sec.get("mpc")
    if loop:
        st = np.array(loop["solve_s"])
        L += ["", f"Receding-horizon MPC around mmgen's compiled plant (`mmgen.bench.mpc.receding_horizon`): the "
              f"built-in robot, the goal of the example above, {loop['seconds']:g} s simulated, a solve every "
              f"{loop['period'] * 1e3:g} ms from the plant's state ({loop['horizon']} intervals of "
              f"{loop['substeps']} compiled `step_rk4` steps, exact Hessian, warm-started), its first torque "
              f"applied; the plant {'with' if loop['friction'] else 'without'} the joint friction the model lacks.",
              "", "| solves | solve time: median (min - max) | iterations: median (max) | distance to the goal at "
              "the end | largest joint speed at the end | peak effort / limit |", "|---|---|---|---|---|---|",
              f"| {st.size} | {np.median(st) * 1e3:.0f} ms ({st.min() * 1e3:.0f} - {st.max() * 1e3:.0f}) | "
              f"{np.median(loop['iterations']):.0f} ({max(loop['iterations'])}) | {loop['final_distance']:.2g} m | "
              f"{loop['final_speed']:.2g} | {loop['peak_effort']:.3f} |",
              "", f"The median solve takes {np.median(st) / loop['period']:.2g} control periods: "
              + ("the loop is simulated, not real time, on this machine." if np.median(st) > loop["period"]
                 else "within its period on this machine.")]
    L += ["", "| goal | met |", "|---|---|",
          "| operations of rnea_derivatives and fd_derivatives at most cpin's (Pinocchio's analytic derivatives "
          "on CasADi SX), every robot above, inputs mode | " + ("yes" if not over else "**no**: " + "; ".join(over))
          + " |",
          "| fd_derivatives at most 0.5x CasADi's AD of mmgen's fd | "
          + ("yes" if not ad_over else "**no**: " + "; ".join(ad_over)) + " |"]
    if sec.get("ipopt"):
        L.append("| ipopt per iteration with the compiled functions at most 0.3x that with the SX ones, exact "
                 "Hessian and L-BFGS, iterates the same to 1e-8 (relative to the largest entry) | "
                 + ("yes" if not ipopt_over else "**no**: " + "; ".join(ipopt_over)) + " |")
    return L
