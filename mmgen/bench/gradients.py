"""The BENCHMARKS.md section on gradients of a rollout: the discrete adjoint against the alternatives.

For each controller, on the paper scenario's own run (20 s at 1 kHz, plant limits on) with the tuner's start
gains (the equal-bandwidth rule), the gradient of the tuner's cost and its three constraint margins
(:func:`mmgen.study.tune._condition_terms`, linearised at the run) with respect to the log of every gain the
tuner moves, by

1. the discrete adjoint (:meth:`mmgen.sim.Simulator.adjoint`: the forward rollout keeping its states, then
   the compiled backward loop; one index, the cost, and all four at once),
2. forward sensitivities (:meth:`mmgen.sim.Simulator.sensitivities`: CasADi's forward mode, one direction per
   gain, one compiled call),
3. one-sided finite differences (one rollout per gain more),

after the adjoint's gradients were checked against the forward sensitivities' (the same derivative, by the
other mode) and the cost's against central differences of the rollout. Times are medians over rounds in
which every method runs in turn, as multiples of one plain rollout of the same round.

``python -m mmgen.bench.report --section gradients --markdown BENCHMARKS.md`` measures it alone.
"""

from __future__ import annotations

import logging

import numpy as np

from .cases import Case, agree
from .markdown import section_head

log = logging.getLogger(__name__)

__all__ = ["SECTION_TITLE", "gradients_section", "gradients_markdown", "GOAL_ROLLOUTS", "AIM_ROLLOUTS"]

SECTION_TITLE = "Gradients of a rollout"
#: One adjoint gradient of a 20 s rollout costs at most this many rollouts' time (aim: AIM_ROLLOUTS).
GOAL_ROLLOUTS = 4.0
AIM_ROLLOUTS = 3.0


#: The chattering budget of the constraint margin differentiated here, N (as the tuning rows of the main section).
BUDGET = 1e7


def _cases(robot, controller: str, P, cond, quick: bool) -> tuple[list[Case], dict]:
    """The timed calls of one controller, and what its checks measured (filled in when they run)."""
    from ..study.scenario import PAPER
    from ..study.tune import FREE, GAIN_TYPES, TuneOptions, _condition_terms, start_gains
    n, sim, opts = robot.n, P.sim, TuneOptions()
    g = start_gains(PAPER, robot, P)[controller].to_vector(n)
    names = GAIN_TYPES[controller].unpack(np.arange(len(g)), n)
    free = [int(i) for name in FREE[controller] for i in np.asarray(getattr(names, name))]
    kw = dict(x0=cond.x0, ref=cond.R, noise=cond.noise, payload=cond.payload, p_true=cond.p_true,
              p_nom=robot.params, gains=g, env=cond.env, limits=cond.limits)
    _, _, W = _condition_terms(sim.run(controller, **kw), cond, opts, BUDGET, weights=True)
    W1 = {k: v[:, :, :1] for k, v in W.items()}
    measured = {"controller": controller, "gains": len(free), "steps": sim.steps}

    def check():
        adj = sim.adjoint(controller, W, **kw).gains[free] * g[free, None]
        sens = sim.sensitivities(controller, tuple(free), **kw)
        fwd = (np.einsum("kaj,kai->ij", W["ee"], sens.dee) + np.einsum("kaj,kai->ij", W["tau"], sens.dtau)
               + np.einsum("kaj,kai->ij", W["x"][:, :n], sens.dq))
        agree(f"{controller}: adjoint vs forward sensitivities, d(cost, margins)/d log g", adj, fwd, rtol=1e-9,
              atol=1e-9 * float(np.abs(fwd).max()))
        j, h = free[len(free) // 2], 1e-6
        up, dn = g.copy(), g.copy()
        up[j] *= np.exp(h)
        dn[j] *= np.exp(-h)
        cu = _condition_terms(sim.run(controller, **dict(kw, gains=up)), cond, opts, BUDGET)[0]
        cd = _condition_terms(sim.run(controller, **dict(kw, gains=dn)), cond, opts, BUDGET)[0]
        fd = (cu - cd) / (2 * h)
        got = float(adj[free.index(j), 0])
        agree(f"{controller}: adjoint vs central differences, d cost / d log g[{j}]", got, fd, atol=1e-4 * abs(fd))
        measured["fd_rel_err"] = abs(got - fd) / abs(fd)
        measured["sens_rel_err"] = float(np.max(np.abs(adj - fwd)) / np.max(np.abs(fwd)))

    def adjoint(weights):
        r = sim.run(controller, keep_states=True, **kw)
        return sim.adjoint(controller, weights, xs=r.states, **kw)

    def finite_differences():
        sim.raw(controller, **kw)
        for j in free:
            gj = g.copy()
            gj[j] *= np.exp(1e-6)
            sim.raw(controller, **dict(kw, gains=gj))

    group = f"one gradient of a 20 s {controller.upper()} rollout"
    cases = [Case(group, "one rollout (no gradient)", lambda: sim.raw(controller, **kw), lambda: None,
                  note="the unit"),
             Case(group, "adjoint, the cost", lambda: adjoint(W1), check,
                  note="the rollout keeping its states, then the compiled backward loop"),
             Case(group, "adjoint, the cost and the 3 margins", lambda: adjoint(W), lambda: None,
                  note="one backward loop, 4 weight columns")]
    if not quick:
        cases += [Case(group, "forward sensitivities", lambda: sim.sensitivities(controller, tuple(free), **kw),
                       lambda: None, note=f"{len(free)} directions, one compiled call"),
                  Case(group, "finite differences, one-sided", finite_differences, lambda: None,
                       note=f"{len(free) + 1} rollouts")]
    return cases, measured


def gradients_section(quick: bool = False, repeats: int = 5) -> dict:
    """Measure the section (see the module docstring).

    Parameters
    ----------
    quick : bool
        The adjoint rows only (no forward sensitivities or finite differences), fewer rounds.
    repeats : int
        Timing rounds.

    Returns
    -------
    dict
        ``rows`` (timing rows: group, name, median_s, min_s, max_s, note) and ``checks`` (per controller: the
        gains differentiated, the relative differences found by the checks).
    """
    import mmgen

    from ..sim import CONTROLLERS
    from ..study.conditions import prepare
    from ..study.scenario import PAPER
    from ..study.tune import tuning_conditions
    from .floating import time_interleaved
    robot = mmgen.load_robot("mobile_manipulator")
    P = prepare(PAPER, robot, "c")
    (cond,) = tuning_conditions(PAPER, robot, P, 1, 0)
    rows, checks = [], []
    for c in CONTROLLERS:
        log.info("gradients: %s", c)
        cases, measured = _cases(robot, c, P, cond, quick)
        rows += [dict(r.__dict__) for r in time_interleaved(cases, 2 if quick else repeats, min_time=0.0)]
        checks.append(measured)
    return {"quick": quick, "rows": rows, "checks": checks}


def gradients_markdown(rep: dict, command: str | None = None) -> list[str]:
    """The section's markdown from a measured report.

    Parameters
    ----------
    rep : dict
        A report holding ``gradients`` (from :func:`gradients_section`) and the machine (``date``, ``commit``,
        ``cpu``, ``cores``).
    command : str or None
        The command that measured this section alone, quoted in it.

    Returns
    -------
    list of str
        Markdown lines, starting with an empty line and the section's heading.
    """
    sec = rep["gradients"]
    cmd = command or "python -m mmgen.bench.report --section gradients --markdown BENCHMARKS.md"
    L = section_head(rep, SECTION_TITLE, cmd) + [
         "The gradient of the tuner's cost (ITAE of the end-effector error) and of its three constraint margins "
         "(peak torque, chattering, position limits) with respect to the log of every gain the tuner moves, on "
         "one of its conditions of the paper scenario (20 s at 1 kHz, plant limits on, the equal-bandwidth start "
         "gains): by the discrete adjoint (`Simulator.adjoint`: the rollout keeping its states, then the "
         "compiled backward loop of the step's vector-Jacobian product, `codegen_templates/c/adjoint_loop.in.c`), "
         "by forward sensitivities (`Simulator.sensitivities`, one direction per gain) and by one-sided finite "
         "differences. Before timing, the adjoint's gradients were checked against the forward sensitivities' "
         "(to 1e-9 relative; found in the table) and the cost's against central differences of the rollout "
         "(to 1e-4). Median (min - max) over rounds in which every method runs in turn; ratios are to one "
         "plain rollout in the same rounds.", "",
         "| controller | gains | method | median | min - max | rollouts | note |", "|---|---|---|---|---|---|---|"]
    worst = {}
    for chk in sec["checks"]:
        c = chk["controller"]
        group = [r for r in sec["rows"] if r["group"] == f"one gradient of a 20 s {c.upper()} rollout"]
        base = next(r for r in group if r["name"] == "one rollout (no gradient)")
        for r in group:
            ratio = r["median_s"] / base["median_s"]
            note = r["note"]
            if r["name"] == "adjoint, the cost" and "sens_rel_err" in chk:
                note += (f"; against forward sensitivities {chk['sens_rel_err']:.1e}, against central "
                         f"differences {chk['fd_rel_err']:.1e}")
            L.append(f"| {c.upper()} | {chk['gains']} | {r['name']} | {r['median_s'] * 1e3:.1f} ms | "
                     f"{r['min_s'] * 1e3:.1f} - {r['max_s'] * 1e3:.1f} ms | {ratio:.2f} | {note} |")
            if r["name"] == "adjoint, the cost":
                worst[c] = ratio
    if worst:
        w = max(worst, key=worst.get)
        text = ", ".join(f"{c.upper()} {v:.2f}" for c, v in worst.items())
        L += ["", "| goal | measured | met |", "|---|---|---|",
              f"| one adjoint gradient of a 20 s rollout at most {GOAL_ROLLOUTS:g} rollouts' time, every "
              f"controller | {text} | " + ("yes" if worst[w] <= GOAL_ROLLOUTS
                                            else f"**no**, {worst[w] / GOAL_ROLLOUTS:.2f}x the limit") + " |",
              f"| (aim) at most {AIM_ROLLOUTS:g} rollouts' time | {text} | "
              + ("yes" if worst[w] <= AIM_ROLLOUTS else f"**no**, {worst[w] / AIM_ROLLOUTS:.2f}x the aim") + " |"]
    return L
