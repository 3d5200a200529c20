"""Scenarios: everything one robustness run needs, from a TOML file.

A scenario file (all tables optional; values below are the ``paper``
scenario's)::

    name = "paper"                   # a plain file name: the default output folder
    robot = "mobile_manipulator"     # built-in name or path (relative to the file)
    duration = 20.0                  # s
    control_rate = 1000.0            # Hz, zero-order hold
    substeps = 1                     # RK4 plant steps per control period
    seed = 1

    [path]                           # see mmgen.trajectory
    amplitude = [0.8, 0.4, 0.1]      # m
    q_rest = [0, 0, 0, 0.2, 0, 0.6, 0.9]

    [initial]
    offset = [0.02, -0.02, 0.01, 0.01, 0.01, -0.01, 0.01]   # q(0) - q_d(0)

    [uncertainty]                    # true plant parameters vs the nominal model
    mode = "worst"                   # none | factor | random | worst
    range = 0.4                      # +-40 %
    factor = 1.4                     # for mode = "factor"

    [payload]
    mass = 2.0                       # kg, picked at t = 0, unknown to the controllers
    release_fraction = 0.5           # released where this fraction of the path is done
                                     # (release_s, its former name, is deprecated)
    design_mass = 2.5                # the envelope used by the eq. 21 design

    [disturbance]                    # eq. 23, a force at the end effector
    amplitude = 5.0                  # N
    frequency = 1.0                  # w_d, rad/s
    frequency_range = [0.0, 2.0]     # envelope for the eq. 21 design

    [friction]
    enabled = true

    [limits]                         # the robot file's limits, applied by the plant
    effort = true                    # actuator saturation at each joint's effort limit
    position = true                  # stiff, damped end stops at the position limits

    [noise]                          # Gaussian, on measured q and qd
    q_std = 1e-4                     # m or rad
    qd_std = 1e-3                    # m/s or rad/s

    [ntsmc]                          # scalars or per-joint lists
    p = 5
    q = 3
    beta = 8.0
    zeta = 15.0
    phi = 0.009

    [ctc]
    k1 = 4.56
    k2 = 6.32

    [pid]
    kp = 6.5
    ki = 3.5
    kd = 1.25
    form = "scaled"                  # or "literal"

    [smc]                            # conventional sliding mode; the paper prints none:
    lam = 40.8                       # NTSMC's zeta and phi, lam = sqrt(zeta / phi)
    zeta = 15.0
    phi = 0.009

    [design]
    zeta = true                      # add the row "NTSMC, zeta by eq. 21"
    margin = 1.5                     # zeta_i = margin * bound_i

Gains are finite, one number or one per joint, with the signs of
:data:`mmgen.controllers.gains.GAIN_RULES`: ``beta > 0``, ``zeta >= 0``,
``phi > 0``; ``k1 > 0``, ``k2 > 0``; ``kp > 0``, ``ki >= 0`` (0: a PD
controller), ``kd >= 0``; ``lam > 0`` (SMC). Tuned-gains files (:func:`mmgen.study.tuned_file.load_tuned`)
are read by the same rules. A controller registered from outside mmgen
(:func:`mmgen.controllers.registry.register`) has a table of its own name,
with the fields of its gain dataclass (numbers or per-joint lists, checked
finite here and by the dataclass itself when it is made); a table left out
gives its dataclass's defaults (:func:`scenario_gains`).

A key a file leaves out takes the value above, which is the paper's, made
for the built-in mobile manipulator. On another robot (the file's
``robot``, or the ROBOT of ``mmgen compare``, ``analyze`` and ``tune``),
the keys the file leaves out among ``name``, ``path.q_rest``,
``path.amplitude``, ``initial.offset``, ``payload.mass``,
``payload.design_mass`` and ``disturbance.amplitude`` are sized for that
robot instead (:func:`mmgen.study.adapt.adapt_scenario`; the keys a file
sets are :func:`scenario_fields`).

Bad files raise :class:`mmgen.SpecError` naming the file, field and rule.
The rules are one table, :data:`FIELDS`; the rules that need the robot
(lengths, memory) are :func:`check_against_robot`, and the reference's joint
limits are checked when it is computed (:func:`mmgen.study.conditions.check_reference`).
"""

from __future__ import annotations

import dataclasses
import os
import re
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

from ..controllers import CTCGains, NTSMCGains, PIDGains, RandomPerLink, SMCGains, Uniform
from ..controllers.gains import PID_FORMS, gain_rule_violation
from ..controllers.registry import controller_spec, controller_specs
from ..errors import SpecError
from ..model.environment import Environment
from ..model.toml_reader import Table, read_source, toml_data
from ..sim import PathSpec

__all__ = ["Scenario", "load_scenario", "load_scenario_fields", "scenario_fields", "builtin_scenario",
           "BUILTIN_SCENARIOS", "FIELDS", "Field", "scenario_from_dict", "check_against_robot", "UNCERTAINTY_MODES",
           "scenario_gains", "all_fields"]

UNCERTAINTY_MODES = ("none", "factor", "random", "worst")
#: RK4 substeps per control period are unrolled into the compiled step: its code grows with them.
MAX_SUBSTEPS = 64
#: A run needs at least this many controller ticks (indices are integrals over them).
MIN_STEPS = 2
#: More ticks than this are refused outright (the memory estimate refuses far fewer on any real machine).
MAX_TICKS = 1e12
#: Largest share of the machine's memory a study may plan to use.
MEMORY_SHARE = 0.5
#: fk(q_d) may leave the path by at most this much (m) before the scenario is refused.
PATH_TOLERANCE = 1e-3
#: A scenario name is a plain file-name component: it names the output folder.
NAME_RE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]{0,63}$")


@dataclass(frozen=True)
class Scenario:
    """One robustness run (the module docstring shows the file format).

    Attributes
    ----------
    name : str
        A plain file name; the default output folder is ``results/NAME``.
    robot : str
        Built-in robot name or a path to a .toml/.urdf file.
    duration : float
        s.
    control_rate : float
        Hz; the controller is held over each period (zero-order hold).
    substeps : int
        RK4 plant steps per control period.
    seed : int
        Seed of the measurement noise (and, plus one, of random factors).
    path : PathSpec
        The task-space figure-eight.
    initial_offset : tuple of float
        q(0) - q_d(0), m or rad per joint.
    uncertainty_mode : {"none", "factor", "random", "worst"}
        How the true plant's link masses and inertias differ from the model.
    uncertainty_range : float
        Fraction, 0.4 is +-40 %.
    uncertainty_factor : float
        The factor of mode ``factor``.
    payload_mass : float
        kg, held from t = 0, unknown to the controllers.
    payload_release_fraction : float
        Fraction of the path (0..1) where the payload is released.
    payload_design_mass : float
        kg, the payload envelope of the eq. 21 design.
    disturbance_amplitude : float
        N, of the eq. 23 end-effector force.
    disturbance_frequency : float
        w_d, rad/s.
    disturbance_frequency_range : tuple of float
        rad/s, the eq. 21 design envelope.
    friction : bool
        Joint friction in the plant.
    saturation : bool
        The plant clips each joint's commanded force at its effort limit.
    end_stops : bool
        The plant holds each joint at its position limits by stiff, damped end stops.
    noise_q_std, noise_qd_std : float
        Gaussian measurement noise, m or rad and m/s or rad/s.
    ntsmc, ctc, pid, smc : NTSMCGains, CTCGains, PIDGains, SMCGains
    controller_gains : tuple of (str, gains)
        The tables of other registered controllers the file gives (:func:`scenario_gains` reads them).
    design_zeta : bool
        Add the run "NTSMC, zeta by eq. 21".
    design_margin : float
        zeta_i = margin x bound_i, >= 1.
    source : str
        The file the scenario came from.
    """

    name: str = "paper"
    robot: str = "mobile_manipulator"
    duration: float = 20.0
    control_rate: float = 1000.0
    substeps: int = 1
    seed: int = 1
    path: PathSpec = field(default_factory=PathSpec)
    initial_offset: tuple = (0.02, -0.02, 0.01, 0.01, 0.01, -0.01, 0.01)
    uncertainty_mode: str = "worst"
    uncertainty_range: float = 0.4
    uncertainty_factor: float = 1.4
    payload_mass: float = 2.0
    payload_release_fraction: float = 0.5
    payload_design_mass: float = 2.5
    disturbance_amplitude: float = 5.0
    disturbance_frequency: float = 1.0
    disturbance_frequency_range: tuple = (0.0, 2.0)
    friction: bool = True
    saturation: bool = True
    end_stops: bool = True
    noise_q_std: float = 1e-4
    noise_qd_std: float = 1e-3
    ntsmc: NTSMCGains = field(default_factory=NTSMCGains)
    ctc: CTCGains = field(default_factory=CTCGains)
    pid: PIDGains = field(default_factory=PIDGains)
    smc: SMCGains = field(default_factory=SMCGains)
    controller_gains: tuple = ()
    design_zeta: bool = True
    design_margin: float = 1.5
    source: str = "<builtin>"

    @property
    def dt(self) -> float:
        """Controller period, s."""
        return 1.0 / self.control_rate

    @property
    def steps(self) -> int:
        """Controller ticks in the run."""
        return int(round(self.duration * self.control_rate))

    @property
    def environment(self) -> Environment:
        """Friction switch and eq. 23 force of the run."""
        return Environment(self.friction, self.disturbance_amplitude, self.disturbance_frequency)

    def envelope_factors(self) -> list[float]:
        """Uniform uncertainty factors the eq. 21 bound covers."""
        r = self.uncertainty_range
        return {"none": [1.0], "factor": [self.uncertainty_factor], "random": [1 - r, 1 + r],
                "worst": [1 - r, 1 + r]}[self.uncertainty_mode]


#: The controllers whose gains are fields of :class:`Scenario` (the built-in tables of a scenario file).
_GAIN_FIELDS = frozenset(f.name for f in dataclasses.fields(Scenario)
                         if isinstance(f.default_factory, type) and hasattr(f.default_factory, "unpack"))


def scenario_gains(sc: Scenario, controller: str):
    """A registered controller's gains as the scenario gives them (its dataclass's defaults where it does not).

    Parameters
    ----------
    sc : Scenario
    controller : str
        A registered controller's name.

    Returns
    -------
    gains
        An instance of the controller's gain dataclass.

    Raises
    ------
    ValueError
        If no such controller is registered.
    """
    spec = controller_spec(controller)
    if controller in _GAIN_FIELDS:
        return getattr(sc, controller)
    given = dict(sc.controller_gains).get(controller)
    return spec.gains() if given is None else given


PAPER = Scenario()
#: f_dis = 0: no payload, exact model, no disturbance, friction or noise.
NOMINAL = Scenario(name="nominal", uncertainty_mode="none", payload_mass=0.0, payload_design_mass=0.0,
                   disturbance_amplitude=0.0, friction=False, noise_q_std=0.0, noise_qd_std=0.0,
                   design_zeta=False)
BUILTIN_SCENARIOS = {"paper": PAPER, "nominal": NOMINAL}


def builtin_scenario(name: str) -> Scenario:
    """The built-in scenario ``name``.

    Parameters
    ----------
    name : {"paper", "nominal"}
    """
    return BUILTIN_SCENARIOS[name]


def _positive(v):
    return None if v > 0 else f"must be positive, got {v}"


def _nonneg(v):
    return None if v >= 0 else f"must be >= 0, got {v}"


def _odd(v):
    return None if v > 0 and v % 2 == 1 else f"must be a positive odd integer, got {v!r}"


def _one_of(what, choices):
    return lambda v: None if v in choices else f"unknown {what} {v!r}; expected one of {', '.join(choices)}"


def _gain(controller: str, name: str):
    """The rule of a gain key: the gains dataclasses' own table (a file and the Python API agree)."""
    return lambda v: gain_rule_violation(controller, name, v)


@dataclass(frozen=True)
class Field:
    """One key of a scenario file.

    Attributes
    ----------
    table : str
        TOML table ("" for the top level).
    key : str
    attr : str
        Scenario attribute, or ``group.attribute`` for the path and gain sets.
    kind : {"number", "int", "string", "bool", "vector", "gain"}
        ``vector``: a list of numbers (``size`` entries when given);
        ``gain``: a number or a list of numbers (one per joint).
    rule : callable value -> message or None
    size : int or None
    """

    table: str
    key: str
    attr: str
    kind: str
    rule: Callable | None = None
    size: int | None = None


def _name_rule(v):
    if NAME_RE.fullmatch(v) and v not in (".", ".."):
        return None
    return (f"must be a plain file name (letters, digits, '.', '_', '-', starting with a letter or digit, "
            f"at most 64 characters): it names the output folder; got {v!r}")


FIELDS: tuple[Field, ...] = (
    Field("", "name", "name", "string", _name_rule),
    Field("", "robot", "robot", "string"),
    Field("", "duration", "duration", "number", _positive),
    Field("", "control_rate", "control_rate", "number", _positive),
    Field("", "substeps", "substeps", "int",
          lambda v: None if 1 <= v <= MAX_SUBSTEPS else f"must be an integer in [1, {MAX_SUBSTEPS}] (each substep "
                                                         f"is unrolled into the compiled step), got {v!r}"),
    Field("", "seed", "seed", "int", lambda v: None if v >= 0 else f"must be an integer >= 0, got {v!r}"),
    Field("path", "amplitude", "path.amplitude", "vector", size=3),
    Field("path", "q_rest", "path.q_rest", "vector"),
    Field("initial", "offset", "initial_offset", "vector"),
    Field("uncertainty", "mode", "uncertainty_mode", "string", _one_of("mode", UNCERTAINTY_MODES)),
    Field("uncertainty", "range", "uncertainty_range", "number",
          lambda v: None if 0 <= v < 1 else f"must be in [0, 1) (a fraction, 0.4 is +-40 %), got {v}"),
    Field("uncertainty", "factor", "uncertainty_factor", "number", _positive),
    Field("payload", "mass", "payload_mass", "number", _nonneg),
    Field("payload", "release_fraction", "payload_release_fraction", "number",
          lambda v: None if 0 <= v <= 1 else f"must be a fraction of the path in [0, 1], got {v}"),
    Field("payload", "design_mass", "payload_design_mass", "number", _nonneg),
    Field("disturbance", "amplitude", "disturbance_amplitude", "number", _nonneg),
    Field("disturbance", "frequency", "disturbance_frequency", "number", _nonneg),
    Field("disturbance", "frequency_range", "disturbance_frequency_range", "vector",
          lambda v: None if 0 <= v[0] <= v[1] else f"must be [low, high] with 0 <= low <= high, got {list(v)}", 2),
    Field("friction", "enabled", "friction", "bool"),
    Field("limits", "effort", "saturation", "bool"),
    Field("limits", "position", "end_stops", "bool"),
    Field("noise", "q_std", "noise_q_std", "number", _nonneg),
    Field("noise", "qd_std", "noise_qd_std", "number", _nonneg),
    Field("ntsmc", "p", "ntsmc.p", "int", _odd),
    Field("ntsmc", "q", "ntsmc.q", "int", _odd),
    Field("ntsmc", "beta", "ntsmc.beta", "gain", _gain("ntsmc", "beta")),
    Field("ntsmc", "zeta", "ntsmc.zeta", "gain", _gain("ntsmc", "zeta")),
    Field("ntsmc", "phi", "ntsmc.phi", "gain", _gain("ntsmc", "phi")),
    Field("ctc", "k1", "ctc.k1", "gain", _gain("ctc", "k1")),
    Field("ctc", "k2", "ctc.k2", "gain", _gain("ctc", "k2")),
    Field("pid", "kp", "pid.kp", "gain", _gain("pid", "kp")),
    Field("pid", "ki", "pid.ki", "gain", _gain("pid", "ki")),
    Field("pid", "kd", "pid.kd", "gain", _gain("pid", "kd")),
    Field("pid", "form", "pid.form", "string", _one_of("form", PID_FORMS)),
    Field("smc", "lam", "smc.lam", "gain", _gain("smc", "lam")),
    Field("smc", "zeta", "smc.zeta", "gain", _gain("smc", "zeta")),
    Field("smc", "phi", "smc.phi", "gain", _gain("smc", "phi")),
    Field("design", "zeta", "design_zeta", "bool"),
    Field("design", "margin", "design_margin", "number",
          lambda v: None if v >= 1 else f"must be >= 1 (zeta at least the bound), got {v}"),
)

def _finite_numbers(v):
    a = np.asarray(v, dtype=float)
    return None if a.ndim <= 1 and a.size and np.all(np.isfinite(a)) else \
        f"must be a finite number or a flat list of finite numbers (one per joint), got {v!r}"


#: Keys a registered controller's name cannot take: it names a table of scenario and tuned-gains files.
RESERVED_NAMES = frozenset({f.table or f.key for f in FIELDS} | {"format", "scenario", "tune", "result"})


def _controller_fields(spec) -> tuple[Field, ...]:
    """The keys of a registered controller's table: its gain dataclass's fields.

    A free gain (and any field whose default is not a bool, a string or an integer) is a ``gain`` key: a
    number or one per joint; an integer default that is not tuned (NTSMC's p, q) an ``int`` key.
    """
    if spec.name in RESERVED_NAMES:
        raise SpecError("<registry>", spec.name, f"controller {spec.name!r}: its name is a key or table of scenario "
                                                 f"and tuned-gains files ({', '.join(sorted(RESERVED_NAMES))}); "
                                                 "register it under another name")
    out = []
    for f in dataclasses.fields(spec.gains):
        d = f.default if f.default is not dataclasses.MISSING else None
        kind = "gain" if f.name in spec.free else "bool" if isinstance(d, bool) else \
            "string" if isinstance(d, str) else "int" if isinstance(d, int) else "gain"
        out.append(Field(spec.name, f.name, f"{spec.name}.{f.name}", kind,
                         _finite_numbers if kind == "gain" else None))
    return tuple(out)


def all_fields() -> tuple[Field, ...]:
    """:data:`FIELDS` and the tables of the other registered controllers (:func:`scenario_gains`)."""
    return FIELDS + tuple(f for spec in controller_specs() if spec.name not in _GAIN_FIELDS
                          for f in _controller_fields(spec))


#: Keys accepted under a former name: (table, old key) -> new key.
DEPRECATED_KEYS = {("payload", "release_s"): "release_fraction"}


def _read(t: Table, f: Field):
    if f.kind == "number":
        return t.number(f.key)
    if f.kind == "string":
        return t.string(f.key)
    if f.kind == "bool":
        return t.boolean(f.key)
    if f.kind == "vector":
        return t.vector(f.key, size=f.size)
    if f.kind == "int":
        v = t.raw(f.key)
        if isinstance(v, bool) or not isinstance(v, int):
            raise t.error(f.key, f"must be an integer, got {v!r}")
        return v
    if f.kind == "gain":
        return t.vector(f.key, size=None) if isinstance(t.raw(f.key), list) else t.number(f.key)
    raise AssertionError(f.kind)


def _read_fields(data, source: str) -> dict:
    """Values of every key present, checked by its rule: attr -> value."""
    top = Table(data, "", source)
    values: dict = {}
    fields_all = all_fields()
    for table in dict.fromkeys(f.table for f in fields_all):
        t = top if not table else top.table(table, required=False)
        if t is None:
            continue
        fields = [f for f in fields_all if f.table == table]
        for (tb, old), new in DEPRECATED_KEYS.items():
            if tb == table and t.has(old):
                warnings.warn(f"{source}: {table}.{old} is deprecated; write {table}.{new}", DeprecationWarning,
                              stacklevel=4)
                t.data = {new if k == old else k: v for k, v in t.data.items()}
        t.declare(f.key for f in fields)
        for f in fields:
            if not t.has(f.key):
                continue
            v = _read(t, f)
            msg = f.rule(v) if f.rule else None
            if msg:
                raise t.error(f.key, msg)
            values[f.attr] = (v, t)
        if t is not top:
            t.finish()
    top.finish()
    return values


def scenario_from_dict(data, source: str = "<string>") -> Scenario:
    """Build and check a Scenario from parsed TOML (rules in :data:`FIELDS`).

    Parameters
    ----------
    data : dict
        Parsed TOML.
    source : str
        The file it came from, for messages and relative robot paths.

    Returns
    -------
    Scenario

    Raises
    ------
    SpecError
    """
    d = PAPER
    raw = _read_fields(data, source)
    kw: dict = {"source": source}
    groups: dict[str, dict] = {"path": {}, **{spec.name: {} for spec in controller_specs()}}
    for attr, (v, _) in raw.items():
        head, _, rest = attr.partition(".")
        if rest:
            groups[head][rest] = v
        else:
            kw[attr] = v
    robot = kw.get("robot", d.robot)
    if robot.endswith((".toml", ".urdf")) and source not in ("<string>", "<builtin>") and not Path(robot).is_absolute():
        kw["robot"] = str((Path(source).parent / robot).resolve())
    kw["path"] = dataclasses.replace(d.path, duration=kw.get("duration", d.duration), **groups["path"])
    p, q = groups["ntsmc"].get("p", d.ntsmc.p), groups["ntsmc"].get("q", d.ntsmc.q)
    if not q < p < 2 * q:
        raise SpecError(source, "ntsmc.p", f"needs q < p < 2 q (1 < p/q < 2), got p={p}, q={q}")
    extra = []
    for spec in controller_specs():
        ctrl = spec.name
        try:
            if ctrl in _GAIN_FIELDS:
                kw[ctrl] = dataclasses.replace(getattr(d, ctrl), **groups[ctrl])
            elif groups[ctrl]:
                extra.append((ctrl, spec.gains(**groups[ctrl])))
        except (ValueError, TypeError) as exc:  # FIELDS has the built-ins' rules; this keeps any other a SpecError
            raise SpecError(source, ctrl, str(exc)) from None
    if extra:
        kw["controller_gains"] = tuple(extra)
    if "payload_design_mass" not in kw and "payload_mass" in kw:
        kw["payload_design_mass"] = max(d.payload_design_mass, kw["payload_mass"])
    ticks = kw.get("duration", d.duration) * kw.get("control_rate", d.control_rate)
    if not ticks < MAX_TICKS:
        raise SpecError(source, "duration", f"duration x control_rate = {ticks:.3g} controller ticks; at most "
                                            f"{MAX_TICKS:.0e} are accepted")
    sc = Scenario(**kw)
    if sc.steps < MIN_STEPS:
        raise SpecError(source, "duration", f"duration x control_rate gives {sc.steps} controller ticks; a run needs "
                                            f"at least {MIN_STEPS}")
    return sc


def uncertainty_factor_of(sc: Scenario, worst: float | None = None):
    """The typed uncertainty factor of a run.

    Parameters
    ----------
    sc : Scenario
    worst : float or None
        For ``mode = "worst"``: the end of the range chosen by the caller.

    Returns
    -------
    Uniform or RandomPerLink
    """
    if sc.uncertainty_mode == "none":
        return Uniform(1.0)
    if sc.uncertainty_mode == "factor":
        return Uniform(sc.uncertainty_factor)
    if sc.uncertainty_mode == "random":
        return RandomPerLink(sc.uncertainty_range)
    if worst is None:
        raise ValueError("mode 'worst' needs the chosen end of the range")
    return Uniform(worst)


def estimated_bytes(sc: Scenario, n: int, npar: int, runs: int = 4) -> int:
    """Memory a comparison of ``runs`` controllers will allocate, bytes (an estimate from above).

    Parameters
    ----------
    sc : Scenario
    n, npar : int
        Joints and parameters of the robot.
    runs : int
        Rollouts kept at once (every run of every rule).


    Per tick: the reference (3n) and its resolution (about 8n), the noise
    (2n) and payload, and for each run the rollout's outputs (the state with
    the constants it carries, 3n + 2 np + 3n + 5, then tau, s, e: 3n, and
    the end effector, 3) and the copies the indices keep (about 6n).
    """
    per_tick = 3 * n + 8 * n + 2 * n + 1 + runs * ((3 * n + 2 * npar + 3 * n + 5) + 3 * n + 3 + 6 * n)
    return 8 * max(sc.steps, 0) * per_tick


def _machine_bytes() -> int:
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):
        return 8 * 2**30


def check_against_robot(sc: Scenario, n: int, npar: int | None = None, runs: int = 4) -> None:
    """Rules that need the robot: per-joint vectors have n entries; the run fits in memory.

    Parameters
    ----------
    sc : Scenario
    n : int
        The robot's joints.
    npar : int or None
        Its parameters; when given, the run's memory is estimated and a run
        that would need more than :data:`MEMORY_SHARE` of the machine is refused.
    runs : int
        Rollouts the comparison keeps (see :func:`estimated_bytes`).

    Raises
    ------
    SpecError
    """
    src = sc.source
    if npar is not None:
        need, have = estimated_bytes(sc, n, npar, runs), _machine_bytes()
        if need > MEMORY_SHARE * have:
            raise SpecError(src, "duration", f"{sc.steps} controller ticks need about {need / 2**30:.3g} GiB; this "
                                             f"machine has {have / 2**30:.3g} GiB and a run may plan at most "
                                             f"{100 * MEMORY_SHARE:g} % of it (shorten duration or control_rate)")
    for fld, v in (("initial.offset", sc.initial_offset), ("path.q_rest", sc.path.q_rest)):
        if len(v) != n:
            raise SpecError(src, fld, f"must have {n} entries (one per joint), got {len(v)}")
    # Signs and finiteness were checked when the gains were made (GAIN_RULES); lengths need n.
    for table, g in ((spec.name, scenario_gains(sc, spec.name)) for spec in controller_specs()):
        for f in dataclasses.fields(g):
            v = getattr(g, f.name)
            if not isinstance(v, str) and hasattr(v, "__len__") and len(v) != n:
                raise SpecError(src, f"{table}.{f.name}", f"must be a number or {n} numbers (one per joint), "
                                                          f"got {len(v)}")


def field_path(f: Field) -> str:
    """How a field is named in messages and in :func:`scenario_fields`: ``payload.mass``, ``duration``.

    Parameters
    ----------
    f : Field
    """
    return f"{f.table}.{f.key}" if f.table else f.key


def scenario_fields(data) -> frozenset:
    """The fields a scenario file sets itself, as ``table.key`` (``"payload.mass"``, ``"duration"``).

    What a file leaves out takes the ``paper`` scenario's value; on another
    robot than the paper's, :func:`mmgen.study.adapt.adapt_scenario` sizes
    those for the robot and keeps these. A deprecated key counts as its
    new name (``payload.release_s`` as ``payload.release_fraction``).

    Parameters
    ----------
    data : dict
        Parsed TOML of a scenario file (checked by :func:`scenario_from_dict`).

    Returns
    -------
    frozenset of str
    """
    out = set()
    for f in all_fields():
        t = data.get(f.table, {}) if f.table else data
        if isinstance(t, dict) and f.key in t:
            out.add(field_path(f))
    for (table, old), new in DEPRECATED_KEYS.items():
        if isinstance(data.get(table), dict) and old in data[table]:
            out.add(f"{table}.{new}")
    return frozenset(out)


def load_scenario_fields(what: str | Path) -> tuple[Scenario, frozenset]:
    """:func:`load_scenario`, and the fields the file sets itself (:func:`scenario_fields`).

    Parameters
    ----------
    what : str or Path
        A built-in scenario's name (which sets no field: the result is empty) or a TOML file.

    Returns
    -------
    scenario : Scenario
    fields : frozenset of str

    Raises
    ------
    SpecError
    """
    s = str(what)
    if s in BUILTIN_SCENARIOS:
        return BUILTIN_SCENARIOS[s], frozenset()
    if Path(s).suffix.lower() != ".toml":
        raise SpecError(s, "<file>", f"not a built-in scenario ({', '.join(BUILTIN_SCENARIOS)}) nor a .toml file")
    data = toml_data(read_source(s), s)
    # Kept apart from Scenario: its fields are what a run is (results.json, sweep keys), not where they came from.
    return scenario_from_dict(data, s), scenario_fields(data)


def load_scenario(what: str | Path) -> Scenario:
    """A built-in scenario (``paper``, ``nominal``) or a TOML file.

    Parameters
    ----------
    what : str or Path

    Returns
    -------
    Scenario

    Raises
    ------
    SpecError
    """
    return load_scenario_fields(what)[0]
