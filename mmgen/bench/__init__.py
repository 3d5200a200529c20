"""Stage 9, bench: mmgen beside the tools users would pick instead.

Enters: a robot name.
Leaves: a JSON-able report of agreement-checked timings (:func:`run_suite`),
its text, figure and BENCHMARKS.md (:mod:`.report`). The cases are defined
once (:mod:`.cases`) and run by ``mmgen bench`` and by ``benchmarks/``.
The Pinocchio reference (:mod:`.pinocchio`) is shared with the tests.
"""

from __future__ import annotations

import importlib

__all__ = ["run_suite", "Row", "format_report", "plot_steps", "write_markdown"]

# Imported on first use: the suite and the report pull in the study, scipy and matplotlib, which
# the light modules of this package (chains, the Pinocchio reference) and their users do not need.
_LAZY = {"run_suite": ".suite", "Row": ".suite", "format_report": ".report", "plot_steps": ".report",
         "write_markdown": ".report"}


def __getattr__(name: str):
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name], __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
