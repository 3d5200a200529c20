"""Robustness campaigns: the study's controllers over ranges of conditions.

A sweep file (TOML; the built-in ``paper-ranges`` is this file without the
lines marked "optional")::

    name = "paper-ranges"
    scenario = "paper"             # the base scenario: built-in name or file
    rules = ["paper", "tuned"]     # paper | equal-bandwidth | tuned
    tuned = "gains.toml"           # optional; default: the base scenario's shipped tuned gains
    sampling = "grid"              # grid (every combination) | lhs (Latin hypercube)
    samples = 32                   # optional, lhs only: points
    seed = 0                       # optional, lhs only: seed of the design
    budget_seconds = 7200          # refuse a sweep estimated to take longer (on one core)

    [axes.payload_mass]            # kg
    values = [0.0, 0.5, 1.0, 1.5, 2.0, 2.5]
    [axes.uncertainty_factor]      # true / nominal link masses and inertias
    start = 0.6
    stop = 1.4
    num = 5
    [axes.disturbance_frequency]   # w_d, rad/s
    start = 0.0
    stop = 2.0
    num = 5

Axes (:data:`AXES`): ``payload_mass`` (kg), ``uncertainty_factor`` (a
uniform factor), ``random_seed`` (random per-link factors within the base
scenario's ``uncertainty.range``, one draw per seed; excludes
``uncertainty_factor``), ``disturbance_frequency`` (rad/s),
``disturbance_amplitude`` (N), ``noise_scale`` and ``offset_scale``
(multiply the base scenario's noise and initial offset). Each axis gives
``values`` or ``start``/``stop``/``num``; an ``lhs`` sweep draws from
``[start, stop]``.

The gains are fixed for the whole sweep, as a design is: the eq. 21 design
is made once, over the base scenario's envelope, and the tuned gains come
from their file. Every point uses the base scenario's noise seed (common
random numbers: differences between cells are the conditions', not the
noise's); results are identical for any number of workers.

Each run (point x controller x rule) is one row of ``DIR/runs.csv`` (the
columns of :mod:`mmgen.study.runs_table`, shared with ``mmgen compare``),
appended as its point finishes and keyed by a hash of everything that
determines it; ``resume`` skips the keys already there and writes only the
missing ones. A table damaged by hand or by a crash is repaired from what
can be read when it is resumed (a warning says how many lines were
dropped: not UTF-8, a wrong number of fields, a key already seen); a table
whose header is not mmgen's, or a ``sweep.json`` that cannot be parsed
("damaged"), is refused and left as it was.

Limits are checked in exact integers before anything is allocated: at most
:data:`MAX_POINTS` points (an axis's ``num``, the product of the grid's
axes, an lhs sweep's ``samples``). A sweep folder is locked while a sweep
writes into it, by a lock file in the compiled-artifact cache's ``locks``
folder named after the folder's resolved path (nothing is created in the
folder for it). A ``--scheduler`` address is connected before planning, each
step within :data:`SCHEDULER_TIMEOUT` s, and its first message is checked
to be a Dask handshake before Dask's own client talks to it.
"""

from __future__ import annotations

import csv
import dataclasses
import hashlib
import io
import itertools
import json
import logging
import math
import os
import re
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from filelock import FileLock, Timeout
from scipy.stats import qmc

from .._system import usable_cores
from .._version import __version__
from ..codegen.lanes import resolve_vector_math
from ..controllers import RandomPerLink, Uniform
from ..controllers.registry import CONTROLLERS, controller_specs
from ..errors import OutputError, SimulationDiverged, SpecError
from ..fsutil import atomic_write, describe
from ..model.toml_reader import Table, read_source, toml_data
from ..sim.rollout import LANES
from .cluster import SCHEDULER_TIMEOUT, SchedulerError, check_version, connect, worker_cached
from .cluster import fingerprint as _hash
from .metrics import TRACKING_FROM, chattering, effort, limit_indices, task_indices
from .rules import rms_norm
from .runs_table import RUN_COLUMNS, RUNS_FORMAT
from .scenario import BUILTIN_SCENARIOS, Scenario

__all__ = ["SweepSpec", "Axis", "AXES", "SWEEP_RULES", "BUILTIN_SWEEPS", "load_sweep", "plan", "run_point",
           "run_points", "run_sweep", "SweepPlan", "SWEEP_FORMAT", "COLUMNS", "HEADER", "read_rows", "SchedulerError",
           "SCHEDULER_TIMEOUT"]

log = logging.getLogger(__name__)

SWEEP_FORMAT = "mmgen-sweep/1"
#: Axis name -> (unit, rule on a value).
AXES = {
    "payload_mass": ("kg", lambda v: v >= 0, ">= 0"),
    "uncertainty_factor": ("", lambda v: v > 0, "> 0"),
    "random_seed": ("", lambda v: float(v).is_integer() and v >= 0, "an integer >= 0"),
    "disturbance_frequency": ("rad/s", lambda v: v >= 0, ">= 0"),
    "disturbance_amplitude": ("N", lambda v: v >= 0, ">= 0"),
    "noise_scale": ("", lambda v: v >= 0, ">= 0"),
    "offset_scale": ("", lambda v: v >= 0, ">= 0"),
}
SWEEP_RULES = ("paper", "equal-bandwidth", "tuned")
SAMPLINGS = ("grid", "lhs")
#: Estimated cost of one controller tick of a rollout, s (measured: about 5 us; kept above it).
TICK_SECONDS = 8e-6
#: Most points a sweep may have.
MAX_POINTS = 100_000
#: The table's columns: the shared schema of :mod:`mmgen.study.runs_table`, with ``key`` and ``point`` first and
#: ``wall_seconds`` last.
COLUMNS = ["key", "point", *RUN_COLUMNS, "wall_seconds"]


@dataclass(frozen=True)
class Axis:
    """One axis of a sweep.

    Attributes
    ----------
    name : str
        A key of :data:`AXES`.
    values : tuple of float
        The grid's values, or ``(start, stop)`` of an lhs range, in the axis's unit.
    """

    name: str
    values: tuple


@dataclass(frozen=True)
class SweepSpec:
    """A sweep file, checked.

    Attributes
    ----------
    name : str
    scenario : str
        Built-in scenario name or the path of its file.
    rules : tuple of str
    tuned : str or None
        Tuned-gains file.
    sampling : {"grid", "lhs"}
    samples, seed : int
        lhs only.
    axes : tuple of Axis
    budget_seconds : float
        Largest estimated one-core time accepted, s.
    source : str
    """

    name: str
    scenario: str
    rules: tuple
    tuned: str | None
    sampling: str
    samples: int
    seed: int
    axes: tuple
    budget_seconds: float
    source: str = "<builtin>"


PAPER_RANGES = SweepSpec(
    name="paper-ranges", scenario="paper", rules=("paper", "tuned"), tuned=None, sampling="grid", samples=0, seed=0,
    axes=(Axis("payload_mass", (0.0, 0.5, 1.0, 1.5, 2.0, 2.5)),
          Axis("uncertainty_factor", tuple(np.linspace(0.6, 1.4, 5).round(12))),
          Axis("disturbance_frequency", tuple(np.linspace(0.0, 2.0, 5).round(12)))),
    budget_seconds=7200.0)
BUILTIN_SWEEPS = {"paper-ranges": PAPER_RANGES}


def _axis(t: Table, name: str, sampling: str) -> Axis:
    unit, ok, rule = AXES[name]
    if t.has("values"):
        t.declare(["start", "stop", "num"])
        if any(t.has(k) for k in ("start", "stop", "num")):
            raise t.error("values", "give either values or start/stop/num, not both")
        vals = tuple(float(v) for v in t.vector("values", size=None))
        if len(vals) > MAX_POINTS:
            raise t.error("values", f"has {len(vals)} values; a sweep has at most {MAX_POINTS} points")
        if sampling == "lhs":
            raise t.error("values", "an lhs sweep draws from a range: give start and stop")
    else:
        start, stop = t.number("start"), t.number("stop")
        if sampling == "lhs":
            if not start < stop:
                raise t.error("stop", f"must be above start for an lhs range, got [{start}, {stop}]")
            vals = (start, stop)
        else:
            num = t.raw("num")
            if isinstance(num, bool) or not isinstance(num, int) or num < 1:
                raise t.error("num", f"must be an integer >= 1, got {num!r}")
            if num > MAX_POINTS:  # before linspace allocates num values
                raise t.error("num", f"must be at most {MAX_POINTS} (the most points a sweep may have), got {num}")
            if num > 1 and not start < stop:
                raise t.error("stop", f"must be above start, got [{start}, {stop}]")
            vals = tuple(np.linspace(start, stop, num).round(12)) if num > 1 else (start,)
    if not vals:
        raise t.error("values", "empty range: an axis needs at least one value")
    if len(set(vals)) != len(vals):
        raise t.error("values", f"repeats a value ({sorted(vals)}): every grid point must be distinct")
    for v in vals:
        if not np.isfinite(v) or not ok(v):
            where = "values" if t.has("values") else ("start" if v == vals[0] else "stop")
            raise t.error(where, f"every value must be {rule}, got {v}")
    t.finish()
    return Axis(name, vals)


def load_sweep(what: str | Path) -> SweepSpec:
    """A built-in sweep (``paper-ranges``) or a sweep file (rules in the module docstring).

    Parameters
    ----------
    what : str or Path

    Returns
    -------
    SweepSpec

    Raises
    ------
    SpecError
        Naming the file, the field and the rule.
    """
    s = str(what)
    if s in BUILTIN_SWEEPS:
        return BUILTIN_SWEEPS[s]
    if Path(s).suffix.lower() != ".toml":
        raise SpecError(s, "<file>", f"not a built-in sweep ({', '.join(BUILTIN_SWEEPS)}) nor a .toml file")
    data = toml_data(read_source(s), s)
    top = Table(data, "", s)
    name = top.string("name")
    if not all(c.isalnum() or c in "._-" for c in name) or not name or not name[0].isalnum() or len(name) > 64:
        raise top.error("name", f"must be a plain file name (letters, digits, '.', '_', '-'), got {name!r}")
    scenario = top.string("scenario", required=False, default="paper")
    if scenario not in BUILTIN_SCENARIOS and not Path(scenario).is_absolute():
        scenario = str((Path(s).parent / scenario).resolve())
    rules = top.raw("rules", required=False, default=["paper"])
    if not isinstance(rules, list) or not rules or any(r not in SWEEP_RULES for r in rules):
        raise top.error("rules", f"must be a non-empty list of {', '.join(SWEEP_RULES)}, got {rules!r}")
    tuned = top.string("tuned", required=False)
    if tuned is not None and not Path(tuned).is_absolute():
        tuned = str((Path(s).parent / tuned).resolve())
    sampling = top.string("sampling", required=False, default="grid")
    if sampling not in SAMPLINGS:
        raise top.error("sampling", f"must be one of {', '.join(SAMPLINGS)}, got {sampling!r}")
    samples = top.raw("samples", required=sampling == "lhs", default=0)
    if isinstance(samples, bool) or not isinstance(samples, int) or (sampling == "lhs" and not 1 <= samples
                                                                      <= MAX_POINTS):
        raise top.error("samples", f"must be an integer in [1, {MAX_POINTS}], got {samples!r}")
    seed = top.raw("seed", required=False, default=0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise top.error("seed", f"must be an integer >= 0, got {seed!r}")
    budget = top.number("budget_seconds", required=False, default=PAPER_RANGES.budget_seconds)
    if not budget > 0:
        raise top.error("budget_seconds", f"must be > 0, got {budget}")
    at = top.table("axes")
    if not at.data:
        raise at.error("axes", "a sweep needs at least one axis")
    axes = []
    for key in list(at.data):
        if key not in AXES:
            raise at.error(key, f"unknown axis; expected some of {', '.join(AXES)}")
        axes.append(_axis(at.table(key), key, sampling))
    names = {a.name for a in axes}
    if {"random_seed", "uncertainty_factor"} <= names:
        raise at.error("random_seed", "random per-link factors and a uniform factor are exclusive axes")
    _check_count(s, sampling, [len(a.values) for a in axes], samples)
    at.finish()
    top.finish()
    return SweepSpec(name, scenario, tuple(dict.fromkeys(rules)), tuned, sampling, samples, seed, tuple(axes),
                     budget, s)


def _check_count(src: str, sampling: str, sizes: list[int], samples: int) -> int:
    """The number of points, counted in exact integers; SpecError beyond :data:`MAX_POINTS`.

    Python integers do not wrap: four axes of 65536 values are 2**64 points, not 0 (numpy's product would be).
    """
    if sampling == "grid":
        count = math.prod(int(n) for n in sizes)
        if count > MAX_POINTS:
            raise SpecError(src, "axes", f"the grid has {count} points; at most {MAX_POINTS} are accepted")
    else:
        count = int(samples)
        if not 1 <= count <= MAX_POINTS:
            raise SpecError(src, "samples", f"must be an integer in [1, {MAX_POINTS}], got {count}")
    return count


@dataclass
class RunDef:
    """One controller x rule of every point: its label and gain vector."""

    label: str
    controller: str
    rule: str
    gains: list


@dataclass
class SweepPlan:
    """Everything the workers need, and the list of points.

    Attributes
    ----------
    spec : SweepSpec
    base : Scenario
    runs : list of RunDef
    points : list of dict
        Axis name -> value, one dict per point.
    robot_spec : RobotSpec
        The robot itself (not its file): workers never read the user's files.
    fingerprint : str
        Hash of the base scenario, the robot, the runs and mmgen's version (part of every key).
    keys : list of list of str
        Per point, per run: the row's key.
    notes : list of str
        What sizing the scenario (and a built-in sweep's axes) for another robot chose (:func:`plan`).
    chattering_budget : float or None
        N: the tuned file's chattering budget (its ``[tune]`` record), which the summary counts the points
        over; None without a tuned rule, or when the file's budget is not over the table's window
        (``settle`` other than :data:`mmgen.study.metrics.TRACKING_FROM`).
    """

    spec: SweepSpec
    base: Scenario
    robot_spec: object
    runs: list
    points: list
    fingerprint: str
    keys: list = field(default_factory=list)
    notes: list = field(default_factory=list)
    chattering_budget: float | None = None


def _fmt_values(values) -> str:
    return "[" + ", ".join(f"{v:.3g}" for v in values) + "]"


def _points(spec: SweepSpec) -> list[dict]:
    names = [a.name for a in spec.axes]
    if spec.sampling == "grid":
        combos = itertools.product(*(a.values for a in spec.axes))
        return [dict(zip(names, map(float, c))) for c in combos]
    u = qmc.LatinHypercube(d=len(spec.axes), seed=np.random.default_rng(spec.seed)).random(spec.samples)
    out = []
    for row in u:
        p = {}
        for a, x in zip(spec.axes, row):
            lo, hi = a.values
            v = lo + (hi - lo) * x
            p[a.name] = float(np.floor(v)) if a.name == "random_seed" else float(v)
        out.append(p)
    return out


def plan(spec: SweepSpec, robot=None) -> SweepPlan:
    """The points, the runs and their gains; every rule checked before any work.

    Parameters
    ----------
    spec : SweepSpec
    robot : Robot or None
        Run the sweep on this robot instead of the base scenario's. On another robot than the built-in
        mobile manipulator, the base scenario's unset fields are sized for it
        (:func:`mmgen.study.adapt.adapt_scenario`), a built-in sweep's payload (kg) and disturbance (N)
        axes are scaled by :func:`mmgen.study.adapt.load_scales`, and its tuned rule, whose shipped gains
        are the mobile manipulator's, is left out (a sweep file's ``tuned = FILE`` must fit the robot).

    Returns
    -------
    SweepPlan

    Raises
    ------
    SpecError
        A grid beyond :data:`MAX_POINTS`, a sweep whose estimated time exceeds ``budget_seconds``, an axis
        value the robot or scenario cannot take, or tuned gains missing.
    """
    from ..robot import load_robot
    from .adapt import adapt_scenario, load_scales
    from .conditions import check_reference, designed_run, eq21_analysis, equal_bandwidth_runs, paper_runs, tuned_runs
    from .rules import builtin_tuned
    from .scenario import check_against_robot, load_scenario_fields
    from .tuned_file import check_tuned_fit, load_tuned
    src = spec.source
    count = _check_count(src, spec.sampling, [len(a.values) for a in spec.axes], spec.samples)
    base, fields = load_scenario_fields(spec.scenario)
    if robot is None:
        robot = load_robot(base.robot)
    else:
        base = dataclasses.replace(base, robot=str(robot.spec.source or robot.name))
    base, notes = adapt_scenario(base, robot, fields)
    adapted = bool(notes)
    if adapted and src == "<builtin>":
        mass_scale, force_scale = load_scales(robot, np.asarray(base.path.q_rest, float))
        scale = {"payload_mass": mass_scale, "disturbance_amplitude": force_scale}
        axes = tuple(Axis(a.name, tuple(float(v) * scale[a.name] for v in a.values)) if a.name in scale else a
                     for a in spec.axes)
        if axes != spec.axes:
            notes.append("sweep axes scaled alike: " + "; ".join(
                f"{a.name} {_fmt_values(a.values)}" for a in axes if a.name in scale))
        rules = spec.rules
        if "tuned" in rules and spec.tuned is None:
            rules = tuple(r for r in rules if r != "tuned")
            notes.append(f"the tuned rule is left out: the shipped tuned gains are the mobile manipulator's "
                         f"(`mmgen tune ROBOT` writes them for {robot.name!r}; a sweep file's tuned = FILE uses them)")
        spec = dataclasses.replace(spec, axes=axes, rules=rules)
    check_against_robot(base, robot.n, len(robot.params), runs=1)
    n = robot.n
    specs = controller_specs()
    runs_per_point = sum({"paper": len(specs) + 1,
                          "equal-bandwidth": sum(s.role == "baseline" and s.start is not None for s in specs),
                          "tuned": len(specs)}[r] for r in spec.rules) \
        + ("equal-bandwidth" in spec.rules and "paper" not in spec.rules)
    est = count * runs_per_point * base.steps * TICK_SECONDS
    if est > spec.budget_seconds:
        raise SpecError(src, "budget_seconds", f"{count} points x {runs_per_point} runs x {base.steps} ticks are "
                                               f"estimated at {est:.3g} s on one core, above the budget of "
                                               f"{spec.budget_seconds:g} s (raise it or shrink the axes)")
    tuned_file = spec.tuned or (builtin_tuned(spec.scenario) if spec.scenario in BUILTIN_SCENARIOS and not adapted
                                else None)
    if "tuned" in spec.rules and tuned_file is None:
        raise SpecError(src, "tuned", f"the tuned rule needs tuned gains for scenario {base.name!r} "
                                      "(mmgen tune writes them)")
    from ..sim import resolve
    ref = resolve(robot.registry("inputs"), robot.params, base.path, base.dt)
    check_reference(base, robot, ref)  # joint limits and singularities, as compare refuses them
    eq21, bound = eq21_analysis(base, robot, ref)
    if base.uncertainty_mode == "worst":
        # The end of the range `mmgen compare` picks (compare.prepare): the larger eq. 21 ratio.
        r, zp = base.uncertainty_range, np.array(eq21["zeta_paper"])
        ratios = {f: float(np.max(bound.cases[(f, base.payload_mass)] / zp)) for f in (1 - r, 1 + r)}
        base = dataclasses.replace(base, uncertainty_mode="factor", uncertainty_factor=max(ratios, key=ratios.get))
    # The runs compare makes of each rule (mmgen.study.conditions), every one listed under its rule here.
    made, chat_budget = [], None
    for rule in spec.rules:
        if rule == "paper":
            made += [(rule, r) for r in paper_runs(base, n, eq21, True, CONTROLLERS)]
        elif rule == "equal-bandwidth":
            if "paper" not in spec.rules:  # the proposed law's design this rule is compared against
                made.append((rule, designed_run(base, n, eq21, rule)))
            made += [(rule, r) for r in equal_bandwidth_runs(base, n, eq21, robot.joint_names)]
        else:
            # compare's runs of the tuned rule: a controller the file lacks runs with its paper gains, labelled so.
            tuned = load_tuned(tuned_file, base)
            check_tuned_fit(tuned, n, robot)
            made += [(rule, r) for r in tuned_runs(base, n, tuned)]
            b = tuned["tune"].get("chattering_budget")
            # Comparable with the table's chattering_tracking_N only where the file's budget is over the same
            # window (a file without "settle" was tuned over the whole run).
            settle = tuned["tune"].get("settle", 0.0)
            same = isinstance(settle, (int, float)) and abs(float(settle) - TRACKING_FROM) < 1e-12
            chat_budget = float(b) if same and isinstance(b, (int, float)) and not isinstance(b, bool) else None
    runs: list[RunDef] = [RunDef(r.label, r.controller, rule, list(r.gains)) for rule, r in made]
    points = _points(spec)
    for p in points:
        if "random_seed" in p and base.uncertainty_range == 0:
            raise SpecError(src, "axes.random_seed", "random factors need the base scenario's uncertainty.range > 0")
    # The math is part of what a row is (libm and glibc's vector math differ at round-off, more where a run
    # chatters): a folder resumed under the other one starts afresh instead of mixing rows.
    fp = _hash({"scenario": dataclasses.asdict(base), "robot": robot.spec,
                "runs": [dataclasses.asdict(r) for r in runs], "version": __version__,
                **({"vector_math": True} if resolve_vector_math(None) else {})})
    pl = SweepPlan(spec, base, robot.spec, runs, points, fp, notes=notes, chattering_budget=chat_budget)
    pl.keys = [[_hash({"fp": fp, "index": i, "point": p, "run": r.label}) for r in runs]
               for i, p in enumerate(points)]
    return pl


def _worker_state(base: Scenario, robot_spec, backend: str, vector_math: bool = False):
    """A worker's robot, reference and simulator for ``base``, built once per process (:func:`worker_cached`)."""
    key = ("sweep", _hash(dataclasses.asdict(base)), _hash(robot_spec), backend, bool(vector_math))
    return worker_cached(key, lambda: _build_state(base, robot_spec, backend, vector_math))


def _build_state(base: Scenario, robot_spec, backend: str, vector_math: bool = False):
    """Build a worker's robot, reference and simulator, and load the compiled rollouts it will call.

    Every registered controller is loaded (a worker process has the registry of the module that started it
    when forked; a remote Dask worker must import a plug-in itself before it takes work).
    """
    from ..robot import Robot
    from ..sim import resolve
    robot = Robot(robot_spec)
    ref = resolve(robot.registry("inputs"), robot.params, base.path, base.dt)
    sim = robot.simulator(dt=base.dt, substeps=base.substeps, steps=base.steps, backend=backend,
                          vector_math=vector_math)
    for c in CONTROLLERS:
        sim.load(c, lanes=True)  # compiled (or loaded from the cache) now, not in the first point
    return robot, ref, sim


def _variant(base: Scenario, point: dict) -> tuple[Scenario, object]:
    """The base scenario at a point, and the true plant's uncertainty factor."""
    kw = {}
    if "payload_mass" in point:
        kw["payload_mass"] = point["payload_mass"]
    if "disturbance_frequency" in point:
        kw["disturbance_frequency"] = point["disturbance_frequency"]
    if "disturbance_amplitude" in point:
        kw["disturbance_amplitude"] = point["disturbance_amplitude"]
    if "noise_scale" in point:
        kw["noise_q_std"] = base.noise_q_std * point["noise_scale"]
        kw["noise_qd_std"] = base.noise_qd_std * point["noise_scale"]
    if "offset_scale" in point:
        kw["initial_offset"] = tuple(v * point["offset_scale"] for v in base.initial_offset)
    sc = dataclasses.replace(base, **kw)
    if "uncertainty_factor" in point:
        factor = Uniform(point["uncertainty_factor"])
    elif "random_seed" in point:
        factor = RandomPerLink(base.uncertainty_range)
    elif base.uncertainty_mode == "factor":
        factor = Uniform(base.uncertainty_factor)
    elif base.uncertainty_mode == "random":
        factor = RandomPerLink(base.uncertainty_range)
    else:  # "none" (plan() turned "worst" into the factor compare picks)
        factor = Uniform(1.0)
    return sc, factor


def run_point(base: Scenario, robot_spec, point: dict, runs: list, keys: list, index: int,
              backend: str = "c", version: str = __version__, vector_math: bool | None = None) -> list[dict]:
    """Every run of one point: the rows of the table.

    Parameters
    ----------
    base : Scenario
    robot_spec : RobotSpec
        The robot (built once per worker process, compiled through the worker's cache).
    point : dict
        Axis name -> value.
    runs : list of RunDef
    keys : list of str
        One per run.
    index : int
        The point's position in the sweep.
    backend : {"c", "casadi"}
    version : str
        The client's mmgen version: a worker running another refuses the work.
    vector_math : bool or None
        The client's math (:func:`mmgen.codegen.lanes.resolve_vector_math`), which the worker computes with,
        whatever its own environment says (refused where the worker has no glibc vector math); None: the
        worker's environment.

    Returns
    -------
    list of dict
        One row per run (columns :data:`COLUMNS`).
    """
    return run_points(base, robot_spec, [point], runs, [keys], [index], backend, version, vector_math)


def run_points(base: Scenario, robot_spec, points: list, runs: list, keys: list, indices: list,
               backend: str = "c", version: str = __version__, vector_math: bool | None = None) -> list[dict]:
    """Every run of several points (a worker's unit of work): the rows of the table, point by point.

    The runs of one controller, over all the points, go in one batched call, which advances them in SIMD
    lanes (:meth:`mmgen.sim.Simulator.run_batch`); each lane is bitwise its own scalar run, so a row does not
    depend on the points it was computed with.

    Parameters
    ----------
    base, robot_spec, runs, backend, version, vector_math
        As :func:`run_point`.
    points : list of dict
        Axis name -> value, one per point.
    keys : list of list of str
        Per point, one key per run.
    indices : list of int
        The points' positions in the sweep.

    Returns
    -------
    list of dict
        One row per run and point (columns :data:`COLUMNS`), in point order.
    """
    check_version(version, "sweep")
    from .conditions import condition
    robot, ref, sim = _worker_state(base, robot_spec, backend, resolve_vector_math(vector_math))
    setups = []
    for point in points:
        sc, factor = _variant(base, point)
        # Random factors: compare's draw (seed + 1) for the base scenario, one draw per seed on the axis; the
        # noise is the base scenario's draw at every point (common random numbers).
        rng_f = np.random.default_rng([base.seed + 1, int(point["random_seed"])]) if "random_seed" in point \
            else np.random.default_rng(base.seed + 1)
        setups.append((sc, condition(sc, robot, ref, factor, rng_f, np.random.default_rng(base.seed))))
    done: dict[tuple, tuple] = {}
    for controller in sorted({r.controller for r in runs}):
        mine = [(j, i) for j in range(len(points)) for i, r in enumerate(runs) if r.controller == controller]
        t0 = time.perf_counter()
        got = sim.run_batch(controller, [
            dict(x0=c.x0, ref=c.R, noise=c.noise, payload=c.payload, p_true=c.p_true, p_nom=robot.params,
                 gains=np.asarray(runs[i].gains), env=c.env, limits=c.limits, label=runs[i].label)
            for j, i in mine for c in (setups[j][1],)])
        share = (time.perf_counter() - t0) / len(mine)
        done.update({ji: (roll, share) for ji, roll in zip(mine, got)})
    rows = []
    for j, (point, index) in enumerate(zip(points, indices)):
        sc = setups[j][0]
        for i, (run, key) in enumerate(zip(runs, keys[j])):
            roll, share = done[j, i]
            row = {"key": key, "point": index, "label": run.label, "controller": run.controller, "rule": run.rule}
            row.update({a: point.get(a) for a in AXES})
            t0 = time.perf_counter()
            if isinstance(roll, SimulationDiverged):
                row.update({"diverged": 1, "wall_seconds": share})
                rows.append(row)
                continue
            idx = task_indices(roll.t, ref.p[:sc.steps] - roll.ee)
            lim = limit_indices(roll, sc.dt)
            row.update({"diverged": 0, "rms_norm": rms_norm(idx),
                        **{f"{a}_{k}": idx[a]["continuous"][k] for a in "xyz" for k in ("RMS", "IAE", "ITAE")},
                        "effort_N2s": effort(roll.t, roll.tau), "chattering_N": chattering(roll.tau),
                        "peak_tau_over_limit": lim["max_peak_tau_over_limit"],
                        "saturated_percent_max": lim["max_saturated_percent"],
                        "limit_contacts": lim["total_limit_contacts"],
                        "peak_tau_over_limit_tracking": lim["max_peak_tau_over_limit_tracking"],
                        "chattering_tracking_N": lim["chattering_tracking"],
                        "wall_seconds": share + time.perf_counter() - t0})
            rows.append(row)
    return rows


def _row_text(row: dict) -> str:
    buf = io.StringIO()
    csv.writer(buf, lineterminator="\n").writerow(
        ["" if row.get(c) is None else (repr(row[c]) if isinstance(row[c], float) else row[c]) for c in COLUMNS])
    return buf.getvalue()


#: The first line of every sweep table.
HEADER = ",".join(COLUMNS)
#: A row's key: :func:`_hash`'s 20 hex digits.
_KEY = re.compile(r"[0-9a-f]{20}")


@dataclass
class _TableScan:
    """What :func:`_scan_table` found in a sweep table."""

    rows: list  # the complete rows, the first of each key, in file order
    header: str  # "ok"; "missing" (no complete line: empty, or the header cut short); "foreign"
    damaged: int  # lines dropped: not UTF-8, a wrong number of fields, no key or no wall time
    duplicates: int  # rows dropped: their key came earlier
    partial: bool  # the last line has no newline (a write cut short)


def _scan_table(path: Path) -> _TableScan:
    """Read a sweep table line by line, keeping what can be read (OSError if the file cannot be read)."""
    lines = path.read_bytes().split(b"\n")
    tail = lines.pop()  # b"" when the file ends with a newline
    if not lines:
        return _TableScan([], "missing" if HEADER.encode().startswith(tail) else "foreign", 0, 0, bool(tail))
    if lines[0].rstrip(b"\r") != HEADER.encode():
        return _TableScan([], "foreign", 0, 0, bool(tail))
    rows, seen, damaged, duplicates = [], set(), 0, 0
    for line in lines[1:]:
        try:
            fields = next(csv.reader([line.rstrip(b"\r").decode("utf-8")]), [])
        except (UnicodeDecodeError, csv.Error):
            damaged += 1
            continue
        if len(fields) != len(COLUMNS) or not _KEY.fullmatch(fields[0]) or not fields[-1]:
            damaged += 1
            continue
        if fields[0] in seen:
            duplicates += 1
            continue
        seen.add(fields[0])
        rows.append(dict(zip(COLUMNS, fields)))
    return _TableScan(rows, "ok", damaged, duplicates, bool(tail))


def read_rows(path: Path) -> list[dict]:
    """The complete rows of a sweep table, each key once, in file order.

    A partial last line (an interrupted write) and damaged lines (not UTF-8,
    a wrong number of fields, no key or no wall time) are left out; a row
    whose key came earlier is left out too.

    Parameters
    ----------
    path : Path
        ``runs.csv``.

    Returns
    -------
    list of dict
        Column name -> text, columns :data:`COLUMNS`; empty for an empty file.

    Raises
    ------
    OutputError
        The file cannot be read, or its first line is not a sweep table's header.
    """
    path = Path(path)
    try:
        scan = _scan_table(path)
    except OSError as exc:
        raise OutputError(f"{path}: cannot be read ({describe(exc)})") from None
    if scan.header == "foreign":
        raise OutputError(f"{path}: its first line is not the header of an mmgen sweep table")
    return scan.rows


def _write(path: Path, data: str) -> None:
    """:func:`atomic_write`, its failures as OutputError (the earlier file, if any, stays as it was)."""
    try:
        atomic_write(path, data)
    except OSError as exc:
        raise OutputError(f"{path}: cannot be written ({describe(exc)}); the earlier file, if any, is unchanged") \
            from None


def _append(table: Path, text: str) -> None:
    """Append rows to the table and flush them to disk; a failed append is cut off again (OutputError)."""
    try:
        fd = os.open(table, os.O_WRONLY | os.O_APPEND)
    except OSError as exc:
        raise OutputError(f"{table}: cannot be appended to ({describe(exc)})") from None
    try:
        size = os.fstat(fd).st_size
        try:
            view = memoryview(text.encode("utf-8"))
            while view:
                view = view[os.write(fd, view):]
            os.fsync(fd)  # a full disk may say so only here
        except OSError as exc:
            try:
                os.ftruncate(fd, size)  # no partial row: the table keeps its complete rows only
            except OSError:
                pass
            raise OutputError(f"{table}: cannot append the rows of a point ({describe(exc)}); the rows written "
                              "before stay: make room and run again with --resume") from None
    finally:
        os.close(fd)


def _folder_lock(out: Path) -> FileLock:
    """Hold the lock of a sweep folder (OutputError if another sweep holds it).

    The lock file is mmgen's own, in the cache's ``locks`` folder, named by a
    hash of the folder's resolved path: nothing is created in the user's
    folder for it, and no file of the user can be taken for it. It is left
    in place when released (removing a lock file that another process has
    opened would let a third one lock a new file beside it).
    """
    from ..codegen.build import cache_dir
    folder = cache_dir() / "locks"
    path = folder / f"sweep-{hashlib.sha256(os.fsencode(out.resolve())).hexdigest()[:20]}.lock"
    try:
        folder.mkdir(parents=True, exist_ok=True)
        lock = FileLock(str(path))
        lock.acquire(timeout=0)
    except Timeout:
        raise OutputError(f"{out}: another mmgen sweep is writing into this folder") from None
    except OSError as exc:
        raise OutputError(f"{out}: cannot take the sweep lock {path} ({describe(exc)}); set MMGEN_CACHE_DIR to a "
                          "writable folder") from None
    return lock


def _read_marker(out: Path, meta: Path, marker: dict) -> dict:
    """The earlier ``sweep.json`` of a folder; OutputError if it is not a file, is damaged or is not mmgen's."""
    if meta.is_symlink() or not meta.is_file():
        raise OutputError(f"{out}: sweep.json is not a regular file (mmgen writes one there); choose another folder "
                          "(nothing is deleted)")
    try:
        raw = meta.read_bytes()
    except OSError as exc:
        raise OutputError(f"{meta}: cannot be read ({describe(exc)})") from None
    try:
        old = json.loads(raw.decode("utf-8"))
    except (UnicodeDecodeError, ValueError) as exc:
        cause = "the file is empty" if not raw.strip() else str(exc)
        raise OutputError(f"{out}: sweep.json is damaged: {cause}; it no longer says which sweep the folder holds: "
                          "choose another folder (nothing is deleted)") from None
    if not isinstance(old, dict) or old.get("format") != SWEEP_FORMAT:
        raise OutputError(f"{out}: its sweep.json was not written by mmgen sweep; choose another folder")
    lost = [k for k in marker if k not in old]
    if lost:
        raise OutputError(f"{out}: sweep.json is damaged: it has no {', '.join(lost)}; it no longer says which sweep "
                          "the folder holds: choose another folder (nothing is deleted)")
    return old


def _open_folder(out: Path, pl: SweepPlan, resume: bool, force: bool) -> tuple[set, FileLock]:
    """Check or create the sweep folder; the keys already in its table, and the folder's lock (held).

    A folder is mmgen's when its ``sweep.json`` says so. ``force`` lets a
    sweep into a non-empty folder that is not, but never over a ``runs.csv``,
    ``sweep.json`` or heatmap that mmgen did not write there (whatever they
    are: files, folders, links). Every check is made before anything is
    written; the lock is released again if one fails.
    """
    marker = {"format": SWEEP_FORMAT, "name": pl.spec.name, "fingerprint": pl.fingerprint,
              "axes": {a.name: list(a.values) for a in pl.spec.axes}, "sampling": pl.spec.sampling,
              "samples": pl.spec.samples, "seed": pl.spec.seed, "points": len(pl.points),
              "runs": [r.label for r in pl.runs], "columns": COLUMNS, "runs_format": RUNS_FORMAT,
              "mmgen": __version__}
    marker = json.loads(json.dumps(marker))  # as it reads back
    if out.exists() and not out.is_dir():
        raise OutputError(f"{out}: not a folder")
    lock = _folder_lock(out)
    try:
        return _prepare_folder(out, marker, resume, force), lock
    except BaseException:
        lock.release()
        raise


def _prepare_folder(out: Path, marker: dict, resume: bool, force: bool) -> set:
    from .figures import written_by_mmgen
    meta, table = out / "sweep.json", out / "runs.csv"
    if os.path.lexists(meta):
        old = _read_marker(out, meta, marker)
        if not resume:
            raise OutputError(f"{out}: holds an earlier sweep; pass --resume to complete it, or choose another "
                              "folder (nothing is deleted)")
        if old != marker:
            raise OutputError(f"{out}: holds a different sweep (other axes, sampling, gains or mmgen version); "
                              "--resume continues only the same one")
    elif out.is_dir() and any(out.iterdir()):
        if not force:
            raise OutputError(f"{out}: not empty and not an mmgen sweep folder; choose a new or empty folder, or "
                              "pass --force (nothing there is deleted)")
        foreign = [p.name for p in [table, *out.glob("heatmap-*.png")] if os.path.lexists(p)
                   and not (p.suffix == ".png" and not p.is_symlink() and p.is_file() and written_by_mmgen(p))]
        if foreign:
            raise OutputError(f"{out}: {', '.join(sorted(foreign))} would be overwritten and mmgen did not write "
                              "it; choose another folder")
    scan = None
    if os.path.lexists(table):  # the table of the sweep being resumed: readable, or repairable, or refused
        if table.is_symlink() or not table.is_file():
            raise OutputError(f"{out}: runs.csv is not a regular file (mmgen writes one there); choose another "
                              "folder")
        try:
            scan = _scan_table(table)
        except OSError as exc:
            raise OutputError(f"{table}: cannot be read ({describe(exc)})") from None
        if scan.header == "foreign":
            raise OutputError(f"{table}: its first line is not the header this mmgen writes (an older mmgen's "
                              f"table has other columns; runs format {RUNS_FORMAT}), so its rows cannot be "
                              "trusted; it is left as it was: move it away to start the table again")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"{out}: cannot be created ({describe(exc)})") from None
    _write(meta, json.dumps(marker, indent=1) + "\n")
    if scan is None or scan.header == "missing":
        if scan is not None:
            log.warning("%s: no complete header (the file is empty, or its first write was cut short); the table "
                        "is started again", table)
        _write(table, HEADER + "\n")
        return set()
    if scan.damaged or scan.duplicates:
        log.warning("%s: dropped %d damaged line(s) (not UTF-8, a wrong number of fields, no key or no wall time) "
                    "and %d duplicate row(s) (a key that came earlier); the damaged lines' runs are computed again",
                    table, scan.damaged, scan.duplicates)
    if scan.damaged or scan.duplicates or scan.partial:  # keep the complete rows only, each once
        _write(table, HEADER + "\n" + "".join(_row_text(r) for r in scan.rows))
    return {r["key"] for r in scan.rows}


def run_sweep(spec: SweepSpec, out: Path, *, workers: int | None = None, scheduler: str | None = None,
              resume: bool = False, force: bool = False, backend: str = "c", progress=None,
              plan_: SweepPlan | None = None, robot=None, announce=None) -> dict:
    """Run a sweep, appending one row per run to ``out/runs.csv`` as points finish.

    Parameters
    ----------
    spec : SweepSpec
    out : Path
        The sweep folder (``sweep.json`` marks it as mmgen's).
    workers : int or None
        Local processes (default: the cores this process may use); 1 runs in this process.
    scheduler : str or None
        A Dask scheduler address (``tcp://host:8786``): the points go to its workers instead. It is connected
        before planning, each step within :data:`~mmgen.study.cluster.SCHEDULER_TIMEOUT` s; nothing is
        written if that fails.
    resume : bool
        Skip the runs already in the table (a damaged table is repaired first: its unreadable lines and
        repeated keys are dropped, with a warning saying how many).
    force : bool
        Use a non-empty folder that is not a sweep folder (nothing is deleted).
    backend : {"c", "casadi"}
    progress : callable or None
        ``progress(done, total)`` after each point, counting points.
    plan_ : SweepPlan or None
        The sweep's plan, when the caller made it already (:func:`plan`).
    robot : Robot or None
        Run on this robot instead of the base scenario's (see :func:`plan`).
    announce : callable or None
        Called with the plan once it is made, before any run (the CLI prints its ``notes``).

    Returns
    -------
    dict
        ``plan``, ``rows`` (all rows of the table), ``computed`` (points run now), ``skipped``, ``seconds``
        (in all) and ``run_seconds`` (the points alone, without planning and the eq. 21 design).

    Raises
    ------
    SpecError
        From :func:`plan`, before any work.
    SchedulerError
        No Dask scheduler answers at ``scheduler`` (nothing listens, or another kind of server does).
    OutputError
        The folder is not this sweep's or cannot be written: refused before any work; a write that fails later
        (a full disk) leaves the rows written before it in the table.
    """
    t0 = time.perf_counter()
    out = Path(out)
    # The scheduler first: an address with no scheduler fails in seconds, before planning, and leaves no folder.
    client = connect(scheduler) if scheduler else None
    try:
        pl = plan_ or plan(spec, robot)
        if announce is not None:
            announce(pl)
        done_keys, lock = _open_folder(out, pl, resume, force)
        try:
            return _run(pl, out, t0, done_keys, workers, client, backend, progress)
        finally:
            lock.release()
    finally:
        if client is not None:
            client.close()


def _run(pl: SweepPlan, out: Path, t0: float, done_keys: set, workers, client, backend, progress) -> dict:
    todo = [i for i, ks in enumerate(pl.keys) if not all(k in done_keys for k in ks)]
    skipped = len(pl.points) - len(todo)
    if skipped:
        log.info("resume: %d of %d points already in %s", skipped, len(pl.points), out / "runs.csv")
    table = out / "runs.csv"
    total = len(todo)
    count = 0

    def write(rows):
        nonlocal count
        # A point's rows in one append, point by point: a write that fails keeps the points before it.
        for point in dict.fromkeys(r["point"] for r in rows):
            new = [r for r in rows if r["point"] == point and r["key"] not in done_keys]  # a chunk may come twice
            if not new:
                continue
            _append(table, "".join(_row_text(r) for r in new))
            done_keys.update(r["key"] for r in new)
            count += 1
            if progress is not None:
                progress(count, total)

    def collect(futures, completed):
        try:
            for fut in completed(futures):
                write(fut.result())
        except BaseException:
            for fut in futures:  # a failed write or point ends the sweep now, not after the queued points
                fut.cancel()
            raise

    n_workers = workers or usable_cores()
    # Points go to the workers in chunks of up to LANES, so that the runs of a controller fill the SIMD lanes
    # (run_points), and small enough that every worker gets two chunks or more.
    nw = n_workers if client is None else sum(client.nthreads().values())  # threads: a point runs on one
    size = max(1, min(LANES, total // (2 * max(1, nw))))
    chunks = [todo[k:k + size] for k in range(0, total, size)]
    vector_math = resolve_vector_math(None)  # the client's: remote workers compute with it too
    args = [(pl.base, pl.robot_spec, [pl.points[i] for i in ch], pl.runs, [pl.keys[i] for i in ch], ch, backend,
             __version__, vector_math) for ch in chunks]
    t_run = time.perf_counter()
    if client is not None:
        from distributed import as_completed
        log.info("sweep: %d points on the Dask cluster at %s", total, client.scheduler.address)
        collect([client.submit(run_points, *a, key=f"mmgen-sweep-{pl.keys[a[5][0]][0]}", pure=False, retries=3)
                 for a in args], as_completed)
    else:
        if n_workers <= 1 or total <= 1:
            log.info("sweep: %d points in this process", total)
            for a in args:
                write(run_points(*a))
        else:
            import multiprocessing
            from concurrent.futures import ProcessPoolExecutor, as_completed
            log.info("sweep: %d points on %d local processes", total, n_workers)
            if "fork" in multiprocessing.get_all_start_methods():
                # Build the robot and load its compiled rollouts once, here, and fork:
                # every worker starts with them instead of spending seconds on its own.
                _worker_state(pl.base, pl.robot_spec, backend, vector_math)
                ctx = multiprocessing.get_context("fork")
            else:
                ctx = multiprocessing.get_context("spawn")
            with ProcessPoolExecutor(max_workers=min(n_workers, total), mp_context=ctx) as ex:
                collect([ex.submit(run_points, *a) for a in args], as_completed)
    run_seconds = time.perf_counter() - t_run
    rows = read_rows(table)
    order = {k: (i, j) for i, ks in enumerate(pl.keys) for j, k in enumerate(ks)}
    rows = sorted((r for r in rows if r["key"] in order), key=lambda r: order[r["key"]])
    if len(rows) == sum(len(ks) for ks in pl.keys):
        # Complete: rows in point and run order, whatever order the workers finished in.
        _write(table, HEADER + "\n" + "".join(_row_text(r) for r in rows))
    return {"plan": pl, "rows": rows, "computed": total, "skipped": skipped, "seconds": time.perf_counter() - t0,
            "run_seconds": run_seconds}
