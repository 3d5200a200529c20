"""The ``mmgen`` command: parser, logging and signals.

The exit-code table, the command table and the exceptions that map to exit
codes are in :mod:`mmgen.cli.shared`, which the subcommands import (they do
not import this module).

Start-up is kept light: this module imports only the standard library,
:mod:`mmgen.errors`, :mod:`mmgen._version` and :mod:`mmgen.cli.shared`, and a subcommand's module
(which brings numpy, CasADi or sympy) is imported only when that command
runs or its help is asked for. ``mmgen --version`` and ``mmgen --help``
therefore import none of them (:data:`COMMANDS` holds the one-line help of
every command for the overview).

Every way out of :func:`main` is an exit code of :data:`EXIT_CODES`: the
library's errors map to 2-6, SIGINT and SIGTERM stop the command through
its ``finally`` blocks (locks released, finished results kept) and exit
130, and a standard output closed early (``mmgen info | head -1``) exits
141 without a traceback.
"""

from __future__ import annotations

import argparse
import errno
import importlib
import logging
import os
import signal
import sys
import threading

from .._version import __version__
from ..errors import CacheError, CompileError, CompilerNotFound, OutputError, SimulationDiverged, SpecError
from .shared import BROKEN_PIPE, COMMANDS, EXIT_CODES, INTERRUPTED, Interrupted, RunsDiverged, UsageError

__all__ = ["main", "build_parser", "EXIT_CODES", "COMMANDS", "OutputError", "RunsDiverged", "UsageError",
           "Interrupted", "INTERRUPTED", "BROKEN_PIPE"]

DESCRIPTION = """Robot description -> symbolic dynamics -> CasADi -> verified, fast C, and the
paper's robust-tracking study on compiled closed loops."""


class _Parser(argparse.ArgumentParser):
    """argparse's parser, except that a closed standard output is reported, not ignored.

    argparse drops ``OSError`` when it prints help, a version or a usage
    message, so ``mmgen --help`` into a closed pipe would exit 0 as if the
    text had been read; :func:`main` turns the ``BrokenPipeError`` into
    its exit code instead. Subparsers are made of this class too.
    """

    def _print_message(self, message, file=None):
        if message:
            (file or sys.stderr).write(message)


def _epilog() -> str:
    return "exit codes:\n" + "\n".join(f"  {k}  {v}" for k, v in EXIT_CODES.items())


def build_parser(commands=None) -> argparse.ArgumentParser:
    """The argument parser of every subcommand.

    Parameters
    ----------
    commands : iterable of str or None
        The commands whose full parsers are built (their modules are
        imported); the others get only their one-line entry of
        :data:`COMMANDS`, enough for the overview. None: every command.

    Returns
    -------
    argparse.ArgumentParser
    """
    full = set(COMMANDS) if commands is None else set(commands)
    ap = _Parser(prog="mmgen", description=DESCRIPTION, epilog=_epilog(),
                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--version", action="version", version=f"mmgen {__version__}")
    verbosity = ap.add_mutually_exclusive_group()
    verbosity.add_argument("-v", "--verbose", action="store_true", help="also print debugging messages")
    verbosity.add_argument("-q", "--quiet", action="store_true", help="print only warnings, errors and results")
    sub = ap.add_subparsers(dest="command", required=True, metavar="COMMAND",
                            help="what to do; `mmgen COMMAND --help` lists its options")
    for module in dict.fromkeys(m for m, _ in COMMANDS.values()):
        names = [c for c, (m, _) in COMMANDS.items() if m == module]
        if full.intersection(names):
            importlib.import_module(f"{__package__}.{module}").add_commands(sub, _epilog())
        else:  # an entry of the overview only: this command is not the one being parsed
            for c in names:
                sub.add_parser(c, help=COMMANDS[c][1], description=COMMANDS[c][1], epilog=_epilog())
    for p in sub.choices.values():  # keep the exit-code table's lines
        p.formatter_class = argparse.RawDescriptionHelpFormatter
    return ap


def _command_of(argv: list[str]) -> str | None:
    """The subcommand named in ``argv``, or None (the top-level options take no values).

    None too when ``--help`` or ``--version`` comes first: argparse answers
    those before it reaches the subcommand, so its module is not needed.
    """
    for a in argv:
        if a in ("-h", "--help", "--version"):
            return None
        if not a.startswith("-"):
            return a if a in COMMANDS else None
    return None


class _Handler(logging.StreamHandler):
    """``mmgen: message`` on standard error; warnings say so."""

    def format(self, record: logging.LogRecord) -> str:
        prefix = "mmgen: warning: " if record.levelno >= logging.WARNING else "mmgen: "
        return prefix + record.getMessage()


def _install_logging(args) -> logging.Handler:
    level = logging.DEBUG if args.verbose else logging.WARNING if args.quiet else logging.INFO
    handler = _Handler(sys.stderr)
    root = logging.getLogger("mmgen")
    root.addHandler(handler)
    root.setLevel(level)
    logging.captureWarnings(True)
    return handler


def _fail(code: int, msg: str) -> int:
    print(f"mmgen: error: {msg}", file=sys.stderr)
    return code


def _install_signals():
    """SIGINT and SIGTERM raise :class:`Interrupted` in this process; returns the function that restores them.

    A forked worker (a sweep's local process) inherits the handler and
    ignores the signal, which Ctrl-C sends to it too: its parent decides,
    stops collecting, cancels the queued points and waits only for the ones
    in progress, so the pool shuts down cleanly and every row written stays.
    A second signal while the first one's clean-up runs stops the command
    at once.
    """
    if threading.current_thread() is not threading.main_thread():  # signal.signal works in the main thread only
        return lambda: None
    owner = os.getpid()
    seen = []

    def handler(signum, frame):
        if os.getpid() != owner:
            return
        name = signal.Signals(signum).name
        if seen:
            os.write(2, f"mmgen: interrupted ({name}) again: stopped at once\n".encode())
            os._exit(INTERRUPTED)
        seen.append(name)
        raise Interrupted(signal_name=name)

    old = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    for s in old:
        signal.signal(s, handler)

    def restore():
        for s, h in old.items():
            signal.signal(s, h)

    return restore


def _drop_stdout() -> None:
    """Point standard output at the null device, so that the flush at exit cannot fail again.

    The recipe of the Python documentation (signal module, "Note on SIGPIPE").
    """
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError, AttributeError):  # not a real file (a test's capture): nothing to redirect
        pass


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit code (see :data:`EXIT_CODES`).

    Parameters
    ----------
    argv : list of str or None
        Arguments without the program name; None: ``sys.argv[1:]``.

    Returns
    -------
    int
        The exit code. ``--help``, ``--version`` and argument errors raise
        ``SystemExit`` (codes 0 and 2) as argparse does.
    """
    argv = sys.argv[1:] if argv is None else [str(a) for a in argv]
    restore = _install_signals()
    handler = None
    try:
        command = _command_of(argv)
        ap = build_parser(() if command is None else (command,))
        try:
            args = ap.parse_args(argv)
        except SystemExit:
            sys.stdout.flush()  # the help text is still buffered: a closed pipe shows here, not at exit
            raise
        handler = _install_logging(args)
        code = _run(args)
        sys.stdout.flush()
        return code
    except BrokenPipeError:
        _drop_stdout()
        return BROKEN_PIPE
    except KeyboardInterrupt as exc:
        name = getattr(exc, "signal_name", "SIGINT")
        msg = getattr(exc, "message", "") or "stopped; files written before the signal are kept"
        print(f"mmgen: interrupted ({name}): {msg}", file=sys.stderr)
        return INTERRUPTED
    finally:
        if handler is not None:
            logging.getLogger("mmgen").removeHandler(handler)
        restore()


#: errno values of an output path that cannot take the write (exit 6 wherever they surface).
_OUTPUT_ERRNOS = {getattr(errno, name) for name in ("ENOSPC", "EDQUOT", "EROFS", "EACCES", "EPERM", "EFBIG", "EIO",
                                                     "ENOTDIR", "EISDIR", "ENAMETOOLONG", "ELOOP", "EEXIST")
                  if hasattr(errno, name)}


def _run(args) -> int:
    """The command's exit code, the library's errors mapped to theirs."""
    try:
        return int(args.func(args) or 0)
    except SpecError as exc:
        return _fail(3, str(exc))
    except (CompilerNotFound, CompileError, CacheError) as exc:
        way_out = ("(way out: set CC to a working C compiler, MMGEN_CACHE_DIR to a writable folder, or use "
                   "--backend casadi where the command has it)")
        text = str(exc)
        # One line, unless the compiler's own output follows (it is shown whole).
        return _fail(4, f"{text} {way_out}" if "\n" not in text else f"{way_out}: {text}")
    except SimulationDiverged as exc:
        return _fail(5, str(exc))
    except RunsDiverged as exc:
        return _fail(5, str(exc))
    except UsageError as exc:
        return _fail(2, f"{args.command}: {exc}")
    except OutputError as exc:
        return _fail(6, str(exc))
    except BrokenPipeError:
        raise  # a closed standard output: main() exits 141
    except OSError as exc:
        # A write the command did not wrap (a full disk, a read-only file system while writing figures, say):
        # still exit 6 in one line. Other OS errors are faults of mmgen, not of the output path: a traceback.
        if exc.errno not in _OUTPUT_ERRNOS:
            raise
        where = f"{exc.filename}: " if exc.filename else ""
        return _fail(6, f"{where}cannot be written ({exc.strerror or exc})")
