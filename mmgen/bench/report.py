"""The benchmark report: printed text, the per-step bar chart, BENCHMARKS.md.

Every number in BENCHMARKS.md comes from one run's measurements
(``mmgen bench --markdown``); none is typed by hand.
"""

from __future__ import annotations

import argparse
import logging
import os
from pathlib import Path

import numpy as np

from ..fsutil import atomic_write
from ..functions import op_count
from ..robot import load_robot
from ..study.figures import save_figure
from .cases import AGREE_RTOL, STATE_ATOL

__all__ = ["format_report", "plot_steps", "write_markdown", "step_profile", "floating_markdown",
           "update_markdown_section", "floating_main"]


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


def _gradient_price(rep: dict) -> list[str]:
    """The paragraph on what a forward-mode or finite-difference gradient costs, read off the main table's rows."""
    group = "gain tuning: one gradient of a 20 s CTC rollout"
    grad, base, fd = (_row(rep, group, n) for n in ("forward sensitivities (CasADi)", "one rollout (no gradient)",
                                                     "finite differences"))
    if not (grad and base and fd):
        return []
    return ["", f"An exact gradient of a 20 s CTC rollout with respect to its log-gains (K1, K2 per joint; CasADi "
                f"forward sensitivities, one compiled call) costs {grad['median_s'] / base['median_s']:.3g} "
                f"rollouts; a one-sided finite-difference gradient costs {fd['median_s'] / base['median_s']:.3g}. "
                "Forward mode carries one direction per gain through every operation of the step, so it buys "
                "exactness (no step-size error), not speed; the discrete adjoint (`Simulator.adjoint`, what "
                "`mmgen tune --method gradient` uses) does not grow with the number of gains: see \"Gradients of a "
                "rollout\". `mmgen tune` defaults to its derivative-free method, which also applies to NTSMC's "
                "non-smooth law; the `tuned` rule uses it for every controller."]


def _campaigns(rep: dict) -> list[str]:
    """What tuning and sweeps cost: the tuning section where measured, else read off the main table's rows."""
    if "tuning" in rep:
        from .tuning import tuning_markdown
        return tuning_markdown(rep) + _gradient_price(rep)
    full = next((r for r in rep["rows"] if r["group"] == "sweep: paper-ranges"), None)
    L = _gradient_price(rep)
    if full:
        L += ["", f"The `paper-ranges` sweep ({full['note'].split(',')[0]} of 20 s) took "
                  f"{full['median_s']:.3g} s on this machine ({full['name']}), planning excluded."]
    return ["", "## Tuning and sweeps"] + L if L else []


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
    L = (_header(rep, command) + _table(rep) + _goals(rep) + _scaling(rep) + _floating(rep) + _derivatives(rep)
         + _gradients(rep) + _mujoco(rep) + _lanes(rep) + _campaigns(rep) + _profile(rep, robot_name))
    return atomic_write(path, "\n".join(L) + "\n")


def _ratio_cell(mine: int, theirs: int | None) -> str:
    return f"{mine} / -" if theirs is None else f"{mine} / {theirs} ({mine / theirs:.2f})"


def _over(pairs) -> tuple[bool, float, list[str]]:
    """(all at most, worst ratio, the misses as text) of ``(label, mine, theirs)`` triples."""
    pairs = [(lbl, a, b) for lbl, a, b in pairs if b]
    if not pairs:
        return True, float("nan"), []
    worst = max(a / b for _, a, b in pairs)
    misses = [f"{lbl} {a} against {b} (+{a - b}, {a / b:.4f}x)" for lbl, a, b in pairs if a > b]
    return not misses, worst, misses


def floating_markdown(rep: dict, command: str | None = None) -> list[str]:
    """The "Floating base against cpin and adam" section from a measured report.

    Parameters
    ----------
    rep : dict
        A report holding ``floating`` (from :func:`mmgen.bench.floating.floating_section`) and the machine
        fields (``date``, ``commit``, ``cpu``, ``cores``).
    command : str or None
        The command that measured this section alone, quoted in it.

    Returns
    -------
    list of str
        Markdown lines, starting with an empty line and the section's heading.
    """
    from . import floating as F
    fl = rep.get("floating")
    if not fl:
        return []
    L = ["", f"## {F.SECTION_TITLE}", ""]
    if fl.get("skipped"):
        return L + [f"Not measured: {fl['skipped']}."]
    cmd = command or "python -m mmgen.bench.report --markdown BENCHMARKS.md"
    L += [f"Measured {rep['date']} at mmgen commit `{rep['commit']}` on {rep['cpu']} ({rep['cores']} cores)"
          + (" in a quick run (no talos_reduced, no trees beyond "
             f"{F.TREE_DOFS[0]} DOF)" if fl.get("quick") else "")
          + f". This section alone: `{cmd}` (it rewrites only this section); `mmgen bench --markdown "
          "BENCHMARKS.md` writes it with the rest."
          + (f" Load average (1 min) at the start and the end of the run: {fl['load_before'][0]:.1f}, "
             f"{fl['load_after'][0]:.1f} (times are of a machine that was this busy)."
             if fl.get("load_before") and fl.get("load_after") else ""), "",
          "Floating-base robots under a free-flyer root: solo12, ANYmal B (`anymal_b_simple_description`) and "
          "TALOS reduced (32 joints) of example-robot-data, loaded with `mmgen.load_robot(path, snap=None, "
          "root_joint='free-flyer', frames=[foot])` beside `pin.buildModelFromUrdf(path, "
          "pin.JointModelFreeFlyer())`, and seeded random floating trees "
          f"(`mmgen.bench.floating.random_floating_tree(dof, {F.TREE_SEED})`: a free-flyer base carrying a "
          "random tree of revolute joints with tilted axes, offsets and rotations on every origin and full "
          "inertias; dof counts the free-flyer's 6; built in Pinocchio joint by joint). "
          "cpin is Pinocchio's crba, rnea, aba, computeCoriolisMatrix and computeGeneralizedGravity on CasADi "
          "SX (`mmgen.bench.cpin`, extended to the free-flyer), in the cheaper of its LOCAL and WORLD "
          "conventions, given mmgen's payload (a point mass on the end-effector body, which for a free-flyer "
          "URDF loaded without `ee=` is the base): in `inputs` mode inertias, gravity and the payload are "
          "inputs of both, in `baked` mode numbers of both (payload 0 kg). adam is adam-robotics' "
          "`adam.casadi.KinDynComputations` (mass matrix, bias force h = C(q, v) v + g(q), the foot's "
          "Jacobian), whose inertias are numbers: it is set beside mmgen's `baked` counts, in adam's "
          "default `mixed` base-velocity representation and in `body` (Pinocchio's free-flyer velocity, "
          "the one mmgen's functions take). Every count is `casadi.Function.n_instructions` after "
          "`casadi.cse`, arithmetic only."]
    if fl.get("messages"):
        L += ["", "Missing baselines: " + "; ".join(f"{k}: {m}" for k, m in fl["messages"].items()) + "."]
    rows = fl["rows"]
    # agreement
    keys = list(dict.fromkeys(k for r in rows for k in r["agreement"]))
    L += ["", f"Agreement first (every count and time below is of functions that passed it): the largest "
          f"error relative to max(1, |Pinocchio|) over two seeded random states and M, rnea, fd, C, g and the "
          f"foot's Jacobian (adam: M, h, J after the change of base-velocity representation), Pinocchio "
          f"called from Python on the same model; in `inputs` mode with a {F.CHECK_PAYLOAD[0]:g} kg payload "
          f"(added to Pinocchio's model as its user would), tolerance {AGREE_RTOL:g}.", "",
          "| robot | nq / nv | " + " | ".join(keys) + " |", "|---|---|" + "---|" * len(keys)]
    for r in rows:
        L.append(f"| {r['robot']} | {r['nq']} / {r['nv']} | "
                 + " | ".join(f"{r['agreement'][k]:.1e}" if k in r["agreement"] else "-" for k in keys) + " |")
    # mmgen against cpin
    L += ["", "Operations, mmgen / cpin (ratio); shape: depth (joints on the longest path below the free-flyer) "
          "and the number of joints on the base:", "",
          "| robot | nq / nv | shape | mode | " + " | ".join(F.FUNCTIONS) + " |",
          "|---|---|---|---|" + "---|" * len(F.FUNCTIONS)]
    for r in rows:
        for mode in ("inputs", "baked"):
            o = r["ops"][mode]
            shape = f"depth {r['depth']}, {r['base_children']} on the base" if "depth" in r else "-"
            L.append(f"| {r['robot']} | {r['nq']} / {r['nv']} | {shape} | {mode} | "
                     + " | ".join(_ratio_cell(o["mmgen"][k], o["cpin"][k] if o["cpin"] else None)
                                  for k in F.FUNCTIONS) + " |")
    conv = {r["robot"]: r["cpin_conventions"] for r in rows if r.get("cpin_conventions")}
    if conv:
        L += ["", "cpin's conventions (the cheaper of LOCAL and WORLD): "
              + ", ".join(f"{k} M {c['M']}, aba {c['fd']}" for k, c in conv.items()) + "."]
    # mmgen against adam
    if any(r.get("adam_ops") for r in rows):
        reps = F.ADAM_REPRESENTATIONS
        L += ["", "Operations, mmgen (`baked`) / adam: the mass matrix; the bias force h against mmgen's `rnea` "
              "(which also takes qdd, so more work than h) and against mmgen's `rnea` at qdd = 0 (CasADi "
              "folding the zeros: the same function as h); the foot's 6 x nv Jacobian against mmgen's "
              "`frames_jacobian` of that one frame (LOCAL_WORLD_ALIGNED: rows in world axes, columns "
              "Pinocchio's base velocity; adam's mixed J has the same rows, its body J the foot frame's "
              "rows):", "",
              "| robot | foot | M: mmgen / " + " / ".join(f"adam {x}" for x in reps)
              + " | h: mmgen rnea / mmgen rnea(q, v, 0) / " + " / ".join(f"adam {x}" for x in reps)
              + " | J: mmgen / " + " / ".join(f"adam {x}" for x in reps) + " |", "|---|---|---|---|---|"]
        for r in rows:
            a, m = r.get("adam_ops"), r["mmgen_vs_adam"]
            if not a:
                why = f"adam fails on it: {r['adam_error']}" if r.get("adam_error") else "-"
                L.append(f"| {r['robot']} | {r['frame']} | {m['M']} / {why} | {m['rnea']} / {m['rnea_at_rest']} "
                         f"| {m['J']} |")
                continue
            L.append(f"| {r['robot']} | {r['frame']} | {m['M']} / " + " / ".join(str(a[x]["M"]) for x in reps)
                     + f" | {m['rnea']} / {m['rnea_at_rest']} / " + " / ".join(str(a[x]["h"]) for x in reps)
                     + f" | {m['J']} / " + " / ".join(str(a[x]["J"]) for x in reps) + " |")
    # cold builds
    cold = fl.get("cold_builds") or {}
    if cold:
        L += ["", "Cold builds in a fresh process with an empty cache (`mmgen.bench.scaling.cold_build`: import, "
              "derivation in `inputs` mode, CasADi graphs, C of every dynamics function, compilation; peak "
              "resident memory of the Python process):", "",
              "| robot | total s | import + derive s | graphs s | C s | peak MiB | limit |",
              "|---|---|---|---|---|---|---|"]
        for name, c in cold.items():
            lim = f"{F.COLD_GOALS[name]:g} s" if name in F.COLD_GOALS else "-"
            L.append(f"| {name} | {c['total_s']:.1f} | {c['derive_s']:.1f} | {c['graphs_s']:.1f} "
                     f"| {c['compile_s']:.1f} | {c['maxrss_mib']:.0f} | {lim} |")
    # per call
    pc = fl.get("per_call") or []
    if pc:
        robot = pc[0]["group"].split(" per call")[0]
        impls = list(dict.fromkeys(r["name"] for r in pc))
        L += ["", f"Per call from Python on {robot} (free-flyer), median with min - max over rounds in which every "
              "implementation runs a batch in turn (the same load for each), each call checked against Pinocchio "
              "first: `dyn.M(q)`, `dyn.rnea(q, v, a)`, `dyn.fd(q, v, tau)` of "
              "`robot.dynamics()` (compiled C; `inputs` mode with the default p, and `baked`) beside "
              "`pin.crba(model, data, q)`, `pin.rnea`, `pin.aba` with a pre-created `Data` and the arrays made "
              "once outside the timing (crba fills the upper triangle only and is timed so).", "",
              "| function | " + " | ".join(impls) + " | mmgen C (inputs) / Pinocchio |",
              "|---|" + "---|" * (len(impls) + 1)]
        for fn in dict.fromkeys(r["group"].rsplit(": ", 1)[1] for r in pc):
            mem = {r["name"]: r for r in pc if r["group"].endswith(f": {fn}")}
            cells = [f"{_fmt_t(mem[i]['median_s'])} ({_fmt_t(mem[i]['min_s'])} - {_fmt_t(mem[i]['max_s'])})"
                     if i in mem else "-" for i in impls]
            mine, pin_ = mem.get("mmgen C (Python)"), mem.get("Pinocchio (Python)")
            ratio = f"{mine['median_s'] / pin_['median_s']:.2f}" if mine and pin_ else "-"
            L.append(f"| {fn} | " + " | ".join(cells) + f" | {ratio} |")
    # goals
    L += ["", "Goals of this section; a missed goal says by how much (exact counts where over):", "",
          "| goal | measured | met |", "|---|---|---|"]

    def goal(text, measured, ok, by=""):
        met = "-" if ok is None else "yes" if ok else "**no**" + (", " + by if by else "")
        L.append(f"| {text} | {measured} | {met} |")

    names = ", ".join(r["robot"] for r in rows)
    if all(r["ops"]["inputs"]["cpin"] for r in rows):
        for mode in ("inputs", "baked"):
            triples = [(f"{k} on {r['robot']}", r["ops"][mode]["mmgen"][k], r["ops"][mode]["cpin"][k])
                       for r in rows for k in F.GOAL_FUNCTIONS]
            ok, worst, misses = _over(triples)
            per = ", ".join(f"{k} {max(r['ops'][mode]['mmgen'][k] / r['ops'][mode]['cpin'][k] for r in rows):.4f}"
                            for k in F.GOAL_FUNCTIONS)
            goal(f"free-flyer, `{mode}` mode: operations at most cpin's for M, rnea, fd and C ({names})",
                 f"worst mmgen / cpin: {per}", ok, f"{worst:.3f}x at worst; over: " + "; ".join(misses))
            g_ok, g_worst, g_miss = _over([(f"g on {r['robot']}", r["ops"][mode]["mmgen"]["g"],
                                            r["ops"][mode]["cpin"]["g"]) for r in rows])
            goal(f"g (shown, not among the goals): `{mode}` mode, at most cpin's", f"worst mmgen / cpin: "
                 f"{g_worst:.3f}", g_ok, "over: " + "; ".join(g_miss))
    with_adam = [r for r in rows if r.get("adam_ops")]
    for rep_ in F.ADAM_REPRESENTATIONS if with_adam else ():
        triples = []
        for r in with_adam:
            a, m = r["adam_ops"][rep_], r["mmgen_vs_adam"]
            triples += [(f"M on {r['robot']}", m["M"], a["M"]), (f"h (mmgen rnea) on {r['robot']}", m["rnea"], a["h"]),
                        (f"J on {r['robot']}", m["J"], a["J"])]
        ok, worst, misses = _over(triples)
        per = {k: max(x[1] / x[2] for x in triples if x[0].startswith(k)) for k in ("M", "h", "J")}
        note = " (adam's body J has the foot frame's rows, mmgen's world-aligned ones: not the same function)" \
            if rep_ == "body" else ""
        goal(f"operations at most adam's ({rep_} representation) for M, h (against mmgen's full rnea) and the "
             f"foot's J, mmgen `baked` ({', '.join(r['robot'] for r in with_adam)})",
             "worst mmgen / adam: " + ", ".join(f"{k} {v:.3f}" for k, v in per.items()) + note, ok,
             f"{worst:.3f}x at worst; over: " + "; ".join(misses))
    for name, lim in F.COLD_GOALS.items():
        c = cold.get(name)
        text = f"cold derive + generate + compile of {name} (free-flyer) at most {lim:g} s"
        if c is None:
            goal(text, "not measured in this run", None)
            continue
        goal(text, f"{c['total_s']:.1f} s (import + derive {c['derive_s']:.1f}, graphs {c['graphs_s']:.1f}, C "
             f"{c['compile_s']:.1f}); {c['maxrss_mib']:.0f} MiB", c["total_s"] <= lim,
             f"{c['total_s'] / lim:.2f}x the limit")
    if pc:
        for fn, theirs in (("M", "pin.crba"), ("rnea", "pin.rnea"), ("fd", "pin.aba")):
            mem = {r["name"]: r for r in pc if r["group"].endswith(f": {fn}")}
            mine, pin_ = mem.get("mmgen C (Python)"), mem.get("Pinocchio (Python)")
            if mine and pin_:
                goal(f"`dyn.{fn}` of {robot} from Python at most {theirs} from Python",
                     f"{_fmt_t(mine['median_s'])} against {_fmt_t(pin_['median_s'])}",
                     mine["median_s"] <= pin_["median_s"], f"{mine['median_s'] / pin_['median_s']:.2f}x Pinocchio's")
    return L


def _floating(rep: dict) -> list[str]:
    return floating_markdown(rep)


def _derivatives(rep: dict) -> list[str]:
    if "derivatives" not in rep:  # a report of an mmgen without the section
        return []
    from .derivatives import derivatives_markdown
    return derivatives_markdown(rep)


def _gradients(rep: dict) -> list[str]:
    if "gradients" not in rep:  # a report of an mmgen without the section
        return []
    from .gradients import gradients_markdown
    return gradients_markdown(rep)


def _mujoco(rep: dict) -> list[str]:
    if "mujoco" not in rep:  # a report of an mmgen without the section
        return []
    from .mujoco_anchor import mujoco_markdown
    return mujoco_markdown(rep)


def _lanes(rep: dict) -> list[str]:
    if "lanes" not in rep:  # a report of an mmgen without the section
        return []
    from .lanes import lanes_markdown
    return lanes_markdown(rep)


def update_markdown_section(path: Path, lines: list[str], follows: tuple = ("## Tuning and sweeps",
                                                                             "## Where the operations of a step go")
                            ) -> Path:
    """Replace one ``## `` section of a markdown file (or add it), leaving the rest of the file as it is.

    Parameters
    ----------
    path : Path
        The file (created when missing).
    lines : list of str
        The section, its ``## `` heading among the first lines (as :func:`floating_markdown` gives it).
    follows : tuple of str
        Headings before the first of which a new section goes (the order :func:`write_markdown` writes);
        at the end of the file when none is there.

    Returns
    -------
    Path
    """
    heading = next(x for x in lines if x.startswith("## "))
    body = list(lines)
    while body and not body[0].strip():
        body.pop(0)
    while body and not body[-1].strip():
        body.pop()
    old = Path(path).read_text().splitlines() if Path(path).is_file() else []
    if heading in old:
        i = old.index(heading)
        j = next((k for k in range(i + 1, len(old)) if old[k].startswith("## ")), len(old))
    else:
        i = j = next((old.index(h) for h in follows if h in old), len(old))
    before, after = old[:i], old[j:]
    while before and not before[-1].strip():
        before.pop()
    while after and not after[0].strip():
        after.pop(0)
    new = before + ([""] if before else []) + body + ([""] + after if after else [])
    return atomic_write(Path(path), "\n".join(new) + "\n")


def floating_main(argv=None) -> int:
    """Measure one section (floating base, derivatives, gradients, tuning, MuJoCo, lanes) alone and write only it.

    ``python -m mmgen.bench.report --markdown BENCHMARKS.md`` (the floating base, about 10 minutes on 2
    cores); ``--section derivatives`` the analytic derivatives; ``--section gradients`` the gradients of a
    rollout; ``--section tuning`` the tuning time and the sweep (about 10 minutes); ``--section mujoco``
    the plant against MuJoCo (about 2 minutes); ``--section lanes`` batched rollouts in SIMD lanes and the sweep
    (about 8 minutes); see ``--help``.

    Parameters
    ----------
    argv : list of str or None
        Command-line arguments (default: ``sys.argv[1:]``).

    Returns
    -------
    int
        The exit code: 0, or 1 when the section could not be measured (MuJoCo missing for ``mujoco``).
    """
    from .derivatives import SECTION_TITLE as DERIV_TITLE
    from .derivatives import derivatives_markdown, derivatives_section
    from .floating import SECTION_TITLE, floating_section
    from .gradients import SECTION_TITLE as GRAD_TITLE
    from .gradients import gradients_markdown, gradients_section
    from .lanes import SECTION_TITLE as LANES_TITLE
    from .lanes import lanes_markdown, lanes_section
    from .mujoco_anchor import SECTION_TITLE as MUJOCO_TITLE
    from .mujoco_anchor import mujoco_markdown, mujoco_section
    from .suite import _machine
    from .tuning import SECTION_TITLE as TUNE_TITLE
    from .tuning import tuning_markdown, tuning_section
    ap = argparse.ArgumentParser(prog="python -m mmgen.bench.report",
                                 description=f"Measure the '{SECTION_TITLE}' section of BENCHMARKS.md alone.")
    ap.add_argument("--section", choices=("floating", "derivatives", "gradients", "tuning", "mujoco", "lanes"),
                    default="floating",
                    help=f"the section: floating ('{SECTION_TITLE}', default), derivatives ('{DERIV_TITLE}'), "
                         f"gradients ('{GRAD_TITLE}'), tuning ('{TUNE_TITLE}'), mujoco ('{MUJOCO_TITLE}') or lanes "
                         f"('{LANES_TITLE}')")
    ap.add_argument("--quick", action="store_true", help="without talos_reduced and the larger trees (floating); "
                                                          "fewer robots and timing rounds (derivatives); the "
                                                          "adjoint rows only (gradients); a 2 s scenario, 2 "
                                                          "evaluations per gain and no sweep (tuning); a 5 s "
                                                          "scenario and 16 runs per batch (mujoco); CTC only, 2 s "
                                                          "runs, 2 rounds, no sweep (lanes)")
    ap.add_argument("--markdown", metavar="FILE", help="replace (or add) this section in FILE, the rest untouched")
    ap.add_argument("--json", metavar="FILE", help="write the measurements as JSON")
    ap.add_argument("--no-cold", action="store_true", help="skip the cold builds")
    ap.add_argument("--from-json", metavar="FILE", help="render the measurements of an earlier --json (no measuring)")
    args = ap.parse_args(argv)
    logging.basicConfig(level=os.environ.get("MMGEN_LOG", "INFO"), format="%(message)s")
    if args.from_json:
        import json
        rep = json.loads(Path(args.from_json).read_text())
        args.quick = rep[args.section].get("quick", False)
    elif args.section == "floating":
        rep = {**_machine(), "floating": floating_section(args.quick, cold=not args.no_cold)}
    elif args.section == "derivatives":
        rep = {**_machine(), "derivatives": derivatives_section(args.quick)}
    elif args.section == "gradients":
        rep = {**_machine(), "gradients": gradients_section(args.quick)}
    elif args.section == "mujoco":
        rep = {**_machine(), "mujoco": mujoco_section(args.quick)}
    elif args.section == "lanes":
        rep = {**_machine(), "lanes": lanes_section(args.quick)}
    else:
        rep = {**_machine(), "tuning": tuning_section(args.quick)}
    command = ("python -m mmgen.bench.report" + ("" if args.section == "floating" else f" --section {args.section}")
               + (" --quick" if args.quick else "") + (f" --markdown {args.markdown}" if args.markdown else ""))
    render = {"floating": floating_markdown, "derivatives": derivatives_markdown, "gradients": gradients_markdown,
              "tuning": tuning_markdown, "mujoco": mujoco_markdown, "lanes": lanes_markdown}
    lines = render[args.section](rep, command)
    print("\n".join(lines))
    if rep[args.section].get("available") is False:
        # Nothing was measured: an earlier measurement in the file stays.
        print(f"{args.section}: not measured ({rep[args.section].get('message', '')}); nothing written")
        return 1
    if args.json:
        import json
        Path(args.json).write_text(json.dumps(rep, indent=1, default=float))
    if args.markdown:
        print(f"wrote {update_markdown_section(Path(args.markdown), lines)}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(floating_main())
