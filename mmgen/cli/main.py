"""The ``mmgen`` command: parser, logging, and the exit-code table."""

from __future__ import annotations

import argparse
import logging
import sys

from .._version import __version__
from ..errors import CacheError, CompileError, CompilerNotFound, OutputError, SimulationDiverged, SpecError

__all__ = ["main", "build_parser", "EXIT_CODES", "OutputError", "RunsDiverged", "UsageError"]

#: Exit codes of every command (README, "Exit codes", shows the same table).
EXIT_CODES = {
    0: "success",
    1: "a check failed (generate --check: the folder is stale; bench: implementations disagree)",
    2: "usage error (unknown option, bad argument value)",
    3: "bad input file (robot or scenario description breaks a rule)",
    4: "C compiler or compiled-cache fault (no compiler, compile error, unusable cache folder)",
    5: "a simulation diverged (the other runs' results are still written)",
    6: "an output path cannot be written",
}

DESCRIPTION = """Robot description -> symbolic dynamics -> CasADi -> verified, fast C, and the
paper's robust-tracking study on compiled closed loops."""


class UsageError(Exception):
    """An argument value that argparse cannot check (exit code 2)."""


class RunsDiverged(Exception):
    """Some runs of a study diverged (exit code 5); their results are written."""


def _epilog() -> str:
    return "exit codes:\n" + "\n".join(f"  {k}  {v}" for k, v in EXIT_CODES.items())


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of every subcommand."""
    from . import bench, codegen, info, study, sweep, tune
    ap = argparse.ArgumentParser(prog="mmgen", description=DESCRIPTION, epilog=_epilog(),
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--version", action="version", version=f"mmgen {__version__}")
    verbosity = ap.add_mutually_exclusive_group()
    verbosity.add_argument("-v", "--verbose", action="store_true", help="also print debugging messages")
    verbosity.add_argument("-q", "--quiet", action="store_true", help="print only warnings, errors and results")
    sub = ap.add_subparsers(dest="command", required=True, metavar="COMMAND",
                            help="what to do; `mmgen COMMAND --help` lists its options")
    for mod in (info, codegen, study, tune, sweep, bench):
        mod.add_commands(sub, _epilog())
    for p in sub.choices.values():  # keep the exit-code table's lines
        p.formatter_class = argparse.RawDescriptionHelpFormatter
    return ap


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


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit code (see :data:`EXIT_CODES`).

    Parameters
    ----------
    argv : list of str or None
        Arguments without the program name; None: ``sys.argv[1:]``.
    """
    ap = build_parser()
    args = ap.parse_args(argv)
    handler = _install_logging(args)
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
    finally:
        logging.getLogger("mmgen").removeHandler(handler)
