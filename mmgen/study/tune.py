"""Gain tuning on compiled rollouts: one optimiser, budget and cost for every controller.

:func:`tune` chooses a controller's gains by minimising a task-space cost
over a handful of conditions sampled from the scenario's uncertainty
envelope, subject to constraints that are the same for every controller:

cost
    ``itae``: sum over x, y, z of ``w_a int t |e_a| dt`` (m s^2), or ``rms``:
    ``sqrt(sum_a w_a RMS_a^2)`` (m), with ``e = ee_ref - ee``, taken over
    the tracking window ``t >= settle`` (default 0.5 s); the mean over the
    conditions, or the worst (``aggregate = "worst"``); both are reported
    whichever is optimised. Reported normalised by the start point's cost.
settling window
    The initial offset's transient dominates any index over the whole run
    (an audit of an earlier tuned file: 72-100 % of the integrated
    squared error), so a cost over the whole run tunes the first second. The cost
    and the chattering constraint therefore start at ``settle``; the
    transient is reported on its own (:func:`transient_terms`: its IAE, its
    peak ``|tau|/effort`` and how long it saturates). The peak-torque
    constraint covers the whole run by default (``torque_window = "run"``),
    so it is the initial offset that bounds the gains: with it from
    ``settle`` on (``"tracking"``) the tuner chose gains that command up to
    10x the effort limit for 245 ms at the start (CTC) and whose saturated
    start does not recover everywhere (the tuned PID's integrator winds up:
    12 m RMS on the held-out ``paper`` run, failures at 35 of the 150
    ``paper-ranges`` points, CTC at 15).
constraints (in every condition)
    peak ``|tau_i| <= effort_i`` of the commanded force over the run (or
    the window, above); chattering index (:func:`mmgen.study.metrics.chattering`, N, over the
    window) ``<= budget``, by default the chattering of NTSMC with zeta by
    eq. 21 on the same conditions and window (no tuned controller chatters
    more than the paper's design); no joint-limit contact over the whole
    run: ``lower_i <= q_i <= upper_i`` on every joint with limits. The
    force and position constraints use the limits the plant applies: a
    scenario that turns saturation or end stops off (``[limits]``) tunes
    without them.

Parameters
----------
    The logarithms of the per-joint gains, ``k1, k2`` (CTC), ``kp, ki, kd``
    (PID), ``beta, zeta, phi`` (NTSMC; ``p, q`` stay), each bounded to
    ``[g0 / span, g0 span]`` around its start ``g0``. Every controller
    starts from the same information, the eq. 21 design: NTSMC from zeta by
    eq. 21, CTC and PID from the equal-bandwidth rule
    (:mod:`mmgen.study.rules`).
conditions
    ``conditions`` conditions that cover the envelope (:func:`tuning_conditions`):
    two corners (the uniform factor ``1 - range`` with no payload and the
    highest ``w_d``, ``1 + range`` with the design payload and the lowest),
    then a Latin hypercube (seeded by ``seed``) over the payload
    ``[0, design_mass]`` kg and ``w_d`` over ``frequency_range`` with random
    per-link factors in ``[1 - range, 1 + range]``; every condition's
    initial offset has the scenario's magnitudes (its own signs, their
    mirror image, then seeded signs);
    measurement noise drawn from the seed too. The scenario's own run (its
    seed and point of the envelope) is not among them: ``mmgen compare``
    evaluates tuned gains on held-out conditions, unless the scenario has
    no envelope to sample (no uncertainty range, payload, disturbance or
    noise, as ``nominal``): then the conditions differ from its own run
    only in the offsets' signs, and :func:`tune` says so.
methods
    ``derivative-free``: scipy's COBYQA (bounds and nonlinear constraints,
    no derivatives), which applies to every law and is what the ``tuned``
    rule uses for every controller; ``gradient``: scipy's SLSQP with
    exact gradients of cost and constraints from one discrete adjoint of
    the compiled rollout per condition (:mod:`mmgen.sim.adjoint`; its cost
    does not grow with the number of gains), for laws that are
    differentiable (CTC, PID, SMC: their spec's ``smooth``); ``auto``: ``gradient`` where the law is differentiable,
    ``derivative-free`` for NTSMC, whose ``sig(edot)^(1/3)`` has an
    unbounded derivative at ``edot = 0``.
starts
    ``starts`` searches per controller (:func:`start_offsets`): the first
    from the eq. 21 start, the others from it with every free log-gain
    moved by a seeded normal offset (standard deviation
    :data:`START_SPREAD`); each has the full budget, the same bounds and
    the same normalisation; the best feasible one is kept, and the spread
    of the costs and of the near-best gains is reported
    (:func:`start_summary`), so that a result that depends on where the
    search began says so.
budget
    At most ``budget_per_gain`` (default 25) cost evaluations per free gain
    and search (NTSMC, PID and SMC 525 on the 7-joint robot, CTC 350), or
    ``budget`` for every controller when given; one evaluation is one
    rollout per condition, a gradient evaluation counts once and is timed
    apart. The search stops earlier when the optimiser's own test says it
    has converged (COBYQA: the trust region reached radius 1e-3 in log-gain;
    SLSQP: ``ftol``); the evaluations used and whether it converged are
    reported. The answer is the best feasible point evaluated (lowest cost
    with every constraint met to :data:`FEASIBILITY_TOL`), whatever the
    optimiser's last iterate.
"""

from __future__ import annotations

import dataclasses
import logging
import time
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.optimize import Bounds, NonlinearConstraint, minimize
from scipy.stats import qmc

from .._version import __version__
from ..controllers import RandomPerLink, Uniform
from ..controllers.registry import CONTROLLERS, by_controller, controller_spec, proposed_spec
from ..errors import MmgenError, SimulationDiverged
from ..fsutil import atomic_write
from ..model.toml_reader import read_source, toml_data
from ..robot import Robot
from ..sim import Rollout
from .cluster import SCHEDULER_TIMEOUT, SchedulerError, check_version, connect, fingerprint, worker_cached
from .conditions import DESIGNED, Condition, Prepared, condition, designed_gains, prepare
from .metrics import TRACKING_FROM, chattering
from .rules import start_of
from .scenario import Scenario
from .tuned_file import FREE, TUNED_FORMAT, check_tuned_fit, load_tuned, tuned_vectors

__all__ = ["TuneOptions", "Condition", "ControllerTuning", "TuneReport", "tune", "tune_controller",
           "tuning_conditions", "write_tuned", "load_tuned", "tuned_vectors", "check_tuned_fit", "check_tuned_target",
           "COSTS", "AGGREGATES", "METHODS", "FREE", "TUNED_FORMAT", "DIVERGED_COST", "FEASIBILITY_TOL",
           "start_offsets", "start_summary", "START_SPREAD", "NEAR_BEST"]

log = logging.getLogger(__name__)

COSTS = ("itae", "rms")
AGGREGATES = ("mean", "worst")
METHODS = ("derivative-free", "gradient", "auto")
#: Where the peak-torque constraint applies (:attr:`TuneOptions.torque_window`).
TORQUE_WINDOWS = ("run", "tracking")
#: Laws whose rollouts are differentiable in their gains almost everywhere with bounded derivatives (each
#: registered controller's ``smooth``).
SMOOTH = by_controller(lambda spec: spec.smooth)
#: Normalised cost given to a point where a rollout diverges (constraints then read -1).
DIVERGED_COST = 1e3
#: A constraint (each is dimensionless, >= 0 when met) counts as met down to -FEASIBILITY_TOL: SLSQP lands on
#: an active constraint to round-off, from either side.
FEASIBILITY_TOL = 1e-6
#: Each registered controller's gain dataclass.
GAIN_TYPES = by_controller(lambda spec: spec.gains)
CONSTRAINTS = ("torque", "chattering", "limits")


@dataclass(frozen=True)
class TuneOptions:
    """How :func:`tune` tunes (the module docstring gives the meaning of each).

    Attributes
    ----------
    cost : {"itae", "rms"}
    weights : tuple of 3 float
        Weights of the x, y, z errors.
    aggregate : {"mean", "worst"}
        Over the conditions.
    conditions : int
        Conditions sampled from the envelope, >= 1 (:func:`tuning_conditions`).
    budget : int or None
        Cost evaluations per search, >= 2; None: ``budget_per_gain`` times the controller's free gains.
    budget_per_gain : int
        Evaluations per free gain when ``budget`` is None, >= 2.
    settle : float
        s: the cost and the chattering constraint see the run from this time on; what comes before is the
        start-up transient, reported apart (>= 0, less than the run).
    torque_window : {"run", "tracking"}
        Where the peak-torque constraint applies: the whole run (default: on the tuning conditions no tuned
        controller saturates, not even in the transient) or from ``settle`` on (the transient may saturate).
    method : {"derivative-free", "gradient", "auto"}
    seed : int
        Seed of the conditions (>= 0).
    chattering_budget : float or None
        N; None: the chattering of NTSMC with zeta by eq. 21 on the conditions (the worst one).
    span : float
        Each gain stays within [g0 / span, g0 span], > 1.
    starts : int
        Searches per controller (1 to 64): the first from the eq. 21 start, the others from it perturbed
        (:func:`start_offsets`); the best is kept and the spread over all is reported.
    """

    cost: str = "itae"
    weights: tuple = (1.0, 1.0, 1.0)
    aggregate: str = "mean"
    conditions: int = 3
    budget: int | None = None
    budget_per_gain: int = 25
    settle: float = TRACKING_FROM
    torque_window: str = "run"
    method: str = "derivative-free"
    seed: int = 0
    chattering_budget: float | None = None
    span: float = 100.0
    starts: int = 1

    def check(self, sc: Scenario | None = None) -> None:
        """Raise ValueError naming the first option out of its range (with ``sc``: also for that scenario's run).

        Parameters
        ----------
        sc : Scenario or None
            The scenario to be tuned: ``settle`` must leave it a tracking window of two ticks or more.
        """
        rules = [
            ("cost", self.cost in COSTS, f"one of {', '.join(COSTS)}"),
            ("aggregate", self.aggregate in AGGREGATES, f"one of {', '.join(AGGREGATES)}"),
            ("method", self.method in METHODS, f"one of {', '.join(METHODS)}"),
            ("weights", len(self.weights) == 3 and all(np.isfinite(w) and w >= 0 for w in self.weights)
             and sum(self.weights) > 0, "three finite numbers >= 0, not all 0"),
            ("conditions", isinstance(self.conditions, int) and 1 <= self.conditions <= 64, "an integer in [1, 64]"),
            ("budget", self.budget is None or (isinstance(self.budget, int) and 2 <= self.budget <= 100_000),
             "None or an integer in [2, 100000]"),
            ("budget_per_gain", isinstance(self.budget_per_gain, int) and 2 <= self.budget_per_gain <= 10_000,
             "an integer in [2, 10000]"),
            ("settle", isinstance(self.settle, (int, float)) and np.isfinite(self.settle) and self.settle >= 0,
             "a number of seconds >= 0"),
            ("torque_window", self.torque_window in TORQUE_WINDOWS, f"one of {', '.join(TORQUE_WINDOWS)}"),
            ("seed", isinstance(self.seed, int) and self.seed >= 0, "an integer >= 0"),
            ("chattering_budget", self.chattering_budget is None or (np.isfinite(self.chattering_budget)
                                                                     and self.chattering_budget > 0), "> 0 (N)"),
            ("span", np.isfinite(self.span) and self.span > 1, "> 1"),
            ("starts", isinstance(self.starts, int) and 1 <= self.starts <= 64, "an integer in [1, 64]"),
        ]
        for name, ok, rule in rules:
            if not ok:
                raise ValueError(f"tune option {name} must be {rule}, got {getattr(self, name)!r}")
        if sc is not None and self.settle > (sc.steps - 2) * sc.dt:
            raise ValueError(f"tune option settle ({self.settle:g} s) leaves no tracking window in scenario "
                             f"{sc.name!r}'s {sc.duration:g} s run")

    def budget_for(self, gains: int) -> int:
        """Evaluations one search of a controller may spend.

        Parameters
        ----------
        gains : int
            Its free gains (entries of the gain vector the search moves).
        """
        return int(self.budget) if self.budget is not None else int(self.budget_per_gain) * int(gains)


def tuning_conditions(sc: Scenario, robot: Robot, P: Prepared, count: int, seed: int) -> list[Condition]:
    """``count`` conditions that cover the scenario's envelope (seeded), sharing P's reference.

    Where the scenario has an uncertainty range r (modes ``worst`` and ``random``) the first two are its
    corners: the uniform factor 1 - r with no payload and the highest ``w_d``, then 1 + r with the design
    payload and the lowest ``w_d`` (the lightest and the heaviest true plant). The others are a Latin
    hypercube (seeded) over the payload and ``w_d``, each with per-link factors drawn in [1 - r, 1 + r]
    (:class:`mmgen.controllers.RandomPerLink`), which no uniform factor reaches. Modes ``none`` and
    ``factor`` keep their one factor. Each condition starts at a corner of the box of initial offsets (each
    joint's offset has the scenario's magnitude): the scenario's own in the first, its mirror image in the
    second, seeded signs in the others.

    Parameters
    ----------
    sc : Scenario
    robot : Robot
    P : Prepared
        The scenario's prepared run (its reference and initial state are reused).
    count : int
        >= 1; with 1, the first corner only.
    seed : int

    Returns
    -------
    list of Condition
    """
    interior = max(count - 2, 0)
    u = qmc.LatinHypercube(d=2, seed=np.random.default_rng(seed)).random(interior) if interior else np.zeros((0, 2))
    r = sc.uncertainty_range
    lo_w, hi_w = sc.disturbance_frequency_range
    ranged = sc.uncertainty_mode in ("worst", "random")
    out = []
    for i in range(count):
        rng = np.random.default_rng([seed, i])
        # The first two offsets are the scenario's and its mirror image, the others seeded sign patterns.
        signs = (np.ones(robot.n) if i == 0 else -np.ones(robot.n) if i == 1
                 else np.random.default_rng([seed, i, 1]).choice([-1.0, 1.0], size=robot.n))
        if i < 2:
            mass, frac_w = (0.0, 1.0) if i == 0 else (sc.payload_design_mass, 0.0)
        else:
            mass, frac_w = float(u[i - 2, 0] * sc.payload_design_mass), float(u[i - 2, 1])
        if sc.uncertainty_mode == "none":
            factor = Uniform(1.0)
        elif sc.uncertainty_mode == "factor":
            factor = Uniform(sc.uncertainty_factor)
        elif i < 2:
            factor = Uniform(1 - r if i == 0 else 1 + r)
        else:
            factor = RandomPerLink(r)
        mass = mass if sc.payload_mass > 0 else 0.0
        w_d = float(lo_w + (hi_w - lo_w) * frac_w) if sc.disturbance_amplitude > 0 else sc.disturbance_frequency
        offset = signs * np.asarray(sc.initial_offset, float)
        desc = {"kind": ("corner" if i < 2 else "interior") if ranged else "sample", "factor": str(factor),
                "payload_mass": mass, "w_d": w_d, "initial_offset": offset.tolist(), "noise_seed": [seed, i]}
        out.append(condition(sc, robot, P.ref, factor, rng, rng, payload_mass=mass,
                             env=dataclasses.replace(P.env, disturbance_frequency=w_d), t_release=P.t_release,
                             description=desc, initial_offset=offset))
    return out


@dataclass
class Evaluation:
    """Cost and constraints at one point (``dcost``, ``dcons`` when gradients were asked; ``costs`` per condition)."""

    cost: float
    cons: np.ndarray
    dcost: np.ndarray | None = None
    dcons: np.ndarray | None = None
    diverged: bool = False
    costs: np.ndarray | None = None


def _trapz(y, t):
    """Trapezoidal integral over the first axis (y may carry trailing axes)."""
    dt = np.diff(t).reshape((-1,) + (1,) * (y.ndim - 1))
    return np.sum(0.5 * (y[1:] + y[:-1]) * dt, axis=0)


def _trapz_weights(t: np.ndarray) -> np.ndarray:
    """(N,) weights c with ``sum(c * y) = _trapz(y, t)``: d(integral)/d(y_k)."""
    dt = np.diff(t)
    c = np.zeros(len(t))
    c[:-1] += dt / 2
    c[1:] += dt / 2
    return c


def settle_index(t: np.ndarray, settle: float) -> int:
    """First tick at or after ``settle`` s (round-off below it counts): where the tuner's window begins."""
    k0 = int(np.searchsorted(t, settle - 1e-9 * max(1.0, abs(settle)), side="left"))
    if k0 > len(t) - 2:
        raise ValueError(f"tune option settle ({settle:g} s) leaves fewer than two ticks of the {t[-1]:.4g} s run")
    return k0


def _condition_terms(roll: Rollout, cond: Condition, opts: TuneOptions, budget: float, weights: bool = False):
    """Raw cost and the three constraints (>= 0 when met) of one rollout.

    The cost and the chattering are taken over the window ``t >= opts.settle`` (ticks ``k0`` on,
    :func:`settle_index`), the peak torque over the run or that window (``opts.torque_window``), the
    joint-limit margin over the whole run (an end stop is never allowed). With ``weights``, also their
    derivatives with respect to the run's logs, linearised at this run: a dict of
    :meth:`mmgen.sim.Simulator.adjoint` weights (``ee`` (N, 3, 4), ``tau`` (N, n, 4), ``x`` (N, 3n, 4);
    columns: cost, torque margin, chattering margin, limit margin), else None. A maximum or minimum (the
    peak torque, the closest approach to a limit) is differentiated at its argument, ``|.|`` by
    its sign: the gradient of the branch the run took.
    """
    t, w = cond.t, np.asarray(opts.weights, float)
    k0 = settle_index(t, opts.settle)
    tw = t[k0:]
    e = (cond.ee_ref - roll.ee)[k0:]
    tau = roll.tau[k0:]
    N, n = roll.tau.shape
    c = _trapz_weights(tw)
    W = {"ee": np.zeros((N, 3, 4)), "tau": np.zeros((N, n, 4)), "x": np.zeros((N, 3 * n, 4))} if weights else None
    if opts.cost == "itae":
        per = _trapz(tw[:, None] * np.abs(e), tw)
        cost = float(w @ per)
        if weights:
            W["ee"][k0:, :, 0] = -(c * tw)[:, None] * np.sign(e) * w
    else:
        T = tw[-1] - tw[0]
        sq = _trapz(e ** 2, tw) / T
        cost = float(np.sqrt(w @ sq))
        if weights:
            W["ee"][k0:, :, 0] = -c[:, None] * 2 * e * w / T / (2 * cost)
    cons = np.ones(3)
    eff = np.asarray(roll.effort, float)
    lim = np.isfinite(eff)
    if lim.any():
        kt = k0 if opts.torque_window == "tracking" else 0
        ratio = np.abs(roll.tau[kt:, lim]) / eff[lim]
        kk, jj = np.unravel_index(int(np.argmax(ratio)), ratio.shape)
        cons[0] = 1 - ratio[kk, jj]
        if weights:
            j = np.flatnonzero(lim)[jj]
            W["tau"][kt + kk, j, 1] = -np.sign(roll.tau[kt + kk, j]) / eff[j]
    dtau = np.diff(tau, axis=0)
    cons[1] = 1 - float(np.sum(np.abs(dtau))) / budget
    if weights:
        # d sum_k |tau_{k+1} - tau_k| / d tau_k = sign(tau_k - tau_{k-1}) - sign(tau_{k+1} - tau_k)
        sd = np.sign(dtau)
        W["tau"][k0 + 1:, :, 2] -= sd / budget
        W["tau"][k0:-1, :, 2] += sd / budget
    lower, upper = np.asarray(roll.lower, float), np.asarray(roll.upper, float)
    lim = np.isfinite(lower) & np.isfinite(upper)
    if lim.any():
        rng_ = (upper - lower)[lim]
        up = (upper[lim] - roll.q[:, lim]) / rng_
        dn = (roll.q[:, lim] - lower[lim]) / rng_
        m = np.minimum(up, dn)
        kk, jj = np.unravel_index(int(np.argmin(m)), m.shape)
        cons[2] = m[kk, jj]
        if weights:
            j = np.flatnonzero(lim)[jj]
            W["x"][kk, j, 3] = (-1.0 if up[kk, jj] <= dn[kk, jj] else 1.0) / rng_[jj]
    return cost, cons, W


def transient_terms(roll: Rollout, cond: Condition, opts: TuneOptions) -> dict:
    """The start-up transient of one rollout (``t < opts.settle``), which the tuner's cost leaves out.

    Returns
    -------
    dict
        ``iae`` (m s): the weighted IAE of the task-space error over the transient; ``peak_torque``: the
        largest ``|tau_i| / effort_i`` of the commanded force there (> 1: the actuators saturate; None without
        effort limits); ``saturated_seconds`` (s): how long some commanded force exceeds its limit there.
    """
    t, w = cond.t, np.asarray(opts.weights, float)
    k0 = settle_index(t, opts.settle)
    if k0 == 0:
        return {"iae": 0.0, "peak_torque": None, "saturated_seconds": 0.0}
    k1 = k0 + 1  # the integrals run to the window's first tick
    e = np.abs(cond.ee_ref - roll.ee)[:k1]
    eff = np.asarray(roll.effort, float)
    lim = np.isfinite(eff)
    peak = sat = None
    if lim.any():
        ratio = np.max(np.abs(roll.tau[:k0, lim]) / eff[lim], axis=1)
        peak, sat = float(np.max(ratio)), float(np.sum(ratio > 1 + FEASIBILITY_TOL) * (t[1] - t[0]))
    return {"iae": float(w @ _trapz(e, t[:k1])), "peak_torque": peak, "saturated_seconds": sat or 0.0}


class _BudgetExhausted(Exception):
    pass


def _rollout_kw(c: Condition, p_nom, gains) -> dict:
    """What :meth:`mmgen.sim.Simulator.run` takes for condition ``c`` besides the controller."""
    return dict(x0=c.x0, ref=c.R, noise=c.noise, payload=c.payload, p_true=c.p_true, p_nom=p_nom, gains=gains,
                env=c.env, limits=c.limits)


class Objective:
    """Cost and constraints of one controller's log-gains over the conditions.

    Parameters
    ----------
    robot : Robot
    sim : Simulator
    controller : str
        A registered controller's name.
    start : (ng,) array
        Start gain vector; the free entries are replaced by ``exp(theta)``.
    free : tuple of int
        Positions of the tuned gains in the vector.
    conditions : list of Condition
    options : TuneOptions
    chattering_budget : float
        N.
    """

    def __init__(self, robot, sim, controller, start, free, conditions, options, chattering_budget):
        self.robot, self.sim, self.controller = robot, sim, controller
        self.start, self.free = np.asarray(start, float), tuple(free)
        self.conditions, self.opts, self.budget = conditions, options, float(chattering_budget)
        self.scale: float | None = None  # the start's raw cost, set by the first evaluation
        self.max_evaluations = options.budget_for(len(self.free))
        self.evaluations = self.gradient_evaluations = 0
        self.rollout_seconds: list[float] = []
        self.gradient_seconds: list[float] = []
        self._cache: dict[bytes, Evaluation] = {}
        self.best: tuple | None = None  # (feasible, cost or -violation, theta)
        self.history: list[dict] = []

    def gains(self, theta) -> np.ndarray:
        """The full gain vector at log-gains ``theta``."""
        g = self.start.copy()
        g[list(self.free)] = np.exp(theta)
        return g

    def evaluate(self, theta, grad: bool = False) -> Evaluation:
        """Cost (normalised) and constraints at ``theta``; cached per point.

        Parameters
        ----------
        theta : (k,) array
            Log-gains.
        grad : bool
            Also the gradients (a discrete adjoint per condition, :meth:`mmgen.sim.Simulator.adjoint`).

        Returns
        -------
        Evaluation

        Raises
        ------
        _BudgetExhausted
            Once the budget of evaluations is spent.
        """
        theta = np.asarray(theta, float)
        key = theta.tobytes()
        hit = self._cache.get(key)
        if hit is not None and (not grad or hit.dcost is not None or hit.diverged):
            return hit
        if hit is None and self.evaluations >= self.max_evaluations:
            raise _BudgetExhausted
        g = self.gains(theta)
        costs, conss, dcosts, dconss = [], [], [], []
        t0 = time.perf_counter()
        diverged = False
        # The conditions in one batched call: SIMD lanes, each bitwise its own run (Simulator.run_batch).
        kws = [_rollout_kw(c, self.robot.params, g) for c in self.conditions]
        rolls = self.sim.run_batch(self.controller, [dict(kw, label=self.controller, keep_states=grad)
                                                     for kw in kws])
        for c, kw, roll in zip(self.conditions, kws, rolls):
            if isinstance(roll, SimulationDiverged):
                diverged = True
                break
            cost, cons, W = _condition_terms(roll, c, self.opts, self.budget, weights=grad)
            if grad:
                # One backward pass for all four: d/d log g = g d/dg, on the free gains.
                free = list(self.free)
                D = self.sim.adjoint(self.controller, W, xs=roll.states, **kw).gains[free] * g[free, None]
                dcosts.append(D[:, 0]), dconss.append(D[:, 1:].T)
            costs.append(cost), conss.append(cons)
        wall = time.perf_counter() - t0
        if hit is None:
            self.evaluations += 1
        (self.gradient_seconds if grad else self.rollout_seconds).append(wall)
        if grad:
            self.gradient_evaluations += 1
        k = len(self.free)
        if diverged:  # zero gradients, asked for or not: a later gradient request hits this entry
            ev = Evaluation(DIVERGED_COST, -np.ones(3), np.zeros(k), np.zeros((3, k)), diverged=True)
        else:
            i = int(np.argmax(costs)) if self.opts.aggregate == "worst" else None
            if self.scale is None:
                self.scale = float(costs[i]) if i is not None else float(np.mean(costs))
            costs_a = np.array(costs) / self.scale
            cost = float(costs_a[i]) if i is not None else float(np.mean(costs_a))
            C = np.array(conss)
            worst = np.argmin(C, axis=0)
            cons = C[worst, np.arange(3)]
            dcost = dcons = None
            if grad:
                D = np.array(dcosts) / self.scale
                dcost = D[i] if i is not None else D.mean(axis=0)
                dcons = np.array([dconss[worst[j]][j] for j in range(3)])
            ev = Evaluation(cost, cons, dcost, dcons, costs=costs_a)
        if not np.all(np.isfinite([ev.cost, *ev.cons])) or (grad and not (np.all(np.isfinite(ev.dcost))
                                                                            and np.all(np.isfinite(ev.dcons)))):
            log.warning("%s: non-finite cost, constraint or gradient at an evaluated point; treated as diverged",
                        self.controller)
            ev = Evaluation(DIVERGED_COST, -np.ones(3), np.zeros(k), np.zeros((3, k)), diverged=True)
        self._cache[key] = ev
        self._note(theta, ev)
        return ev

    def _note(self, theta, ev: Evaluation) -> None:
        feasible = bool(np.all(ev.cons >= -FEASIBILITY_TOL))
        score = (feasible, -ev.cost if feasible else float(np.min(ev.cons)))
        if self.best is None or score > self.best[:2]:
            self.best = (*score, theta.copy(), ev)


@dataclass
class ControllerTuning:
    """What :func:`tune_controller` found for one controller.

    Attributes
    ----------
    controller : str
    method : str
        The method that ran.
    gains : gains dataclass instance
        The best feasible point evaluated (or the least infeasible), of the controller's gain dataclass.
    start : gains dataclass instance
    cost, start_cost : float
        Normalised by the start's cost (the start is 1).
    start_cost_raw : float
        The start's cost in the cost's units (m s^2 for itae, m for rms).
    constraints : dict
        ``torque`` (1 - peak |tau|/effort), ``chattering`` (1 - chattering/budget),
        ``limits`` (smallest distance to a position limit over the range); each >= 0 when met.
    feasible : bool
    evaluations, gradient_evaluations, iterations : int
    budget : int
        The evaluations the search might spend (:meth:`TuneOptions.budget_for`).
    converged : bool
        The optimiser stopped by its own test (COBYQA's trust region shrank to its final radius; SLSQP's
        ``ftol``), not by the budget.
    wall_seconds : float
    rollout_seconds, gradient_seconds : float or None
        Mean wall time of one evaluation without and with gradients (all conditions), s.
    message : str
        The optimiser's own.
    history : list of dict
        One entry per iteration: evaluation count, cost, worst constraint.
    condition_costs : list of float
        The tuned gains' cost in each condition, normalised like ``cost``: their mean and their largest (the
        worst case) are reported whichever the tuning aggregated.
    transient : dict
        The start-up transient the cost leaves out (:func:`transient_terms`) at the tuned gains, over the
        conditions: ``iae`` (m s, mean), ``peak_torque`` (largest ``|tau|/effort``; None without limits),
        ``saturated_seconds`` (s, longest).
    starts : dict or None
        For the best start of a multi-start tuning, :func:`start_summary` over all its starts; else None.
    """

    controller: str
    method: str
    gains: object
    start: object
    cost: float
    start_cost: float
    start_cost_raw: float
    constraints: dict
    feasible: bool
    evaluations: int
    gradient_evaluations: int
    iterations: int
    wall_seconds: float
    rollout_seconds: float | None
    gradient_seconds: float | None
    message: str
    history: list = field(default_factory=list)
    budget: int = 0
    converged: bool = False
    condition_costs: list = field(default_factory=list)
    transient: dict = field(default_factory=dict)
    starts: dict | None = None


#: Perturbation of the starts of a multi-start tuning after the first: each free log-gain of the eq. 21 start
#: plus a normal variable of this standard deviation (a factor 1.65 at one sigma), clipped to half the span.
START_SPREAD = 0.5
#: Starts whose cost is within this fraction of the best one's count as "as good" when the spread of the
#: gains is reported.
NEAR_BEST = 0.02


def start_offsets(controller: str, k: int, starts: int, seed: int, span: float) -> list[np.ndarray]:
    """The offsets of the log-gains from the eq. 21 start at which the searches of a multi-start tuning begin.

    Parameters
    ----------
    controller : str
        Seeds its own stream (a CRC of the name), so one controller's starts do not move with the others.
    k : int
        Free gains.
    starts : int
    seed : int
        The tuning's seed.
    span : float
        The tuning's span (the offsets stay within half of it, in log).

    Returns
    -------
    list of (k,) arrays
        ``starts`` offsets, the first zero (the start itself).
    """
    import zlib
    rng = np.random.default_rng([seed, 20261217, zlib.crc32(controller.encode())])
    half = 0.5 * np.log(span)
    return [np.zeros(k)] + [np.clip(rng.normal(0.0, START_SPREAD, k), -half, half) for _ in range(starts - 1)]


def start_summary(runs: list) -> dict:
    """Best, median and worst cost over the starts of one controller, and how far apart the best gains are.

    Parameters
    ----------
    runs : list of ControllerTuning
        One per start, in order.

    Returns
    -------
    dict
        ``best_start`` (index), ``costs`` (every start's, normalised by the eq. 21 start's cost),
        ``feasible`` (per start), ``best``, ``median``, ``worst`` (over the feasible starts; None if none is),
        ``near_best`` (starts within :data:`NEAR_BEST` of the best cost), ``gain_spread`` (the largest ratio
        between a gain of such a start and the best start's, >= 1) and ``gains`` (every start's tuned gains,
        ``{name: list}`` per start, so that a report can say which results hold whichever start won).
    """
    costs = [float(r.cost) for r in runs]
    feas = [bool(r.feasible) for r in runs]
    order = sorted(range(len(runs)), key=lambda i: (not feas[i], costs[i]))
    b = order[0]
    ok = [c for c, f in zip(costs, feas) if f]
    near = [i for i in range(len(runs)) if feas[i] and costs[i] <= costs[b] * (1 + NEAR_BEST)] if feas[b] else [b]
    gb = runs[b].gains
    free = FREE[runs[b].controller]

    def logs(g):
        return np.concatenate([np.log(np.atleast_1d(np.asarray(getattr(g, k), float))) for k in free])

    spread = max(float(np.max(np.abs(logs(runs[i].gains) - logs(gb)))) for i in near)
    return {"best_start": b, "costs": costs, "feasible": feas, "best": min(ok) if ok else None,
            "median": float(np.median(ok)) if ok else None, "worst": max(ok) if ok else None,
            "near_best": near, "gain_spread": float(np.exp(spread)),
            "gains": [{k: np.atleast_1d(np.asarray(getattr(r.gains, k), float)).tolist() for k in free} for r in runs]}


def near_text(summary: dict) -> str:
    """How many other starts came within :data:`NEAR_BEST` of the best, and how far apart their gains are."""
    others = len(summary["near_best"]) - 1
    if others <= 0:
        return f"no other start within {100 * NEAR_BEST:g} % of the best"
    return (f"{others} other start{'s' if others > 1 else ''} within {100 * NEAR_BEST:g} % of the best, gains up "
            f"to {summary['gain_spread']:.3g}x apart")


#: What a forked worker of :func:`_run_jobs` reads (set by the parent before the fork).
_JOBS: dict = {}


def _one_job(job: tuple) -> "ControllerTuning":
    c = _JOBS
    ctrl, k, offset = job
    return tune_controller(c["robot"], c["sim"], ctrl, c["starts"][ctrl], c["conditions"], c["options"], c["budget"],
                           c["progress"] if k == 0 else None, offset=offset)


def _worker_tuning(robot_spec, sim_args: tuple, backend: str, job: tuple, start, conds, options, budget,
                   version: str = __version__) -> "ControllerTuning":
    """One search on a Dask worker: the robot, its simulator and each controller's rollouts built once per process.

    ``sim_args`` is (dt, substeps, steps) of the scenario and the client's math (``vector_math``, which the
    worker computes with, whatever its own environment says); ``version`` the client's mmgen version (a worker
    running another refuses the work, as a sweep's do).
    """
    check_version(version, "tuning")
    ctrl, k, offset = job
    if ctrl not in CONTROLLERS:
        raise RuntimeError(f"controller {ctrl!r} is not registered on this worker: start the worker with "
                           "`dask worker --preload MODULE`, MODULE being the one that registers it")

    def build():
        robot = Robot(robot_spec)
        dt, substeps, steps, vector_math = sim_args
        return robot, robot.simulator(dt=dt, substeps=substeps, steps=steps, backend=backend,
                                      vector_math=vector_math)

    key = ("tune", fingerprint(robot_spec), tuple(sim_args), backend)
    robot, sim = worker_cached(key, build)
    worker_cached((*key, ctrl), lambda: sim.load(ctrl, lanes=True))  # compiled or loaded once, under the cache's lock
    return tune_controller(robot, sim, ctrl, start, conds, options, budget, None, offset=offset)


def _registered_names() -> list:
    """The controllers registered in this process (what a Dask worker is asked before any search)."""
    return list(CONTROLLERS)


def _check_workers(client, controllers) -> None:
    """SchedulerError unless every worker of ``client`` has ``controllers`` registered (asked before any work)."""
    answers = client.run(_registered_names)
    if not answers:
        log.warning("the Dask cluster at %s has no workers yet: the searches wait for them",
                    client.scheduler.address)
    for addr, names in answers.items():
        missing = [c for c in controllers if c not in names]
        if missing:
            raise SchedulerError(f"--scheduler {client.scheduler.address}: the Dask worker at {addr} has no "
                                 f"controller {', '.join(missing)} registered: start the workers with `dask worker "
                                 "--preload MODULE`, MODULE being the one that registers it")


def _run_jobs(robot, sim, jobs: list, starts: dict, conds, options, budget, workers, progress, finish,
              evaluations: dict, client=None, remote: tuple | None = None) -> None:
    """Every search of ``jobs``, on ``workers`` forked processes where the platform forks (else in order).

    ``jobs`` holds (controller, start index, offset); ``finish(controller, runs)`` is called once all of a
    controller's searches are in; ``evaluations`` gives each controller's budget (for the log). With a Dask
    ``client`` the searches go to its workers instead (``remote``: the robot's spec, the simulator's
    (dt, substeps, steps, vector_math) and the backend, from which a worker builds its own).
    """
    import multiprocessing
    count = Counter(ctrl for ctrl, _, _ in jobs)
    got: dict = {c: [None] * n for c, n in count.items()}

    def done(job, r) -> None:
        ctrl, k, _ = job
        got[ctrl][k] = r
        # One line per finished search (the CLI shows INFO messages).
        log.info("%s: %s done: tuned/start %.4g%s, %d evaluations, %.0f s", ctrl,
                 f"start {k + 1} of {count[ctrl]}" if count[ctrl] > 1 else "search", r.cost,
                 "" if r.feasible else " (infeasible)", r.evaluations, r.wall_seconds)
        if all(x is not None for x in got[ctrl]):
            finish(ctrl, got[ctrl])

    if client is not None:
        from distributed import as_completed
        robot_spec, sim_args, backend = remote
        log.info("tuning %s: %d searches on the Dask cluster at %s (%s, budgets %s evaluations x %d conditions "
                 "per search)", ", ".join(count), len(jobs), client.scheduler.address, options.method,
                 ", ".join(f"{c} {evaluations[c]}" for c in count), len(conds))
        futures = {client.submit(_worker_tuning, robot_spec, sim_args, backend, job, starts[job[0]], conds,
                                 options, budget, __version__, pure=False): job for job in jobs}
        try:
            for fut in as_completed(list(futures)):
                done(futures[fut], fut.result())
        except BaseException:
            # Interrupted or a search failed: the queued searches are not wanted (one already running finishes
            # on its worker, Dask does not stop a running task). A failure to cancel must not replace the
            # interrupt, which carries the partial result.
            try:
                client.cancel(list(futures))
            except Exception as exc:  # the scheduler gone, say
                log.warning("could not cancel the queued searches on the Dask cluster: %s", exc)
            raise
        return
    workers = max(1, min(int(workers or 1), len(jobs)))
    if workers > 1 and "fork" not in multiprocessing.get_all_start_methods():
        log.warning("this platform cannot fork: the %d searches run one after another", len(jobs))
        workers = 1
    if workers == 1:
        for job in jobs:
            ctrl, k, offset = job
            if k == 0:
                log.info("tuning %s (%s, budget %d evaluations x %d conditions)", ctrl, options.method,
                         evaluations[ctrl], len(conds))
            done(job, tune_controller(robot, sim, ctrl, starts[ctrl], conds, options, budget,
                                      progress if k == 0 else None, offset=offset))
        return
    for ctrl in count:
        sim.load(ctrl, lanes=True)  # compiled (or loaded from the cache) before the fork, not once per worker
    log.info("tuning %s on %d processes (%s, budgets %s evaluations x %d conditions per search)",
             ", ".join(count), workers, options.method,
             ", ".join(f"{c} {evaluations[c]}" for c in count), len(conds))
    _JOBS.update(robot=robot, sim=sim, starts=starts, conditions=conds, options=options, budget=budget,
                 progress=progress)
    from concurrent.futures import ProcessPoolExecutor, as_completed
    ex = ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("fork"))
    try:
        futures = {ex.submit(_one_job, job): job for job in jobs}
        for fut in as_completed(futures):
            done(futures[fut], fut.result())
    except BaseException:
        # Interrupted (SIGTERM reaches this process only; the CLI's workers ignore SIGINT and SIGTERM, leaving
        # the decision to this process) or a search failed: stop the searches still running now rather than
        # after they finish (a search holds no file). The executor keeps its processes in a private mapping.
        for proc in list(getattr(ex, "_processes", {}).values()):
            proc.kill()
        # Wait for the executor's manager thread (the killed processes end it at once): left running, it is
        # woken at interpreter exit through a pipe already closed, and Python prints that traceback.
        ex.shutdown(wait=True, cancel_futures=True)
        raise
    else:
        ex.shutdown()
    finally:
        _JOBS.clear()


def _gains_object(controller: str, base, vector: np.ndarray, n: int):
    """The gains dataclass of ``vector``, keeping the base's non-tuned fields (p, q, form)."""
    parts = GAIN_TYPES[controller].unpack(vector, n)
    kw = {name: tuple(float(v) for v in np.asarray(getattr(parts, name))) for name in FREE[controller]}
    return dataclasses.replace(base, **kw)


def _free_positions(controller: str, start, n: int) -> tuple:
    """Positions of the tuned gains in the controller's gain vector (``start`` gives its length)."""
    names = GAIN_TYPES[controller].unpack(np.arange(len(start.to_vector(n))), n)
    return tuple(int(i) for name in FREE[controller] for i in np.asarray(getattr(names, name)).ravel())


def tune_controller(robot: Robot, sim, controller: str, start, conditions: list[Condition], options: TuneOptions,
                    chattering_budget: float, progress=None, *, offset=None) -> ControllerTuning:
    """Tune one controller's gains (see the module docstring).

    Parameters
    ----------
    robot : Robot
    sim : Simulator
        Built for the conditions' tick count.
    controller : str
        A registered controller's name.
    start : gains dataclass instance
        Of the controller's gain dataclass.
    conditions : list of Condition
    options : TuneOptions
    chattering_budget : float
        N.
    progress : callable or None
        Called with one dict per iteration (controller, iteration, evaluations, cost, violation, gains).
    offset : (k,) array or None
        Where the search begins, as an offset of the free log-gains from ``start`` (a multi-start tuning's,
        :func:`start_offsets`); None: at ``start``. The bounds and the cost's normalisation stay those of
        ``start``.

    Returns
    -------
    ControllerTuning

    Raises
    ------
    SimulationDiverged
        If the start point diverges in a condition.
    """
    options.check()
    n = robot.n
    method = options.method
    if method == "auto":
        method = "gradient" if SMOOTH[controller] else "derivative-free"
    elif method == "gradient" and not SMOOTH[controller]:
        log.warning("%s: its law is not differentiable everywhere (sig(edot)^(1/3), sat); gradients may be "
                    "unbounded near edot = 0", controller)
    v0 = start.to_vector(n)
    free = _free_positions(controller, start, n)
    obj = Objective(robot, sim, controller, v0, free, conditions, options, chattering_budget)
    theta0 = np.log(v0[list(free)])
    t0 = time.perf_counter()
    first = obj.evaluate(theta0)  # sets the scale: every cost reported is relative to the start's
    if first.diverged:
        raise SimulationDiverged(f"{controller}: the start gains diverge in a tuning condition")
    start_raw = obj.scale
    span = np.log(options.span)
    bounds = Bounds(theta0 - span, theta0 + span)
    theta_init = theta0 if offset is None else np.clip(theta0 + np.asarray(offset, float), bounds.lb, bounds.ub)
    iters = [0]

    def report(theta):
        iters[0] += 1
        ev = obj.evaluate(theta)
        entry = {"controller": controller, "iteration": iters[0], "evaluations": obj.evaluations, "cost": ev.cost,
                 "violation": float(max(0.0, -np.min(ev.cons))), "gains": obj.gains(theta)[list(free)].tolist()}
        obj.history.append({k: entry[k] for k in ("iteration", "evaluations", "cost", "violation")})
        log.debug("%s iteration %d: %d evaluations, cost %.4g, violation %.3g", controller, iters[0],
                 obj.evaluations, ev.cost, entry["violation"])
        if progress is not None:
            progress(entry)

    message, converged = "", False
    try:
        if method == "derivative-free":
            res = minimize(lambda th: obj.evaluate(th).cost, theta_init, method="COBYQA", bounds=bounds,
                           constraints=NonlinearConstraint(lambda th: obj.evaluate(th).cons, 0.0, np.inf),
                           callback=lambda intermediate_result: report(intermediate_result.x),
                           options={"maxfev": obj.max_evaluations, "initial_tr_radius": 0.5,
                                    "final_tr_radius": 1e-3})
        else:
            # Trial points of SLSQP's line search need no gradient; an accepted point's gradient reruns its
            # plain rollouts too (a tenth of the sensitivity rollouts' time).
            res = minimize(lambda th: obj.evaluate(th).cost, theta_init, method="SLSQP",
                           jac=lambda th: obj.evaluate(th, grad=True).dcost, bounds=bounds,
                           constraints=[{"type": "ineq", "fun": lambda th: obj.evaluate(th).cons,
                                         "jac": lambda th: obj.evaluate(th, grad=True).dcons}],
                           callback=report, options={"maxiter": obj.max_evaluations, "ftol": 1e-6})
        message, converged = str(res.message), bool(res.success)
    except _BudgetExhausted:
        message = f"budget of {obj.max_evaluations} evaluations spent"
    feasible, _, theta, ev = obj.best
    best = obj.gains(theta)
    transient = _transient_at(obj, best)
    return ControllerTuning(
        controller=controller, method=method, gains=_gains_object(controller, start, best, n), start=start,
        cost=ev.cost, start_cost=1.0, start_cost_raw=start_raw,
        constraints=dict(zip(CONSTRAINTS, (float(c) for c in ev.cons))), feasible=bool(feasible),
        evaluations=obj.evaluations, gradient_evaluations=obj.gradient_evaluations, iterations=iters[0],
        wall_seconds=time.perf_counter() - t0,
        rollout_seconds=float(np.mean(obj.rollout_seconds)) if obj.rollout_seconds else None,
        gradient_seconds=float(np.mean(obj.gradient_seconds)) if obj.gradient_seconds else None,
        message=message, history=obj.history, budget=obj.max_evaluations, converged=converged,
        condition_costs=[] if ev.costs is None else [float(c) for c in ev.costs], transient=transient)


def _transient_at(obj: Objective, gains: np.ndarray) -> dict:
    """:func:`transient_terms` of ``gains`` over the objective's conditions (one rollout each, not counted)."""
    terms = []
    for c in obj.conditions:
        try:
            roll = obj.sim.run(obj.controller, label=obj.controller, **_rollout_kw(c, obj.robot.params, gains))
        except SimulationDiverged:
            return {"iae": None, "peak_torque": None, "saturated_seconds": None}
        terms.append(transient_terms(roll, c, obj.opts))
    peaks = [x["peak_torque"] for x in terms if x["peak_torque"] is not None]
    return {"iae": float(np.mean([x["iae"] for x in terms])), "peak_torque": max(peaks) if peaks else None,
            "saturated_seconds": float(max(x["saturated_seconds"] for x in terms))}


@dataclass
class TuneReport:
    """Everything :func:`tune` found.

    Attributes
    ----------
    scenario : Scenario
    options : TuneOptions
    chattering_budget : float
        N, the budget applied.
    conditions : list of dict
        Descriptions of the conditions.
    results : dict
        controller -> ControllerTuning.
    seconds : float
    """

    scenario: Scenario
    options: TuneOptions
    chattering_budget: float
    conditions: list
    results: dict
    seconds: float


def start_gains(sc: Scenario, robot: Robot, P: Prepared, controllers=None) -> dict:
    """The start of every controller: its spec's start rule from the eq. 21 information.

    NTSMC starts from zeta by eq. 21, CTC and PID from the equal-bandwidth rule (:mod:`mmgen.study.rules`).

    Parameters
    ----------
    sc : Scenario
    robot : Robot
    P : Prepared
    controllers : collection of str or None
        Which (None: every registered controller).

    Returns
    -------
    dict
        controller -> gains.

    Raises
    ------
    SpecError
        If a start rule does not apply (PID not in the ``scaled`` form: the rule sets acceleration gains),
        or a controller has none.
    """
    names = tuple(CONTROLLERS) if controllers is None else tuple(controllers)
    return {c: start_of(controller_spec(c), sc, robot.n, P.eq21, "the tuner's start", robot.joint_names)
            for c in names}


def tune(sc: Scenario, robot: Robot, *, controllers: tuple | None = None,
         options: TuneOptions = TuneOptions(), backend: str = "c", progress=None,
         workers: int | None = None, scheduler: str | None = None) -> TuneReport:
    """Tune the controllers of a scenario, each by the same cost, constraints, budget and method.

    Parameters
    ----------
    sc : Scenario
    robot : Robot
        The robot the scenario names.
    controllers : tuple of str or None
        Registered controllers (None: all that have a start rule).
    options : TuneOptions
    backend : {"c", "casadi"}
    progress : callable or None
        See :func:`tune_controller`; called for the first start of each controller. With ``workers`` > 1 it
        runs in the forked worker processes: what it prints shows, what it stores stays there.
    workers : int or None
        Local processes for the searches (every controller's, and each start of a multi-start tuning); None or
        1: one after another in this process. The result does not depend on it.
    scheduler : str or None
        A Dask scheduler address (``tcp://host:8786``): the searches go to its workers instead of local
        processes (each worker process builds the robot once and loads a controller's compiled rollouts
        at its first search; the start-up, the conditions and the chattering budget stay here), and
        ``workers`` is not used. It is connected before any work, each step within
        :data:`mmgen.study.cluster.SCHEDULER_TIMEOUT` s; every worker must have the tuned controllers
        registered (a plug-in through ``dask worker --preload MODULE``). Workers of the same machine type
        and mmgen version give the same file as local processes; ``progress`` is not called for remote
        searches. On an interrupt the queued searches are cancelled; one already running finishes on its
        worker.

    Returns
    -------
    TuneReport
        With ``options.starts`` > 1 each controller's result is its best start's, carrying
        :func:`start_summary` in ``starts``.

    Raises
    ------
    SchedulerError
        No Dask scheduler answers at ``scheduler``, or a worker there lacks a controller to be tuned.
    """
    options.check(sc)
    t0 = time.perf_counter()
    # The scheduler first: an address with nothing behind it fails in seconds, before the start-up work.
    client = connect(scheduler) if scheduler else None
    try:
        return _tune(sc, robot, controllers, options, backend, progress, workers, client, t0)
    finally:
        if client is not None:
            try:
                client.close(timeout=SCHEDULER_TIMEOUT)
            except Exception as exc:  # closing must not hide the result or the interrupt
                log.warning("closing the Dask client failed: %s", exc)


def _tune(sc, robot, controllers, options, backend, progress, workers, client, t0) -> TuneReport:
    # None: every registered controller the tuner can start (a spec without a start rule is tuned only by name).
    controllers = tuple(c for c in CONTROLLERS if controller_spec(c).start is not None) if controllers is None \
        else tuple(controllers)
    unknown = [c for c in controllers if c not in FREE]
    if unknown:
        raise ValueError(f"unknown controller(s) {unknown}; expected some of {', '.join(FREE)}")
    if client is not None:
        _check_workers(client, controllers)
    P = prepare(sc, robot, backend)
    starts = start_gains(sc, robot, P, controllers)
    conds = tuning_conditions(sc, robot, P, options.conditions, options.seed)
    k0 = settle_index(conds[0].t, options.settle)
    if sc.uncertainty_mode in ("none", "factor") and sc.payload_mass == 0 and sc.disturbance_amplitude == 0 \
            and sc.noise_q_std == 0 and sc.noise_qd_std == 0:
        log.warning("scenario %r has no envelope to sample: the tuning conditions differ from its own run only in "
                    "the signs of the initial offset, so `mmgen compare` will hardly evaluate the tuned gains on "
                    "held-out conditions", sc.name)
    budget = options.chattering_budget
    if budget is None:
        designed = designed_gains(sc, P.eq21).to_vector(robot.n)
        chats = []
        for c in conds:
            roll = P.sim.run(proposed_spec().name, label=DESIGNED, **_rollout_kw(c, robot.params, designed))
            chats.append(chattering(roll.tau[k0:]))
        budget = float(max(chats))
        log.info("chattering budget: %.4g N (%s on the tuning conditions from t = %g s, the worst)", budget,
                 DESIGNED, options.settle)
    results = {}

    def finish(ctrl: str, runs: list) -> None:
        if len(runs) == 1:
            results[ctrl] = runs[0]
            return
        summary = start_summary(runs)
        best = runs[summary["best_start"]]
        best.starts = summary
        fmt = {k: "-" if summary[k] is None else f"{summary[k]:.4g}" for k in ("best", "median", "worst")}
        log.info("%s: %d starts, tuned/start best %s (start %d), median %s, worst %s; %s", ctrl, options.starts,
                 fmt["best"], summary["best_start"], fmt["median"], fmt["worst"], near_text(summary))
        results[ctrl] = best

    size = {c: len(_free_positions(c, starts[c], robot.n)) for c in controllers}
    jobs = [(ctrl, k, o) for ctrl in controllers
            for k, o in enumerate([None] if options.starts == 1 else
                                  start_offsets(ctrl, size[ctrl], options.starts, options.seed, options.span))]
    # The searches with the largest budgets first, so that the pool does not end on one long search (a stable
    # sort: the result does not depend on the order, only the wall time does).
    jobs.sort(key=lambda j: -options.budget_for(size[j[0]]))
    try:
        _run_jobs(robot, P.sim, jobs, starts, conds, options, budget, workers, progress, finish,
                  {c: options.budget_for(k) for c, k in size.items()}, client,
                  (robot.spec, (sc.dt, sc.substeps, sc.steps, P.sim.vector_math), backend))
    except KeyboardInterrupt as exc:
        # The controllers tuned before the signal are a partial tuned file's worth (compare runs the others
        # with their paper gains): the caller may write them (``exc.partial``).
        done = {c: results[c] for c in controllers if c in results}
        exc.partial = TuneReport(sc, options, budget, [c.description for c in conds], done,
                                 time.perf_counter() - t0) if done else None
        raise
    # In the order asked for, whichever finished first.
    results = {c: results[c] for c in controllers}
    return TuneReport(sc, options, budget, [c.description for c in conds], results, time.perf_counter() - t0)


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if not np.isfinite(v):
            raise ValueError(f"cannot write the non-finite number {v} to TOML")
        return repr(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise TypeError(f"no TOML form for {v!r}")


def tuned_text(report: TuneReport) -> str:
    """The tuned-gains file of a report: a scenario-style table per controller (``[ntsmc]`` ...) plus ``[tune]``.

    Parameters
    ----------
    report : TuneReport
    """
    o = report.options
    lines = [f"# Gains tuned by `mmgen tune` (mmgen {__version__}) for scenario {report.scenario.name!r}.",
             f"# The {', '.join(f'[{c}]' for c in report.results)} tables are those of a scenario file; "
             "`mmgen compare --tuned FILE` reads",
             "# them for the `tuned` rule. [tune] records how they were found and [result.*] what the gains do on",
             "# the conditions of its seed; single rollouts reproduce those records to round-off on any CPU. Rerunning",
             "# the search with the same options gives the same gains on the same machine; on another CPU or BLAS",
             "# kernel it may end elsewhere on a flat cost (round-off is amplified over hundreds of evaluations).", "",
             f"format = {_toml_value(TUNED_FORMAT)}", f"scenario = {_toml_value(report.scenario.name)}", "",
             "[tune]",
             f"cost = {_toml_value(o.cost)}", f"weights = {_toml_value([float(w) for w in o.weights])}",
             f"aggregate = {_toml_value(o.aggregate)}", f"conditions = {o.conditions}",
             *([] if o.budget is None else [f"budget = {o.budget}"]), f"budget_per_gain = {o.budget_per_gain}",
             f"settle = {_toml_value(float(o.settle))}", f"torque_window = {_toml_value(o.torque_window)}",
             f"method = {_toml_value(o.method)}", f"seed = {o.seed}",
             f"chattering_budget = {_toml_value(float(report.chattering_budget))}",
             f"span = {_toml_value(float(o.span))}", f"starts = {o.starts}", ""]
    for ctrl, r in report.results.items():
        lines.append(f"[{ctrl}]")
        for name in FREE[ctrl]:
            v = getattr(r.gains, name)
            lines.append(f"{name} = {_toml_value(float(v) if np.ndim(v) == 0 else [float(x) for x in v])}")
        # The fixed settings a start keeps (NTSMC's p and q, PID's form): the file is then complete.
        for f in dataclasses.fields(r.gains):
            v = getattr(r.gains, f.name)
            if f.name not in FREE[ctrl] and isinstance(v, (int, str)):
                lines.append(f"{f.name} = {_toml_value(v)}")
        lines.append("")
        lines.append(f"[result.{ctrl}]")
        lines += [f"method = {_toml_value(r.method)}", f"cost = {_toml_value(float(r.cost))}",
                  f"start_cost = {_toml_value(float(r.start_cost_raw))}", f"feasible = {_toml_value(r.feasible)}",
                  f"evaluations = {r.evaluations}", f"budget = {r.budget}",
                  f"converged = {_toml_value(r.converged)}", f"iterations = {r.iterations}",
                  f"torque_margin = {_toml_value(r.constraints['torque'])}",
                  f"chattering_margin = {_toml_value(r.constraints['chattering'])}",
                  f"limit_margin = {_toml_value(r.constraints['limits'])}"]
        if r.condition_costs:
            lines += [f"condition_costs = {_toml_value(r.condition_costs)}",
                      f"cost_mean = {_toml_value(float(np.mean(r.condition_costs)))}",
                      f"cost_worst = {_toml_value(float(np.max(r.condition_costs)))}"]
        # The transient the cost leaves out (TOML has no null: a missing key is "no such number").
        lines += [f"transient_{k} = {_toml_value(float(v))}" for k, v in r.transient.items() if v is not None]
        if r.starts:
            st = r.starts
            lines += [f"best_start = {st['best_start']}", f"start_costs = {_toml_value(st['costs'])}",
                      f"start_feasible = {_toml_value(st['feasible'])}",
                      f"gain_spread = {_toml_value(st['gain_spread'])}"]
            # Every start's gains, one row per start: what `mmgen compare` uses to say which orderings hold
            # whichever start won.
            lines += ["", f"[starts.{ctrl}]"]
            lines += [f"{name} = {_toml_value([g[name] for g in st['gains']])}" for name in FREE[ctrl]]
        lines.append("")
    return "\n".join(lines)


def check_tuned_target(path: str | Path, force: bool = False) -> Path:
    """Raise OutputError unless ``path`` may receive a tuned-gains file (checked before the work).

    Parameters
    ----------
    path : str or Path
        A ``.toml`` file: absent, or one mmgen tune wrote (any file with ``force``).
    force : bool
    """
    from ..errors import OutputError
    path = Path(path)
    if path.suffix.lower() != ".toml":
        raise OutputError(f"{path}: a tuned-gains file must end in .toml")
    if path.is_dir():
        raise OutputError(f"{path}: is a folder")
    if path.exists() and not force:
        try:
            marker = toml_data(read_source(str(path)), str(path)).get("format")
        except MmgenError:
            marker = None
        if marker != TUNED_FORMAT:
            raise OutputError(f"{path}: exists and is not an mmgen tuned-gains file (format = {TUNED_FORMAT!r}); "
                              "not overwriting it (--force replaces it)")
    return path


def write_tuned(report: TuneReport, path: str | Path, force: bool = False) -> Path:
    """Write the tuned-gains file (atomically).

    Parameters
    ----------
    report : TuneReport
    path : str or Path
        A ``.toml`` file.
    force : bool
        Replace a file that is not an mmgen tuned-gains file.

    Raises
    ------
    OutputError
        If ``path`` exists and is not a tuned-gains file (without ``force``), or is not a .toml name.
    """
    return atomic_write(check_tuned_target(path, force), tuned_text(report))






