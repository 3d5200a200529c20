"""File writes that never leave a half-written file behind, and never replace what is not a file.

:func:`atomic_write` is how mmgen writes every output path. What it does
depends on what the path is (:func:`output_target` decides, and the
checks made before any work call it too, so they agree with the write):

* a regular file, or a new name: the data goes to a temporary file in the
  same folder, which is renamed over the path (readers see the old file or
  the complete new one, never a partial write). A new file gets the mode
  any other file the user creates gets (0666 minus the umask); a replaced
  file keeps its own mode.
* a symbolic link: the write goes to the file the link points to (the link
  stays), by the same rename when that is a regular file. A dangling link
  creates its target, if the target's folder exists (a link is a promise of
  where the file lives; mmgen does not create folders it points into).
* a FIFO, a character device (``/dev/null``, a terminal) or a descriptor
  (``/dev/stdout``, ``/dev/fd/N``, ``/proc/<pid>/fd/N``): written in place
  (a rename would replace the node, and the reader would never see the
  data). This process's own descriptors are written through themselves
  (``--json /dev/stdout > file`` lands between what was printed before and
  after); anything else is opened for appending (opening a FIFO waits for
  its reader).
* a folder, a block device or a socket: refused.

Every failure is an :class:`OSError` whose ``filename`` is the path as
given and whose ``strerror`` says why in a few words; nothing is left
behind (the temporary file is removed; a file being replaced is unchanged).
A pipe closed by its reader is a ``BrokenPipeError``, as for any write.
This module sits below :mod:`mmgen.errors` in the layers, so callers turn
the OSError into an ``OutputError`` (:func:`describe` gives the cause).
"""

from __future__ import annotations

import errno
import os
import re
import stat
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

__all__ = ["atomic_write", "umask_mode", "output_target", "OutputTarget", "describe"]

#: Symbolic links followed before a path is refused as a loop (as the kernel's ELOOP limit).
MAX_LINKS = 40


def umask_mode(mode: int = 0o666) -> int:
    """``mode`` with the process umask applied, as ``open()`` would create a file.

    Parameters
    ----------
    mode : int
        Requested permission bits, e.g. ``0o666``.

    Returns
    -------
    int
        ``mode & ~umask``. The umask is read by setting it and restoring it at once.
    """
    mask = os.umask(0)
    os.umask(mask)
    return mode & ~mask


def describe(exc: OSError) -> str:
    """The cause of a failed write in a few words, for a one-line message.

    Parameters
    ----------
    exc : OSError

    Returns
    -------
    str
        ``strerror`` (``"No space left on device"``), else the exception's text.
    """
    return exc.strerror or str(exc) or type(exc).__name__


@dataclass(frozen=True)
class OutputTarget:
    """What :func:`atomic_write` will write for a path.

    Attributes
    ----------
    kind : {"file", "stream"}
        ``file``: a regular file (or a new one) replaced by a rename; ``stream``: a FIFO, character device
        or descriptor written in place.
    path : Path
        Where the bytes go: the path itself, or the end of its chain of links.
    exists : bool
        Whether ``path`` exists now.
    linked : bool
        Whether the given path is a symbolic link (``path`` is then where its chain ends).
    descriptor : int or None
        The descriptor number when the path is one of this process's own (``/dev/stdout``: 1).
    """

    kind: str
    path: Path
    exists: bool
    linked: bool = False
    descriptor: int | None = None


def _refuse(code: int, why: str, path) -> OSError:
    return OSError(code, why, str(path))


def output_target(path: str | Path) -> OutputTarget:
    """Where and how a write of ``path`` lands (rules in the module docstring); nothing is written.

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    OutputTarget

    Raises
    ------
    OSError
        A folder, block device or socket; a loop of links; a dangling link whose target's folder is missing.
        ``filename`` is ``path`` as given.
    """
    given = str(path)
    p = os.path.abspath(given)
    linked = False
    for _ in range(MAX_LINKS):
        # Resolve the folders (they may be links themselves), then look at the last name only.
        p = os.path.join(os.path.realpath(os.path.dirname(p)), os.path.basename(p))
        if p == "/proc" or p.startswith("/proc/"):
            # /dev/stdout, /dev/fd/N and /proc/self/fd/N end here: a descriptor, whatever it is open on.
            try:
                os.stat(p)
            except OSError as exc:
                raise _refuse(exc.errno or errno.ENOENT, f"cannot be opened ({describe(exc)})", given) from None
            own = re.fullmatch(rf"/proc/(?:self|{os.getpid()})/fd/(\d+)", p)
            return OutputTarget("stream", Path(p), True, linked, int(own.group(1)) if own else None)
        try:
            st = os.lstat(p)
        except FileNotFoundError:
            if linked and not os.path.isdir(os.path.dirname(p)):
                raise _refuse(errno.ENOENT, f"is a link to {p}, whose folder does not exist", given) from None
            return OutputTarget("file", Path(p), False, linked)
        if not stat.S_ISLNK(st.st_mode):
            break
        linked = True
        p = os.path.join(os.path.dirname(p), os.readlink(p))
    else:
        raise _refuse(errno.ELOOP, "is a loop of symbolic links", given)
    mode = st.st_mode
    if stat.S_ISREG(mode):
        return OutputTarget("file", Path(p), True, linked)
    if stat.S_ISDIR(mode):
        raise _refuse(errno.EISDIR, "is a folder, not a file", given)
    if stat.S_ISFIFO(mode) or stat.S_ISCHR(mode):
        return OutputTarget("stream", Path(p), True, linked)
    what = "a block device (mmgen does not write onto disks)" if stat.S_ISBLK(mode) else "a socket"
    raise _refuse(errno.EINVAL, f"is {what}, not a file", given)


def _write_stream(target: OutputTarget, raw: bytes, given: str) -> None:
    """Write ``raw`` into a FIFO, device or descriptor in place (opening a FIFO waits for its reader)."""
    # Whatever this process printed before must come first if the target is its own stdout or stderr.
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (AttributeError, OSError, ValueError):
            pass
    own = target.descriptor is not None
    if own:
        # This process's own descriptor (/dev/stdout): written through it, so that the bytes land at its
        # offset, between what the process printed before and after (a second open would have its own).
        fd = target.descriptor
    else:
        try:
            flags = os.O_WRONLY | os.O_APPEND | getattr(os, "O_NOCTTY", 0) | getattr(os, "O_CLOEXEC", 0)
            fd = os.open(target.path, flags)
        except OSError as exc:
            raise _refuse(exc.errno or errno.EIO, describe(exc), given) from None
    try:
        view = memoryview(raw)
        while view:  # a pipe may take fewer bytes than offered
            view = view[os.write(fd, view):]
    except OSError as exc:
        raise _refuse(exc.errno or errno.EIO, describe(exc), given) from None
    finally:
        if not own:
            os.close(fd)


def _replace(target: Path, raw: bytes, exists: bool, given: str) -> None:
    """Write ``raw`` to a temporary file beside ``target`` and rename it over ``target``."""
    if exists:
        mode = stat.S_IMODE(os.stat(target).st_mode)  # a replaced file keeps its permissions
    else:
        mode = umask_mode()
    try:
        fd, tmp = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=".tmp")
    except OSError as exc:
        raise _refuse(exc.errno or errno.EIO, f"cannot create a temporary file in {target.parent} "
                                              f"({describe(exc)})", given) from None
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(raw)
            fh.flush()
            os.fchmod(fh.fileno(), mode)
            os.fsync(fh.fileno())  # a full disk may say so only here
        os.replace(tmp, target)
    except BaseException as exc:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        if isinstance(exc, OSError):
            raise _refuse(exc.errno or errno.EIO, describe(exc), given) from None
        raise


def atomic_write(path: str | Path, data: str | bytes) -> Path:
    """Write ``data`` to ``path``: by a temporary file and a rename for files, in place for streams.

    The rules for links, FIFOs, devices and descriptors are in the module
    docstring; for a regular file, readers see either the old file or the
    complete new one, even if the process dies midway.

    Parameters
    ----------
    path : str or Path
        Destination. The folders of a new path are created if missing (not those a dangling link points into).
    data : str or bytes
        Text is written as UTF-8, exactly as given (no newline translation).

    Returns
    -------
    Path
        ``path``, as given.

    Raises
    ------
    OSError
        The write failed or the path is not one mmgen writes (``filename``: ``path``; ``strerror``: why). No
        partial file is left behind.
    """
    given = str(path)
    raw = data.encode("utf-8") if isinstance(data, str) else bytes(data)
    if not os.path.lexists(given):
        try:
            Path(given).parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise _refuse(exc.errno or errno.EIO, f"its folder cannot be created ({describe(exc)})", given) from None
    target = output_target(given)
    if target.kind == "stream":
        _write_stream(target, raw, given)
    else:
        _replace(target.path, raw, target.exists, given)
    return Path(path)
