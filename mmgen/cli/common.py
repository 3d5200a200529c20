"""Options and checks shared by the subcommands."""

from __future__ import annotations

import os
import sys
from pathlib import Path

from ..errors import OutputError
from ..fsutil import atomic_write, describe, output_target
from .shared import UsageError

__all__ = ["add_robot", "add_study_robot", "urdf_options", "robot_arguments", "URDF_OPTIONS", "add_json", "emit_json",
           "write_output", "check_output_file", "check_output_dir", "study_inputs", "print_notes", "scenario_fields",
           "SCHEDULER_TIMEOUT", "add_scheduler"]

#: Seconds each step of connecting to a scheduler may take (:data:`mmgen.study.cluster.SCHEDULER_TIMEOUT`;
#: repeated here so that registering the commands stays light, and kept equal by a test).
SCHEDULER_TIMEOUT = 10.0


def add_scheduler(p, what: str) -> None:
    """Add ``--scheduler ADDRESS``: run ``what`` on a Dask cluster (``sweep`` and ``tune``).

    Parameters
    ----------
    p : argparse.ArgumentParser
    what : str
        What goes to the cluster's workers ("points", "searches").
    """
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help=f"send the {what} to a Dask cluster (tcp://host:8786) instead of local processes (not with "
                        f"--workers); connected before any work, within {SCHEDULER_TIMEOUT:g} s (exit code 2 if no "
                        "Dask scheduler answers)")


def add_robot(p) -> None:
    """Add the optional positional ROBOT argument.

    Parameters
    ----------
    p : argparse.ArgumentParser
    """
    p.add_argument("robot", nargs="?", default="mobile_manipulator", metavar="ROBOT",
                   help="built-in robot name or a .toml/.urdf file (default: mobile_manipulator)")
    _add_urdf_options(p)


#: The load_robot options the URDF option group sets (``--no-snap`` sets ``snap=None``).
URDF_OPTIONS = ("ee", "root", "tip", "mimic", "frames", "root_joint")


def _add_urdf_options(p) -> None:
    """The URDF option group (what is read from a URDF file), the same in every command that takes ROBOT."""
    g = p.add_argument_group("URDF options")
    g.add_argument("--ee", metavar="NAME", help="end-effector link or frame (default: the tip of the chain)")
    g.add_argument("--root", metavar="LINK", help="keep the sub-tree below LINK (it becomes the fixed base)")
    g.add_argument("--tip", metavar="LINK", help="keep the chain from the root to LINK; lock the other joints at 0")
    g.add_argument("--mimic", choices=("couple", "lock", "error"), default=None,
                   help="mimic joints: coupled coordinates q = a q_leader + b (couple, the default), locked at "
                        "their offset (lock), or refused (error)")
    g.add_argument("--frames", metavar="NAME", nargs="+",
                   help="links or frames whose poses and Jacobians are generated too (frames_pose, frames_jacobian)")
    g.add_argument("--root-joint", choices=("fixed", "free-flyer", "planar"), default=None,
                   help="the joint above the root link: fixed (the default: the file as written, as Pinocchio "
                        "reads it), free-flyer (a floating base: q = x, y, z, qx, qy, qz, qw first) or planar")
    g.add_argument("--no-snap", action="store_true",
                   help="keep rounded constants as written (default: snap angles within 1e-5 rad of k pi/2 "
                        "and axis components to exact values)")


def add_study_robot(p) -> None:
    """Add the optional positional ROBOT of the study commands, with the URDF options of ``mmgen info``.

    Unlike :func:`mmgen.cli.common.add_robot` it has no default robot: without ROBOT the scenario's own runs.

    Parameters
    ----------
    p : argparse.ArgumentParser
    """
    p.add_argument("robot", nargs="?", default=None, metavar="ROBOT",
                   help="built-in robot name or a .toml/.urdf file to run the scenario on (default: the scenario's "
                        "robot, mobile_manipulator for the built-in scenarios); on another robot than the "
                        "mobile_manipulator, the paper's numbers the scenario file does not set (path, start "
                        "posture and offset, payload, disturbance, name) are sized for it and printed first")
    _add_urdf_options(p)


def urdf_options(args) -> dict:
    """The keyword arguments of :func:`mmgen.load_robot` that the URDF options of :func:`add_study_robot` give.

    Parameters
    ----------
    args : argparse.Namespace

    Returns
    -------
    dict
        ``ee``, ``root``, ``tip``, ``mimic``, ``frames`` as given, and ``snap=None`` for ``--no-snap``.
    """
    opts = {k: getattr(args, k, None) for k in URDF_OPTIONS}
    opts = {k: v for k, v in opts.items() if v is not None}
    if getattr(args, "no_snap", False):
        opts["snap"] = None
    return opts


def robot_arguments(args) -> list[str]:
    """ROBOT and the URDF options as given, for a command line printed as a hint.

    Parameters
    ----------
    args : argparse.Namespace
        Of a command with :func:`add_study_robot`.

    Returns
    -------
    list of str
        Empty when no ROBOT was given.
    """
    out = [] if getattr(args, "robot", None) is None else [str(args.robot)]
    for k in URDF_OPTIONS:
        v = getattr(args, k, None)
        if v is not None:
            out += [f"--{k.replace('_', '-')}", *(map(str, v) if isinstance(v, list) else [str(v)])]
    if getattr(args, "no_snap", False):
        out.append("--no-snap")
    return out


def robot_from(args):
    """The robot named by :func:`add_robot`'s arguments.

    Parameters
    ----------
    args : argparse.Namespace

    Returns
    -------
    mmgen.Robot
    """
    from ..robot import load_robot
    return load_robot(args.robot, **urdf_options(args))


def add_json(p, what: str) -> None:
    """Add ``--json PATH``, the same in every command: a file, or ``-`` for standard output.

    Parameters
    ----------
    p : argparse.ArgumentParser
    what : str
        What the JSON holds, for the help text.
    """
    p.add_argument("--json", metavar="PATH", help=f"write strict JSON to PATH ('-': standard output): {what}")


def emit_json(path: str, obj, what: str = "--json") -> None:
    """Write ``obj`` as strict JSON to ``path`` (``-``: standard output).

    A file is replaced by a rename; a FIFO, device or ``/dev/stdout`` is written in place; a link is written
    through (:func:`mmgen.fsutil.atomic_write`).

    Parameters
    ----------
    path : str
    obj : JSON-able object
        Non-finite floats become null.
    what : str
        How a failure message names the path (the option).

    Raises
    ------
    OutputError
        The write failed (a full disk, a read-only file system, ...): one line naming the path and the cause;
        no partial file is left.
    """
    from ..study.report import strict_json  # the study stage is heavy: imported when JSON is written
    text = strict_json(obj) + "\n"
    if path == "-":
        sys.stdout.write(text)
        return
    write_output(path, text, what)
    print(f"wrote {path}", file=sys.stderr)


def write_output(path: str | Path, data: str | bytes, what: str = "output file") -> Path:
    """:func:`mmgen.fsutil.atomic_write`, its failures as OutputError.

    Parameters
    ----------
    path : str or Path
    data : str or bytes
        Text is written as UTF-8.
    what : str
        How the message names the path (the option).

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    OutputError
        ``<what> <path>: cannot be written (<cause>)``; nothing partial is left.
    BrokenPipeError
        ``path`` is this process's own standard output (``/dev/stdout``) and its reader has gone, as
        ``--json -`` would raise.
    """
    try:
        return atomic_write(path, data)
    except BrokenPipeError as exc:
        try:
            own = output_target(path).descriptor is not None
        except OSError:
            own = False
        if own:  # /dev/stdout closed early: what `--json -` gives (main's exit code for it)
            raise
        raise OutputError(f"{what} {path}: cannot be written ({describe(exc)})") from None
    except OSError as exc:
        raise OutputError(f"{what} {path}: cannot be written ({describe(exc)})") from None


def _first_existing(path: Path) -> Path:
    p = path
    while not p.exists():
        if p.parent == p:
            break
        p = p.parent
    return p


def check_output_dir(path: str | Path, what: str = "--out") -> Path:
    """Raise OutputError unless ``path`` is, or can be created as, a writable folder.

    Nothing is created: the check runs before any work so that a long run
    never ends on an unwritable folder.

    Parameters
    ----------
    path : str or Path
    what : str
        How the message names the path (the option).
    """
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise OutputError(f"{what} {path}: exists and is not a folder")
    base = _first_existing(path.resolve())
    if not base.is_dir():
        raise OutputError(f"{what} {path}: cannot be created, {base} is not a folder")
    if not os.access(base, os.W_OK | os.X_OK):
        raise OutputError(f"{what} {path}: {base} is not writable")
    return path


def check_output_file(path: str | Path, what: str = "output file") -> Path:
    """Raise OutputError unless ``path`` can be written as a file, before any work.

    The rules are :func:`mmgen.fsutil.output_target`'s (what the write will do): a link is checked at its
    target, a FIFO, character device or ``/dev/stdout`` must be writable, a folder, block device or socket is
    refused.

    Parameters
    ----------
    path : str or Path
    what : str
        How the message names the path (the option).
    """
    path = Path(path)
    try:
        target = output_target(path)
    except OSError as exc:
        raise OutputError(f"{what} {path}: {describe(exc)}") from None
    if target.kind == "stream":
        if not os.access(target.path, os.W_OK):
            raise OutputError(f"{what} {path}: is not writable")
        return path
    if target.linked:  # the target's folder takes the temporary file and the rename
        if not os.access(target.path.parent, os.W_OK | os.X_OK):
            raise OutputError(f"{what} {path}: links to {target.path}, whose folder is not writable")
    else:
        check_output_dir(path.parent, what=f"{what} {path}: folder")
    if target.exists and not os.access(target.path, os.W_OK):
        raise OutputError(f"{what} {path}: is not writable")
    return path


def study_inputs(args):
    """The scenario of ``--scenario`` on the robot of ROBOT (or its own), adapted to it.

    Parameters
    ----------
    args : argparse.Namespace
        ``scenario`` and the arguments of :func:`add_study_robot`.

    Returns
    -------
    scenario : Scenario
        The scenario, its robot replaced by ROBOT when given and, on another robot than the built-in
        mobile manipulator, the paper's numbers it does not set sized for that robot
        (:func:`mmgen.study.adapt.adapt_scenario`).
    robot : Robot
    notes : list of str
        What the adaptation chose and why (empty when the scenario runs as it is).
    """
    import dataclasses

    from ..robot import load_robot
    from ..study.adapt import adapt_scenario
    sc, explicit = scenario_fields(args.scenario)
    robot = load_robot(args.robot if args.robot is not None else sc.robot, **urdf_options(args))
    if args.robot is not None:
        sc = dataclasses.replace(sc, robot=str(args.robot))
    sc, notes = adapt_scenario(sc, robot, explicit)
    return sc, robot, notes


def print_notes(notes: list[str], args) -> None:
    """Print the adaptation's notes before the run: on standard output, unless it carries the JSON.

    Parameters
    ----------
    notes : list of str
        :func:`study_inputs`' notes.
    args : argparse.Namespace
        Its ``json`` (``"-"``: the notes go to standard error).
    """
    if notes:
        print("\n".join(notes), file=sys.stderr if getattr(args, "json", None) == "-" else sys.stdout, flush=True)


def scenario_fields(what: str):
    """The scenario of ``--scenario`` and the fields its file sets (anything but a built-in or .toml: usage error).

    Parameters
    ----------
    what : str
        A built-in scenario's name or a .toml file.

    Returns
    -------
    tuple
        :func:`mmgen.study.scenario.load_scenario_fields`' result.
    """
    from ..study.scenario import BUILTIN_SCENARIOS, load_scenario_fields
    if what not in BUILTIN_SCENARIOS and not what.lower().endswith(".toml"):
        raise UsageError(f"--scenario {what!r}: neither a built-in scenario ({', '.join(BUILTIN_SCENARIOS)}) "
                         "nor a .toml file")
    return load_scenario_fields(what)
