"""``mmgen sweep``: robustness campaigns over ranges of conditions, locally or on a Dask cluster."""

from __future__ import annotations

import json
import shlex
import sys
from pathlib import Path

from ..errors import OutputError
from ..fsutil import describe
from .common import (
    SCHEDULER_TIMEOUT,
    add_json,
    add_scheduler,
    add_study_robot,
    check_output_dir,
    check_output_file,
    emit_json,
    robot_arguments,
    urdf_options,
    write_output,
)
from .shared import Interrupted, RunsDiverged, UsageError

__all__ = ["add_commands", "BUILTIN_SWEEPS", "SCHEDULER_TIMEOUT"]

# The parser's constants, here without importing the study stage (numpy, CasADi): registering the command stays
# light. tests/test_cli_behaviour.py keeps them equal to mmgen.study.sweep's.
#: The built-in sweeps (:data:`mmgen.study.sweep.BUILTIN_SWEEPS`).
BUILTIN_SWEEPS = ("paper-ranges",)


def cmd_sweep(args) -> int:
    from ..codegen import check_toolchain
    from ..study.figures import written_by_mmgen
    from ..study.report import check_markdown, update_markdown
    from ..study.sweep import SchedulerError, load_sweep, run_sweep
    from ..study.sweep_report import summary, summary_markdown, summary_text, write_heatmaps
    what = args.spec
    if what not in BUILTIN_SWEEPS and not what.lower().endswith(".toml"):
        raise UsageError(f"{what!r}: neither a built-in sweep ({', '.join(BUILTIN_SWEEPS)}) nor a .toml file")
    spec = load_sweep(what)
    robot = None
    if args.robot is not None:
        from ..robot import load_robot
        from ..study.adapt import is_paper_robot
        robot = load_robot(args.robot, **urdf_options(args))
        if is_paper_robot(robot):
            robot = None  # the scenario's own robot: nothing to size
    name = spec.name if robot is None else f"{spec.name}-{robot.name}"
    out = Path(args.out or Path("results") / f"sweep-{name}")
    check_output_dir(out)
    if args.json and args.json != "-":
        check_output_file(args.json, "--json")
    if args.markdown:  # the region's markers too: a malformed file is refused now, not after the work
        check_output_file(args.markdown, "--markdown")
        try:
            check_markdown(Path(args.markdown), [f"sweep:{spec.name}"])
        except OutputError as exc:
            raise OutputError(f"--markdown {exc}") from None
    if args.figures:
        check_output_dir(args.figures, "--figures")
        from ..study.sweep_report import INDICES
        for rule in spec.rules:  # every name the copy will use, before the work
            for index in INDICES:
                dest = Path(args.figures) / f"sweep-{spec.name}-heatmap-{rule}-{index}.png"
                check_output_file(dest, "--figures")  # not a folder, device or dangling link
                if dest.exists() and not written_by_mmgen(dest) and not args.force:
                    raise OutputError(f"--figures {args.figures}: {dest.name} exists and was not written by mmgen; "
                                      "move it away or pass --force")
    if args.workers is not None and args.scheduler:
        raise UsageError("--workers and --scheduler exclude each other (the cluster's workers do the work)")
    if args.workers is not None and args.workers < 1:
        raise UsageError(f"--workers must be >= 1, got {args.workers}")
    if args.backend == "c":
        check_toolchain()
    quiet = args.quiet or args.json == "-"
    bar = None

    def progress(done, total):
        nonlocal bar
        if quiet:
            return
        if bar is None:
            from tqdm import tqdm
            bar = tqdm(total=total, unit="point", desc=f"sweep {spec.name}", file=sys.stderr, dynamic_ncols=True)
        bar.update(1)

    try:
        res = run_sweep(spec, out, workers=args.workers, scheduler=args.scheduler, resume=args.resume,
                        force=args.force, backend=args.backend, progress=progress, robot=robot,
                        announce=lambda pl: [print(f"mmgen: {n}", file=sys.stderr) for n in pl.notes
                                             if not args.quiet])
    except SchedulerError as exc:  # a bad argument value: nothing Dask answers at that address
        raise UsageError(str(exc)) from None
    except KeyboardInterrupt as exc:  # SIGINT or SIGTERM: the rows written so far stay; say how to go on
        if bar is not None:
            bar.close()
        raise sweep_interrupted(args, out, exc) from None
    if bar is not None:
        bar.close()
    pl, rows = res["plan"], res["rows"]
    try:
        figs = write_heatmaps(pl, rows, out)
    except OSError as exc:
        raise OutputError(f"{out}: the heatmaps cannot be written ({describe(exc)}); runs.csv is complete") from None
    if args.figures:
        for f in list(figs):  # their names were checked before the work
            figs.append(write_output(Path(args.figures) / f"sweep-{spec.name}-{f.name}", f.read_bytes(),
                                     "--figures"))
    if args.markdown:
        update_markdown(Path(args.markdown), {f"sweep:{spec.name}": summary_markdown(pl, rows)})
    if args.json:
        emit_json(args.json, {"sweep": spec.name, "folder": str(out), "points": len(pl.points),
                              "runs_per_point": len(pl.runs), "computed_points": res["computed"],
                              "skipped_points": res["skipped"], "seconds": res["seconds"],
                              "run_seconds": res["run_seconds"],
                              "summary": summary(pl, rows), "figures": [str(f) for f in figs]})
    if args.json != "-":
        print(summary_text(pl, rows))
        runs = res["computed"] * len(pl.runs)
        rate = runs / res["run_seconds"] if res["run_seconds"] > 0 else float("nan")
        print(f"\n{len(pl.points)} points x {len(pl.runs)} runs; computed {res['computed']} points now "
              f"({res['skipped']} already there) in {res['run_seconds']:.1f} s ({rate:.3g} rollouts/s; "
              f"{res['seconds']:.1f} s in all)")
        print(f"wrote {out / 'runs.csv'}, {out / 'sweep.json'}" + "".join(f", {f}" for f in figs))
    missing = sum(1 for ks in pl.keys for _ in ks) - len(rows)
    if missing:
        raise OutputError(f"{missing} runs are missing from {out / 'runs.csv'}; run again with --resume")
    diverged = sum(1 for r in rows if str(r.get("diverged")) == "1")
    if diverged:  # exit code 5, as compare's, after everything is written
        raise RunsDiverged(f"{diverged} of {len(rows)} runs diverged (diverged = 1 in {out / 'runs.csv'}; the "
                           "summary counts them per controller)")
    return 0


def add_commands(sub, epilog: str) -> None:
    """Register ``sweep``.

    Parameters
    ----------
    sub : argparse subparsers action
        Where the subcommand is added.
    epilog : str
        Text shown after the subcommand's help (the exit codes).
    """
    p = sub.add_parser("sweep", help="robustness campaign: the controllers over ranges of conditions",
                       epilog=epilog,
                       description="Run the study's controllers under their tuning rules at every point of a grid "
                                   "or Latin hypercube over payload, uncertainty, disturbance and noise; append one "
                                   "row per run to DIR/runs.csv as points finish; write heatmaps and print a "
                                   "robustness summary (mmgen/study/sweep.py documents the file format).")
    p.add_argument("spec", metavar="SPEC", help=f"{' | '.join(BUILTIN_SWEEPS)} | FILE.toml")
    add_study_robot(p)
    p.add_argument("--out", metavar="DIR", help="sweep folder (default: results/sweep-NAME)")
    p.add_argument("--workers", type=int, metavar="N",
                   help="local worker processes (default: every core this process may use)")
    add_scheduler(p, "points")
    p.add_argument("--resume", action="store_true", help="complete an interrupted sweep in DIR (skips runs done)")
    p.add_argument("--force", action="store_true", help="use a non-empty DIR that is not a sweep folder")
    p.add_argument("--markdown", metavar="FILE",
                   help="rewrite the region <!-- mmgen:sweep:NAME --> of FILE with the summary")
    p.add_argument("--figures", metavar="DIR",
                   help="also copy the heatmaps into DIR as sweep-NAME-heatmap-*.png (docs/figures for the README)")
    p.add_argument("--backend", choices=("c", "casadi"), default="c", help="compiled rollouts (default) or CasADi")
    add_json(p, "the sweep summary")
    p.set_defaults(func=cmd_sweep)


def sweep_interrupted(args, out, exc: BaseException) -> Interrupted:
    """The :class:`Interrupted` of a stopped ``mmgen sweep``: the runs saved and the command that continues it.

    Parameters
    ----------
    args : argparse.Namespace
        The sweep's arguments (the command is rebuilt from them).
    out : str or Path
        The sweep folder.
    exc : BaseException
        The interruption (its ``signal_name``, when it has one, is kept).

    Returns
    -------
    Interrupted
    """
    from ..study.sweep import read_rows
    out = Path(out)
    table = out / "runs.csv"
    try:
        saved = len(read_rows(table)) if table.is_file() else 0
    except (OSError, ValueError):
        saved = 0
    try:
        meta = json.loads((out / "sweep.json").read_text(encoding="utf-8"))
        total = f" of {int(meta['points']) * len(meta['runs'])}"
    except (OSError, ValueError, KeyError, TypeError):
        total = ""
    cmd = ["mmgen"] + (["-q"] if getattr(args, "quiet", False) else ["-v"] if getattr(args, "verbose", False) else [])
    cmd += ["sweep", str(args.spec)]
    cmd += robot_arguments(args) + ["--out", str(out)]
    for opt in ("workers", "scheduler", "markdown", "figures", "json"):
        if getattr(args, opt, None) is not None:
            cmd += [f"--{opt}", str(getattr(args, opt))]
    if getattr(args, "backend", "c") != "c":
        cmd += ["--backend", args.backend]
    if getattr(args, "force", False):
        cmd.append("--force")
    cmd.append("--resume")
    return Interrupted(f"{saved}{total} runs are saved in {table}; continue with: {shlex.join(cmd)}",
                       getattr(exc, "signal_name", "SIGINT"))
