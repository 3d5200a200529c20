"""The registry: CasADi functions with what a C header needs to document them.

Each :class:`Entry` holds a ``casadi.Function`` with named inputs and
outputs, their shapes and units, and a one-line description. One name per
function serves every layer: it is the registry key, the
:class:`~mmgen.functions.numeric.Dynamics` method, and the C function
``<robot>_<name>(...)`` of the generated header (CasADi's own
arg/res/iw/w entry point is ``<robot>_<name>_casadi``). Later stages
(controllers) add entries to a registry; code generation emits whatever it
holds.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Iterator, Mapping

import casadi as ca

__all__ = ["Port", "Entry", "Registry", "op_count", "c_name", "casadi_name"]

_NON_ARITHMETIC = {ca.OP_INPUT, ca.OP_OUTPUT, ca.OP_CONST, ca.OP_PARAMETER}
_NAME_RE = re.compile(r"^[A-Za-z][A-Za-z0-9]*(_[A-Za-z0-9]+)*$")


def op_count(f: ca.Function) -> int:
    """Arithmetic operations (+, *, sin, ...) in one evaluation of an SX function.

    Parameters
    ----------
    f : casadi.Function
        An SX function; inputs, outputs, constants and parameters are not counted.

    Returns
    -------
    int
    """
    return sum(1 for k in range(f.n_instructions()) if f.instruction_id(k) not in _NON_ARITHMETIC)


def c_name(prefix: str, name: str) -> str:
    """The C function users call for registry entry ``name``: ``<prefix>_<name>``.

    Parameters
    ----------
    prefix : str
        The robot's C prefix (its name).
    name : str
        The registry entry's name.

    Returns
    -------
    str
    """
    return f"{prefix}_{name}"


def casadi_name(prefix: str, name: str) -> str:
    """CasADi's generated entry point (arg/res/iw/w) behind :func:`c_name`.

    Parameters
    ----------
    prefix : str
        The robot's C prefix (its name).
    name : str
        The registry entry's name.

    Returns
    -------
    str
        ``<prefix>_<name>_casadi``.
    """
    return f"{prefix}_{name}_casadi"


@dataclass(frozen=True)
class Port:
    """One input or output of a generated function.

    Parameters
    ----------
    name : str
    shape : tuple of int
        ``(rows, cols)``; column vectors are ``(k, 1)``. Storage is
        column-major (CasADi's convention), which only matters for
        non-symmetric matrices such as ``J``.
    unit : str
    doc : str
    example : tuple of float or None
        Sensible values for example programs (gains); None: a pattern.
    """

    name: str
    shape: tuple[int, int]
    unit: str
    doc: str
    example: tuple | None = None

    @property
    def size(self) -> int:
        """Number of entries, rows x cols."""
        return self.shape[0] * self.shape[1]


@dataclass(frozen=True)
class Entry:
    """A registered function: the CasADi object and its documentation.

    Parameters
    ----------
    function : casadi.Function
        Its name is the entry's name.
    doc : str
        One line, for the header.
    inputs, outputs : tuple of Port
        In the function's order.
    deprecated_aliases : tuple of str
        Former C function names (without the robot prefix), kept for one
        release as macros in the header.
    """

    function: ca.Function
    doc: str
    inputs: tuple[Port, ...]
    outputs: tuple[Port, ...]
    deprecated_aliases: tuple[str, ...] = ()

    @property
    def name(self) -> str:
        """The one name of this function in every layer."""
        return self.function.name()


class Registry(Mapping[str, Entry]):
    """Ordered collection of functions to evaluate and to emit as C.

    Parameters
    ----------
    entries : iterable of Entry
        Registered in order with :meth:`add` (same checks and errors).
    """

    def __init__(self, entries=()) -> None:
        self._entries: dict[str, Entry] = {}
        for e in entries:
            self.add(e)

    def add(self, entry: Entry) -> Entry:
        """Register ``entry``; its ports must match the CasADi function's.

        Parameters
        ----------
        entry : Entry
            The function and its documentation; its name must be new, made of letters and digits
            in words joined by single underscores, and must not end in ``_casadi``.

        Returns
        -------
        Entry
            ``entry`` itself.

        Raises
        ------
        ValueError
            On a duplicate or malformed name, or ports that do not match.
        """
        if not _NAME_RE.fullmatch(entry.name) or entry.name.endswith("_casadi"):
            raise ValueError(f"function name {entry.name!r} must be letters and digits in words joined "
                             "by single underscores, not ending in _casadi")
        if entry.name in self._entries:
            raise ValueError(f"function {entry.name!r} is already registered")
        taken = set(self._entries) | {a for e in self._entries.values() for a in e.deprecated_aliases}
        for a in entry.deprecated_aliases:
            if a in taken or a == entry.name:
                raise ValueError(f"C alias {a!r} of {entry.name!r} clashes with another C name")
        f = entry.function
        if [p.name for p in entry.inputs] != f.name_in() or [p.name for p in entry.outputs] != f.name_out():
            raise ValueError(f"ports of {entry.name!r} do not match the CasADi function's names")
        for i, p in enumerate(entry.inputs):
            if (f.size1_in(i), f.size2_in(i)) != p.shape:
                raise ValueError(f"{entry.name}: input {p.name} has shape {f.size_in(i)}, documented {p.shape}")
        self._entries[entry.name] = entry
        return entry

    def merged(self, other: "Registry") -> "Registry":
        """A new registry with this one's entries, then ``other``'s.

        Parameters
        ----------
        other : Registry
            Entries appended after this registry's; neither registry is changed.

        Returns
        -------
        Registry

        Raises
        ------
        ValueError
            If a name or C alias of ``other`` clashes with one of this registry's.
        """
        return Registry([*self.values(), *other.values()])

    def __getitem__(self, name: str) -> Entry:
        return self._entries[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._entries)

    def __len__(self) -> int:
        return len(self._entries)

    def functions(self) -> dict[str, ca.Function]:
        """Name -> casadi.Function, in registration order."""
        return {k: e.function for k, e in self._entries.items()}


def port_map(entries: Mapping[str, Port], names) -> tuple[Port, ...]:
    """The ports called ``names``, in that order."""
    return tuple(entries[k] for k in names)
