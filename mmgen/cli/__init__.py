"""Stage 10, cli: the ``mmgen`` command.

Enters: command-line arguments. Leaves: printed tables and messages, files
in the folders the user names, and an exit code from :data:`EXIT_CODES`.
The library logs; only this stage prints and installs a log handler.
"""

from .main import EXIT_CODES, build_parser, main

__all__ = ["main", "build_parser", "EXIT_CODES"]
