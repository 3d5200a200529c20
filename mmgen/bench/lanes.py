"""The BENCHMARKS.md section on SIMD lanes: batched closed-loop rollouts against the scalar compiled rollout.

Per controller, 8 rollouts of the paper scenario (20 s at 1 kHz, the tuner's start gains scaled by 0.8 to 1.5),
timed in rounds, every method once per round and side by side in time:

* the scalar compiled rollout, one :meth:`mmgen.sim.Simulator.run` per rollout, and
  :meth:`~mmgen.sim.Simulator.run_batch`, 4 rollouts per instruction stream on one thread, both computing
  with libm (the default);
* the same two with glibc's vector math (``vector_math=True``), where this machine has it.

A ratio is the median over the rounds of the ratio within a round (this machine's speed drifts within
minutes). Before timing, every batched run is checked bitwise against its single run, in both builds.
Outside ``quick``, the ``paper-ranges`` sweep (planning excluded) on the usable cores, with libm and with
``MMGEN_VECTOR_MATH=1``.

``python -m mmgen.bench.report --section lanes --markdown BENCHMARKS.md`` measures it alone (about 8 minutes
on 2 cores of an Intel Xeon at 2.0 GHz; ``--quick``: one controller, 2 s runs, 2 rounds).
"""

from __future__ import annotations

import logging
import tempfile
import time
from pathlib import Path

import numpy as np

from .markdown import section_head

log = logging.getLogger(__name__)

__all__ = ["SECTION_TITLE", "GOAL_RATIO", "AIM_RATIO", "GOAL_SWEEP_SECONDS", "lanes_section", "lanes_markdown"]

SECTION_TITLE = "SIMD lanes for batched rollouts"
#: Batched closed-loop throughput per core at least this many times the scalar compiled rollout's (issue floor).
GOAL_RATIO = 3.0
#: What the issue aims at on AVX2.
AIM_RATIO = 4.0
#: The ``paper-ranges`` sweep on 2 cores, planning excluded, within this long (s).
GOAL_SWEEP_SECONDS = 10.0
#: The single 20 s rollout from Python within this long (s).
GOAL_SINGLE_SECONDS = 0.025
FACTORS = (0.8, 0.9, 1.0, 1.1, 1.2, 1.3, 1.4, 1.5)


def _simulators(P) -> dict:
    """The study's simulator computing with libm and, where glibc has it, one computing with its vector math."""
    from ..codegen.lanes import vector_math
    from ..sim.rollout import Simulator
    s = P.sim
    kw = dict(name=s.name, payload_index=s.payload_index, dt=s.dt, substeps=s.substeps, steps=s.steps)
    sims = {"libm": Simulator(s.reg, vector_math=False, **kw)}
    if vector_math():
        sims["vector"] = Simulator(s.reg, vector_math=True, **kw)
    return sims


def _sweep(workers: int, vector: bool) -> dict:
    """The ``paper-ranges`` sweep's run time (planning excluded), its workers computing with libm or not."""
    import os

    from ..codegen.lanes import VECTOR_MATH_ENV
    from ..study.sweep import BUILTIN_SWEEPS, plan, run_sweep
    spec = BUILTIN_SWEEPS["paper-ranges"]
    old = os.environ.get(VECTOR_MATH_ENV)
    os.environ[VECTOR_MATH_ENV] = "1" if vector else "0"  # the forked workers inherit it
    try:
        pl = plan(spec)
        with tempfile.TemporaryDirectory(prefix="mmgen-bench-sweep-") as d:
            res = run_sweep(spec, Path(d) / "sweep", workers=workers, plan_=pl)
    finally:
        if old is None:
            del os.environ[VECTOR_MATH_ENV]
        else:
            os.environ[VECTOR_MATH_ENV] = old
    return {"rollouts": len(res["rows"]), "seconds": res["run_seconds"], "workers": workers}


def lanes_section(quick: bool = False) -> dict:
    """Measure the section (see the module docstring).

    Parameters
    ----------
    quick : bool
        One controller (CTC), a 2 s scenario and 2 rounds, no sweep: checks that the section runs.

    Returns
    -------
    dict
        ``quick``, ``vector_math`` (whether this machine has glibc's vector math), ``lanes``, ``batch``
        (rollouts per controller), ``rounds``, ``steps``, ``controllers`` (per controller: ``times``, seconds per
        rollout by method over the rounds: ``scalar`` and ``lanes`` with libm, ``scalar_vector`` and
        ``lanes_vector`` with the vector math; ``ratio``, ``ratio_vector`` and ``ratio_vector_vs_libm``,
        medians over rounds of scalar / lanes, scalar_vector / lanes_vector and scalar / lanes_vector) and
        ``sweeps`` (``libm`` and ``vector``: ``rollouts``, ``seconds``, ``workers``; empty when quick).
    """
    import dataclasses

    import mmgen

    from .._system import usable_cores
    from ..sim.rollout import LANES
    from ..study.conditions import prepare
    from ..study.scenario import PAPER
    from ..study.tune import start_gains
    robot = mmgen.load_robot("mobile_manipulator")
    sc = dataclasses.replace(PAPER, duration=2.0) if quick else PAPER
    P = prepare(sc, robot, "c")
    sims = _simulators(P)
    starts = start_gains(sc, robot, P)
    controllers = ("ctc",) if quick else tuple(c for c in ("ntsmc", "ctc", "pid", "smc") if c in starts)
    rounds = 2 if quick else 5
    out = {"quick": quick, "vector_math": "vector" in sims, "lanes": LANES, "batch": len(FACTORS),
           "rounds": rounds, "steps": P.sim.steps, "controllers": {}, "sweeps": {}}
    for c in controllers:
        g = starts[c].to_vector(robot.n)
        runs = [dict(x0=P.x0, ref=P.R, noise=P.noise, payload=P.payload, p_true=P.p_true, p_nom=robot.params,
                     env=P.env, limits=P.limits, gains=g * f, label=f"{c} x{f}") for f in FACTORS]
        for name, sim in sims.items():
            sim.load(c, lanes=True)
            for one, b in zip((sim.run(c, **r) for r in runs), sim.run_batch(c, runs)):
                if one.q.tobytes() != b.q.tobytes() or one.tau.tobytes() != b.tau.tobytes():
                    raise AssertionError(f"{c} ({name}): a batched run is not bitwise its single run")
        log.info("lanes: %s, %d rounds", c, rounds)
        times = {f"{m}{suffix}": [] for m in ("scalar", "lanes") for suffix in ("", "_vector")[:len(sims)]}
        for _ in range(rounds):
            for name, sim in sims.items():
                suffix = "" if name == "libm" else "_vector"
                t0 = time.perf_counter()
                for r in runs:
                    sim.run(c, **r)
                t1 = time.perf_counter()
                sim.run_batch(c, runs)
                t2 = time.perf_counter()
                times["scalar" + suffix].append((t1 - t0) / len(runs))
                times["lanes" + suffix].append((t2 - t1) / len(runs))
        t = {k: np.array(v) for k, v in times.items()}
        rec = {"times": times, "ratio": float(np.median(t["scalar"] / t["lanes"]))}
        if "vector" in sims:
            rec["ratio_vector"] = float(np.median(t["scalar_vector"] / t["lanes_vector"]))
            rec["ratio_vector_vs_libm"] = float(np.median(t["scalar"] / t["lanes_vector"]))
        out["controllers"][c] = rec
    if not quick:
        workers = usable_cores()
        for name in sims:
            log.info("lanes: the paper-ranges sweep on %d processes (%s)", workers, name)
            out["sweeps"][name] = _sweep(workers, name == "vector")
    return out


def _ms(xs) -> str:
    return f"{np.median(xs) * 1e3:.3g} ms"


def lanes_markdown(rep: dict, command: str | None = None) -> list[str]:
    """The section's markdown from a measured report.

    Parameters
    ----------
    rep : dict
        A report holding ``lanes`` (from :func:`lanes_section`) and the machine (``date``, ``commit``,
        ``cpu``, ``cores``).
    command : str or None
        The command that measured this section alone, quoted in it.

    Returns
    -------
    list of str
        Markdown lines, starting with an empty line and the section's heading.
    """
    sec = rep["lanes"]
    vec = sec["vector_math"]
    cmd = command or "python -m mmgen.bench.report --section lanes --markdown BENCHMARKS.md"
    L = section_head(rep, SECTION_TITLE, cmd, ", **quick**: CTC only, 2 s runs, 2 rounds, so its times mean "
                     "nothing" if sec["quick"] else "") + [
        f"{sec['batch']} closed-loop rollouts per controller ({sec['steps']} ticks each; the tuner's start gains "
        f"scaled by {FACTORS[0]:g} to {FACTORS[-1]:g}), per rollout, median of {sec['rounds']} rounds; every "
        "method ran once per round, side by side. *scalar*: one `Simulator.run` each; *lanes*: one "
        f"`Simulator.run_batch` on one thread, {sec['lanes']} runs per instruction stream, each bitwise its "
        "single run (checked before timing). *libm*: the default, libm's functions, the lanes calling them "
        "lane by lane; *vector math*: `vector_math=True` (or `MMGEN_VECTOR_MATH=1`), glibc's vector functions, "
        "four lanes per call in the batches and one value per call in the single runs"
        + ("" if vec else " (not measured: this machine has no glibc vector math)")
        + ". Ratios are medians of the ratios within a round.", ""]
    if vec:
        L += ["| controller | scalar, libm | lanes, libm | lanes vs scalar | scalar, vector math | lanes, vector math "
              "| lanes vs scalar | vector-math lanes vs libm scalar |", "|---|---|---|---|---|---|---|---|"]
    else:
        L += ["| controller | scalar, libm | lanes, libm | lanes vs scalar |", "|---|---|---|---|"]
    for c, s in sec["controllers"].items():
        t = s["times"]
        row = f"| {c.upper()} | {_ms(t['scalar'])} | {_ms(t['lanes'])} | {s['ratio']:.2f}x |"
        if vec:
            row += (f" {_ms(t['scalar_vector'])} | {_ms(t['lanes_vector'])} | {s['ratio_vector']:.2f}x | "
                    f"**{s['ratio_vector_vs_libm']:.3g}x** |")
        L.append(row)
    cs = sec["controllers"].values()
    best = "ratio_vector_vs_libm" if vec else "ratio"
    worst = min(s[best] for s in cs)
    single = min(np.median(s["times"]["scalar"]) for s in cs)
    L += ["", "The floor compares the fastest batch (" + ("vector-math lanes" if vec else "libm lanes")
          + ") with the fastest single rollout (libm's): a batch of one math against single runs of the same math "
          "would credit the batch with the vector functions' cost for one value.", "",
          "| goal | measured | met |", "|---|---|---|",
          f"| batched closed-loop throughput per core at least {GOAL_RATIO:g}x the scalar compiled rollout "
          f"(aim {AIM_RATIO:g}x) | {worst:.3f}x (the slowest controller; with libm in both "
          f"{min(s['ratio'] for s in cs):.2f}x) | "
          + (("yes" + ("" if worst >= AIM_RATIO else ", the aim not")) if worst >= GOAL_RATIO
             else f"**no**, {worst / GOAL_RATIO:.3f}x the floor") + " |"]
    if not sec["quick"]:  # 2 s runs say nothing of a 20 s one
        L.append(f"| a single 20 s rollout from Python within {GOAL_SINGLE_SECONDS * 1e3:g} ms | {single * 1e3:.3g} "
                 "ms (the fastest controller, libm) | " + ("yes" if single <= GOAL_SINGLE_SECONDS else
                                                         f"**no**, {single / GOAL_SINGLE_SECONDS:.1f}x the limit")
                 + " |")
    for name, sw in sec.get("sweeps", {}).items():
        ok = sw["seconds"] <= GOAL_SWEEP_SECONDS
        L.append(f"| the `paper-ranges` sweep within {GOAL_SWEEP_SECONDS:g} s on 2 cores, planning excluded | "
                 f"{sw['seconds']:.3g} s for {sw['rollouts']} rollouts on {sw['workers']} processes, "
                 + ("libm" if name == "libm" else "`MMGEN_VECTOR_MATH=1`") + " | "
                 + ("yes" if ok else f"**no**, {sw['seconds'] / GOAL_SWEEP_SECONDS:.1f}x the limit") + " |")
    return L
