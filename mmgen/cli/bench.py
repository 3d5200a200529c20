"""``mmgen bench`` (the benchmark stage is imported when the command runs)."""

from __future__ import annotations

import sys
from pathlib import Path

from .common import add_json, add_robot, check_output_file, emit_json
from .shared import COMMANDS

__all__ = ["add_commands"]

REPORT_COMMAND = "mmgen bench --json bench.json --plot docs/figures/bench_steps.png --markdown BENCHMARKS.md"


def cmd_bench(args) -> int:
    from ..bench import format_report, plot_steps, run_suite, write_markdown
    for path, what in ((args.json, "--json"), (args.plot, "--plot"), (args.markdown, "--markdown")):
        if path and path != "-":
            check_output_file(path, what)
    from ..bench.cpin import ANCHOR_BUILD_MINUTES, anchor_is_built
    if anchor_is_built() is False and not args.quiet:
        # Said before the work: the first run on a machine is dominated by this one build.
        print(f"mmgen: note: this first run builds the cpin anchor (Pinocchio's algorithms on CasADi SX, C++) into "
              f"the cache once, {ANCHOR_BUILD_MINUTES} on 2 cores; later runs reuse it", file=sys.stderr)
    try:
        rep = run_suite(args.robot, quick=args.quick)
    except AssertionError as exc:
        print(f"mmgen: error: bench: {exc}", file=sys.stderr)
        return 1
    if args.json != "-":  # with --json - standard output holds the JSON alone
        print(format_report(rep))
    if args.json:
        emit_json(args.json, rep)
    if args.plot:
        print(f"wrote {plot_steps(rep, Path(args.plot))}")
        if rep.get("scaling"):
            from ..bench.scaling import plot_scaling
            print(f"wrote {plot_scaling(rep['scaling'], Path(args.plot).with_name('bench_scaling.png'))}")
    if args.markdown:
        print(f"wrote {write_markdown(rep, Path(args.markdown), REPORT_COMMAND, args.robot)}")
    return 0


def add_commands(sub, epilog: str) -> None:
    """Register ``bench``.

    Parameters
    ----------
    sub : argparse subparsers action
        Where the subcommands are added.
    epilog : str
        Text shown after each subcommand's help (the exit codes).
    """
    p = sub.add_parser("bench", help=COMMANDS["bench"][1],
                       epilog=epilog, description="Check that mmgen and the tools users would pick instead agree, "
                                                  "then time them in the same run.")
    add_robot(p)
    p.add_argument("--quick", action="store_true", help="fewer repeats and shorter horizons (a CI smoke run)")
    add_json(p, "the full report")
    p.add_argument("--plot", metavar="FILE", help="write the per-step bar chart (PNG), and the scaling plot "
                                                  "bench_scaling.png beside it")
    p.add_argument("--markdown", metavar="FILE", help="write the report (BENCHMARKS.md) from this run's measurements")
    p.set_defaults(func=cmd_bench)
