"""A scenario's conditions and the runs a tuning rule makes of them: what compare, tune and sweep share.

:func:`prepare` turns a scenario on a robot into the conditions every run of
it shares (the resolved reference, the true plant's parameters with the
uncertainty factor, its worse end where the scenario asks for it, the
measurement noise, the payload schedule, the initial state, the plant's
limits and the eq. 21 analysis); :func:`paper_runs` and :func:`tuned_runs`
give the runs of the ``paper`` and ``tuned`` rules. :mod:`.compare`,
:mod:`.tune` and :mod:`.sweep` take them from here and do not import each
other (an import-linter contract in pyproject.toml).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field

import numpy as np

from ..controllers import CONTROLLERS, UncertaintyFactor, bound, per_joint, scaled_params
from ..controllers.registry import controller_spec, controller_specs, proposed_spec
from ..errors import SpecError
from ..model.environment import Environment, PlantLimits
from ..robot import Robot
from ..sim import Reference, Rollout, Simulator, resolve
from .rules import equal_bandwidth_gains, start_of
from .scenario import PATH_TOLERANCE, Scenario, check_against_robot, scenario_gains, uncertainty_factor_of

__all__ = ["Run", "Prepared", "Condition", "condition", "prepare", "check_reference", "plant_limits", "eq21_analysis",
           "paper_runs", "designed_run", "designed_gains", "equal_bandwidth_runs", "tuned_controllers",
           "tuned_runs", "DESIGNED", "UNTUNED", "LIMIT_TOLERANCE"]

log = logging.getLogger(__name__)

#: Label of the NTSMC run whose zeta is designed by eq. 21.
DESIGNED = "NTSMC, zeta by eq. 21"


#: Label suffix of a tuned-rule run whose controller the tuned-gains file does not hold (it keeps the paper gains).
UNTUNED = "[not tuned: paper gains]"


#: q_d may pass a joint's position limit by this much (m or rad, round-off) before the scenario is refused.
LIMIT_TOLERANCE = 1e-9


@dataclass
class Run:
    """One controller's run and its indices.

    Attributes
    ----------
    label : str
    controller : str
        A registered controller's name.
    gains : list of float
        The gain vector (layout of :mod:`mmgen.controllers.gains`).
    rollout : Rollout or None
        None when the run diverged.
    diverged : str or None
        Why, when it did.
    indices : dict
        ``indices[axis][convention][kind]`` (see :func:`task_indices`).
    effort : float or None, N^2 s
    chattering : float or None, N
    eq21_observed_ratio : list of float or None
        A sliding-mode law (its spec's ``layer``): max_t |d_i| / zeta_i along the run.
    boundary_layer : dict or None
        A sliding-mode law: reaching times and errors inside the layer.
    limits : dict or None
        Saturation and end-stop indices (:func:`mmgen.study.metrics.limit_indices`).
    rule : str
        The tuning rule that gave the gains (:mod:`mmgen.study.rules`).
    calibration : dict or None
        equal-nominal: the frequency scale, the nominal RMS reached and its target;
        tuned: the tuning cost relative to its start, feasibility and the gains file.
    """

    label: str
    controller: str
    gains: list
    rollout: Rollout | None = None
    diverged: str | None = None
    indices: dict = field(default_factory=dict)
    effort: float | None = None
    chattering: float | None = None
    eq21_observed_ratio: list | None = None
    boundary_layer: dict | None = None
    limits: dict | None = None
    rule: str = "paper"
    calibration: dict | None = None


@dataclass
class Prepared:
    """Everything the runs of a scenario share.

    Attributes
    ----------
    robot : Robot
    sim : Simulator
    ref : Reference
    R : (N, 3n) array
        [q_d, qd_d, qdd_d] at the ticks.
    noise : (N, 2n) array
        Measurement noise on q and qd.
    payload : (N,) array
        Payload mass at the ticks, kg.
    p_true : (np,) array
        The true plant's parameters.
    factor : Uniform or RandomPerLink
    env : Environment
    limits : PlantLimits
        What the plant enforces (the robot's effort and position limits).
    x0 : (2n,) array
        Initial state.
    t_release : float
        s.
    eq21 : dict
    """

    robot: Robot
    sim: Simulator
    ref: Reference
    R: np.ndarray
    noise: np.ndarray
    payload: np.ndarray
    p_true: np.ndarray
    factor: UncertaintyFactor
    env: Environment
    limits: PlantLimits
    x0: np.ndarray
    t_release: float
    eq21: dict


@dataclass
class Condition:
    """One condition of a scenario, ready to roll out: what a rollout takes besides the controller and gains.

    Attributes
    ----------
    description : dict
        What varies between conditions, for reports (the tuner's: ``factor``, ``payload_mass`` kg,
        ``w_d`` rad/s, ``noise_seed``).
    x0 : (2n,) array
    R : (N, 3n) array
    noise : (N, 2n) array
    payload : (N,) array, kg
    p_true : (np,) array
    env : Environment
    limits : PlantLimits
    ee_ref : (N, 3) array, m
    t : (N,) array, s
    """

    description: dict
    x0: np.ndarray
    R: np.ndarray
    noise: np.ndarray
    payload: np.ndarray
    p_true: np.ndarray
    env: Environment
    limits: PlantLimits
    ee_ref: np.ndarray
    t: np.ndarray


def condition(sc: Scenario, robot: Robot, ref: Reference, factor: UncertaintyFactor, factor_rng: np.random.Generator,
              noise_rng: np.random.Generator, *, payload_mass: float | None = None, env: Environment | None = None,
              t_release: float | None = None, description: dict | None = None,
              initial_offset=None) -> Condition:
    """The one way a scenario becomes the conditions of a rollout (compare, tune and sweep all use it).

    The true plant's parameters are drawn first (:func:`mmgen.controllers.scaled_params` with
    ``factor_rng``), then the measurement noise (``noise_rng``): the tuner draws both from one
    generator, in this order. The payload is carried until ``t_release`` (default: the
    scenario's release point on the path), the run starts at the reference's first posture
    plus the scenario's initial offset, at rest, and the plant applies the robot file's limits
    as the scenario switches them (:func:`plant_limits`).

    Parameters
    ----------
    sc : Scenario
        Steps, dt, noise levels, payload, initial offset, limits switches, environment.
    robot : Robot
    ref : Reference
        The resolved reference (its first ``sc.steps`` ticks are used).
    factor : Uniform or RandomPerLink
        The true plant's uncertainty factor.
    factor_rng, noise_rng : numpy.random.Generator
        Draw the per-link factors (RandomPerLink) and the noise; may be one generator.
    payload_mass : float or None
        kg; None: the scenario's.
    env : Environment or None
        None: the scenario's.
    t_release : float or None
        s; None: ``ref.time_at_fraction(sc.payload_release_fraction, sc.duration)``.
    description : dict or None
        Kept in :attr:`Condition.description`.
    initial_offset : (n,) array or None
        rad or m per joint, from the reference's first posture; None: the scenario's.

    Returns
    -------
    Condition
    """
    n, N = robot.n, sc.steps
    p_true = scaled_params(robot.layout, factor, factor_rng)
    noise = np.hstack([noise_rng.normal(0, sc.noise_q_std, (N, n)), noise_rng.normal(0, sc.noise_qd_std, (N, n))])
    t = np.arange(N) * sc.dt
    if t_release is None:
        t_release = ref.time_at_fraction(sc.payload_release_fraction, sc.duration)
    payload = np.where(t < t_release, sc.payload_mass if payload_mass is None else payload_mass, 0.0)
    R = np.hstack([ref.q[:N], ref.qd[:N], ref.qdd[:N]])
    offset = np.asarray(sc.initial_offset if initial_offset is None else initial_offset, float)
    x0 = np.concatenate([ref.q[0] + offset, np.zeros(n)])
    return Condition(dict(description or {}), x0, R, noise, payload, p_true, sc.environment if env is None else env,
                     plant_limits(sc, robot, ref.q[0], p_true), ref.p[:N], t)


def eq21_analysis(sc: Scenario, robot: Robot, ref: Reference) -> tuple[dict, object]:
    """The eq. 21 bound over the scenario's envelope, and the Bound itself.

    Parameters
    ----------
    sc : Scenario
    robot : Robot
    ref : Reference
        The resolved reference the bound is taken along.

    Returns
    -------
    eq21 : dict
        ``bound``, ``zeta_paper``, ``margin_paper``, ``zeta_designed`` (per joint, N m or N) and the envelope.
    bound : mmgen.controllers.Bound
    """
    n = robot.n
    prop = proposed_spec()
    zeta_paper = per_joint(getattr(scenario_gains(sc, prop.name), prop.layer[0]), n, f"{prop.name}.{prop.layer[0]}")
    factors = sc.envelope_factors()
    masses = sorted({0.0, sc.payload_mass, sc.payload_design_mass})
    log.info("eq. 21: bounding the lumped disturbance over the envelope")
    b = bound(robot.registry("inputs"), robot.layout, ref, factors, masses, sc.disturbance_amplitude, sc.friction)
    eq21 = {
        "bound": b.per_joint.tolist(),
        "bound_factor": b.factor_of_max.tolist(),
        "bound_payload": b.payload_of_max.tolist(),
        "zeta_paper": zeta_paper.tolist(),
        "margin_paper": (b.per_joint / zeta_paper).tolist(),
        "design_margin": sc.design_margin,
        "zeta_designed": (sc.design_margin * b.per_joint).tolist(),
        "envelope": {"factors": factors, "payload_masses": masses,
                     "disturbance_amplitude": sc.disturbance_amplitude,
                     "frequency_range": list(sc.disturbance_frequency_range), "friction": sc.friction},
    }
    return eq21, b


def prepare(sc: Scenario, robot: Robot, backend: str = "c") -> Prepared:
    """Reference, true parameters, schedules and eq. 21 analysis of a scenario.

    Parameters
    ----------
    sc : Scenario
    robot : Robot
        The robot the scenario names (the caller loads it).
    backend : {"c", "casadi"}

    Returns
    -------
    Prepared
    """
    n = robot.n
    check_against_robot(sc, n, len(robot.params))
    log.info("reference: %g s figure-eight, redundancy resolved at %g Hz", sc.duration, sc.control_rate)
    ref = resolve(robot.registry("inputs"), robot.params, sc.path, sc.dt)
    check_reference(sc, robot, ref)  # before any rollout: a reference beyond the robot gives no result to report
    t_release = ref.time_at_fraction(sc.payload_release_fraction, sc.duration)
    eq21, b = eq21_analysis(sc, robot, ref)
    worst = None
    if sc.uncertainty_mode == "worst":
        # The worse end of the range: the one with the larger worst-case ratio
        # to zeta, with the payload the run carries.
        zeta_paper = np.array(eq21["zeta_paper"])
        r = sc.uncertainty_range
        ratios = {f_: float(np.max(b.cases[(f_, sc.payload_mass)] / zeta_paper)) for f_ in (1 - r, 1 + r)}
        worst = max(ratios, key=ratios.get)
    factor = uncertainty_factor_of(sc, worst)
    c = condition(sc, robot, ref, factor, np.random.default_rng(sc.seed + 1), np.random.default_rng(sc.seed),
                  t_release=t_release)
    sim = robot.simulator(dt=sc.dt, substeps=sc.substeps, steps=sc.steps, backend=backend)
    return Prepared(robot, sim, ref, c.R, c.noise, c.payload, c.p_true, factor, c.env, c.limits, c.x0, t_release,
                    eq21)


def check_reference(sc: Scenario, robot: Robot, ref: Reference) -> None:
    """Refuse a reference the robot cannot follow: off the path, or beyond a joint's position limits.

    A run on such a reference would be reported as an ordinary result
    (the end stops hold the plant back, the error is the path's, not the
    controller's), so the scenario is refused instead.

    Parameters
    ----------
    sc : Scenario
        Its source names the file in the message.
    robot : Robot
        The position limits (``lower``, ``upper``, m or rad; None: unlimited) of its description.
    ref : Reference
        The resolved reference, every sample checked.

    Raises
    ------
    SpecError
        ``path`` when the resolution broke down (``ref.breakdown``: a singularity on the path);
        ``path.amplitude`` when fk(q_d) leaves the path by more than :data:`PATH_TOLERANCE`; ``path``
        (``path.q_rest`` when it is the start posture) when q_d passes a joint's limit by more than
        :data:`LIMIT_TOLERANCE`, naming the joint, the limit, the value reached and when.
    """
    bd = ref.breakdown
    if bd:
        raise SpecError(sc.source, "path", f"the redundancy resolution breaks down at t = {bd['t']:.3g} s: joint "
                                           f"{robot.joint_names[bd['joint']]} runs away (the Jacobian's smallest "
                                           f"singular value falls to {bd['sigma_min']:.2g} at t = "
                                           f"{bd['t_sigma_min']:.3g} s, a singularity on the path); shrink "
                                           "path.amplitude or move path.q_rest")
    if not ref.fk_error <= PATH_TOLERANCE:
        raise SpecError(sc.source, "path.amplitude", f"the arm cannot follow this path: fk(q_d) leaves it by "
                                                     f"{ref.fk_error:.3g} m (at most {PATH_TOLERANCE:g} m is accepted)")
    q = np.asarray(ref.q)
    found = []  # (first sample beyond, joint, side, limit, sample of the extreme)
    for i, jt in enumerate(robot.spec.joints):
        lim = jt.limits
        for side, limit in (("upper", lim.upper), ("lower", lim.lower)):
            if limit is None:
                continue
            past = q[:, i] > limit + LIMIT_TOLERANCE if side == "upper" else q[:, i] < limit - LIMIT_TOLERANCE
            out = np.flatnonzero(past)
            if out.size:
                extreme = int(np.argmax(q[:, i]) if side == "upper" else np.argmin(q[:, i]))
                found.append((int(out[0]), i, side, limit, extreme))
    if not found:
        return
    first, i, side, limit, k = min(found)
    name, unit = robot.joint_names[i], robot.joint_units[i]
    others = sorted({robot.joint_names[f[1]] for f in found} - {name})
    also = f"; {', '.join(others)} also leave their limits" if others else ""
    at_start = first == 0
    raise SpecError(sc.source, "path.q_rest" if at_start else "path",
                    f"q_d of joint {name} reaches {q[k, i]:.4g} {unit} at t = {ref.t[k]:.3g} s, beyond its {side} "
                    f"limit {limit:g} {unit} (robot {robot.spec.source})"
                    + (f"; it starts beyond it, at path.q_rest = {q[0, i]:.4g} {unit}" if at_start
                       else f" from t = {ref.t[first]:.3g} s on") + also
                    + ": the reference must stay within the joint limits ("
                    + ("move path.q_rest inside them)" if at_start else "shrink path.amplitude or move path.q_rest)"))


def plant_limits(sc: Scenario, robot: Robot, q_rest, p_true) -> PlantLimits:
    """The robot file's limits as the scenario has the plant apply them.

    Parameters
    ----------
    sc : Scenario
        Its ``saturation`` and ``end_stops`` switches.
    robot : Robot
        Effort and position limits come from its description.
    q_rest : (n,) array
        Where the end stops' inertia (the diagonal of M) is taken, m or rad.
    p_true : (np,) array
        The plant's parameters.
    """
    lims = [j.limits for j in robot.spec.joints]
    inertia = np.diag(np.array(robot.registry("inputs")["M"].function(q_rest, p_true)))
    return PlantLimits(effort=tuple(np.inf if lim.effort is None else lim.effort for lim in lims),
                       lower=tuple(-np.inf if lim.lower is None else lim.lower for lim in lims),
                       upper=tuple(np.inf if lim.upper is None else lim.upper for lim in lims),
                       stop_inertia=tuple(float(v) for v in inertia), saturation=sc.saturation,
                       end_stops=sc.end_stops)


def paper_runs(sc: Scenario, n: int, eq21: dict, design_zeta: bool | None, controllers) -> list[Run]:
    """The runs of the ``paper`` rule: the scenario's gains, and the proposed law's eq. 21 design if asked.

    Parameters
    ----------
    sc : Scenario
    n : int
        Joints.
    eq21 : dict
        :func:`eq21_analysis`'s first result (``zeta_designed``).
    design_zeta : bool or None
        Whether to add the eq. 21 run (None: the scenario's ``design_zeta``).
    controllers : collection of str
        Which registered controllers run (in registration order).

    Returns
    -------
    list of Run
        Not yet rolled out.
    """
    runs = []
    for spec in controller_specs():
        if spec.name in controllers:
            g = scenario_gains(sc, spec.name)
            runs.append(Run(spec.label_of(g), spec.name, g.to_vector(n).tolist()))
    if design_zeta if design_zeta is not None else sc.design_zeta:
        runs.append(designed_run(sc, n, eq21))
    return runs


def designed_run(sc: Scenario, n: int, eq21: dict, rule: str = "paper") -> Run:
    """The run :data:`DESIGNED`: the proposed law with its eq. 21 design (what every rule is compared with).

    Parameters
    ----------
    sc : Scenario
    n : int
        Joints.
    eq21 : dict
        :func:`eq21_analysis`'s first result.
    rule : str
        The rule the run is listed under.

    Returns
    -------
    Run
    """
    return Run(DESIGNED, proposed_spec().name, designed_gains(sc, eq21).to_vector(n).tolist(), rule=rule)


def designed_gains(sc: Scenario, eq21: dict):
    """The scenario's gains of the proposed law (NTSMC) with zeta designed by eq. 21 (its start rule).

    Parameters
    ----------
    sc : Scenario
    eq21 : dict
        :func:`eq21_analysis`'s first result (its ``zeta_designed``, m/s^2 or rad/s^2 per joint).

    Returns
    -------
    gains
        NTSMCGains for the built-in registry.
    """
    return start_of(proposed_spec(), sc, len(eq21["zeta_designed"]), eq21, "the eq. 21 design")


def equal_bandwidth_runs(sc: Scenario, n: int, eq21: dict, joint_names=None) -> list[Run]:
    """The baselines' runs of the ``equal-bandwidth`` rule (each baseline's start rule).

    Parameters
    ----------
    sc : Scenario
    n : int
        Joints.
    eq21 : dict
        :func:`eq21_analysis`'s first result.
    joint_names : sequence of str or None
        For messages.

    Returns
    -------
    list of Run

    Raises
    ------
    SpecError
        See :func:`mmgen.study.rules.start_of`.
    """
    rule = "equal-bandwidth"
    return [Run(f"{controller_spec(name).label_of(g)} [{rule}]", name, g.to_vector(n).tolist(), rule=rule)
            for name, g in equal_bandwidth_gains(sc, n, eq21, joint_names).items()]


def tuned_controllers(tuned: dict) -> tuple[list[str], list[str]]:
    """The controllers a tuned-gains file holds, and those it does not (which keep the paper gains).

    Parameters
    ----------
    tuned : dict
        :func:`mmgen.study.tuned_file.load_tuned`'s result.

    Returns
    -------
    present, missing : list of str
        Registered controllers, in registration order.
    """
    present = [c for c in CONTROLLERS if c in tuned]
    return present, [c for c in CONTROLLERS if c not in present]


def tuned_runs(sc: Scenario, n: int, tuned: dict | None) -> list[Run]:
    """The runs of the ``tuned`` rule: the file's gains, and the paper gains for a controller it lacks.

    A file may tune some controllers only (``mmgen tune --controller ctc``);
    the others then run under the tuned rule with the scenario's own
    (paper-rule) gains, labelled :data:`UNTUNED` so that no table passes
    them off as tuned.

    Parameters
    ----------
    sc : Scenario
    n : int
        Joints of the robot.
    tuned : dict or None
        :func:`mmgen.study.tuned_file.load_tuned`'s result (None: ValueError).

    Returns
    -------
    list of Run
        Not yet rolled out; ``calibration`` says whether each was tuned.

    Raises
    ------
    SpecError
        If the file holds no controller, or gains that do not fit n joints.
    """
    if tuned is None:
        raise ValueError("the tuned rule needs tuned gains (mmgen tune writes them; pass tuned=load_tuned(...))")
    src = tuned.get("source", "<tuned gains>")
    present, missing = tuned_controllers(tuned)
    if not present:
        raise SpecError(src, "<file>", "holds no tuned gains (no table of "
                                       + ", ".join(f"[{c}]" for c in CONTROLLERS) + "); mmgen tune writes them")
    if missing:
        log.warning("%s has no tuned gains for %s: under the tuned rule %s with the paper gains, labelled %s",
                    src, ", ".join(missing), "it runs" if len(missing) == 1 else "they run", UNTUNED)
    runs = []
    for spec in controller_specs():
        ctrl, paper = spec.name, scenario_gains(sc, spec.name)
        label = spec.label_of(paper)
        if ctrl in missing:
            # No "feasible" key: the tables then show no tuning cost and no constraint flag for this row.
            runs.append(Run(f"{label} {UNTUNED}", ctrl, paper.to_vector(n).tolist(), rule="tuned",
                            calibration={"tuned_cost": None, "source": src, "tuned": False}))
            continue
        try:
            vec = tuned[ctrl].to_vector(n)
        except ValueError as exc:
            raise SpecError(src, ctrl, f"{exc} (the robot has {n} joints)") from None
        info = tuned.get("result", {}).get(ctrl, {})
        runs.append(Run(f"{label} [tuned]", ctrl, vec.tolist(), rule="tuned",
                        calibration={"tuned_cost": info.get("cost"), "feasible": info.get("feasible"),
                                     "source": src, "tuned": True}))
    return runs
