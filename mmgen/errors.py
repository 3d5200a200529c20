"""Every exception mmgen raises on purpose, under one base class.

Catch :class:`MmgenError` to handle anything mmgen reports; the subclasses
also derive from the built-in exception a caller would expect
(``ValueError`` for bad descriptions, ``RuntimeError`` for build and
simulation faults), so existing ``except ValueError`` code keeps working.
"""

from __future__ import annotations

__all__ = ["MmgenError", "SpecError", "TranslationError", "CompilerNotFound", "CompileError",
           "SimulationDiverged", "OutputError", "CacheError"]


class MmgenError(Exception):
    """Base class of every error mmgen raises deliberately."""


class SpecError(MmgenError, ValueError):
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


class TranslationError(MmgenError, TypeError):
    """A sympy node has no CasADi counterpart in the bridge."""


class CompilerNotFound(MmgenError, RuntimeError):
    """No working C compiler; ``backend="casadi"`` still works."""


class CompileError(MmgenError, RuntimeError):
    """The C compiler failed; the message holds its complete output."""


class SimulationDiverged(MmgenError, RuntimeError):
    """A rollout produced NaN, Inf or states beyond the bounds."""


class OutputError(MmgenError, OSError):
    """An output folder or file cannot be written, or is not mmgen's to overwrite."""


class CacheError(MmgenError, RuntimeError):
    """The compiled-artifact cache folder cannot be created, written or locked."""
