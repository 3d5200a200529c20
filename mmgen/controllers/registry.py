"""The controller registry: every controller is one :class:`ControllerSpec`, registered once.

A spec says what the layers below the study need to know of a controller: its
law (for CasADi and numpy arguments alike), which of the measured states and
references the law reads, its gain dataclass (vector layout, defaults, sign
rules), the units and meaning of each gain for the C header, which gains a
tuner moves, whether the law is differentiable, and its display label. What the
study needs (:mod:`mmgen.study`) is there too: the controller's role (the
*proposed* law whose eq. 21 design anchors the tuning rules, or a
*baseline*), its start rule from the eq. 21 information (:class:`Design`),
the frequency order of each gain (the ``equal-nominal`` rule scales a
baseline's closed-loop frequencies), the gains that name its switching gain
and boundary layer (a sliding-mode law's eq. 21 margins), and how its runs
and gains are labelled.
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

__all__ = ["ControllerSpec", "LawTerms", "Design", "StartRuleError", "LAW_INPUTS", "ROLES", "register", "unregister",
           "controller_spec", "controller_specs", "proposed_spec", "baseline_specs", "CONTROLLERS", "by_controller"]

#: What a law may read, as its function's inputs are named (before ``gains``, always last): measured
#: positions and velocities, the reference's positions, velocities and accelerations, the controller state
#: (the integral of e, carried by the closed loop for every controller) and the nominal parameter vector.
LAW_INPUTS = ("q", "qd", "q_d", "qd_d", "qdd_d", "z", "p")
#: ``proposed``: the controller whose eq. 21 design every tuning rule starts from and matches the baselines to
#: (exactly one is registered: NTSMC); ``baseline``: a controller compared with it.
ROLES = ("proposed", "baseline")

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
class Design:
    """The eq. 21 information every start rule starts from (the same for every controller).

    Attributes
    ----------
    zeta : (n,) array
        Switching gain designed by eq. 21 (margin x bound), m/s^2 or rad/s^2 per joint.
    phi : (n,) array
        The proposed controller's boundary layer, m or rad per joint.
    paper : object
        This controller's gains as the scenario gives them (what the rule does not set: NTSMC's beta, p, q,
        PID's form).
    n : int
        Joints.
    """

    zeta: object
    phi: object
    paper: object
    n: int

    @property
    def stiffness(self):
        """``zeta / phi`` per joint, 1/s^2: the proposed law's stiffness inside its boundary layer."""
        return self.zeta / self.phi


class StartRuleError(ValueError):
    """A start rule that does not apply to the scenario's gains.

    Parameters
    ----------
    field_name : str
        The gain (a field of the gain dataclass, ``"form"``); kept as ``field``.
    message : str
        Why, in plain words.
    """

    def __init__(self, field_name: str, message: str):
        super().__init__(message)
        self.field = field_name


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
    role : {"proposed", "baseline"}
        See :data:`ROLES`.
    start : callable (Design) -> gains or None
        The controller's gains from the eq. 21 information: the ``equal-bandwidth`` rule's gains for a
        baseline, the eq. 21 design for the proposed law, and the tuner's start for both. May raise
        :class:`StartRuleError`. None: the study cannot start this controller (only the ``paper`` rule runs it).
    orders : mapping of str -> int
        Per free gain, its order in the closed loop's frequency (K1 1, K2 2): ``equal-nominal`` scales a
        baseline's gains by ``c ** order``. Empty: the rule cannot calibrate this controller.
    layer : (str, str) or None
        The fields of the switching gain and of the boundary layer (``("zeta", "phi")``) of a sliding-mode
        law: its runs then report the eq. 21 observed ratio and the boundary-layer indices.
    display : tuple of (str, str)
        The gains a table prints, (field, label) in order; empty: the free gains under their names.
    run_label : callable (gains) -> str or None
        The label of a run with these gains (``"PID (scaled)"``); None: ``label``.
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
    role: str = "baseline"
    start: Callable | None = None
    orders: Mapping = field(default_factory=dict)
    layer: tuple | None = None
    display: tuple = ()
    run_label: Callable | None = None

    def label_of(self, gains) -> str:
        """The label of a run with these gains (``"PID (scaled)"``).

        Parameters
        ----------
        gains : object
            An instance of the spec's gain dataclass.
        """
        return self.label if self.run_label is None else self.run_label(gains)

    def shown(self) -> tuple:
        """(field, label) of the gains a table prints."""
        return self.display or tuple((f, f) for f in self.free)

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
        if self.role not in ROLES:
            raise ValueError(f"ControllerSpec.role: one of {ROLES}, got {self.role!r}")
        named = {*self.orders, *(self.layer or ()), *(f for f, _ in self.display)}
        if not named <= fields:
            raise ValueError(f"ControllerSpec.orders/layer/display: {sorted(named - fields)} are not fields of "
                             f"{self.gains.__name__}")
        if self.layer is not None and len(self.layer) != 2:
            raise ValueError(f"ControllerSpec.layer: (switching gain, boundary layer), got {self.layer!r}")
        if self.role == "proposed" and (self.start is None or self.layer is None):
            raise ValueError("ControllerSpec: the proposed controller needs a start rule and a layer (its eq. 21 "
                             "design sets the switching gain; its boundary layer sets the baselines' stiffness)")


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
    other = [s.name for s in _SPECS.values() if s.role == "proposed" and s.name != spec.name]
    if spec.role == "proposed" and other:
        raise ValueError(f"{spec.name!r} is registered as the proposed controller, but {other[0]!r} is already; "
                         "register a new controller as a baseline")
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


def proposed_spec() -> ControllerSpec:
    """The registered controller whose role is ``proposed``.

    Returns
    -------
    ControllerSpec

    Raises
    ------
    ValueError
        If none is registered.
    """
    for spec in _SPECS.values():
        if spec.role == "proposed":
            return spec
    raise ValueError("no proposed controller is registered (the study's rules start from its eq. 21 design)")


def baseline_specs() -> tuple[ControllerSpec, ...]:
    """The registered baselines, in registration order.

    Returns
    -------
    tuple of ControllerSpec
    """
    return tuple(s for s in _SPECS.values() if s.role == "baseline")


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
