"""Options and checks shared by the subcommands."""

from __future__ import annotations

import os
import sys
from pathlib import Path

from ..errors import OutputError
from ..fsutil import atomic_write
from ..study.report import strict_json

__all__ = ["add_robot", "add_json", "emit_json", "check_output_file", "check_output_dir"]


def add_robot(p) -> None:
    """Add the optional positional ROBOT argument.

    Parameters
    ----------
    p : argparse.ArgumentParser
    """
    p.add_argument("robot", nargs="?", default="mobile_manipulator", metavar="ROBOT",
                   help="built-in robot name or a .toml/.urdf file (default: mobile_manipulator)")
    g = p.add_argument_group("URDF options")
    g.add_argument("--ee", metavar="NAME", help="end-effector link or frame (default: the tip of the chain)")
    g.add_argument("--root", metavar="LINK", help="keep the sub-tree below LINK (it becomes the fixed base)")
    g.add_argument("--tip", metavar="LINK", help="keep the chain from the root to LINK; lock the other joints at 0")
    g.add_argument("--mimic", choices=("couple", "lock", "error"), default=None,
                   help="mimic joints: coupled coordinates q = a q_leader + b (couple, the default), locked at "
                        "their offset (lock), or refused (error)")
    g.add_argument("--frames", metavar="NAME", nargs="+",
                   help="links or frames whose poses and Jacobians are generated too (frames_pose, frames_jacobian)")
    g.add_argument("--no-snap", action="store_true",
                   help="keep rounded constants as written (default: snap angles within 1e-5 rad of k pi/2 "
                        "and axis components to exact values)")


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
    opts = {k: getattr(args, k, None) for k in ("ee", "root", "tip", "mimic", "frames")}
    opts = {k: v for k, v in opts.items() if v is not None}
    if getattr(args, "no_snap", False):
        opts["snap"] = None
    return load_robot(args.robot, **opts)


def add_json(p, what: str) -> None:
    """Add ``--json PATH``, the same in every command: a file, or ``-`` for standard output.

    Parameters
    ----------
    p : argparse.ArgumentParser
    what : str
        What the JSON holds, for the help text.
    """
    p.add_argument("--json", metavar="PATH", help=f"write strict JSON to PATH ('-': standard output): {what}")


def emit_json(path: str, obj) -> None:
    """Write ``obj`` as strict JSON to ``path`` (``-``: standard output).

    Parameters
    ----------
    path : str
    obj : JSON-able object
        Non-finite floats become null.
    """
    text = strict_json(obj) + "\n"
    if path == "-":
        sys.stdout.write(text)
    else:
        atomic_write(path, text)
        print(f"wrote {path}", file=sys.stderr)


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
    """Raise OutputError unless ``path`` can be written as a file.

    Parameters
    ----------
    path : str or Path
    what : str
        How the message names the path (the option).
    """
    path = Path(path)
    if path.is_dir():
        raise OutputError(f"{what} {path}: is a folder, not a file")
    check_output_dir(path.parent, what=f"{what} {path}: folder")
    if path.exists() and not os.access(path, os.W_OK):
        raise OutputError(f"{what} {path}: is not writable")
    return path
