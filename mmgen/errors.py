"""Exceptions raised by mmgen."""

from __future__ import annotations

__all__ = ["SpecError"]


class SpecError(ValueError):
    """A robot or scenario description breaks a rule.

    The message always names the file, the field path inside it and the
    rule that was broken, for example::

        robot.toml: joints[2].link.mass: must be positive, got -1.0

    Parameters
    ----------
    source : str
        The file (or ``"<string>"``) the description came from.
    field : str
        Path of the offending field, for example ``joints[2].axis``.
    rule : str
        The rule that was broken, in plain words.
    """

    def __init__(self, source: str, field: str, rule: str):
        self.source = str(source)
        self.field = str(field)
        self.rule = str(rule)
        super().__init__(f"{self.source}: {self.field}: {self.rule}")
