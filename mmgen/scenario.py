"""Scenarios: everything one robustness run needs, from a TOML file.

A scenario file (all tables optional; values below are the ``paper``
scenario's)::

    name = "paper"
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
    release_s = 0.5                  # released where the path parameter reaches this
    design_mass = 2.5                # the envelope used by the eq. 21 design

    [disturbance]                    # eq. 23, a force at the end effector
    amplitude = 5.0                  # N
    frequency = 1.0                  # w_d, rad/s
    frequency_range = [0.0, 2.0]     # envelope for the eq. 21 design

    [friction]
    enabled = true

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

    [design]
    zeta = true                      # add the row "NTSMC, zeta by eq. 21"
    margin = 1.5                     # zeta_i = margin * bound_i

Bad files raise :class:`mmgen.SpecError` naming the file, field and rule.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path

from .controllers import CTCGains, NTSMCGains, PIDGains
from .errors import SpecError
from .io_toml import Table, read_source, toml_data
from .trajectory import PathSpec

__all__ = ["Scenario", "load_scenario", "builtin_scenario", "BUILTIN_SCENARIOS"]

UNCERTAINTY_MODES = ("none", "factor", "random", "worst")


@dataclass(frozen=True)
class Scenario:
    """One robustness run (see the module docstring for every field)."""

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
    payload_release_s: float = 0.5
    payload_design_mass: float = 2.5
    disturbance_amplitude: float = 5.0
    disturbance_frequency: float = 1.0
    disturbance_frequency_range: tuple = (0.0, 2.0)
    friction: bool = True
    noise_q_std: float = 1e-4
    noise_qd_std: float = 1e-3
    ntsmc: NTSMCGains = field(default_factory=NTSMCGains)
    ctc: CTCGains = field(default_factory=CTCGains)
    pid: PIDGains = field(default_factory=PIDGains)
    design_zeta: bool = True
    design_margin: float = 1.5
    source: str = "<builtin>"

    @property
    def dt(self) -> float:
        return 1.0 / self.control_rate

    @property
    def steps(self) -> int:
        return int(round(self.duration * self.control_rate))


PAPER = Scenario()
#: f_dis = 0: no payload, exact model, no disturbance, friction or noise.
NOMINAL = Scenario(name="nominal", uncertainty_mode="none", payload_mass=0.0, payload_design_mass=0.0,
                   disturbance_amplitude=0.0, friction=False, noise_q_std=0.0, noise_qd_std=0.0,
                   design_zeta=False)
BUILTIN_SCENARIOS = {"paper": PAPER, "nominal": NOMINAL}


def builtin_scenario(name: str) -> Scenario:
    return BUILTIN_SCENARIOS[name]


def _positive(t: Table, key: str, v, strict=True):
    if v is not None and (v <= 0 if strict else v < 0):
        raise t.error(key, f"must be {'positive' if strict else '>= 0'}, got {v}")
    return v


def _gain(t: Table, key: str, default):
    if not t.has(key):
        return default
    v = t.raw(key)
    if isinstance(v, list):
        return t.vector(key, size=None)
    return t.number(key)


def scenario_from_dict(data, source: str = "<string>") -> Scenario:
    """Build and check a Scenario from parsed TOML (see the module docstring)."""
    d = PAPER
    top = Table(data, "", source)
    kw: dict = {"source": source}
    kw["name"] = top.string("name", required=False, default=d.name)
    robot = top.string("robot", required=False, default=d.robot)
    if robot.endswith((".toml", ".urdf")) and source not in ("<string>", "<builtin>"):
        robot = str((Path(source).parent / robot).resolve()) if not Path(robot).is_absolute() else robot
    kw["robot"] = robot
    kw["duration"] = _positive(top, "duration", top.number("duration", False, d.duration))
    kw["control_rate"] = _positive(top, "control_rate", top.number("control_rate", False, d.control_rate))
    sub = top.raw("substeps", False, d.substeps)
    if isinstance(sub, bool) or not isinstance(sub, int) or sub < 1:
        raise top.error("substeps", f"must be an integer >= 1, got {sub!r}")
    kw["substeps"] = sub
    seed = top.raw("seed", False, d.seed)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise top.error("seed", f"must be an integer >= 0, got {seed!r}")
    kw["seed"] = seed

    t = top.table("path", required=False)
    if t is not None:
        kw["path"] = PathSpec(duration=kw["duration"], amplitude=t.vector("amplitude", 3, False, d.path.amplitude),
                              q_rest=t.vector("q_rest", None, False, d.path.q_rest))
        t.finish()
    else:
        kw["path"] = dataclasses.replace(d.path, duration=kw["duration"])
    t = top.table("initial", required=False)
    if t is not None:
        kw["initial_offset"] = t.vector("offset", None, False, d.initial_offset)
        t.finish()
    t = top.table("uncertainty", required=False)
    if t is not None:
        mode = t.string("mode", False, d.uncertainty_mode)
        if mode not in UNCERTAINTY_MODES:
            raise t.error("mode", f"unknown mode {mode!r}; expected one of {', '.join(UNCERTAINTY_MODES)}")
        kw["uncertainty_mode"] = mode
        r = t.number("range", False, d.uncertainty_range)
        if not 0 <= r < 1:
            raise t.error("range", f"must be in [0, 1) (a fraction, 0.4 is +-40 %), got {r}")
        kw["uncertainty_range"] = r
        kw["uncertainty_factor"] = _positive(t, "factor", t.number("factor", False, d.uncertainty_factor))
        t.finish()
    t = top.table("payload", required=False)
    if t is not None:
        kw["payload_mass"] = _positive(t, "mass", t.number("mass", False, d.payload_mass), strict=False)
        rs = t.number("release_s", False, d.payload_release_s)
        if not 0 <= rs <= 1:
            raise t.error("release_s", f"must be a path parameter in [0, 1], got {rs}")
        kw["payload_release_s"] = rs
        kw["payload_design_mass"] = _positive(t, "design_mass", t.number("design_mass", False,
                                                                          max(d.payload_design_mass, kw["payload_mass"])), strict=False)
        t.finish()
    t = top.table("disturbance", required=False)
    if t is not None:
        kw["disturbance_amplitude"] = _positive(t, "amplitude", t.number("amplitude", False, d.disturbance_amplitude), False)
        kw["disturbance_frequency"] = _positive(t, "frequency", t.number("frequency", False, d.disturbance_frequency), False)
        fr = t.vector("frequency_range", 2, False, d.disturbance_frequency_range)
        if not 0 <= fr[0] <= fr[1]:
            raise t.error("frequency_range", f"must be [low, high] with 0 <= low <= high, got {list(fr)}")
        kw["disturbance_frequency_range"] = fr
        t.finish()
    t = top.table("friction", required=False)
    if t is not None:
        kw["friction"] = t.boolean("enabled", False, d.friction)
        t.finish()
    t = top.table("noise", required=False)
    if t is not None:
        kw["noise_q_std"] = _positive(t, "q_std", t.number("q_std", False, d.noise_q_std), False)
        kw["noise_qd_std"] = _positive(t, "qd_std", t.number("qd_std", False, d.noise_qd_std), False)
        t.finish()
    t = top.table("ntsmc", required=False)
    if t is not None:
        pq = []
        for k, dv in (("p", d.ntsmc.p), ("q", d.ntsmc.q)):
            v = t.raw(k, False, dv)
            if isinstance(v, bool) or not isinstance(v, int) or v <= 0 or v % 2 == 0:
                raise t.error(k, f"must be a positive odd integer, got {v!r}")
            pq.append(v)
        if not pq[1] < pq[0] < 2 * pq[1]:
            raise t.error("p", f"needs q < p < 2 q (1 < p/q < 2), got p={pq[0]}, q={pq[1]}")
        kw["ntsmc"] = NTSMCGains(p=pq[0], q=pq[1], beta=_gain(t, "beta", d.ntsmc.beta),
                                 zeta=_gain(t, "zeta", d.ntsmc.zeta), phi=_gain(t, "phi", d.ntsmc.phi))
        t.finish()
    t = top.table("ctc", required=False)
    if t is not None:
        kw["ctc"] = CTCGains(k1=_gain(t, "k1", d.ctc.k1), k2=_gain(t, "k2", d.ctc.k2))
        t.finish()
    t = top.table("pid", required=False)
    if t is not None:
        form = t.string("form", False, d.pid.form)
        if form not in ("scaled", "literal"):
            raise t.error("form", f"must be 'scaled' or 'literal', got {form!r}")
        kw["pid"] = PIDGains(kp=_gain(t, "kp", d.pid.kp), ki=_gain(t, "ki", d.pid.ki),
                             kd=_gain(t, "kd", d.pid.kd), form=form)
        t.finish()
    t = top.table("design", required=False)
    if t is not None:
        kw["design_zeta"] = t.boolean("zeta", False, d.design_zeta)
        kw["design_margin"] = t.number("margin", False, d.design_margin)
        if kw["design_margin"] < 1:
            raise t.error("margin", f"must be >= 1 (zeta at least the bound), got {kw['design_margin']}")
        t.finish()
    top.finish()
    return Scenario(**kw)


def check_against_robot(sc: Scenario, n: int) -> None:
    """Rules that need the robot: per-joint vectors must have n entries."""
    src = sc.source
    for fld, v in (("initial.offset", sc.initial_offset), ("path.q_rest", sc.path.q_rest)):
        if len(v) != n:
            raise SpecError(src, fld, f"must have {n} entries (one per joint), got {len(v)}")
    for table, g in (("ntsmc", sc.ntsmc), ("ctc", sc.ctc), ("pid", sc.pid)):
        for f in dataclasses.fields(g):
            v = getattr(g, f.name)
            if isinstance(v, tuple) and len(v) != n:
                raise SpecError(src, f"{table}.{f.name}", f"must be a number or {n} numbers, got {len(v)}")
            if f.name in ("beta", "phi") and min(v if isinstance(v, tuple) else (v,)) <= 0:
                raise SpecError(src, f"{table}.{f.name}", "must be positive")
            if f.name == "zeta" and min(v if isinstance(v, tuple) else (v,)) < 0:
                raise SpecError(src, f"{table}.{f.name}", "must be >= 0")


def load_scenario(what: str | Path) -> Scenario:
    """A built-in scenario (``paper``, ``nominal``) or a TOML file."""
    s = str(what)
    if s in BUILTIN_SCENARIOS:
        return BUILTIN_SCENARIOS[s]
    if Path(s).suffix.lower() != ".toml":
        raise SpecError(s, "<file>", f"not a built-in scenario ({', '.join(BUILTIN_SCENARIOS)}) nor a .toml file")
    return scenario_from_dict(toml_data(read_source(s), s), s)
