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

from ..controllers import CONTROLLERS, NTSMCGains, UncertaintyFactor, bound, observed_ratio, scaled_params
from ..errors import SpecError
from ..model.environment import Environment, PlantLimits
from ..robot import Robot
from ..sim import Reference, Rollout, SimulationDiverged, Simulator, resolve
from .metrics import chattering, effort, limit_indices, task_indices
from .scenario import PATH_TOLERANCE, Scenario, check_against_robot, uncertainty_factor_of

__all__ = ["compare", "prepare", "check_reference", "tuned_controllers", "Result", "Run", "Prepared", "DESIGNED",
           "UNTUNED"]

log = logging.getLogger(__name__)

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
    interrupted : bool
        The comparison was stopped (SIGINT or SIGTERM): ``runs`` holds the runs that finished before.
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
    interrupted: bool = False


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
    check_reference(sc, robot, ref)  # before any rollout: a reference beyond the robot gives no result to report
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


def tuned_controllers(tuned: dict) -> tuple[list[str], list[str]]:
    """The controllers a tuned-gains file holds, and those it does not (which keep the paper gains).

    Parameters
    ----------
    tuned : dict
        :func:`mmgen.study.tune.load_tuned`'s result.

    Returns
    -------
    present, missing : list of str
        Of ``ntsmc``, ``ctc``, ``pid``, in that order.
    """
    present = [c for c in CONTROLLERS if c in tuned]
    return present, [c for c in CONTROLLERS if c not in present]


def _tuned_runs(sc: Scenario, n: int, tuned: dict | None, pid_label: str) -> list[Run]:
    """The runs of the ``tuned`` rule: the file's gains, and the paper gains for a controller it lacks.

    A file may tune some controllers only (``mmgen tune --controller ctc``);
    the others then run under the tuned rule with the scenario's own
    (paper-rule) gains, labelled :data:`UNTUNED` so that no table passes
    them off as tuned.
    """
    if tuned is None:
        raise ValueError("the tuned rule needs tuned gains (mmgen tune writes them; pass tuned=load_tuned(...))")
    src = tuned.get("source", "<tuned gains>")
    present, missing = tuned_controllers(tuned)
    if not present:
        raise SpecError(src, "<file>", "holds no tuned gains (no [ntsmc], [ctc] or [pid] table); mmgen tune "
                                       "writes them")
    if missing:
        log.warning("%s has no tuned gains for %s: under the tuned rule %s with the paper gains, labelled %s",
                    src, ", ".join(missing), "it runs" if len(missing) == 1 else "they run", UNTUNED)
    runs = []
    for label, ctrl in (("NTSMC", "ntsmc"), ("CTC", "ctc"), (pid_label, "pid")):
        if ctrl in missing:
            # No "feasible" key: the tables then show no tuning cost and no constraint flag for this row.
            runs.append(Run(f"{label} {UNTUNED}", ctrl, getattr(sc, ctrl).to_vector(n).tolist(), rule="tuned",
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


def _rule_runs(rule: str, sc: Scenario, robot: Robot, P: Prepared, backend: str, tuned: dict | None) -> list[Run]:
    """The runs of a tuning rule other than ``paper`` (gains in :mod:`mmgen.study.rules`)."""
    from .rules import equal_bandwidth_gains, match_nominal, nominal_version, rms_norm, scaled_baseline
    n = robot.n
    pid_label = f"PID ({sc.pid.form})"
    if rule == "tuned":
        return _tuned_runs(sc, n, tuned, pid_label)
    designed = _designed(sc, P.eq21)
    if rule == "equal-bandwidth":
        if sc.pid.form != "scaled":
            raise SpecError(sc.source, "pid.form", "the equal-bandwidth rule sets acceleration gains: it needs "
                                                   "form = 'scaled'")
        ctc, pid = equal_bandwidth_gains(designed, n, sc.pid.form, robot.joint_names, sc.source)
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
        against which it tunes; ``tuned`` runs all three controllers, a
        controller the tuned-gains file lacks with the scenario's (paper)
        gains, labelled :data:`UNTUNED`.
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
    def result(done: list, interrupted: bool = False) -> Result:
        return Result(scenario=sc, runs=done, joint_names=robot.joint_names, joint_units=robot.joint_units,
                      uncertainty_factor=P.factor, eq21=P.eq21, reference_fk_error=P.ref.fk_error,
                      t_release=P.t_release, seconds=time.perf_counter() - t0, rules=tuple(rules),
                      interrupted=interrupted)

    for k, run in enumerate(runs):
        try:
            _execute(run, P, sc, robot)
        except KeyboardInterrupt as exc:
            # Keep what finished: the caller may write it (``exc.partial``, a Result marked interrupted).
            exc.partial = result(runs[:k], interrupted=True)
            raise
    return result(runs)


