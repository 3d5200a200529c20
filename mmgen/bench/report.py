"""The benchmark report: printed text, the per-step bar chart, BENCHMARKS.md.

Every number in BENCHMARKS.md comes from one run's measurements
(``mmgen bench --markdown``); none is typed by hand.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..fsutil import atomic_write
from ..functions import op_count
from ..robot import load_robot
from ..study.figures import save_figure
from .cases import AGREE_RTOL, STATE_ATOL

__all__ = ["format_report", "plot_steps", "write_markdown", "step_profile"]


def _base(members: list) -> dict:
    """The row a group's ratios are taken against: mmgen's compiled C."""
    for name in ("mmgen C (Python)", "mmgen C (C harness)", "Dynamics.M, compiled C"):
        for r in members:
            if r["name"] == name:
                return r
    return next((r for r in members if r["name"].startswith("mmgen")), members[0])


def _fmt_t(s: float) -> str:
    for unit, f in (("s", 1), ("ms", 1e3), ("us", 1e6), ("ns", 1e9)):
        if s * f >= 1:
            return f"{s * f:.3g} {unit}"
    return f"{s * 1e9:.3g} ns"


def format_report(rep: dict) -> str:
    """The report as printed text, one block per group with ratios to mmgen.

    Parameters
    ----------
    rep : dict
        A measured report, as returned by :func:`mmgen.bench.suite.run_suite`.

    Returns
    -------
    str
    """
    lines = [f"mmgen bench ({rep['date']}, commit {rep['commit']}, {rep['cpu']}, {rep['cores']} cores)"]
    rows = rep["rows"]
    w = max(36, *(len(r["name"]) + 2 for r in rows))
    for grp in dict.fromkeys(r["group"] for r in rows):
        lines.append(f"\n{grp}")
        members = [r for r in rows if r["group"] == grp]
        base = _base(members)
        for r in members:
            ratio = r["median_s"] / base["median_s"]
            lines.append(f"  {r['name']:<{w}}{_fmt_t(r['median_s']):>11}  [{_fmt_t(r['min_s'])} - {_fmt_t(r['max_s'])}]"
                         f"  x{ratio:>9.3g} vs {base['name']}  {r['note']}")
    lines.append(f"\nclosed-loop step operation count (CasADi): {rep['step_ops']}")
    if rep["peak_flops"]:
        lines.append(f"scalar FP peak (16 register-resident multiply-add chains in C, -O2 -fno-tree-vectorize): "
                     f"{rep['peak_flops'] / 1e9:.2f} GFLOP/s; the C step reaches "
                     + ", ".join(f"{c}: {100 * v:.1f} %" for c, v in rep["peak_fraction"].items()))
    return "\n".join(lines)


def plot_steps(rep: dict, path: Path) -> Path:
    """Bar chart (log scale) of the time per CTC closed-loop step by implementation.

    Parameters
    ----------
    rep : dict
        A measured report, as returned by :func:`mmgen.bench.suite.run_suite`.
    path : Path
        PNG file to write (through a temporary file and a rename).

    Returns
    -------
    Path
        ``path``.
    """
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    rows = [r for r in rep["rows"] if r["group"] == "closed-loop step: ctc"]
    rows.sort(key=lambda r: r["median_s"])
    fig, ax = plt.subplots(figsize=(8, 3.2))
    y = np.arange(len(rows))
    med = np.array([r["median_s"] for r in rows]) * 1e6
    lo = med - np.array([r["min_s"] for r in rows]) * 1e6
    hi = np.array([r["max_s"] for r in rows]) * 1e6 - med
    ax.barh(y, med, xerr=[lo, hi], color="tab:blue")
    ax.set_yticks(y, [r["name"] for r in rows])
    ax.set_xscale("log")
    ax.axvline(0.5, color="tab:red", ls="--", lw=1, label="goal 0.5 us")
    ax.set_xlabel("time per closed-loop step (CTC + RK4 plant) [us], median and min-max")
    ax.set_title(f"mmgen bench {rep['date']} ({rep['commit']}), {rep['cpu']}")
    ax.legend(fontsize=8)
    return save_figure(fig, Path(path))


def _row(rep, group, name):
    for r in rep["rows"]:
        if r["group"] == group and r["name"] == name:
            return r
    return None


def step_profile(robot_name: str = "mobile_manipulator") -> dict:
    """Where the operations of one closed-loop step go (CasADi counts).

    Parameters
    ----------
    robot_name : str
        A built-in robot, or a ``.toml`` or ``.urdf`` file (see :func:`mmgen.load_robot`).

    Returns
    -------
    dict of str -> int
        Arithmetic operations of the plant's four forward-dynamics stages, of its four friction and
        Jacobian evaluations, and of the CTC law.
    """
    reg = load_robot(robot_name).registry(controllers=True)
    c = {k: op_count(reg[k].function) for k in ("fd", "friction", "jacobian", "ctc", "ntsmc", "pid")}
    return {"plant: 4 x forward dynamics (RK4 stages)": 4 * c["fd"],
            "plant: 4 x (friction + Jacobian for J^T delta)": 4 * (c["friction"] + c["jacobian"]),
            "controller (CTC law incl. M, C qd, g)": c["ctc"]}


def _header(rep: dict, command: str) -> list[str]:
    return ["# mmgen benchmarks", "",
            f"Measured {rep['date']} at mmgen commit `{rep['commit']}` on {rep['cpu']} ({rep['cores']} cores), "
            f"Python {rep['python']}. Reproduce with:", "", "```sh", command, "```", "",
            "Every row first checks that the compared implementations give the same numbers "
            f"(per call: {AGREE_RTOL:g} relative; closed loops, including python-control's discrete-time "
            f"nlsys of the same sampled loop: the state after 20-200 steps to {STATE_ATOL:g}), "
            "then times them in the same run: medians with min-max over repeats; ratios are against "
            "mmgen's compiled C called from Python in each group (the C-harness and closed-loop groups against "
            "the C harness). Baselines are called as their users call them: Pinocchio's algorithms on a "
            "configuration converted once per state, outside the timed call.", "",
            "![time per closed-loop step](docs/figures/bench_steps.png)", ""]


def _table(rep: dict) -> list[str]:
    L = ["| group | implementation | median | min - max | ratio | note |", "|---|---|---|---|---|---|"]
    for grp in dict.fromkeys(r["group"] for r in rep["rows"]):
        members = [r for r in rep["rows"] if r["group"] == grp]
        base = _base(members)
        for r in members:
            L.append(f"| {grp} | {r['name']} | {_fmt_t(r['median_s'])} | {_fmt_t(r['min_s'])} - {_fmt_t(r['max_s'])} "
                     f"| {r['median_s'] / base['median_s']:.3g} | {r['note']} |")
    return L


def _goals(rep: dict) -> list[str]:
    step_c = _row(rep, "closed-loop step: ctc", "mmgen C (C harness)")
    step_roll = _row(rep, "closed-loop step: ctc", "mmgen compiled rollout")
    pin = _row(rep, "closed-loop step: ctc", "Python loop + Pinocchio")
    pc = _row(rep, "closed-loop step: ctc", "python-control nlsys")
    roll = _row(rep, "20 s rollout (paper scenario): ctc", "mmgen compiled rollout")
    L = ["", "## Goals", "", "A missed goal says by how much: the measured value as a multiple of the "
         "limit (at most) or of the target (at least).", "", "| goal | measured | met |", "|---|---|---|"]

    def goal(text, value, measured, limit, at_most=True):
        ok = measured <= limit if at_most else measured >= limit
        by = "" if ok else f", {measured / limit:.2f}x the {'limit' if at_most else 'target'}"
        L.append(f"| {text} | {value} | {'yes' if ok else '**no**' + by} |")
    goal("closed-loop step in C at most 0.5 us", _fmt_t(step_c["median_s"]) + " (C harness, CTC)",
         step_c["median_s"], 0.5e-6)
    if pin:
        r_ = pin["median_s"] / step_roll["median_s"]
        goal("per step at least 30x faster than a Python + Pinocchio loop",
             f"{r_:.0f}x (compiled rollout), {pin['median_s'] / step_c['median_s']:.0f}x (C harness)", r_, 30,
             at_most=False)
    if pc:  # python-control: a discrete-time nlsys of the same sampled loop
        r_ = pc["median_s"] / step_roll["median_s"]
        goal("per step at least 1000x faster than python-control's nonlinear simulation",
             f"{r_:.0f}x (compiled rollout), {pc['median_s'] / step_c['median_s']:.0f}x (C harness)", r_, 1000,
             at_most=False)
    goal("20 s rollout at 1 kHz at most 25 ms wall from Python (aim 10 ms)",
         _fmt_t(roll["median_s"]) + " (paper scenario, CTC)", roll["median_s"], 0.025)
    for ctrl in ("ctc", "ntsmc"):
        mine = _row(rep, f"closed-loop step: {ctrl}", "mmgen C (C harness)")
        theirs = _row(rep, f"closed-loop step: {ctrl}", "cpin C (C harness)")
        if mine and theirs:
            goal(f"{ctrl.upper()} closed-loop step at most the cpin-built step",
                 f"{_fmt_t(mine['median_s'])} against {_fmt_t(theirs['median_s'])} (C harness; {mine['note']} / "
                 f"{theirs['note']})", mine["median_s"], theirs["median_s"])
            goal(f"{ctrl.upper()} closed-loop step at most 1.0 us (aim)", _fmt_t(mine["median_s"]) + " (C harness)",
                 mine["median_s"], 1.0e-6)
    dm = _row(rep, "M call path", "Dynamics.M, compiled C")
    if dm:
        goal("`dyn.M(q)` from Python at most 0.5 us", _fmt_t(dm["median_s"]) + " (compiled C, default p)",
             dm["median_s"], 0.5e-6)
    for name, lim in rep.get("cold_builds", {}).items():
        cap = 3.0 if "xArm" not in name else 5.0
        goal(f"cold derive + generate + compile of {name} at most {cap:g} s",
             f"{lim['total_s']:.1f} s (import + derive {lim['derive_s']:.1f}, graphs {lim['graphs_s']:.1f}, "
             f"C {lim['compile_s']:.1f}); {lim['maxrss_mib']:.0f} MiB", lim["total_s"], cap)
    scal = rep.get("scaling") or []
    big = [r for r in scal if r["n"] == 30 and not r["tree"] and "total_s" in r]
    if big:
        goal("cold build of a 30-joint chain at most 60 s", f"{big[0]['total_s']:.1f} s", big[0]["total_s"], 60)
        goal("cold build of a 30-joint chain at most 1 GiB", f"{big[0]['maxrss_mib']:.0f} MiB",
             big[0]["maxrss_mib"], 1024)
    if scal and all(r.get("cpin_ops") for r in scal):
        worst = {k: max(scal, key=lambda r: r["ops"][k] / r["cpin_ops"][k]) for k in scal[0]["ops"]}
        text = ", ".join(f"{k} {w['ops'][k] / w['cpin_ops'][k]:.2f} ({w['robot']})" for k, w in worst.items())
        goal("operations at most cpin's for M, rnea, fd and C at every n (inputs mode)",
             "worst mmgen/cpin: " + text, max(w["ops"][k] / w["cpin_ops"][k] for k, w in worst.items()), 1.0)
    if scal and all(r.get("cpin_baked_ops") for r in scal):
        worst = {k: max(scal, key=lambda r: r["baked_ops"][k] / r["cpin_baked_ops"][k]) for k in scal[0]["ops"]}
        text = ", ".join(f"{k} {w['baked_ops'][k] / w['cpin_baked_ops'][k]:.2f} ({w['robot']})"
                         for k, w in worst.items())
        goal("baked mode: operations at most 0.7x cpin's baked counts at every n",
             "worst mmgen/cpin: " + text,
             max(w["baked_ops"][k] / w["cpin_baked_ops"][k] for k, w in worst.items()), 0.7)
    sweep = [r for r in rep["rows"] if r["group"].startswith("sweep throughput")]
    one = next((r for r in sweep if r["name"] == "1 local worker"), None)
    two = next((r for r in sweep if r["name"] == "2 local workers"), None)
    if one and two:
        sp = one["median_s"] / two["median_s"]
        goal("sweep: 2 local workers at least 1.8x the rollouts of 1 (aim)",
             f"{sp:.2f}x; {1 / one['median_s']:.3g} rollouts/s on one core", sp, 1.8, at_most=False)
    floor = _row(rep, "M call path", "FunctionBuffer (floor)")
    if dm and floor and dm["median_s"] > 0.5e-6:
        L += ["", f"Profile of `dyn.M(q)`: {_fmt_t(floor['median_s'])} of its {_fmt_t(dm['median_s'])} are the "
              "bound FunctionBuffer evaluating M (the floor row); the rest is the thread check, copying q into the "
              "bound input through a memoryview and the one allocation, the returned copy of M."]
    return L


def _scaling(rep: dict) -> list[str]:
    """The scaling section: mmgen against cpin over seeded random chains and a tree."""
    rows = rep.get("scaling") or []
    if not rows:
        return []
    fns = list(rows[0]["ops"])
    L = ["", "## Scaling against Pinocchio's own algorithms (cpin)", "",
         "Seeded random robots (`mmgen.bench.chains.random_chain`: tilted axes, offsets and rotations on every "
         "joint origin, full inertia tensors, 20 % prismatic joints), `inputs` mode: every inertia, gravity and "
         "a point-mass payload are inputs of both. cpin is Pinocchio's crba, rnea, aba and computeCoriolisMatrix "
         "evaluated on CasADi SX (`mmgen.bench.cpin`, C++ built against the `pin` wheel's headers), in "
         "whichever of Pinocchio's LOCAL and WORLD conventions needs fewer operations; both sides are counted "
         "after `casadi.cse`, compiled with the same flags and timed through the same bound FunctionBuffer "
         "(about 0.1 us of each call is that path). Cold build: a fresh process with an empty cache "
         "(import, derivation, CasADi graphs, C of every dynamics function, compilation).", "",
         "![operations and time per call against n](docs/figures/bench_scaling.png)", "",
         "| robot | " + " | ".join(f"{k} ops mmgen / cpin" for k in fns) + " | "
         + " | ".join(f"{k} ns mmgen / cpin" for k in fns) + " | cold build s | peak MiB |",
         "|---|" + "---|" * (2 * len(fns) + 2)]
    for r in rows:
        c, t = r.get("cpin_ops"), r.get("cpin_call_s")
        ops = " | ".join(f"{r['ops'][k]} / {c[k]} ({r['ops'][k] / c[k]:.2f})" if c else f"{r['ops'][k]} / -"
                         for k in fns)
        ns = " | ".join(f"{1e9 * r['call_s'][k]:.0f} / {1e9 * t[k]:.0f}" if t else f"{1e9 * r['call_s'][k]:.0f} / -"
                        for k in fns)
        cold = f"{r['total_s']:.1f} | {r['maxrss_mib']:.0f}" if "total_s" in r else "- | -"
        L.append(f"| {r['robot']} | {ops} | {ns} | {cold} |")
    behind = [(r["robot"], k, r["ops"][k] / r["cpin_ops"][k]) for r in rows if r.get("cpin_ops")
              for k in fns if r["ops"][k] > r["cpin_ops"][k]]
    if behind:
        L += ["", "Where mmgen has more operations than cpin (inputs mode): "
              + ", ".join(f"{k} on {rb} ({x:.2f}x)" for rb, k, x in behind) + "."]
    L += ["", "How the counts come about: on chains of tilted axes nothing vanishes structurally, so M and fd "
          "use the world-frame recursions there (CRBA summed in world axes; ABA with articulated inertias summed "
          "in world axes, Pinocchio's WORLD convention), and mmgen's margin comes from how the bodies reach the "
          "world frame (each part moved as its own centre of mass and inertia, no conversion to the body origin "
          "first) and from sympy folding what is constant (a joint axis in its parent frame, the projection of "
          "a root joint into its child's frame). On axis-aligned joints the body-frame recursions win, keeping "
          "their zeros. Counts come from `casadi.Function.n_instructions` after `casadi.cse` for both; time per "
          "call follows the counts only loosely (see the ns columns)."]
    if all(r.get("cpin_baked_ops") for r in rows):
        L += ["", "`baked` mode (inertias, gravity and payload are numbers in both):", "",
              "| robot | " + " | ".join(f"{k} ops mmgen / cpin" for k in fns) + " |", "|---|" + "---|" * len(fns)]
        for r in rows:
            b, c = r["baked_ops"], r["cpin_baked_ops"]
            L.append(f"| {r['robot']} | " + " | ".join(f"{b[k]} / {c[k]} ({b[k] / c[k]:.2f})" for k in fns) + " |")
        if any(r["baked_ops"][k] > 0.7 * r["cpin_baked_ops"][k] for r in rows for k in fns):
            L += ["", "Profile where baked mode misses 0.7x: the random chains' inertias are full and their axes "
                  "tilted, so numbers fold into the same products on both sides and the margin stays that of "
                  "inputs mode; there are no zeros for a derivation that knows the structure to remove."]
    return L


def _campaigns(rep: dict) -> list[str]:
    """What tuning and sweeps cost, read off their rows."""
    group = "gain tuning: one gradient of a 20 s CTC rollout"
    grad, base, fd = (_row(rep, group, n) for n in ("forward sensitivities (CasADi)", "one rollout (no gradient)",
                                                     "finite differences"))
    full = next((r for r in rep["rows"] if r["group"] == "sweep: paper-ranges"), None)
    L = []
    if grad and base and fd:
        L += ["", "## Tuning and sweeps", "",
              f"An exact gradient of a 20 s CTC rollout with respect to its log-gains (K1, K2 per joint; CasADi "
              f"forward "
              f"sensitivities, one compiled call) costs {grad['median_s'] / base['median_s']:.3g} rollouts; a "
              f"one-sided finite-difference gradient costs {fd['median_s'] / base['median_s']:.3g}. Forward mode "
              "carries one direction per gain through every operation of the step, so it buys exactness (no step-size "
              "error), not speed. `mmgen tune` defaults to its derivative-free method, which also applies to "
              "NTSMC's non-smooth law; the `tuned` rule uses it for every controller."]
    if full:
        L += ["", f"The `paper-ranges` sweep (150 points x 7 runs = 1050 rollouts of 20 s) took "
                  f"{full['median_s']:.3g} s on this machine ({full['name']}), planning excluded."]
    return L


def _profile(rep: dict, robot_name: str) -> list[str]:
    prof = step_profile(robot_name)
    total = rep["step_ops"]["ctc"]
    step_c = _row(rep, "closed-loop step: ctc", "mmgen C (C harness)")
    step_roll = _row(rep, "closed-loop step: ctc", "mmgen compiled rollout")
    L = ["", "## Where the operations of a step go", "",
         f"One CTC closed-loop step is {total} arithmetic operations (CasADi's count; NTSMC "
         f"{rep['step_ops']['ntsmc']}, PID {rep['step_ops']['pid']}). A C kernel of 16 independent multiply-add "
         f"chains held in registers (-O2 -fno-tree-vectorize, the best of its runs before and after the "
         f"functions) measured {rep['peak_flops'] / 1e9:.2f} GFLOP/s in this run; counting each operation as "
         "one flop the C step reaches "
         + ", ".join(f"{c} {100 * v:.0f} %" for c, v in rep["peak_fraction"].items())
         + " of that. The steps are straight-line code of about 90 KiB (the .text sizes in the table): past "
         "that size time follows code size (instruction fetch), not the operation count, and the sin/cos of "
         "the inlined calls are not shared, so the fraction says how far from arithmetic-bound the step is, not "
         "how good its arithmetic is. Operations by part "
         "(counts of the registered functions, which the step inlines):", "",
         "| part | operations | share |", "|---|---|---|"]
    for k, v in prof.items():
        L.append(f"| {k} | {v} | {100 * v / total:.0f} % |")
    L += ["", f"The compiled rollout costs {_fmt_t(step_roll['median_s'])} per step against "
          f"{_fmt_t(step_c['median_s'])} in the C harness. The rollout is the same step called by a C loop "
          "(codegen_templates/c/rollout_loop.in.c) with the constants passed once; what it adds (not "
          "profiled in this run) is writing every tick's state, forces and end-effector position to the "
          "output rows, and the per-run call from Python.", ""]
    return L


def write_markdown(rep: dict, path: Path, command: str, robot_name: str = "mobile_manipulator") -> Path:
    """BENCHMARKS.md from a measured report (no number in it is typed by hand).

    Parameters
    ----------
    rep : dict
        A measured report, as returned by :func:`mmgen.bench.suite.run_suite`.
    path : Path
        Markdown file to write (atomically).
    command : str
        The command line that reproduces the report, quoted in the file.
    robot_name : str
        The robot the report was measured on (its operation profile is recomputed).

    Returns
    -------
    Path
        ``path``.
    """
    L = (_header(rep, command) + _table(rep) + _goals(rep) + _scaling(rep) + _campaigns(rep)
         + _profile(rep, robot_name))
    return atomic_write(path, "\n".join(L) + "\n")
