"""What every ``mmgen`` command shares: the exit codes, the command table and the exceptions that map to them.

The subcommands' modules import this one, never :mod:`mmgen.cli.main` (which
imports them when their command runs): the command line's modules form no
circle. Standard library only, so that ``mmgen --help`` stays light.
"""

from __future__ import annotations

__all__ = ["EXIT_CODES", "COMMANDS", "INTERRUPTED", "BROKEN_PIPE", "UsageError", "RunsDiverged", "Interrupted"]

#: Exit code of a command stopped by SIGINT (Ctrl-C) or SIGTERM.
INTERRUPTED = 130
#: Exit code when standard output is closed before the command has written it all (128 + SIGPIPE, as a shell
#: reports a process that SIGPIPE ended).
BROKEN_PIPE = 141

#: Exit codes of every command (README, "Exit codes", shows the same table).
EXIT_CODES = {
    0: "success",
    1: "a check failed (generate --check: the folder is stale; bench: implementations disagree)",
    2: "usage error (unknown option, bad argument value)",
    3: "bad input file (robot or scenario description breaks a rule)",
    4: "C compiler or compiled-cache fault (no compiler, compile error, unusable cache folder)",
    5: "a simulation diverged (the other runs' results are still written)",
    6: "an output path cannot be written",
    INTERRUPTED: "interrupted (SIGINT or SIGTERM); finished results are kept",
    BROKEN_PIPE: "standard output was closed early (e.g. piped into head); the rest of the output is dropped",
}

#: Every command: name -> (module of mmgen.cli that registers it, one-line help). The module is imported only
#: when the command is parsed; the overview (``mmgen --help``) shows these lines.
COMMANDS = {
    "info": ("info", "joints, parameters, derivation time, operation counts, M(q)"),
    "urdf": ("info", "write an equivalent URDF"),
    "generate": ("codegen", "write the C sources, header and manifest of a robot"),
    "export": ("codegen", "a self-contained folder that builds for a target"),
    "compare": ("study", "the paper's study: NTSMC vs CTC, PID and SMC on one scenario"),
    "analyze": ("study", "closed-loop poles of CTC and PID on the linearised plant (python-control)"),
    "tune": ("tune", "tune every controller's gains by one optimiser, budget and cost"),
    "sweep": ("sweep", "robustness campaign: the controllers over ranges of conditions"),
    "bench": ("bench", "mmgen beside Pinocchio, CasADi, sympy, numpy and python-control"),
}

class UsageError(Exception):
    """An argument value that argparse cannot check (exit code 2)."""


class RunsDiverged(Exception):
    """Some runs of a study diverged (exit code 5); their results are written."""


class Interrupted(KeyboardInterrupt):
    """SIGINT or SIGTERM stopped the command (exit code 130).

    A ``KeyboardInterrupt``, so every ``finally`` block and ``with`` runs
    on the way out as it does for Ctrl-C; a command that knows what it kept
    re-raises it with the line to print.

    Parameters
    ----------
    message : str
        What was kept and how to continue; empty: a generic line.
    signal_name : str
        ``"SIGINT"`` or ``"SIGTERM"``.
    """

    def __init__(self, message: str = "", signal_name: str = "SIGINT"):
        self.message = message
        self.signal_name = signal_name
        super().__init__(message or signal_name)
