"""Stage 9, bench: mmgen beside the tools users would pick instead.

Enters: a robot name.
Leaves: a JSON-able report of agreement-checked timings (:func:`run_suite`),
its text, figure and BENCHMARKS.md (:mod:`.report`). The cases are defined
once (:mod:`.cases`) and run by ``mmgen bench`` and by ``benchmarks/``.
The Pinocchio reference (:mod:`.pinocchio`) is shared with the tests.
"""

from .report import format_report, plot_steps, write_markdown
from .suite import Row, run_suite

__all__ = ["run_suite", "Row", "format_report", "plot_steps", "write_markdown"]
