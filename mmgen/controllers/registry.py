"""The controller registry: every controller is one :class:`ControllerSpec`, registered once.

A spec says what the layers below the study need to know of a controller: its
law (for CasADi and numpy arguments alike), which of the measured states and
references the law reads, its gain dataclass (vector layout, defaults, sign
rules), the units and meaning of each gain for the C header, which gains a
tuner moves, whether the law is differentiable, and its display label.
:func:`mmgen.controllers.build_controllers` (the robot's registry, hence the
generated C and the exports), :func:`mmgen.sim.build_step` (the closed loop,
its rollouts, forward sensitivities and adjoints) and the C API's gain layout
iterate over the registry; none of them branches on a controller's name.

A gain dataclass is any frozen dataclass with ``size(n)``, ``to_vector(n)``,
``unpack(vector, n)`` (a NamedTuple of slices, numpy or CasADi alike),
``from_vector(vector, n)`` and its fields' defaults, as
:class:`mmgen.controllers.CTCGains`. A controller from outside mmgen is
registered with :func:`register` (and removed with :func:`unregister`); its
name becomes a C identifier (``<robot>_<name>``) and a registry key, so it is
validated first.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Callable

from ..functions.dynamics import DERIVATIVE_FUNCTIONS, DYNAMICS, FLOATING_FUNCTIONS, FRAME_FUNCTIONS, STEP_FUNCTIONS

__all__ = ["ControllerSpec", "LawTerms", "LAW_INPUTS", "register", "unregister", "controller_spec",
           "controller_specs", "CONTROLLERS", "by_controller"]

#: What a law may read, as its function's inputs are named (before ``gains``, always last): measured
#: positions and velocities, the reference's positions, velocities and accelerations, the controller state
#: (the integral of e, carried by the closed loop for every controller) and the nominal parameter vector.
LAW_INPUTS = ("q", "qd", "q_d", "qd_d", "qdd_d", "z", "p")

_NAME_RE = re.compile(r"^[a-z][a-z0-9]*(_[a-z0-9]+)*$")
#: Names a controller cannot take: the functions of a robot's registry (the tables of
#: :mod:`mmgen.functions.dynamics`), which share the registry and the C prefix with the controllers, and the
#: C API's one helper without a registry entry.
_TAKEN = {d.name for table in (DYNAMICS, FRAME_FUNCTIONS, FLOATING_FUNCTIONS, DERIVATIVE_FUNCTIONS, STEP_FUNCTIONS)
          for d in table} | {"fd_with_friction"}


@dataclass(frozen=True)
class LawTerms:
    """What the registry hands a law: the nominal model at the measured state and the errors.

    Attributes
    ----------
    M : (n, n)
        Nominal mass matrix at the measured q, kg or kg m^2.
    nle : (n,)
        Nominal ``C(q, qd) qd + g(q)``, N or N m.
    grav : (n,)
        Nominal gravity vector ``g(q)``, N or N m.
    e, ed : (n,)
        ``q_d (-) q`` and ``qd_d - qd``, m or rad and m/s or rad/s.
    qdd_d : (n,)
        Reference acceleration, m/s^2 or rad/s^2.
    z : (n,)
        The integral of e (controller state), m s or rad s.
    """

    M: object
    nle: object
    grav: object
    e: object
    ed: object
    qdd_d: object
    z: object


@dataclass(frozen=True)
class ControllerSpec:
    """One controller as every layer below the study sees it.

    Parameters
    ----------
    name : str
        Registry key, C function ``<robot>_<name>``, file and table name: lower-case letters, digits and
        single underscores, starting with a letter.
    label : str
        Display label (``"NTSMC"``).
    gains : type
        The gain dataclass (see the module docstring).
    inputs : tuple of str
        Of :data:`LAW_INPUTS`, in the order of the law function's inputs (``gains`` follows).
    law : callable (LawTerms, gains, n) -> tau or (tau, s)
        The law on CasADi (or numpy) quantities; ``gains`` is the gain vector (use ``gains.unpack``).
    doc : str
        One line for the registry and the C header.
    gains_unit, gains_doc : str
        The gain vector's documentation (units; its parts in order).
    part_docs : mapping of str -> (str, str)
        Per field of ``gains.unpack``: (unit, description) for the C header.
    reciprocals : mapping of str -> str
        Parts the C function computes itself as ``1 /`` another part (NTSMC's ``q/p``).
    sliding : bool
        The law returns the sliding variables ``s`` (n) too.
    free : tuple of str
        The gains a tuner moves (fields of the gain dataclass), each per joint.
    smooth : bool
        The law is differentiable wherever it is evaluated (gradient-based tuning applies).
    alias : str or None
        A deprecated alias of the C function.
    """

    name: str
    label: str
    gains: type
    inputs: tuple
    law: Callable
    doc: str
    gains_unit: str = "see doc"
    gains_doc: str = ""
    part_docs: Mapping = field(default_factory=dict)
    reciprocals: Mapping = field(default_factory=dict)
    sliding: bool = False
    free: tuple = ()
    smooth: bool = True
    alias: str | None = None

    def __post_init__(self):
        if not isinstance(self.name, str) or not _NAME_RE.match(self.name):
            raise ValueError(f"ControllerSpec.name: must be lower-case letters, digits and single underscores, "
                             f"starting with a letter (it becomes a C identifier), got {self.name!r}")
        if self.name in _TAKEN:
            raise ValueError(f"ControllerSpec.name: {self.name!r} is a dynamics function of the registry")
        bad = [k for k in self.inputs if k not in LAW_INPUTS]
        if bad or len(set(self.inputs)) != len(self.inputs):
            raise ValueError(f"ControllerSpec.inputs: each of {LAW_INPUTS} at most once, got {self.inputs!r}")
        missing = [m for m in ("size", "to_vector", "unpack", "from_vector") if not hasattr(self.gains, m)]
        if missing:
            raise ValueError(f"ControllerSpec.gains: {self.gains!r} lacks {missing} (see mmgen.controllers.registry)")
        fields = set(getattr(self.gains, "__dataclass_fields__", {}))
        if not set(self.free) <= fields:
            raise ValueError(f"ControllerSpec.free: {sorted(set(self.free) - fields)} are not fields of "
                             f"{self.gains.__name__}")


_SPECS: dict[str, ControllerSpec] = {}


def register(spec: ControllerSpec, *, replace: bool = False) -> ControllerSpec:
    """Add a controller to the registry (after those registered before it).

    Parameters
    ----------
    spec : ControllerSpec
    replace : bool
        Allow replacing a registered controller of the same name.

    Returns
    -------
    ControllerSpec
        ``spec``.

    Raises
    ------
    ValueError
        If the name is taken and ``replace`` is False.
    """
    if not isinstance(spec, ControllerSpec):
        raise TypeError(f"register takes a ControllerSpec, got {type(spec).__name__}")
    if spec.name in _SPECS and not replace:
        raise ValueError(f"a controller named {spec.name!r} is registered already (replace=True replaces it)")
    _SPECS[spec.name] = spec
    return spec


def unregister(name: str) -> None:
    """Remove a controller registered with :func:`register`.

    Parameters
    ----------
    name : str

    Raises
    ------
    KeyError
        If no controller of that name is registered.
    """
    if name not in _SPECS:
        raise KeyError(f"no controller named {name!r}; registered: {tuple(_SPECS)}")
    del _SPECS[name]


def controller_spec(name: str) -> ControllerSpec:
    """The registered controller ``name``.

    Parameters
    ----------
    name : str

    Returns
    -------
    ControllerSpec

    Raises
    ------
    ValueError
        Naming the registered controllers when ``name`` is not one of them.
    """
    try:
        return _SPECS[name]
    except (KeyError, TypeError):
        raise ValueError(f"unknown controller {name!r}; expected one of {tuple(_SPECS)}") from None


def controller_specs() -> tuple[ControllerSpec, ...]:
    """Every registered controller, in registration order.

    Returns
    -------
    tuple of ControllerSpec
    """
    return tuple(_SPECS.values())


class _Names(Sequence):
    """The registered controllers' names, as a live tuple (what :data:`CONTROLLERS` is)."""

    def __getitem__(self, i):
        return tuple(_SPECS)[i]

    def __len__(self) -> int:
        return len(_SPECS)

    def __contains__(self, name) -> bool:
        return name in _SPECS

    def __eq__(self, other) -> bool:
        return tuple(self) == (tuple(other) if isinstance(other, (tuple, list, _Names)) else other)

    def __hash__(self) -> int:
        return hash(tuple(self))

    def __repr__(self) -> str:
        return repr(tuple(_SPECS))


#: Registry names of the controllers, in the order of every table: a live view of the registry.
CONTROLLERS = _Names()


class _View(Mapping):
    """``name -> getter(spec)`` over the registered controllers, live."""

    def __init__(self, getter: Callable):
        self._get = getter

    def __getitem__(self, name):
        if name not in _SPECS:
            raise KeyError(name)
        return self._get(_SPECS[name])

    def __iter__(self):
        return iter(tuple(_SPECS))

    def __len__(self) -> int:
        return len(_SPECS)

    def __repr__(self) -> str:
        return repr(dict(self))


def by_controller(getter: Callable) -> Mapping:
    """A live mapping ``controller name -> getter(spec)`` over the registry (``FREE``, ``GAIN_TYPES``, ...).

    Parameters
    ----------
    getter : callable (ControllerSpec) -> object

    Returns
    -------
    Mapping
    """
    return _View(getter)
