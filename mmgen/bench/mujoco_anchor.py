"""MuJoCo as the simulation anchor: the same plant, the same torques, RK4 at the same step.

The study's robot (the built-in mobile manipulator) written for MuJoCo by
:meth:`mmgen.Robot.to_mjcf` (no contacts, no limits, no armature; the joints'
viscous friction as MuJoCo's damping, its Coulomb and static friction set to
zero on both sides, since MuJoCo's friction loss is a constraint and
mmgen's a smooth force), gravity the same, MuJoCo's classical RK4 integrator
at mmgen's step. One open-loop torque sequence (:func:`open_loop_torques`:
gravity at the start plus a sinusoid per joint at 5 % of its effort limit,
seeded) drives both for 20 s at 1 kHz from the same state.

1. Agreement, before anything is timed: the largest difference of ``q``
   between mmgen's plant rollout (``robot.plant(dt).run``) and MuJoCo's
   (``mujoco.rollout``) at ``dt`` and at ``dt / 2`` (torques held over each
   period on both sides), beside the integrator's own error (the change of
   mmgen's trajectory when its step is halved): the two simulators agree when
   their difference is far below that error.
2. One thread each: a 20 s rollout by mmgen's compiled plant loop
   (:meth:`mmgen.sim.PlantRollout.run`), the same by ``mujoco.rollout``
   (``nthread=0``: the calling thread), per step.
3. A batch of rollouts from B seeded initial states on every core:
   :meth:`mmgen.sim.PlantRollout.run_batch` (SIMD lanes, one thread per
   core; and the scalar loop on one thread) against ``mujoco.rollout.Rollout``
   with one thread and one ``MjData`` per core.

Times are the median (and min - max) of rounds in which every method runs in
turn. MuJoCo (PyPI ``mujoco``) is a test and benchmark dependency: without it
the section says so and measures nothing.
"""

from __future__ import annotations

import dataclasses
import logging
import os
import time

import numpy as np

from .._system import usable_cores
from ..model.spec import Friction
from ..robot import Robot, load_robot
from .markdown import section_head

log = logging.getLogger(__name__)

__all__ = ["SECTION_TITLE", "STEP_GOAL", "BATCH_GOAL", "comparison_robot", "initial_state", "open_loop_torques",
           "mujoco_model", "mujoco_rollout", "agreement", "mujoco_section", "mujoco_markdown"]

#: The section's heading in BENCHMARKS.md.
SECTION_TITLE = "MuJoCo as the simulation anchor"
#: The information row: MuJoCo's own default integrator (not the same ODE solution: not compared).
EULER = "mujoco.rollout, semi-implicit Euler (information)"
#: Goals: mmgen's plant step at most this fraction of MuJoCo's RK4 step (one thread each) ...
STEP_GOAL = 0.3
#: ... and a batch's throughput on every core at least this multiple of ``mujoco.rollout``'s.
BATCH_GOAL = 3.0


def comparison_robot() -> Robot:
    """The built-in mobile manipulator with its viscous friction only (Coulomb and static levels zero).

    Returns
    -------
    Robot
    """
    spec = load_robot("mobile_manipulator").spec
    joints = tuple(dataclasses.replace(j, friction=Friction(viscous=j.friction.viscous)) for j in spec.joints)
    return Robot(dataclasses.replace(spec, joints=joints))


def initial_state(robot: Robot) -> np.ndarray:
    """The start configuration (nq,): the lift at mid-stroke and the upper arm at 90 degrees, the rest zero.

    Parameters
    ----------
    robot : Robot
        The mobile manipulator (joints ``d1`` and ``theta3``).
    """
    q0 = np.zeros(robot.nq)
    names = [j.name for j in robot.spec.joints]
    q0[names.index("d1")] = 0.2
    q0[names.index("theta3")] = np.pi / 2
    return q0


def open_loop_torques(robot: Robot, q0, steps: int, dt: float, seed: int = 0, amplitude: float = 0.05) -> np.ndarray:
    """The open-loop torque sequence (steps, nv): gravity at ``q0`` plus one seeded sinusoid per joint.

    Each joint's sinusoid has ``amplitude`` times its effort limit, a frequency drawn from 0.2-1 Hz and a
    phase drawn from 0-2 pi. Small enough that the damped motion stays regular (not chaotic) over 20 s,
    so that the trajectories of two simulators can be compared point by point.

    Parameters
    ----------
    robot : Robot
    q0 : (nq,) array
    steps : int
        Periods.
    dt : float
        Period, s.
    seed : int
    amplitude : float
        Fraction of each joint's effort limit.

    Returns
    -------
    (steps, nv) array
        N or N m.
    """
    rng = np.random.default_rng(seed)
    effort = np.array([j.limits.effort or 0.0 for j in robot.spec.joints])
    f, ph = rng.uniform(0.2, 1.0, robot.nv), rng.uniform(0.0, 2 * np.pi, robot.nv)
    t = dt * np.arange(steps)[:, None]
    g0 = np.asarray(robot.dynamics().g(np.asarray(q0, float))).ravel()
    return g0 + amplitude * effort * np.sin(2 * np.pi * f * t + ph)


def mujoco_model(robot: Robot, dt: float):
    """The ``mujoco.MjModel`` of :meth:`mmgen.Robot.to_mjcf`.

    Parameters
    ----------
    robot : Robot
    dt : float
        MuJoCo's time step, s.
    """
    import mujoco
    return mujoco.MjModel.from_xml_string(robot.to_mjcf(dt))


def mujoco_rollout(model, q0s, v0s, U, nthread: int = 0, substeps: int = 1) -> tuple[np.ndarray, np.ndarray, float]:
    """Rollouts by ``mujoco.rollout``, the applied joint forces held over each period.

    Parameters
    ----------
    model : mujoco.MjModel
        With timestep ``dt / substeps``.
    q0s, v0s : (B, nq), (B, nv) arrays
    U : (B, N, nv) array
        Joint forces per period (``qfrc_applied``), repeated over the ``substeps`` MuJoCo steps of a period.
    nthread : int
        0: the calling thread; else MuJoCo's thread pool of this size, one ``MjData`` per thread.
    substeps : int

    Returns
    -------
    Q, V : (B, N, nq), (B, N, nv) arrays
        The states at the end of each period.
    wall : float
        Seconds of the rollout call.
    """
    import mujoco
    from mujoco import rollout
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    size = mujoco.mj_stateSize(model, spec)
    B = U.shape[0]
    x0 = np.zeros((B, size))
    d = mujoco.MjData(model)
    for b in range(B):
        d.qpos[:], d.qvel[:] = q0s[b], v0s[b]
        mujoco.mj_getState(model, d, x0[b], spec)
    ctrl = np.ascontiguousarray(np.repeat(U, substeps, axis=1))
    datas = [mujoco.MjData(model) for _ in range(max(1, nthread))]
    with rollout.Rollout(nthread=nthread) as ro:
        t0 = time.perf_counter()
        state, _ = ro.rollout(model, datas if nthread else datas[0], x0, ctrl,
                              control_spec=mujoco.mjtState.mjSTATE_QFRC_APPLIED)
        wall = time.perf_counter() - t0
    # The full physics state is (time, qpos, qvel, ...), in mjtState's order.
    state = state[:, substeps - 1::substeps]
    return state[:, :, 1:1 + model.nq], state[:, :, 1 + model.nq:1 + model.nq + model.nv], wall


def agreement(robot: Robot, seconds: float = 20.0, dt: float = 1e-3) -> dict:
    """The trajectories of mmgen and MuJoCo under the open-loop torques, at ``dt`` and ``dt / 2``.

    Parameters
    ----------
    robot : Robot
        Fixed-base, one coordinate per joint, viscous friction only (:func:`comparison_robot`).
    seconds : float
    dt : float
        s.

    Returns
    -------
    dict
        ``diff`` (``"1"``, ``"2"``: RK4 steps per period -> largest |q_mmgen - q_mujoco| over the run, m or
        rad), ``integrator`` (largest |q(dt) - q(dt/2)| of mmgen's runs), ``steps``, ``dt``, ``seconds``.
    """
    N = int(round(seconds / dt))
    q0, v0 = initial_state(robot), np.zeros(robot.nv)
    U = open_loop_torques(robot, q0, N, dt)
    runs, diff = {}, {}
    for s in (1, 2):
        runs[s] = robot.plant(dt=dt, substeps=s, vector_math=False).run(q0, v0, U)
        Q, _, _ = mujoco_rollout(mujoco_model(robot, dt / s), q0[None], v0[None], U[None], substeps=s)
        diff[str(s)] = float(np.abs(Q[0] - runs[s].q[1:]).max())
    err = float(np.abs(runs[1].q - runs[2].q).max())
    return {"diff": diff, "integrator": err, "steps": N, "dt": dt, "seconds": seconds}


def _stats(ts: list[float]) -> dict:
    return {"median_s": float(np.median(ts)), "min_s": float(min(ts)), "max_s": float(max(ts)),
            "rounds_s": [float(t) for t in ts]}


def _ratio(a: dict, b: dict) -> float:
    """Median over rounds of a's time over b's in the same round (the machine's drift cancels within a round)."""
    if "rounds_s" in a and "rounds_s" in b:
        return float(np.median(np.array(a["rounds_s"]) / np.array(b["rounds_s"])))
    return a["median_s"] / b["median_s"]


def mujoco_section(quick: bool = False, rounds: int | None = None, batch: int | None = None) -> dict:
    """Measure the section (see the module docstring).

    Parameters
    ----------
    quick : bool
        A 5 s scenario, 16 runs in the batch and 3 rounds (else 20 s, 64 runs, 5 rounds).
    rounds, batch : int or None
        Override the rounds and the batch size.

    Returns
    -------
    dict
        JSON-able: ``available`` (False, with ``message``, without MuJoCo), ``mujoco_version``, ``agreement``
        (:func:`agreement`), ``single`` and ``batch`` (method -> median/min/max seconds of the whole call),
        ``steps``, ``batch_size``, ``threads``, ``quick``.
    """
    try:
        import mujoco
    except ImportError:
        msg = "MuJoCo (PyPI mujoco) is not installed: the section measures nothing"
        log.warning(msg)
        return {"available": False, "message": msg, "quick": quick}
    seconds = 5.0 if quick else 20.0
    rounds = rounds or (3 if quick else 5)
    B = batch or (16 if quick else 64)
    threads = usable_cores()
    dt = 1e-3
    robot = comparison_robot()
    log.info("mujoco: agreement over %g s", seconds)
    agree = agreement(robot, seconds, dt)
    N = agree["steps"]
    q0 = initial_state(robot)
    v0 = np.zeros(robot.nv)
    U = open_loop_torques(robot, q0, N, dt)
    rng = np.random.default_rng(0)
    Q0s = q0 + rng.normal(0.0, 0.05, (B, robot.nq))
    V0s = np.zeros((B, robot.nv))
    Us = np.broadcast_to(U, (B, N, robot.nv)).copy()
    # libm, whatever MMGEN_VECTOR_MATH says: the section's numbers are the default plant's.
    plant, model = robot.plant(dt=dt, vector_math=False), mujoco_model(robot, dt)
    plant.run(q0, v0, U)                                   # build (or load) the compiled loops first
    plant.run_batch(Q0s[:5], V0s[:5], Us[:5])
    euler = mujoco_model(robot, dt)
    euler.opt.integrator = mujoco.mjtIntegrator.mjINT_EULER
    single = {"mmgen plant loop": [], "mujoco.rollout": [], EULER: []}
    many = {"mmgen lanes, all cores": [], "mmgen scalar, one thread": [], "mujoco.rollout, all cores": []}
    for r in range(rounds):
        log.info("mujoco: timing round %d of %d", r + 1, rounds)
        single["mmgen plant loop"].append(plant.run(q0, v0, U).wall_seconds)
        single["mujoco.rollout"].append(mujoco_rollout(model, q0[None], v0[None], U[None])[2])
        single[EULER].append(mujoco_rollout(euler, q0[None], v0[None], U[None])[2])
        t0 = time.perf_counter()
        plant.run_batch(Q0s, V0s, Us, threads=threads)
        many["mmgen lanes, all cores"].append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        plant.run_batch(Q0s, V0s, Us, lanes=False, threads=1)
        many["mmgen scalar, one thread"].append(time.perf_counter() - t0)
        many["mujoco.rollout, all cores"].append(mujoco_rollout(model, Q0s, V0s, Us, nthread=threads)[2])
    return {"available": True, "mujoco_version": mujoco.__version__, "quick": quick, "agreement": agree,
            "single": {k: _stats(v) for k, v in single.items()}, "batch": {k: _stats(v) for k, v in many.items()},
            "steps": N, "batch_size": B, "threads": threads, "rounds": rounds, "load_after": list(os.getloadavg())}


def _us(s: float) -> str:
    return f"{s * 1e6:.2f} us"


def mujoco_markdown(rep: dict, command: str | None = None) -> list[str]:
    """The section's markdown from a measured report.

    Parameters
    ----------
    rep : dict
        A report holding ``mujoco`` (from :func:`mujoco_section`) and the machine (``date``, ``commit``,
        ``cpu``, ``cores``).
    command : str or None
        The command that measured this section alone, quoted in it.

    Returns
    -------
    list of str
        Markdown lines, starting with an empty line and the section's heading.
    """
    sec = rep["mujoco"]
    cmd = command or "python -m mmgen.bench.report --section mujoco --markdown BENCHMARKS.md"
    L = section_head(rep, SECTION_TITLE, cmd)
    if not sec.get("available"):
        return L + [sec.get("message", "not measured"), ""]
    a, N, B = sec["agreement"], sec["steps"], sec["batch_size"]
    L += [f"The built-in mobile manipulator written for MuJoCo {sec['mujoco_version']} by `robot.to_mjcf()` "
          "(no contacts or limits; the joints' viscous friction as MuJoCo's damping, their Coulomb and static "
          "friction zero on both sides), MuJoCo's RK4 integrator at mmgen's step, the applied joint forces "
          "(`qfrc_applied`) held over each period. The same seeded open-loop torques "
          "(`mmgen.bench.mujoco_anchor.open_loop_torques`: gravity at the start plus a sinusoid per joint at "
          f"5 % of its effort limit) drive both for {a['seconds']:g} s at {1 / a['dt']:g} Hz "
          "(`mmgen.bench.mujoco_anchor`).", "",
          "Agreement first (largest |q| difference over the run, m or rad): "
          f"mmgen against MuJoCo {a['diff']['1']:.1e} at dt and {a['diff']['2']:.1e} at dt/2, while halving the "
          f"step moves mmgen's own trajectory by {a['integrator']:.1e} (the integrator's error): the two agree "
          f"{a['integrator'] / max(a['diff']['1'], 1e-300):.0e} times more closely than that.", "",
          f"Times: median (min - max) over {sec['rounds']} rounds, every method in turn; the ratios are medians "
          f"of the ratios within a round, whose methods ran side by side in time. One rollout of {N} "
          f"steps per call; the batch is {B} rollouts from seeded initial states, on {sec['threads']} threads "
          "where it says all cores (mmgen: `PlantRollout.run_batch`, SIMD lanes, the compiled loop running "
          "without Python's lock; MuJoCo: `mujoco.rollout.Rollout(nthread=...)`, one `MjData` per thread). "
          f"Load average after the run: {', '.join(f'{x:.2f}' for x in sec.get('load_after', []))}. The ratios "
          "hold for RK4 on this 7-joint robot: MuJoCo's step has a fixed cost (its pipeline, four times per RK4 "
          "step) that a small model does not amortise. MuJoCo's default semi-implicit Euler, a different "
          "integrator (not compared), is in the table for information.", "",
          "| what | method | median | min - max | per step | vs MuJoCo |", "|---|---|---|---|---|---|"]
    single, many = sec["single"], sec["batch"]
    for k, v in single.items():  # (a report from before the Euler row has none)
        L.append(f"| one {N}-step rollout, one thread | {k} | {v['median_s'] * 1e3:.1f} ms | "
                 f"{v['min_s'] * 1e3:.1f} - {v['max_s'] * 1e3:.1f} ms | {_us(v['median_s'] / N)} | "
                 f"{_ratio(v, single['mujoco.rollout']):.2f}x |")
    for k, v in many.items():
        L.append(f"| {B} rollouts | {k} | {v['median_s']:.2f} s | {v['min_s']:.2f} - {v['max_s']:.2f} s | "
                 f"{_us(v['median_s'] / (N * B))} | {1 / _ratio(v, many['mujoco.rollout, all cores']):.2f}x the "
                 "throughput |")
    step = _ratio(single["mmgen plant loop"], single["mujoco.rollout"])
    thr = 1 / _ratio(many["mmgen lanes, all cores"], many["mujoco.rollout, all cores"])
    L += ["", "Goals:", "", "| goal | measured | met |", "|---|---|---|",
          f"| plant step at most {STEP_GOAL}x MuJoCo's RK4 step, one thread each | {step:.2f}x | "
          f"{'yes' if step <= STEP_GOAL else f'**no**, {step / STEP_GOAL:.2f}x the limit'} |",
          f"| a batch's throughput on all cores at least {BATCH_GOAL:g}x `mujoco.rollout`'s | {thr:.2f}x | "
          f"{'yes' if thr >= BATCH_GOAL else f'**no**, {thr / BATCH_GOAL:.2f} of the goal'} |", ""]
    return L
