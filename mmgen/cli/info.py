"""``mmgen info`` and ``mmgen urdf``.

numpy and the derivation stages are imported inside the commands, so that
registering them (``mmgen --help``) stays light.
"""

from __future__ import annotations

import sys
import time

from ..fsutil import atomic_write
from .common import add_json, add_robot, check_output_file, emit_json, robot_from
from .shared import COMMANDS

__all__ = ["add_commands"]

#: A generic configuration (no joint at zero) where M(q) is shown.
SAMPLE_CONFIGURATION = (0.5, -0.3, 0.4, 0.2, 0.3, -0.5, 0.8)


def _joints_table(robot) -> list[str]:
    spec = robot.spec
    wj = max(10, *(len(j.name) for j in spec.joints))
    wl = max(16, *(len(j.link.name) for j in spec.joints))
    lines = [f"  {'#':>2}  {'joint':<{wj}} {'type':<10} {'axis':<16} {'link':<{wl}} {'mass kg':>8}"]
    for i, j in enumerate(spec.joints):
        ax = "[" + ", ".join(f"{a:g}" for a in j.axis) + "]"
        mass = "massless" if j.link.massless else f"{j.link.mass:g}"
        lines.append(f"  {i:>2}  {j.name:<{wj}} {j.type:<10} {ax:<16} {j.link.name:<{wl}} {mass:>8}")
    return lines


def _structure_lines(spec) -> list[str]:
    """Tree, frames, locked joints and what the loader snapped."""
    tree = spec.tree
    if spec.is_chain:
        lines = ["structure: serial chain"]
    else:
        # Only the joints (mimic joints too) that do not hang from the one listed before them.
        branches = [f"{b.joint.name} on {tree[b.parent].joint.link.name if b.parent >= 0 else spec.base}"
                    for i, b in enumerate(tree) if b.parent != i - 1]
        lines = [f"structure: tree; branches: {', '.join(branches)}"]
    if spec.mimics:
        shown = ", ".join(f"{m.joint.name} = {m.multiplier:g} {m.leader} {m.offset:+g}" for m in spec.mimics[:8])
        more = f" and {len(spec.mimics) - 8} more" if len(spec.mimics) > 8 else ""
        lines.append(f"mimic joints (coupled, not coordinates): {len(spec.mimics)} ({shown}{more})")
    if spec.frames:
        shown = ", ".join(f.name for f in spec.frames[:12])
        more = f" and {len(spec.frames) - 12} more" if len(spec.frames) > 12 else ""
        lines.append(f"frames: {len(spec.frames)} ({shown}{more})")
    if spec.requested_frames:
        lines.append(f"requested frames (frames_pose, frames_jacobian): {', '.join(spec.requested_frames)}")
    from ..model.names import c_renames_line
    renamed = c_renames_line(spec)
    if renamed:
        lines.append(renamed)
    if spec.locked:
        lines.append(f"locked joints: {len(spec.locked)} ({', '.join(spec.locked[:12])}"
                     f"{' ...' if len(spec.locked) > 12 else ''})")
    if spec.adjustments:
        where, d = max(spec.adjustments, key=lambda c: c[1])
        lines.append(f"snapped {len(spec.adjustments)} rounded constants to exact values; largest change "
                     f"{d:.3g} (rad or axis component) at {where} (--no-snap keeps them)")
    else:
        lines.append("snapped constants: none")
    return lines


def _params_lines(robot, all_params: bool) -> list[str]:
    lay = robot.layout
    lines = [f"parameter vector p ({len(lay)} entries, `inputs` mode):"]
    if all_params:
        w = max(32, *(len(nm) for nm in lay.names))
        lines += [f"  p[{i:>3}] {nm:<{w}} {v:>10.6g}  {lay.unit(nm)}"
                  for i, (nm, v) in enumerate(zip(lay.names, lay.values))]
        return lines
    for g, idx in lay.groups.items():
        if g == "inertial" or not idx:
            continue
        first = lay.names[idx[0]]
        lines.append(f"  {g:<9} {len(idx):>3} entries, first p[{idx[0]}] {first} = "
                     f"{lay.values[idx[0]]:g} {lay.unit(first)}")
    lines.append("  (mmgen info --all-params lists every entry)")
    return lines


def cmd_info(args) -> int:
    import numpy as np

    from ..functions import op_count
    robot = robot_from(args)
    spec = robot.spec
    if args.json and args.json != "-":
        check_output_file(args.json)
    if args.json == "-":  # standard output holds the JSON alone
        return _info_json(args, robot)
    print(f"robot {robot.name}  ({spec.source})")
    sizes = "" if spec.one_dof else f" (q has {robot.nq} entries, qd {robot.nv}: Pinocchio's nq and nv)"
    print(f"{robot.n} joints{sizes}, gravity {list(spec.gravity)} m/s^2\n")
    print("\n".join(_joints_table(robot)))
    ee = spec.end_effector
    named = f" (frame {ee.frame})" if ee.frame else ""
    print(f"\nend effector{named} {list(ee.xyz)} m in {spec.tree[spec.ee_index].joint.link.name}; "
          f"payload {spec.payload.mass:g} kg at {list(spec.payload.offset)} m")
    print("\n".join(_structure_lines(spec)) + "\n")
    print("\n".join(_params_lines(robot, args.all_params)))
    t0 = time.perf_counter()
    sym = robot.symbolic(args.mode)
    t1 = time.perf_counter()
    reg = robot.registry(args.mode, controllers=True, derivatives=True, steps=True)
    t2 = time.perf_counter()
    print(f"\nderivation ({args.mode} mode): recursive algorithms in sympy, {len(sym.assignments)} intermediate "
          f"variables, {sym.derive_seconds:.2f} s; sympy -> CasADi {t2 - t1:.2f} s; total {t2 - t0:.2f} s")
    print(f"forward dynamics: {reg['fd'].doc}")
    print("\noperation counts (arithmetic operations per evaluation):")
    ops = {}
    for name, e in reg.items():
        ins = ", ".join(p.name for p in e.inputs)
        ops[name] = op_count(e.function)
        print(f"  {name + '(' + ins + ')':<34} {ops[name]:>6}   {e.doc}")
    dyn = robot.dynamics(args.mode, backend="casadi")
    q = np.resize(np.array(SAMPLE_CONFIGURATION), robot.nq)
    if not spec.one_dof:
        q = np.array(robot.info.normalize_q(q))  # a valid configuration: unit quaternions
    with np.printoptions(precision=4, suppress=True, linewidth=120):
        print(f"\nM(q) at q = {q.tolist()}:")
        print(dyn.M(q))
    if args.json:
        emit_json(args.json, _info_dict(robot, args.mode, sym.derive_seconds, ops))
    return 0


def _info_dict(robot, mode: str, derive_seconds: float, ops: dict) -> dict:
    from ..model.names import c_renames
    spec = robot.spec
    return {"robot": robot.name, "source": spec.source, "joints": robot.joint_names,
            "parents": list(spec.parents), "end_effector": {"link": spec.tree[spec.ee_index].joint.link.name,
                                                            "frame": spec.end_effector.frame},
            "frames": [f.name for f in spec.frames], "locked": list(spec.locked),
            "mimics": [{"joint": m.joint.name, "leader": m.leader, "multiplier": m.multiplier, "offset": m.offset}
                       for m in spec.mimics],
            "largest_snap": max((d for _, d in spec.adjustments), default=0.0),
            "c_names": dict(c_renames(spec)),
            "parameters": dict(zip(robot.param_names, robot.params.tolist())), "mode": mode,
            "derive_seconds": derive_seconds, "operation_counts": ops}


def _info_json(args, robot) -> int:
    from ..functions import op_count
    sym = robot.symbolic(args.mode)
    ops = {name: op_count(e.function)
           for name, e in robot.registry(args.mode, controllers=True, derivatives=True, steps=True).items()}
    emit_json("-", _info_dict(robot, args.mode, sym.derive_seconds, ops))
    return 0


def cmd_urdf(args) -> int:
    text = robot_from(args).to_urdf()
    if args.output and args.output != "-":
        check_output_file(args.output)
        atomic_write(args.output, text)
        print(f"wrote {args.output}", file=sys.stderr)
    else:
        sys.stdout.write(text)
    return 0


def add_commands(sub, epilog: str) -> None:
    """Register ``info`` and ``urdf``.

    Parameters
    ----------
    sub : argparse subparsers action
        Where the subcommands are added.
    epilog : str
        Text shown after each subcommand's help (the exit codes).
    """
    p = sub.add_parser("info", help=COMMANDS["info"][1],
                       description="Describe a robot: joints, parameter vector, derivation time, the operation "
                                   "count of every function and M(q) at a sample configuration.", epilog=epilog)
    add_robot(p)
    p.add_argument("--mode", "--params", dest="mode", choices=("inputs", "baked"), default="inputs",
                   help="parameter mode: inputs (a runtime vector p, default) or baked (constants); "
                        "--params is the deprecated spelling")
    p.add_argument("--all-params", action="store_true", help="list every entry of the parameter vector")
    add_json(p, "the description, parameters and operation counts")
    p.set_defaults(func=cmd_info)

    p = sub.add_parser("urdf", help=COMMANDS["urdf"][1], epilog=epilog,
                       description="Write a URDF equivalent to the robot description (Pinocchio and RViz load it).")
    add_robot(p)
    p.add_argument("-o", "--output", metavar="FILE", help="file to write (default, or '-': standard output)")
    p.set_defaults(func=cmd_urdf)
