"""The BENCHMARKS.md section on what tuning and sweeps cost.

1. ``mmgen tune`` at its defaults on the ``paper`` scenario, one start per controller: every registered
   controller the tuner can start, the searches shared by as many local processes as the usable cores,
   timed in all (the eq. 21 start, the conditions and the chattering budget included) and per search
   (evaluations used of its budget, whether the optimiser's own test stopped it, seconds per evaluation).
2. The multi-start spread of the shipped tuned file (``mmgen/study/tuned/paper.toml``, written by
   ``mmgen tune --starts 5``), read off the file rather than rerun (five starts of four controllers take
   20 minutes or more on 2 cores): per controller the best, median and worst tuned cost over the feasible
   starts, and whether a second start came within :data:`mmgen.study.tune.NEAR_BEST` of the best.
3. The ``paper-ranges`` sweep on the usable cores, planning excluded.

``python -m mmgen.bench.report --section tuning --markdown BENCHMARKS.md`` measures it alone (13 minutes on
2 cores of an Intel Xeon at 2.0 GHz); ``mmgen bench`` measures the tuning in its full run (not with
``--quick``) and takes the sweep from its own row.
"""

from __future__ import annotations

import logging
import tempfile
import time
from pathlib import Path

import numpy as np

from .markdown import section_head

log = logging.getLogger(__name__)

__all__ = ["SECTION_TITLE", "GOAL_SECONDS", "tuning_section", "tuning_markdown"]

SECTION_TITLE = "Tuning and sweeps"
#: Tuning every controller at the defaults (one start each) takes at most this long on 2 cores, s.
GOAL_SECONDS = 180.0


def _shipped() -> dict:
    """The shipped paper file's multi-start record, per controller."""
    from ..study.rules import builtin_tuned
    from ..study.scenario import PAPER
    from ..study.tune import NEAR_BEST
    from ..study.tuned_file import load_tuned
    path = builtin_tuned("paper")
    data = load_tuned(path, PAPER)
    out = {}
    for c, r in data["result"].items():
        costs, feas = r.get("start_costs"), r.get("start_feasible")
        if not costs:
            continue
        ok = sorted(x for x, f in zip(costs, feas or [True] * len(costs)) if f)
        if not ok:  # no feasible start: nothing to rank
            continue
        out[c] = {"costs": list(costs), "feasible": list(feas or []), "best": ok[0], "median": float(np.median(ok)),
                  "worst": ok[-1],
                  "near": sum(x <= ok[0] * (1 + NEAR_BEST) for x in ok) - 1, "evaluations": r.get("evaluations"),
                  "budget": r.get("budget"), "converged": r.get("converged")}
    return {"file": f"mmgen/study/tuned/{Path(path).name}", "starts": data["tune"].get("starts"),
            "near_best": NEAR_BEST, "controllers": out}


def tuning_section(quick: bool = False, sweep: bool = True) -> dict:
    """Measure the section (see the module docstring).

    Parameters
    ----------
    quick : bool
        A 2 s scenario, one condition and 2 evaluations per gain (checks that the section runs; its times
        mean nothing), and no sweep.
    sweep : bool
        Also time the ``paper-ranges`` sweep (``mmgen bench`` has its own row of it).

    Returns
    -------
    dict
        ``quick``, ``workers``, ``options`` (the tuning's), ``seconds`` (the tuning in all), ``searches``
        (per controller: ``gains``, ``budget``, ``evaluations``, ``converged``, ``seconds``,
        ``per_evaluation``, ``cost``, ``feasible``), ``shipped`` (the shipped file's multi-start record) and
        ``sweep`` (``rollouts``, ``seconds``) or None.
    """
    import dataclasses

    import mmgen

    from .._system import usable_cores
    from ..study.scenario import PAPER
    from ..study.tune import TuneOptions, _free_positions, tune
    robot = mmgen.load_robot("mobile_manipulator")
    sc, opts = PAPER, TuneOptions()
    if quick:
        sc, opts = dataclasses.replace(PAPER, duration=2.0), TuneOptions(budget_per_gain=2, conditions=1)
    workers = usable_cores()
    log.info("tuning: every controller at the defaults, one start each, %d processes", workers)
    t0 = time.perf_counter()
    rep = tune(sc, robot, options=opts, workers=workers)
    seconds = time.perf_counter() - t0
    searches = {c: {"gains": len(_free_positions(c, r.start, robot.n)), "budget": r.budget,
                    "evaluations": r.evaluations, "converged": bool(r.converged), "seconds": r.wall_seconds,
                    "per_evaluation": r.rollout_seconds, "cost": r.cost, "feasible": bool(r.feasible)}
                for c, r in rep.results.items()}
    out = {"quick": quick, "workers": workers, "conditions": opts.conditions, "budget_per_gain": opts.budget_per_gain,
           "seconds": seconds, "searches": searches, "shipped": _shipped(), "sweep": None}
    if sweep and not quick:
        from ..study.sweep import BUILTIN_SWEEPS, plan, run_sweep
        spec = BUILTIN_SWEEPS["paper-ranges"]
        log.info("tuning: the paper-ranges sweep on %d processes", workers)
        pl = plan(spec)
        with tempfile.TemporaryDirectory(prefix="mmgen-bench-sweep-") as d:
            res = run_sweep(spec, Path(d) / "sweep", workers=workers, plan_=pl)
        out["sweep"] = {"points": len(pl.points), "rollouts": len(res["rows"]), "seconds": res["run_seconds"],
                        "workers": workers, "what": "the points alone, without planning and the folder's set-up"}
    return out


def _sweep_row(rep: dict) -> dict | None:
    """The sweep's measurement: the section's own, else the main table's ``sweep: paper-ranges`` row."""
    sec = rep["tuning"]
    if sec.get("sweep"):
        return sec["sweep"]
    row = next((r for r in rep.get("rows", []) if r["group"] == "sweep: paper-ranges"), None)
    if row is None:
        return None
    rollouts = int(row["note"].split(" rollouts")[0]) if row["note"].split(" ")[0].isdigit() else None
    return {"rollouts": rollouts, "seconds": row["median_s"], "workers": row["name"].split(" ")[0],
            "what": "the whole sweep call, planning excluded"}


def tuning_markdown(rep: dict, command: str | None = None) -> list[str]:
    """The section's markdown from a measured report.

    Parameters
    ----------
    rep : dict
        A report holding ``tuning`` (from :func:`tuning_section`) and the machine (``date``, ``commit``,
        ``cpu``, ``cores``).
    command : str or None
        The command that measured this section alone, quoted in it.

    Returns
    -------
    list of str
        Markdown lines, starting with an empty line and the section's heading.
    """
    sec = rep["tuning"]
    cmd = command or "python -m mmgen.bench.report --section tuning --markdown BENCHMARKS.md"
    total = sec["seconds"]
    L = section_head(rep, SECTION_TITLE, cmd, ", **quick**: a 2 s scenario and 2 evaluations per gain, so its times "
                     "mean nothing" if sec["quick"] else "") + [
         f"`mmgen tune` at its defaults on the `paper` scenario, one start per controller ({sec['conditions']} "
         f"condition{'s' if sec['conditions'] != 1 else ''}, {sec['budget_per_gain']} cost evaluations per free "
         "gain, COBYQA), the searches on "
         f"{sec['workers']} local processes: **{total:.0f} s** in all, the eq. 21 start, the conditions and the "
         "chattering budget included. An evaluation is one rollout per condition; the gradient cost of the "
         "other method is in \"Gradients of a rollout\".", "",
         "| controller | free gains | evaluations / budget | converged | tuned/start | search | per evaluation |",
         "|---|---|---|---|---|---|---|"]
    for c, s in sec["searches"].items():
        per = "-" if s["per_evaluation"] is None else f"{s['per_evaluation'] * 1e3:.0f} ms"
        L.append(f"| {c.upper()} | {s['gains']} | {s['evaluations']} / {s['budget']} | "
                 f"{'yes' if s['converged'] else 'no'} | {s['cost']:.4g}{'' if s['feasible'] else ' (infeasible)'} | "
                 f"{s['seconds']:.0f} s | {per} |")
    work = sum(s["seconds"] for s in sec["searches"].values())
    L += ["", f"The searches add up to {work:.0f} s of work, {work / sec['workers']:.0f} s per process if it "
              "divided evenly; the longest search bounds the wall time from below."]
    sh = sec["shipped"]
    if sh["controllers"]:
        L += ["", f"Spread over the starts of the shipped `{sh['file']}` (`mmgen tune --starts {sh['starts']}`, "
                  "read off the file): tuned cost relative to each controller's eq. 21 start.", "",
              "| controller | best | median | worst | feasible starts | other starts within "
              f"{100 * sh['near_best']:g} % of the best |", "|---|---|---|---|---|---|"]
        for c, s in sh["controllers"].items():
            feas = sum(s["feasible"]) if s["feasible"] else len(s["costs"])
            L.append(f"| {c.upper()} | {s['best']:.4g} | {s['median']:.4g} | {s['worst']:.4g} | "
                     f"{feas} of {len(s['costs'])} | {s['near']} |")
    sw = _sweep_row(rep)
    if sw:
        L += ["", f"The `paper-ranges` sweep ({sw['rollouts']} rollouts of 20 s) took {sw['seconds']:.3g} s "
                  f"on {sw['workers']} local processes ({sw.get('what', 'planning excluded')})."]
    met = total <= GOAL_SECONDS
    L += ["", "| goal | measured | met |", "|---|---|---|",
          f"| tuning every controller at the defaults, one start each, within {GOAL_SECONDS:g} s on 2 cores | "
          f"{total:.0f} s on {sec['workers']} | " + ("yes" if met else f"**no**, {total / GOAL_SECONDS:.2f}x the "
                                                   "limit") + " |"]
    if sh["controllers"]:
        near = {c: s["near"] for c, s in sh["controllers"].items()}
        L.append(f"| (aim) {sh['starts']} starts: each controller's best costs within {100 * sh['near_best']:g} % "
                 "of each other | " + ", ".join(f"{c.upper()} {n}" for c, n in near.items())
                 + " other starts within it | " + ("yes" if all(n >= 1 for n in near.values()) else "**no**") + " |")
    return L
