"""The paper's comparison: the proposed NTSMC against its baselines (CTC, PID, any registered) on one scenario.

:func:`compare` runs the controllers on identical conditions (same
reference, true plant, payload schedule, disturbance and noise sequence),
computes the indices of Table 1 in both conventions and the eq. 21
margins. :mod:`mmgen.study.report` prints and writes the result.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field

import numpy as np

from ..controllers import UncertaintyFactor, observed_ratio, per_joint
from ..controllers.registry import CONTROLLERS, baseline_specs, controller_spec, proposed_spec
from ..robot import Robot
from ..sim import Rollout, SimulationDiverged
from .conditions import (
    DESIGNED,
    UNTUNED,
    Prepared,
    Run,
    check_reference,
    designed_gains,
    designed_run,
    equal_bandwidth_runs,
    paper_runs,
    prepare,
    tuned_controllers,
    tuned_runs,
)
from .metrics import chattering, effort, limit_indices, task_indices
from .scenario import Scenario, scenario_gains

__all__ = ["compare", "prepare", "check_reference", "tuned_controllers", "Result", "Run", "Prepared", "DESIGNED",
           "UNTUNED"]  # the shared ones from .conditions, where they live

log = logging.getLogger(__name__)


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
    start_indices : dict
        Under the ``tuned`` rule with a multi-start tuned file: controller -> one entry per feasible start of
        its search (the file's ``[starts.*]`` gains on the same run), each ``indices[axis][convention][kind]``
        or None where that start's gains diverge. The tables show the best start's; a report uses these
        to say which results hold whichever start the search kept.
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
    start_indices: dict = field(default_factory=dict)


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


def _execute(run: Run, P: Prepared, sc: Scenario, robot: Robot, layer: bool = True) -> None:
    """Roll one run out on the prepared conditions and fill in its indices (``layer``: and the boundary layer's)."""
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
    spec = controller_spec(run.controller)
    if layer and spec.layer is not None:
        g = spec.gains.from_vector(np.array(run.gains), n)
        zeta, phi = (per_joint(getattr(g, f), n, f) for f in spec.layer)
        ratio = observed_ratio(robot.registry("inputs"), robot.layout, roll, P.R[:, 2 * n:], P.p_true, P.env, zeta)
        run.eq21_observed_ratio = ratio.tolist()
        run.boundary_layer = _boundary_layer(roll, phi, ratio)


def _rule_runs(rule: str, sc: Scenario, robot: Robot, P: Prepared, backend: str, tuned: dict | None) -> list[Run]:
    """The runs of a tuning rule other than ``paper`` (gains in :mod:`mmgen.study.rules`)."""
    from .rules import match_nominal, nominal_version, rms_norm, scaled_baseline
    n = robot.n
    if rule == "tuned":
        return tuned_runs(sc, n, tuned)
    if rule == "equal-bandwidth":
        return equal_bandwidth_runs(sc, n, P.eq21, robot.joint_names)
    if rule != "equal-nominal":
        raise ValueError(f"unknown tuning rule {rule!r}")
    designed = designed_gains(sc, P.eq21)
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

    target = nominal_rms(proposed_spec().name, designed)
    if not np.isfinite(target):
        raise SimulationDiverged(f"{DESIGNED} diverged in the nominal version of {sc.name!r}: "
                                 "the equal-nominal rule has no target")
    runs = []
    for spec in baseline_specs():
        if not spec.orders:
            log.warning("equal-nominal: %s has no frequency orders (ControllerSpec.orders); left out", spec.label)
            continue
        ctrl, base = spec.name, scenario_gains(sc, spec.name)
        c, rms, ok = match_nominal(
            lambda c, ctrl=ctrl, base=base, spec=spec: nominal_rms(ctrl, scaled_baseline(base, c, spec)), target)
        g = scaled_baseline(base, c, spec)
        runs.append(Run(f"{spec.label_of(base)} [{rule}]", ctrl, g.to_vector(n).tolist(), rule=rule,
                        calibration={"frequency_scale": c, "nominal_rms": rms, "target_nominal_rms": target,
                                     "matched": ok}))
    return runs


def compare(sc: Scenario, robot: Robot, *, backend: str = "c", design_zeta: bool | None = None,
            controllers: tuple | None = None, rules: tuple = ("paper",),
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
    controllers : tuple of str or None
        Which registered controllers run with the scenario's gains (the ``paper`` rule); None: all.
    rules : tuple of str
        Tuning rules (:data:`mmgen.study.rules.RULES`); each adds its
        runs. Any rule besides ``paper`` adds NTSMC with zeta by eq. 21,
        against which it tunes; ``tuned`` runs every registered controller, a
        controller the tuned-gains file lacks with the scenario's (paper)
        gains, labelled :data:`UNTUNED`.
    tuned : dict or None
        Gains of the ``tuned`` rule (:func:`mmgen.study.tuned_file.load_tuned`).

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
    controllers = tuple(CONTROLLERS) if controllers is None else tuple(controllers)
    runs = paper_runs(sc, n, P.eq21, True if others else design_zeta, controllers) if "paper" in rules else \
        [designed_run(sc, n, P.eq21)]
    for rule in others:
        runs += _rule_runs(rule, sc, robot, P, backend, tuned)
    starts: dict = {}

    def result(done: list, interrupted: bool = False) -> Result:
        return Result(scenario=sc, runs=done, joint_names=robot.joint_names, joint_units=robot.joint_units,
                      uncertainty_factor=P.factor, eq21=P.eq21, reference_fk_error=P.ref.fk_error,
                      t_release=P.t_release, seconds=time.perf_counter() - t0, rules=tuple(rules),
                      interrupted=interrupted, start_indices=starts)

    for k, run in enumerate(runs):
        try:
            _execute(run, P, sc, robot)
        except KeyboardInterrupt as exc:
            # Keep what finished: the caller may write it (``exc.partial``, a Result marked interrupted).
            exc.partial = result(runs[:k], interrupted=True)
            raise
    if "tuned" in rules and tuned:
        try:
            starts.update(_start_indices(tuned, P, sc, robot, runs))
        except KeyboardInterrupt as exc:
            exc.partial = result(runs, interrupted=True)
            raise
    return result(runs)


def _start_indices(tuned: dict, P: Prepared, sc: Scenario, robot: Robot, done: list) -> dict:
    """The feasible starts' gains of a multi-start tuned file on the prepared run: controller -> list of indices.

    A start whose search ended infeasible (``start_feasible`` in the file) is left out: the tuning could not
    have kept it. A start with the gains of a tuned run in ``done`` (the best one) reuses that run's indices.
    """
    out = {}
    for ctrl, rows in tuned.get("starts", {}).items():
        out[ctrl] = []
        feasible = tuned.get("result", {}).get(ctrl, {}).get("start_feasible", [True] * len(rows))
        ran = {tuple(r.gains): r for r in done if r.rule == "tuned" and r.controller == ctrl}
        for k, g in enumerate(rows):
            if k < len(feasible) and not feasible[k]:
                continue
            same = ran.get(tuple(g.to_vector(robot.n).tolist()))
            if same is not None:
                out[ctrl].append(None if same.diverged else same.indices)
                continue
            run = Run(f"{controller_spec(ctrl).label} [tuned, start {k}]", ctrl, g.to_vector(robot.n).tolist(),
                      rule="tuned")
            _execute(run, P, sc, robot, layer=False)
            out[ctrl].append(None if run.diverged else run.indices)
    return out


