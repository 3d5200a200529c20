"""The ``mmgen`` command line."""

from __future__ import annotations

import argparse
import sys
import time

import casadi as ca
import numpy as np

from . import __version__
from .errors import SpecError
from .simulate import SimulationDiverged

__all__ = ["main", "op_count", "SAMPLE_CONFIGURATION"]

#: A generic configuration (no joint at zero) where M(q) is shown.
SAMPLE_CONFIGURATION = (0.5, -0.3, 0.4, 0.2, 0.3, -0.5, 0.8)

_NON_ARITHMETIC = {ca.OP_INPUT, ca.OP_OUTPUT, ca.OP_CONST, ca.OP_PARAMETER}


def op_count(f: ca.Function) -> int:
    """Arithmetic operations (+, *, sin, ...) in one evaluation of an SX function."""
    return sum(1 for k in range(f.n_instructions()) if f.instruction_id(k) not in _NON_ARITHMETIC)


def _sample_q(n: int) -> np.ndarray:
    base = np.array(SAMPLE_CONFIGURATION)
    return np.resize(base, n)


def cmd_info(args) -> int:
    from .robot import load_robot
    robot = load_robot(args.robot)
    spec = robot.spec
    print(f"robot {robot.name}  ({spec.source})")
    print(f"{robot.n} joints, gravity {list(spec.gravity)} m/s^2\n")
    print(f"  {'#':>2}  {'joint':<10} {'type':<10} {'axis':<16} {'link':<16} {'mass kg':>8}")
    for i, j in enumerate(spec.joints):
        ax = "[" + ", ".join(f"{a:g}" for a in j.axis) + "]"
        mass = "massless" if j.link.massless else f"{j.link.mass:g}"
        print(f"  {i:>2}  {j.name:<10} {j.type:<10} {ax:<16} {j.link.name:<16} {mass:>8}")
    print(f"\nend effector {list(spec.end_effector.xyz)} m in {spec.joints[-1].link.name}; "
          f"payload {spec.payload.mass:g} kg at {list(spec.payload.offset)} m")
    lay = robot.layout
    print(f"\nparameter vector p ({len(lay)} entries, `inputs` mode):")
    if args.all_params:
        for i, (nm, v) in enumerate(zip(lay.names, lay.values)):
            print(f"  p[{i:>3}] {nm:<32} {v:>10.6g}  {lay.unit(nm)}")
    else:
        for g, idx in lay.groups.items():
            if g == "inertial" or not idx:
                continue
            first = lay.names[idx[0]]
            print(f"  {g:<9} {len(idx):>3} entries, first p[{idx[0]}] {first} = "
                  f"{lay.values[idx[0]]:g} {lay.unit(first)}")
        print("  (mmgen info --all-params lists every entry)")
    t0 = time.perf_counter()
    sym = robot.symbolic(args.params)
    t1 = time.perf_counter()
    reg = robot.registry(args.params)
    t2 = time.perf_counter()
    print(f"\nderivation ({args.params} mode): Newton-Euler in sympy {sym.derive_seconds:.2f} s, "
          f"sympy -> CasADi {t2 - t1:.2f} s, total {t2 - t0:.2f} s")
    print("\noperation counts (arithmetic operations per evaluation):")
    for name, e in reg.items():
        ins = ", ".join(p.name for p in e.inputs)
        print(f"  {name + '(' + ins + ')':<26} {op_count(e.function):>6}   {e.doc}")
    dyn = robot.dynamics(args.params, backend="casadi")
    q = _sample_q(robot.n)
    np.set_printoptions(precision=4, suppress=True, linewidth=120)
    print(f"\nM(q) at q = {q.tolist()}:")
    print(dyn.M(q))
    return 0


def cmd_urdf(args) -> int:
    from .fsutil import atomic_write
    from .robot import load_robot
    text = load_robot(args.robot).to_urdf()
    if args.output:
        atomic_write(args.output, text)
        print(f"wrote {args.output}", file=sys.stderr)
    else:
        sys.stdout.write(text)
    return 0


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="mmgen", description=__doc__)
    ap.add_argument("--version", action="version", version=f"mmgen {__version__}")
    sub = ap.add_subparsers(dest="command", required=True)

    p = sub.add_parser("info", help="joints, parameters, derivation time, operation counts, M(q)")
    p.add_argument("robot", nargs="?", default="mobile_manipulator",
                   help="built-in robot name or a .toml/.urdf file (default: mobile_manipulator)")
    p.add_argument("--params", choices=("inputs", "baked"), default="inputs")
    p.add_argument("--all-params", action="store_true", help="list every parameter")
    p.set_defaults(func=cmd_info)

    p = sub.add_parser("urdf", help="write an equivalent URDF")
    p.add_argument("robot", nargs="?", default="mobile_manipulator")
    p.add_argument("-o", "--output", help="file to write (default: standard output)")
    p.set_defaults(func=cmd_urdf)

    from . import cli_codegen, cli_experiment
    cli_codegen.add_commands(sub)
    cli_experiment.add_commands(sub)
    return ap


def main(argv: list[str] | None = None) -> int:
    ap = build_parser()
    args = ap.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except SpecError as exc:
        print(f"mmgen: error: {exc}", file=sys.stderr)
        return 2
    except SimulationDiverged as exc:
        print(f"mmgen: error: {exc}", file=sys.stderr)
        return 3
