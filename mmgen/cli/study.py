"""``mmgen compare`` (the main job) and ``mmgen analyze``.

The study stage (numpy, CasADi, the compiled rollouts) is imported inside
the commands, so that registering them stays light; :data:`RULES` repeats
:data:`mmgen.study.rules.RULES` for the parser (a test keeps them equal).
"""

from __future__ import annotations

import math
import shlex
import sys
from pathlib import Path

from ..errors import OutputError
from .common import (
    URDF_OPTIONS,
    add_json,
    add_study_robot,
    check_output_dir,
    check_output_file,
    emit_json,
    print_notes,
    robot_arguments,
    study_inputs,
    urdf_options,
)
from .shared import COMMANDS, Interrupted, RunsDiverged, UsageError

__all__ = ["add_commands", "add_study_robot", "study_inputs", "robot_arguments", "urdf_options", "RULES",
           "URDF_OPTIONS"]

#: The tuning rules ``--rule`` accepts: :data:`mmgen.study.rules.RULES`, here without importing the study.
RULES = ("paper", "equal-bandwidth", "equal-nominal", "tuned")
#: The URDF options of :func:`add_study_robot` that name a value (``--no-snap`` is the switch besides them).


def _eq21_lines(res, w: int) -> list[str]:
    e = res.eq21
    obs = [r for r in res.runs if r.eq21_observed_ratio is not None]
    head = f"  {'joint':<{w}}{'bound':>10}{'zeta paper':>12}{'ratio':>8}{'zeta eq.21':>12}"
    head += "".join(f"{'obs/' + r.label[:12]:>18}" for r in obs)
    lines = ["eq. 21 sliding condition, per joint (bound = max |(M^-1 f_dis)_i| over the envelope):", head]
    for i, name in enumerate(res.joint_names):
        row = (f"  {name:<{w}}{e['bound'][i]:>10.3g}{e['zeta_paper'][i]:>12.3g}{e['margin_paper'][i]:>8.2f}"
               f"{e['zeta_designed'][i]:>12.3g}")
        lines.append(row + "".join(f"{r.eq21_observed_ratio[i]:>18.2f}" for r in obs))
    lines.append("  (ratio > 1: the paper's zeta violates its own sliding condition on that joint;"
                 f" zeta eq.21 = {e['design_margin']:g} x bound)")
    return lines


def _boundary_lines(r) -> list[str]:
    bl = r.boundary_layer
    reach = [f"{x:.2f}" if x is not None else "never" for x in bl["reach_time"]]
    settled = [x for x in bl["settled_from"] if x is not None]
    return [f"{r.label}: boundary layer reached at t = [{', '.join(reach)}] s; "
            f"{100 * bl['fraction_inside_after_reaching']:.1f} % of ticks inside afterwards (mean over joints; "
            f"lowest joint {100 * bl['fraction_inside_after_reaching_min']:.1f} %)",
            "  max |e_i| after reaching:      " + ", ".join(f"{x:.2e}" for x in bl["max_abs_e_after"]),
            f"  max |e_i| for t >= {settled[0] if settled else math.nan:.0f} s:        "
            + ", ".join(f"{x:.2e}" for x in bl["max_abs_e_settled"]),
            "  bound phi_i x observed ratio:  " + ", ".join(f"{x:.2e}" for x in bl["bound"])]


def _print_result(res, sc) -> None:
    from ..study import format_table
    w = max(8, *(len(nm) + 2 for nm in res.joint_names))
    print(f"\nscenario '{sc.name}': {sc.duration:g} s at {sc.control_rate:g} Hz, payload {sc.payload_mass:g} kg "
          f"released at t = {res.t_release:.2f} s, uncertainty factor {res.uncertainty_factor}, "
          f"disturbance {sc.disturbance_amplitude:g} N at w_d = {sc.disturbance_frequency:g} rad/s, "
          f"friction {'on' if sc.friction else 'off'}, noise {sc.noise_q_std:g} / {sc.noise_qd_std:g}")
    print(f"reference: fk(q_d) on the path to {res.reference_fk_error:.1e} m\n")
    print("\n".join(_eq21_lines(res, w)))
    for conv, what in (("continuous", "integrals over time: IAE = int |e| dt [m s], ITAE = int t |e| dt [m s^2]"),
                       ("paper", "the paper's sums over 1000 samples, ITAE weighted by sample index")):
        print(f"\nTask-space error indices, {conv} convention ({what}); RMS in m:")
        print(format_table(res, conv))
    lw = max(24, *(len(r.label) + 2 for r in res.runs))
    on = [w for w, f in (("effort limits", sc.saturation), ("end stops", sc.end_stops)) if f]
    print(f"\nlimits in the plant: {', '.join(on) or 'none'}")
    print(f"{'controller':<{lw}}{'effort [N^2 s]':>16}{'chattering [N]':>16}{'peak |tau|/limit':>18}"
          f"{'% ticks sat.':>14}{'limit contacts':>16}{'rollout [s]':>13}")
    for r in res.runs:
        if r.rollout is not None:
            lim = r.limits
            peak = lim["max_peak_tau_over_limit"]
            print(f"{r.label:<{lw}}{r.effort:>16.4g}{r.chattering:>16.4g}"
                  f"{'-' if peak is None else f'{peak:.3g}':>18}{lim['max_saturated_percent']:>14.3g}"
                  f"{lim['total_limit_contacts']:>16d}{r.rollout.wall_seconds:>13.3f}")
    for r in res.runs:
        if r.boundary_layer:
            print()
            print("\n".join(_boundary_lines(r)))


def results_folder_name(scenario: str, rules: tuple, default_rules: tuple) -> str:
    """The default folder under ``results/``: the scenario's name, plus the rules when they are not the default.

    Parameters
    ----------
    scenario : str
        The scenario's name (a plain file name).
    rules : tuple of str
        The rules compared, in order.
    default_rules : tuple of str
        What ``mmgen compare`` compares without ``--rule`` for this scenario.

    Returns
    -------
    str
        ``paper`` for the default comparison, ``paper-rules-paper-equal-bandwidth`` for another.
    """
    if tuple(rules) == tuple(default_rules):
        return scenario
    return f"{scenario}-rules-{'-'.join(rules)}"


def _check_same_comparison(out: Path, old: dict | None, sc, rules: tuple, force: bool) -> None:
    """Refuse to replace an mmgen results folder holding another scenario's or another set of rules' results."""
    if old is None or force:
        return
    # The rules asked for (results.json records them; older files only the runs' rules, a superset).
    old_rules = old.get("rules")
    if not isinstance(old_rules, list):
        old_rules = list(dict.fromkeys(str(r.get("rule")) for r in old.get("runs", []) if isinstance(r, dict)))
    scenario = old.get("scenario")
    old_name = scenario.get("name") if isinstance(scenario, dict) else None
    if old_name != sc.name or sorted(old_rules) != sorted(rules):
        raise OutputError(f"{out}: holds the results of scenario {old_name!r} under the rules "
                          f"{', '.join(old_rules) or 'none'}; this run compares {sc.name!r} under "
                          f"{', '.join(rules)}. Choose another --out (the default names the rules), or pass --force "
                          "to replace them")


def cmd_compare(args) -> int:
    import time
    t_start = time.perf_counter()
    from ..codegen import check_toolchain
    from ..fsutil import atomic_write
    from ..study import compare, result_dict, write_outputs
    from ..study.figures import FIGURE_NAMES, written_by_mmgen
    from ..study.report import check_markdown, check_results_folder, markdown_tables, region_prefix, update_markdown
    from ..study.rules import builtin_tuned
    from ..study.scenario import check_against_robot
    from ..study.tuned_file import check_tuned_fit, load_tuned
    sc, robot, notes = study_inputs(args)
    print_notes(notes, args)
    shipped = builtin_tuned(args.scenario)
    # A shipped tuned file holds gains for the mobile manipulator only: an adapted scenario compares without it.
    tuned_file = args.tuned or (shipped if not notes else None)
    hint = " ".join(shlex.quote(a) for a in ["mmgen", "tune", *robot_arguments(args), "--scenario", args.scenario])
    if args.rule:
        rules = tuple(dict.fromkeys(args.rule))
        if "tuned" in rules and tuned_file is None:
            raise UsageError(f"--rule tuned: no tuned gains for scenario {sc.name!r}; write them with `{hint} "
                             "--out FILE` and pass --tuned FILE")
    elif tuned_file is not None:
        rules = ("paper", "tuned")
    else:
        rules = ("paper",)
        if not args.quiet:
            why = (f"the tuned gains shipped for scenario {args.scenario!r} are for the mobile_manipulator, not robot "
                   f"{robot.name!r}" if shipped is not None and notes else f"no tuned gains for scenario {sc.name!r}")
            print(f"mmgen: note: {why}, so the comparison runs the paper rule only (`{hint}` writes them; "
                  "--tuned FILE reads them)", file=sys.stderr)
    if args.tuned and "tuned" not in rules:
        print(f"mmgen: note: --tuned {args.tuned} is not used: the rules compared are {', '.join(rules)}",
              file=sys.stderr)
    tuned = load_tuned(tuned_file, sc) if "tuned" in rules else None
    if tuned is not None:
        check_tuned_fit(tuned, robot.n, f"robot {robot.name!r}")  # before minutes of work, not after
    default_rules = ("paper", "tuned") if tuned_file is not None else ("paper",)
    out = Path(args.out or Path("results") / results_folder_name(sc.name, rules, default_rules))
    check_output_dir(out)
    _check_same_comparison(out, check_results_folder(out, args.force), sc, rules, args.force)
    if args.json and args.json != "-":
        check_output_file(args.json, "--json")
    if args.markdown:
        check_output_file(args.markdown, "--markdown")
        prefix = region_prefix(sc.name, rules)
        try:  # malformed regions too: refused now, not after minutes of work
            check_markdown(Path(args.markdown), [f"{prefix}:{k}" for k in ("continuous", "paper", "limits", "gains",
                                                                            "eq21", "summary")])
        except OutputError as exc:
            raise OutputError(f"--markdown {exc}") from None
    if args.figures and args.no_figures:
        raise UsageError("--figures DIR copies the figures, --no-figures writes none: choose one")
    if args.figures:
        check_output_dir(args.figures, "--figures")
        for name in FIGURE_NAMES:
            dest = Path(args.figures) / name
            if dest.exists() and not written_by_mmgen(dest) and not args.force:
                raise OutputError(f"--figures {args.figures}: {name} exists and was not written by mmgen; move it "
                                  "away or pass --force")
    check_against_robot(sc, robot.n, len(robot.params), runs=4 * len(rules))
    if args.backend == "c":
        check_toolchain()  # before minutes of work, not after
    try:
        res = compare(sc, robot, backend=args.backend, design_zeta=True if args.design_zeta else None, rules=rules,
                      tuned=tuned)
    except KeyboardInterrupt as exc:
        raise _interrupted_compare(exc, out, args) from None
    t_outputs = time.perf_counter()
    written = write_outputs(res, out, force=args.force, figures=not args.no_figures, series=not args.no_series)
    if args.markdown:
        written.append(update_markdown(Path(args.markdown), markdown_tables(res)))
    if args.figures:
        Path(args.figures).mkdir(parents=True, exist_ok=True)
        for p in [p for p in written if p.suffix == ".png"]:  # their places were checked before the work
            written.append(atomic_write(Path(args.figures) / p.name, p.read_bytes()))
    if args.json:
        emit_json(args.json, result_dict(res))
    if args.json != "-":
        _print_result(res, sc)
        now = time.perf_counter()
        print(f"\nwrote {', '.join(str(p) for p in written)}  (study {res.seconds:.1f} s, outputs "
              f"{now - t_outputs:.1f} s; {now - t_start:.1f} s in all, with loading the robot and the checks)")
    diverged = [r.label for r in res.runs if r.diverged]
    if diverged:
        raise RunsDiverged(f"{len(diverged)} of {len(res.runs)} runs diverged: {', '.join(diverged)} "
                           f"(results of the others are in {out})")
    return 0


def _interrupted_compare(exc: KeyboardInterrupt, out: Path, args) -> Interrupted:
    """Write the runs that finished before the signal (tables only: no figures, to stop fast) and say so."""
    from ..study import write_outputs
    partial = getattr(exc, "partial", None)
    name = getattr(exc, "signal_name", "SIGINT")
    if partial is None or not partial.runs:
        return Interrupted(f"no run had finished, so nothing was written to {out}; run the same command again "
                           "(the compiled rollouts stay cached)", name)
    try:
        write_outputs(partial, out, force=args.force, figures=False, series=False)
    except (OSError, KeyboardInterrupt) as why:
        return Interrupted(f"the {len(partial.runs)} runs that had finished could not be written to {out} ({why})",
                           name)
    return Interrupted(f"the {len(partial.runs)} runs that had finished are in {out} (results.json, table.csv, "
                       "runs.csv; results.json says interrupted = true; no figures or series); run the same command "
                       "again for all of them", name)


def cmd_analyze(args) -> int:
    import numpy as np

    from ..controllers import analyze
    from ..study.scenario import check_against_robot
    sc, robot, notes = study_inputs(args)
    print_notes(notes, args)
    check_against_robot(sc, robot.n)
    if args.q is None:
        q = np.asarray(sc.path.q_rest, dtype=float)
    else:
        q = np.asarray(args.q, dtype=float)
        if q.shape != (robot.n,):
            raise UsageError(f"--q needs {robot.n} values (one per joint: {', '.join(robot.joint_names)}), "
                             f"got {q.size}")
        if not np.all(np.isfinite(q)):
            raise UsageError(f"--q values must be finite numbers, got {args.q}")
    rep = analyze(robot.registry("inputs", controllers=True), q, robot.params, sc.ctc, sc.pid)
    print(rep.text())
    return 0


def add_commands(sub, epilog: str) -> None:
    """Register ``compare`` and ``analyze``.

    Parameters
    ----------
    sub : argparse subparsers action
        Where the subcommands are added.
    epilog : str
        Text shown after each subcommand's help (the exit codes).
    """
    p = sub.add_parser("compare", help=COMMANDS["compare"][1], epilog=epilog,
                       description="Run NTSMC, computed torque, PID and SMC on identical conditions and print Table 1 "
                                   "of the paper in two conventions, the eq. 21 margins and the boundary-layer "
                                   "behaviour; write results.json, table.csv and PNG figures.")
    add_study_robot(p)
    p.add_argument("--scenario", default="paper", metavar="S",
                   help="paper | nominal | FILE.toml (default: paper)")
    p.add_argument("--out", metavar="DIR", help="output folder (default: results/SCENARIO for the default rules, "
                                                "results/SCENARIO-rules-RULE-... for others)")
    add_json(p, "the results (what DIR/results.json holds; with '-' the tables are not printed)")
    p.add_argument("--design-zeta", action="store_true",
                   help="add the row 'NTSMC, zeta by eq. 21' (on by default in the paper scenario)")
    p.add_argument("--backend", choices=("c", "casadi"), default="c",
                   help="compiled rollouts (default) or CasADi's virtual machine (no compiler needed)")
    p.add_argument("--rule", action="append", choices=RULES, metavar="RULE",
                   help="tuning rule, repeatable: paper (the printed gains), equal-bandwidth (the designed "
                        "NTSMC's stiffness), equal-nominal (matched nominal RMS), tuned (mmgen tune's gains); "
                        "default: paper and tuned where tuned gains exist, else paper")
    p.add_argument("--tuned", metavar="FILE",
                   help="tuned-gains file of `mmgen tune` for the tuned rule (default: the one shipped for a "
                        "built-in scenario, if any)")
    p.add_argument("--markdown", metavar="FILE",
                   help="rewrite the result tables of this scenario in FILE (regions <!-- mmgen:SCENARIO:CONVENTION "
                        "--> of README.md)")
    p.add_argument("--figures", metavar="DIR", help="also copy the figures into DIR (docs/figures for the README)")
    p.add_argument("--no-figures", action="store_true", help="write no PNG figures (they take most of the output time)")
    p.add_argument("--no-series", action="store_true", help="write no run-<label>.npz time series")
    p.add_argument("--force", action="store_true",
                   help="write into a non-empty --out folder, or over PNGs in --figures, that mmgen did not write, or "
                        "replace an mmgen results folder of another scenario or other rules")
    p.set_defaults(func=cmd_compare)

    p = sub.add_parser("analyze", help=COMMANDS["analyze"][1], epilog=epilog,
                       description="Linearise the nominal plant at rest, close the loop with the linearised CTC and "
                                   "PID laws, print poles and damping.")
    add_study_robot(p)
    p.add_argument("--scenario", default="nominal", metavar="S", help="scenario whose gains are analysed "
                   "(default: nominal)")
    p.add_argument("--q", type=float, nargs="+", metavar="Q",
                   help="configuration to linearise at, one value per joint (default: the path's start posture)")
    p.set_defaults(func=cmd_analyze)
