"""The paper's comparison: NTSMC vs CTC vs PID on one scenario.

:func:`compare` runs the controllers on identical conditions (same
reference, true plant, payload schedule, disturbance and noise sequence),
computes the indices of Table 1 in both conventions and the eq. 21
margins. :mod:`mmgen.study.report` prints and writes the result.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field, replace

import numpy as np

from ..controllers import NTSMCGains, UncertaintyFactor, bound, observed_ratio, scaled_params
from ..errors import SpecError
from ..model.environment import Environment, PlantLimits
from ..robot import Robot
from ..sim import Reference, Rollout, SimulationDiverged, Simulator, resolve
from .metrics import chattering, effort, limit_indices, task_indices
from .scenario import PATH_TOLERANCE, Scenario, check_against_robot, uncertainty_factor_of

__all__ = ["compare", "prepare", "Result", "Run", "Prepared", "DESIGNED"]

log = logging.getLogger(__name__)

DESIGNED = "NTSMC, zeta by eq. 21"


@dataclass
class Run:
    """One controller's run and its indices.

    Attributes
    ----------
    label : str
    controller : {"ntsmc", "ctc", "pid"}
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
        NTSMC: max_t |d_i| / zeta_i along the run.
    boundary_layer : dict or None
        NTSMC: reaching times and errors inside the layer.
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
class Result:
    """Everything :func:`compare` found.

    Attributes
    ----------
    scenario : Scenario
    runs : list of Run
    joint_names, joint_units : list of str
    uncertainty_factor : Uniform or RandomPerLink
        The factor of the true plant.
    eq21 : dict
        The eq. 21 bound, paper and designed zeta, margins and envelope.
    reference_fk_error : float
        max |fk(q_d) - p| along the reference, m.
    rules : tuple of str
        The tuning rules compared.
    t_release : float
        Payload release time, s.
    seconds : float
        Wall time of the comparison.
    """

    scenario: Scenario
    runs: list
    joint_names: list
    joint_units: list
    uncertainty_factor: UncertaintyFactor
    eq21: dict
    reference_fk_error: float
    t_release: float
    seconds: float
    rules: tuple = ("paper",)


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


def _eq21(sc: Scenario, robot: Robot, ref: Reference) -> tuple[dict, object]:
    """The eq. 21 bound over the scenario's envelope, and the Bound itself."""
    n = robot.n
    zeta_paper = sc.ntsmc.to_vector(n)[n:2 * n]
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
    N, dt = sc.steps, sc.dt
    log.info("reference: %g s figure-eight, redundancy resolved at %g Hz", sc.duration, sc.control_rate)
    ref = resolve(robot.registry("inputs"), robot.params, sc.path, dt)
    if not ref.fk_error <= PATH_TOLERANCE:
        raise SpecError(sc.source, "path.amplitude", f"the arm cannot follow this path: fk(q_d) leaves it by "
                                                     f"{ref.fk_error:.3g} m (at most {PATH_TOLERANCE:g} m is accepted)")
    R = np.hstack([ref.q[:N], ref.qd[:N], ref.qdd[:N]])
    rng = np.random.default_rng(sc.seed)
    noise = np.hstack([rng.normal(0, sc.noise_q_std, (N, n)), rng.normal(0, sc.noise_qd_std, (N, n))])
    t = np.arange(N) * dt
    t_release = ref.time_at_fraction(sc.payload_release_fraction, sc.duration)
    payload = np.where(t < t_release, sc.payload_mass, 0.0)
    eq21, b = _eq21(sc, robot, ref)
    worst = None
    if sc.uncertainty_mode == "worst":
        # The worse end of the range: the one with the larger worst-case ratio
        # to zeta, with the payload the run carries.
        zeta_paper = np.array(eq21["zeta_paper"])
        r = sc.uncertainty_range
        ratios = {f_: float(np.max(b.cases[(f_, sc.payload_mass)] / zeta_paper)) for f_ in (1 - r, 1 + r)}
        worst = max(ratios, key=ratios.get)
    factor = uncertainty_factor_of(sc, worst)
    p_true = scaled_params(robot.layout, factor, np.random.default_rng(sc.seed + 1))
    sim = robot.simulator(dt=dt, substeps=sc.substeps, steps=N, backend=backend)
    x0 = np.concatenate([ref.q[0] + np.asarray(sc.initial_offset), np.zeros(n)])
    return Prepared(robot, sim, ref, R, noise, payload, p_true, factor, sc.environment,
                    plant_limits(sc, robot, ref.q[0], p_true), x0, t_release, eq21)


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


def _boundary_layer(roll: Rollout, phi: np.ndarray, ratio: np.ndarray) -> dict:
    """Reaching time of |s_i| <= phi_i, and the error inside the layer.

    Inside the layer the error settles to about phi_i times the
    disturbance-to-zeta ratio (docs/paper.md). Right after entry e is still
    about phi (the layer is entered at its edge), so the error is compared
    with that bound on the settled window, the second half of the run (and
    after reaching).
    """
    inside = np.abs(roll.s) <= phi[None, :]
    half = roll.t[-1] / 2
    out = {"reach_time": [], "max_abs_s_after": [], "max_abs_e_after": [], "bound": [],
           "max_abs_e_settled": [], "settled_from": [], "fraction_inside_after_reaching_per_joint": []}
    for i in range(roll.s.shape[1]):
        k = int(np.argmax(inside[:, i])) if inside[:, i].any() else None
        out["reach_time"].append(None if k is None else float(roll.t[k]))
        after = slice(k, None) if k is not None else slice(0, 0)
        out["max_abs_s_after"].append(float(np.max(np.abs(roll.s[after, i]), initial=0.0)))
        out["max_abs_e_after"].append(float(np.max(np.abs(roll.e[after, i]), initial=0.0)))
        out["bound"].append(float(phi[i] * ratio[i]))
        t_set = max(half, roll.t[k]) if k is not None else None
        out["settled_from"].append(None if t_set is None else float(t_set))
        sel = roll.t >= t_set if t_set is not None else np.zeros(len(roll.t), bool)
        out["max_abs_e_settled"].append(float(np.max(np.abs(roll.e[sel, i]), initial=0.0)))
        out["fraction_inside_after_reaching_per_joint"].append(
            float(inside[k:, i].mean()) if k is not None else 0.0)
    per = out["fraction_inside_after_reaching_per_joint"]
    out["fraction_inside_after_reaching"] = float(np.mean(per))
    out["fraction_inside_after_reaching_min"] = float(np.min(per))
    return out


def _runs(sc: Scenario, n: int, eq21: dict, design_zeta: bool | None, controllers) -> list[Run]:
    runs = []
    if "ntsmc" in controllers:
        runs.append(Run("NTSMC", "ntsmc", sc.ntsmc.to_vector(n).tolist()))
    if "ctc" in controllers:
        runs.append(Run("CTC", "ctc", sc.ctc.to_vector(n).tolist()))
    if "pid" in controllers:
        runs.append(Run(f"PID ({sc.pid.form})", "pid", sc.pid.to_vector(n).tolist()))
    if design_zeta if design_zeta is not None else sc.design_zeta:
        g = replace(sc.ntsmc, zeta=tuple(eq21["zeta_designed"]))
        runs.append(Run(DESIGNED, "ntsmc", g.to_vector(n).tolist()))
    return runs


def _execute(run: Run, P: Prepared, sc: Scenario, robot: Robot) -> None:
    """Roll one run out on the prepared conditions and fill in its indices."""
    n = robot.n
    ee_ref = P.ref.p[:sc.steps]
    log.info("running %s (%d steps, compiled rollout)", run.label, sc.steps)
    try:
        roll = P.sim.run(run.controller, x0=P.x0, ref=P.R, noise=P.noise, payload=P.payload, p_true=P.p_true,
                         p_nom=robot.params, gains=np.array(run.gains), env=P.env, limits=P.limits,
                         label=run.label)
    except SimulationDiverged as exc:
        run.diverged = str(exc)
        log.warning("%s", exc)
        return
    roll.ee_ref = ee_ref
    run.rollout = roll
    run.indices = task_indices(roll.t, ee_ref - roll.ee)
    run.effort = effort(roll.t, roll.tau)
    run.chattering = chattering(roll.tau)
    run.limits = limit_indices(roll, sc.dt)
    if run.controller == "ntsmc":
        g = NTSMCGains.unpack(np.array(run.gains), n)
        ratio = observed_ratio(robot.registry("inputs"), robot.layout, roll, P.R[:, 2 * n:], P.p_true, P.env,
                               np.asarray(g.zeta))
        run.eq21_observed_ratio = ratio.tolist()
        run.boundary_layer = _boundary_layer(roll, np.asarray(g.phi), ratio)


def _designed(sc: Scenario, eq21: dict) -> NTSMCGains:
    return replace(sc.ntsmc, zeta=tuple(eq21["zeta_designed"]))


def _rule_runs(rule: str, sc: Scenario, robot: Robot, P: Prepared, backend: str, tuned: dict | None) -> list[Run]:
    """The runs of a tuning rule other than ``paper`` (gains in :mod:`mmgen.study.rules`)."""
    from .rules import equal_bandwidth_gains, match_nominal, nominal_version, rms_norm, scaled_baseline
    n = robot.n
    pid_label = f"PID ({sc.pid.form})"
    if rule == "tuned":
        if tuned is None:
            raise ValueError("the tuned rule needs tuned gains (mmgen tune writes them; pass tuned=load_tuned(...))")
        from .tune import tuned_vectors
        vec = tuned_vectors(tuned, n)
        runs = []
        for label, ctrl in (("NTSMC", "ntsmc"), ("CTC", "ctc"), (pid_label, "pid")):
            info = tuned.get("result", {}).get(ctrl, {})
            runs.append(Run(f"{label} [{rule}]", ctrl, vec[ctrl].tolist(), rule=rule,
                            calibration={"tuned_cost": info.get("cost"), "feasible": info.get("feasible"),
                                         "source": tuned.get("source")}))
        return runs
    designed = _designed(sc, P.eq21)
    if rule == "equal-bandwidth":
        if sc.pid.form != "scaled":
            raise SpecError(sc.source, "pid.form", "the equal-bandwidth rule sets acceleration gains: it needs "
                                                   "form = 'scaled'")
        ctc, pid = equal_bandwidth_gains(designed, n, sc.pid.form)
        return [Run(f"CTC [{rule}]", "ctc", ctc.to_vector(n).tolist(), rule=rule),
                Run(f"{pid_label} [{rule}]", "pid", pid.to_vector(n).tolist(), rule=rule)]
    if rule != "equal-nominal":
        raise ValueError(f"unknown tuning rule {rule!r}")
    nom = nominal_version(sc)
    log.info("equal-nominal: calibrating on the nominal version of %r", sc.name)
    PN = prepare(nom, robot, backend)

    def nominal_rms(controller: str, gains) -> float:
        """Nominal RMS of the error norm, m; inf when the calibration run diverges."""
        try:
            roll = PN.sim.run(controller, x0=PN.x0, ref=PN.R, noise=PN.noise, payload=PN.payload,
                              p_true=PN.p_true, p_nom=robot.params, gains=np.asarray(gains.to_vector(n)),
                              env=PN.env, limits=PN.limits, label=f"{controller} [equal-nominal calibration]")
        except SimulationDiverged:
            return float("inf")
        return rms_norm(task_indices(roll.t, PN.ref.p[:nom.steps] - roll.ee))

    target = nominal_rms("ntsmc", designed)
    if not np.isfinite(target):
        raise SimulationDiverged(f"{DESIGNED} diverged in the nominal version of {sc.name!r}: "
                                 "the equal-nominal rule has no target")
    runs = []
    for label, ctrl, base in (("CTC", "ctc", sc.ctc), (pid_label, "pid", sc.pid)):
        c, rms, ok = match_nominal(lambda c, ctrl=ctrl, base=base: nominal_rms(ctrl, scaled_baseline(base, c)),
                                   target)
        g = scaled_baseline(base, c)
        runs.append(Run(f"{label} [{rule}]", ctrl, g.to_vector(n).tolist(), rule=rule,
                        calibration={"frequency_scale": c, "nominal_rms": rms, "target_nominal_rms": target,
                                     "matched": ok}))
    return runs


def compare(sc: Scenario, robot: Robot, *, backend: str = "c", design_zeta: bool | None = None,
            controllers: tuple = ("ntsmc", "ctc", "pid"), rules: tuple = ("paper",),
            tuned: dict | None = None) -> Result:
    """Run the controllers of a scenario on identical conditions.

    Parameters
    ----------
    sc : Scenario
    robot : Robot
        The robot the scenario names.
    backend : {"c", "casadi"}
        Compiled rollouts or CasADi's virtual machine.
    design_zeta : bool or None
        Add the row "NTSMC, zeta by eq. 21"; None: as the scenario says.
    controllers : tuple of str
        Which of ``ntsmc``, ``ctc``, ``pid`` to run with the scenario's gains.
    rules : tuple of str
        Tuning rules (:data:`mmgen.study.rules.RULES`); each adds its
        runs. Any rule besides ``paper`` adds NTSMC with zeta by eq. 21,
        against which it tunes; ``tuned`` runs all three controllers.
    tuned : dict or None
        Gains of the ``tuned`` rule (:func:`mmgen.study.tune.load_tuned`).

    Returns
    -------
    Result
    """
    from .rules import RULES
    bad = [r for r in rules if r not in RULES]
    if bad:
        raise ValueError(f"unknown tuning rule(s) {bad}; expected some of {', '.join(RULES)}")
    t0 = time.perf_counter()
    P = prepare(sc, robot, backend)
    n = robot.n
    others = [r for r in rules if r != "paper"]
    runs = _runs(sc, n, P.eq21, True if others else design_zeta, controllers) if "paper" in rules else \
        [Run(DESIGNED, "ntsmc", _designed(sc, P.eq21).to_vector(n).tolist())]
    for rule in others:
        runs += _rule_runs(rule, sc, robot, P, backend, tuned)
    for run in runs:
        _execute(run, P, sc, robot)
    return Result(scenario=sc, runs=runs, joint_names=robot.joint_names, joint_units=robot.joint_units,
                  uncertainty_factor=P.factor, eq21=P.eq21,
                  reference_fk_error=P.ref.fk_error, t_release=P.t_release, seconds=time.perf_counter() - t0,
                  rules=tuple(rules))


