"""The heading every measured section of BENCHMARKS.md opens with (what, where, when, and how to remeasure it)."""

from __future__ import annotations

__all__ = ["section_head"]


def section_head(rep: dict, title: str, command: str, note: str = "") -> list[str]:
    """A section's first lines: an empty line, its ``## `` heading, the machine and the command that remeasures it.

    Parameters
    ----------
    rep : dict
        The report's machine fields: ``date``, ``commit``, ``cpu``, ``cores``.
    title : str
        The section's title (its heading without ``## ``).
    command : str
        The command that measures this section alone.
    note : str
        Appended to the command's sentence before its full stop (e.g. that the run was quick).

    Returns
    -------
    list of str
    """
    return ["", f"## {title}", "",
            f"Measured {rep['date']} at mmgen commit `{rep['commit']}` on {rep['cpu']} ({rep['cores']} cores). "
            f"This section alone: `{command}` (it rewrites only this section){note}.", ""]
