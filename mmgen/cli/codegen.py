"""``mmgen generate`` and ``mmgen export`` (the code generator is imported when they run)."""

from __future__ import annotations

import logging
import sys
import time
from pathlib import Path

from ..errors import OutputError
from .common import add_robot, check_output_dir, robot_from
from .shared import COMMANDS

__all__ = ["add_commands"]

log = logging.getLogger("mmgen.cli")


def _registry(robot, mode: str, controllers: bool, derivatives: bool = False, steps: bool = False):
    t0 = time.perf_counter()
    log.info("deriving %s (%s mode) ...", robot.name, mode)
    reg = robot.registry(mode, controllers=controllers, derivatives=derivatives, steps=steps)
    log.info("derived %d functions in %.1f s", len(reg), time.perf_counter() - t0)
    return reg


def _check_owner(out: Path, robot: str, force: bool) -> None:
    """Refuse a foreign non-empty folder before minutes of derivation, not after."""
    from .. import codegen
    if codegen.ownership(out, robot) == "foreign" and not force:
        raise OutputError(f"{out}: refusing to write into a non-empty folder mmgen did not create (no mmgen "
                          f"manifest.json of robot {robot!r}); choose a new or empty folder, or pass --force")


def cmd_generate(args) -> int:
    from .. import codegen
    robot = robot_from(args)
    out = Path(args.out or Path("generated") / robot.name)
    if not args.check:
        check_output_dir(out)
        _check_owner(out, robot.name, args.force)
    reg = _registry(robot, args.mode, not args.dynamics_only, args.derivatives, args.steps)
    tree = codegen.emit(robot.info, reg, args.mode, args.precision)
    if args.check:
        res = codegen.check(tree, out)
        if res.stale:
            print(f"mmgen generate --check: {out} is stale:\n{res.report()}\n"
                  f"Regenerate with: mmgen generate {args.robot} --mode {args.mode} "
                  f"--precision {args.precision}{' --dynamics-only' if args.dynamics_only else ''}"
                  f"{' --derivatives' if args.derivatives else ''}{' --steps' if args.steps else ''} --out {out}",
                  file=sys.stderr)
            return 1
        print(f"{out}: up to date ({len(tree.all_files())} files)")
        return 0
    why = codegen.explain(codegen.read_manifest(out), tree.manifest)
    status = codegen.write(tree, out, force=args.force)
    changed = {k: v for k, v in status.items() if v != "unchanged"}
    if not changed:
        print(f"{out}: up to date, nothing rewritten ({len(status)} files)")
        return 0
    for rel, st in sorted(changed.items()):
        print(f"  {st:<9} {out / rel}")
    print(f"{len(changed)} of {len(status)} files rewritten in {out}, {len(status) - len(changed)} unchanged")
    for w in why:
        print(f"  because {w}")
    return 0


def cmd_export(args) -> int:
    from .. import codegen
    robot = robot_from(args)
    check_output_dir(args.out)
    _check_owner(Path(args.out), robot.name, args.force)
    precision = args.precision or ("float" if args.target == "cortex-m4" else "double")
    reg = _registry(robot, args.mode, not args.dynamics_only, args.derivatives, args.steps)
    status = codegen.export(robot.info, reg, args.target, args.out, precision, args.mode, force=args.force)
    changed = sum(v != "unchanged" for v in status.values())
    print(f"{args.out}: {len(status)} files for {args.target} ({precision}, {args.mode}), "
          f"{changed} written. Build with: make -C {args.out}")
    return 0


def _common(p, default_mode: str) -> None:
    add_robot(p)
    p.add_argument("--mode", "--params", dest="mode", choices=("inputs", "baked"), default=default_mode,
                   help=f"parameter mode: inputs (a runtime vector p) or baked (constants; smaller code); "
                        f"default {default_mode}; --params is the deprecated spelling")
    p.add_argument("--dynamics-only", action="store_true",
                   help="emit the dynamics functions only, without the controllers (NTSMC, CTC, PID, SMC)")
    p.add_argument("--derivatives", action="store_true",
                   help="also emit rnea_derivatives and fd_derivatives: the analytic dtau/dq, dtau/dqd, M and "
                        "dqdd/dq, dqdd/dqd, M^-1 (for MPC)")
    p.add_argument("--steps", action="store_true",
                   help="also emit the discrete-time steps step_rk4, step_euler (x_next = step(x, tau, dt)) and "
                        "their Jacobians A, B (step_rk4_jacobians, step_euler_jacobians), for MPC")
    p.add_argument("--force", action="store_true",
                   help="write into a non-empty folder that mmgen did not create (its files are kept; "
                        "same-named ones are overwritten)")


def add_commands(sub, epilog: str) -> None:
    """Register ``generate`` and ``export``.

    Parameters
    ----------
    sub : argparse subparsers action
        Where the subcommands are added.
    epilog : str
        Text shown after each subcommand's help (the exit codes).
    """
    p = sub.add_parser("generate", help=COMMANDS["generate"][1], epilog=epilog,
                       description="Write one C file per function, the header, the wrappers and manifest.json "
                                   "(byte-identical between runs; only changed files are rewritten).")
    _common(p, "inputs")
    p.add_argument("--precision", choices=("double", "float"), default="double",
                   help="C floating-point type of the generated code (default double)")
    p.add_argument("--out", metavar="DIR", help="output folder (default: generated/ROBOT)")
    p.add_argument("--check", action="store_true",
                   help="write nothing; exit 1, naming files and reasons, if DIR differs from a fresh generation")
    p.set_defaults(func=cmd_generate)

    p = sub.add_parser("export", help=COMMANDS["export"][1], epilog=epilog,
                       description="Write the generated library with an example main.c, a Makefile and a "
                                   "CMakeLists.txt (and start-up code for bare-metal targets).")
    _common(p, "baked")
    p.add_argument("--target", choices=("host", "cortex-m4", "arm-linux"), default="host",
                   help="build target (default host)")
    p.add_argument("--precision", choices=("double", "float"), default=None,
                   help="C floating-point type (default: float on cortex-m4, whose FPU is single precision; "
                        "double elsewhere)")
    p.add_argument("--out", metavar="DIR", required=True, help="output folder")
    p.set_defaults(func=cmd_export)
