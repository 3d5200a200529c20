"""``mmgen generate`` and ``mmgen export``."""

from __future__ import annotations

import sys
import time
from pathlib import Path

__all__ = ["add_commands"]


def _progress(msg: str) -> None:
    print(f"mmgen: {msg}", file=sys.stderr, flush=True)


def _registry(robot, params):
    t0 = time.perf_counter()
    _progress(f"deriving {robot.name} ({params} mode) ...")
    reg = robot.registry(params)
    _progress(f"derived {len(reg)} functions in {time.perf_counter() - t0:.1f} s")
    return reg


def cmd_generate(args) -> int:
    from . import codegen
    from .robot import load_robot
    robot = load_robot(args.robot)
    out = Path(args.out or Path("generated") / robot.name)
    reg = _registry(robot, args.params)
    tree = codegen.emit(robot, reg, args.params, args.precision)
    if args.check:
        res = codegen.check(tree, out)
        if res.stale:
            print(f"mmgen generate --check: {out} is stale:\n{res.report()}\n"
                  f"Regenerate with: mmgen generate {args.robot} --params {args.params} "
                  f"--precision {args.precision} --out {out}", file=sys.stderr)
            return 1
        print(f"{out}: up to date ({len(tree.all_files())} files)")
        return 0
    why = codegen.explain(codegen.read_manifest(out), tree.manifest)
    status = codegen.write(tree, out)
    changed = {k: v for k, v in status.items() if v != "unchanged"}
    if not changed:
        print(f"{out}: up to date, nothing rewritten ({len(status)} files)")
        return 0
    for rel, st in sorted(changed.items()):
        print(f"  {st:<9} {out / rel}")
    print(f"{len(changed)} of {len(status)} files rewritten in {out}, "
          f"{len(status) - len(changed)} unchanged")
    for w in why:
        print(f"  because {w}")
    return 0


def cmd_export(args) -> int:
    from .export import export
    from .robot import load_robot
    robot = load_robot(args.robot)
    reg = _registry(robot, args.params)
    status = export(robot, reg, args.target, args.out, args.precision, args.params)
    changed = sum(v != "unchanged" for v in status.values())
    print(f"{args.out}: {len(status)} files for {args.target} ({args.precision}, {args.params}), "
          f"{changed} written. Build with: make -C {args.out}")
    return 0


def add_commands(sub) -> None:
    """Register the code-generation subcommands on an argparse subparsers object."""
    p = sub.add_parser("generate", help="write the C sources, header and manifest of a robot")
    p.add_argument("robot", nargs="?", default="mobile_manipulator")
    p.add_argument("--params", choices=("inputs", "baked"), default="inputs")
    p.add_argument("--precision", choices=("double", "float"), default="double")
    p.add_argument("--out", help="output folder (default: generated/ROBOT)")
    p.add_argument("--check", action="store_true",
                   help="write nothing; exit 1 if the folder differs from a fresh generation")
    p.set_defaults(func=cmd_generate)

    p = sub.add_parser("export", help="a self-contained folder that builds for a target")
    p.add_argument("robot", nargs="?", default="mobile_manipulator")
    p.add_argument("--target", choices=("host", "cortex-m4", "arm-linux"), default="host")
    p.add_argument("--precision", choices=("double", "float"), default="double")
    p.add_argument("--params", choices=("inputs", "baked"), default="baked")
    p.add_argument("--out", required=True)
    p.set_defaults(func=cmd_export)
