"""Tuning rules: how the controllers compared side by side get their gains.

A comparison is only as fair as its gains, so every table names the rule
that produced them:

``paper``
    The gains the paper prints (and NTSMC with zeta by eq. 21, when the
    scenario asks for it).
``equal-bandwidth``
    The baselines get the stiffness the designed NTSMC has inside its
    boundary layer, where ``zeta sat(s / phi)`` acts on e like a spring of
    ``zeta_i / phi_i``: CTC ``K2_i = zeta_i / phi_i`` and
    ``K1_i = 2 sqrt(K2_i)`` (critically damped); PID (scaled) its three
    closed-loop poles at ``-omega_i`` with ``omega_i = sqrt(zeta_i / phi_i)``:
    ``Kp = 3 omega^2``, ``Ki = omega^3``, ``Kd = 3 omega``.
    A scenario whose eq. 21 bound is 0 on a joint (no disturbance in its
    envelope, as ``nominal``) has no stiffness to match there and is refused.
``equal-nominal``
    The paper's calibration statement: each baseline's printed gains are
    scaled by one number ``c`` (its closed-loop frequencies by ``c``:
    CTC ``K1 c, K2 c^2``; PID ``Kp c^2, Ki c^3, Kd c``), found by root
    finding on compiled rollouts of the scenario's nominal version
    (f_dis = 0, limits kept), so that its nominal RMS of the task-space
    error norm matches that of NTSMC with zeta by eq. 21 within
    :data:`EQUAL_NOMINAL_RTOL`. The search tries :data:`GRID_POINTS`
    log-spaced scales in [:data:`C_MIN`, :data:`C_MAX`] and refines the
    first bracket by Brent's method; a baseline with no bracket gets the
    closest scale tried and is flagged "not reached".

``tuned``
    Every controller (NTSMC too) gets the gains :mod:`mmgen.study.tune`
    found for it: the same optimiser, budget, cost, constraints and start
    information, on conditions sampled from the scenario's envelope that
    exclude the scenario's own run. ``mmgen tune`` writes them to a file;
    the built-in ``paper`` scenario ships the file mmgen's own run wrote
    (:func:`builtin_tuned`). A file that tunes some controllers only
    (``mmgen tune --controller ctc``) leaves the others their paper gains
    under this rule, labelled ``[not tuned: paper gains]``.

The rules read every controller from the registry
(:mod:`mmgen.controllers.registry`): the proposed law (NTSMC) is the one
whose eq. 21 design they start from; a baseline's ``start`` gives its
equal-bandwidth gains (the formulas above are CTC's and PID's), its
``orders`` the frequency scaling of ``equal-nominal``. A registered
controller of one's own takes part in every rule it supplies these for.
"""

from __future__ import annotations

import dataclasses
import logging
from pathlib import Path

import numpy as np
from scipy.optimize import brentq

from ..controllers import per_joint
from ..controllers.registry import (
    ControllerSpec,
    Design,
    StartRuleError,
    baseline_specs,
    controller_specs,
    proposed_spec,
)
from ..errors import SpecError
from ..sim import SimulationDiverged

__all__ = ["RULES", "builtin_tuned", "TUNED_DIR", "equal_bandwidth_gains", "design_of", "start_of", "scaled_baseline",
           "nominal_version",
           "rms_norm", "EQUAL_NOMINAL_RTOL", "C_MIN", "C_MAX"]

log = logging.getLogger(__name__)

RULES = ("paper", "equal-bandwidth", "equal-nominal", "tuned")
#: Tuned gains shipped for the built-in scenarios (written by ``mmgen tune SCENARIO``).
TUNED_DIR = Path(__file__).with_name("tuned")
#: equal-nominal: relative tolerance of the matched nominal RMS.
EQUAL_NOMINAL_RTOL = 0.05
#: equal-nominal: the range of the frequency scale c searched, and the log-spaced points tried before root finding.
C_MIN, C_MAX = 0.05, 200.0
GRID_POINTS = 13


def builtin_tuned(scenario: str) -> Path | None:
    """The shipped tuned-gains file of a built-in scenario, or None.

    Parameters
    ----------
    scenario : str
        A built-in scenario's name.
    """
    from .scenario import BUILTIN_SCENARIOS
    path = TUNED_DIR / f"{scenario}.toml"
    return path if scenario in BUILTIN_SCENARIOS and path.is_file() else None


def rms_norm(indices: dict) -> float:
    """RMS of the task-space error norm, m: sqrt(RMS_x^2 + RMS_y^2 + RMS_z^2), continuous convention.

    Parameters
    ----------
    indices : dict
        :func:`mmgen.study.metrics.task_indices` of a run.
    """
    return float(np.sqrt(sum(indices[a]["continuous"]["RMS"] ** 2 for a in "xyz")))


def design_of(sc, n: int, eq21: dict, spec: ControllerSpec) -> Design:
    """The eq. 21 information a controller's start rule gets (the same for every controller).

    Parameters
    ----------
    sc : Scenario
    n : int
        Joints.
    eq21 : dict
        :func:`mmgen.study.conditions.eq21_analysis`'s first result (its ``zeta_designed``).
    spec : ControllerSpec
        The controller to start (its scenario gains go in ``paper``).

    Returns
    -------
    Design
    """
    from .scenario import scenario_gains
    prop = proposed_spec()
    layer = prop.layer[1]
    phi = per_joint(getattr(scenario_gains(sc, prop.name), layer), n, f"{prop.name}.{layer}")
    return Design(zeta=np.asarray(eq21["zeta_designed"], dtype=float), phi=phi,
                  paper=scenario_gains(sc, spec.name), n=n)


def start_of(spec: ControllerSpec, sc, n: int, eq21: dict, what: str = "the equal-bandwidth rule",
             joint_names=None):
    """A controller's gains by its start rule: a baseline's equal-bandwidth gains, the proposed law's design.

    Parameters
    ----------
    spec : ControllerSpec
    sc : Scenario
    n : int
        Joints.
    eq21 : dict
        :func:`mmgen.study.conditions.eq21_analysis`'s first result.
    what : str
        Who asks, for messages (``"the equal-bandwidth rule"``, ``"the tuner's start"``).
    joint_names : sequence of str or None
        For the message when a joint has no stiffness to match.

    Returns
    -------
    gains
        An instance of ``spec.gains``.

    Raises
    ------
    SpecError
        When the controller has no start rule, when its rule does not apply to the scenario's gains
        (naming the gain), or, for a baseline, when zeta by eq. 21 is 0 on a joint (a scenario whose
        envelope holds no disturbance, such as ``nominal``): the rule would give it no feedback there.
    """
    if spec.start is None:
        raise SpecError(sc.source, spec.name, f"{what} needs a start rule, and controller {spec.name!r} has none "
                                              "(ControllerSpec.start)")
    D = design_of(sc, n, eq21, spec)
    zero = np.flatnonzero(D.zeta <= 0)
    if spec.role == "baseline" and zero.size:
        names = [joint_names[i] if joint_names is not None else str(i) for i in zero]
        who = ", ".join(s.label for s in baseline_specs() if s.start is not None)
        raise SpecError(sc.source, "rules", f"{what} matches the stiffness zeta_i / phi_i of "
                                            f"{proposed_spec().label} with zeta by eq. 21, which is 0 on joint(s) "
                                            f"{', '.join(names)} (the scenario's envelope holds no disturbance "
                                            f"there), so the baselines ({who}) would get no feedback; use a "
                                            "scenario with a disturbance envelope, or another rule")
    try:
        return spec.start(D)
    except StartRuleError as exc:
        raise SpecError(sc.source, f"{spec.name}.{exc.field}", f"{exc} ({what})") from None


def equal_bandwidth_gains(sc, n: int, eq21: dict, joint_names=None) -> dict:
    """Every baseline's gains of the stiffness the designed proposed law has inside its boundary layer.

    Parameters
    ----------
    sc : Scenario
    n : int
        Joints.
    eq21 : dict
        :func:`mmgen.study.conditions.eq21_analysis`'s first result (``zeta_designed``, per joint).
    joint_names : sequence of str or None
        For the message when a joint has no stiffness to match.

    Returns
    -------
    dict
        Baseline name -> gains (each spec's start rule, :mod:`mmgen.controllers.registry`); a baseline
        without a start rule is left out (logged).

    Raises
    ------
    SpecError
        See :func:`start_of`.
    """
    out = {}
    for spec in baseline_specs():
        if spec.start is None:
            log.warning("equal-bandwidth: %s has no start rule (ControllerSpec.start); left out", spec.label)
            continue
        out[spec.name] = start_of(spec, sc, n, eq21, "the equal-bandwidth rule", joint_names)
    return out


def scaled_baseline(gains, c: float, spec: ControllerSpec | None = None):
    """A baseline's gains with its closed-loop frequencies scaled by ``c`` (see the module docstring).

    Each gain of the spec's ``orders`` is multiplied by ``c ** order``.

    Parameters
    ----------
    gains : gains dataclass instance
        Of a registered controller with ``orders``.
    c : float
        > 0.
    spec : ControllerSpec or None
        The controller (None: the registered one whose gain dataclass ``gains`` is an instance of).
    """
    if spec is None:
        spec = next((s for s in controller_specs() if type(gains) is s.gains), None)
    if spec is None or not spec.orders:
        raise TypeError(f"no frequency scaling for {gains!r} (its controller's spec has no orders)")

    def mul(v, f):
        a = np.asarray(v, dtype=float) * f
        return float(a) if a.ndim == 0 else tuple(a)

    return dataclasses.replace(gains, **{k: mul(getattr(gains, k), c ** o) for k, o in spec.orders.items()})


def nominal_version(sc):
    """The scenario with f_dis = 0 (exact model, no payload, force, friction or noise); path and limits kept.

    Parameters
    ----------
    sc : Scenario
    """
    return dataclasses.replace(sc, name=f"{sc.name}-nominal", uncertainty_mode="none", payload_mass=0.0,
                               payload_design_mass=0.0, disturbance_amplitude=0.0, friction=False,
                               noise_q_std=0.0, noise_qd_std=0.0, design_zeta=False)


def match_nominal(run_rms, target: float) -> tuple[float, float, bool]:
    """The frequency scale c whose nominal RMS matches ``target``.

    Parameters
    ----------
    run_rms : callable c -> float
        Nominal RMS of the error norm with gains scaled by c, m (inf when the run diverges).
    target : float
        m.

    Returns
    -------
    c : float
    rms : float
        The RMS reached, m.
    matched : bool
        Whether it is within :data:`EQUAL_NOMINAL_RTOL` of the target.
    """
    def f(logc):
        try:
            return float(np.log(run_rms(float(np.exp(logc)))) - np.log(target))
        except (SimulationDiverged, FloatingPointError):
            return np.inf

    grid = np.linspace(np.log(C_MIN), np.log(C_MAX), GRID_POINTS)
    vals = np.array([f(g) for g in grid])
    for k in range(len(grid) - 1):
        a, b = vals[k], vals[k + 1]
        if np.isfinite(a) and np.isfinite(b) and a * b <= 0:
            try:
                logc = brentq(f, grid[k], grid[k + 1], xtol=1e-3, rtol=1e-4)
            except (ValueError, RuntimeError):  # a run diverged inside the bracket
                continue
            rms = run_rms(float(np.exp(logc)))
            return float(np.exp(logc)), rms, abs(rms / target - 1) <= EQUAL_NOMINAL_RTOL
    finite = np.where(np.isfinite(vals), np.abs(vals), np.inf)
    k = int(np.argmin(finite))
    c = float(np.exp(grid[k]))
    rms = run_rms(c) if np.isfinite(finite[k]) else float("inf")
    log.warning("equal-nominal: none of %d frequency scales in [%g, %g] brackets the target RMS %.3g m; closest: "
                "c = %.3g gives %.3g m", GRID_POINTS, C_MIN, C_MAX, target, c, rms)
    return c, rms, bool(np.isfinite(rms) and abs(rms / target - 1) <= EQUAL_NOMINAL_RTOL)
