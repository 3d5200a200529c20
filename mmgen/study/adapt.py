"""A scenario sized for the robot it runs on.

The paper's numbers (a 2 kg payload, 2.5 kg in the eq. 21 design, a 5 N
disturbance, a 0.8 x 0.4 x 0.1 m figure-eight from a posture of 7 joints)
were made for the built-in 7-joint mobile manipulator. On another robot
:func:`adapt_scenario` replaces every one of them that the scenario file
does not set by a rule that gives the paper's number on the paper's robot
(a built-in scenario sets none of them):

``path.q_rest``
    The most manipulable posture, largest ``sqrt(det(J J^T))`` of the
    3 x n position Jacobian, among the midpoint of the joint ranges and
    :data:`POSTURES` seeded postures drawn uniformly in the central
    :data:`CENTRAL` of each joint's range (``[-1, 1]`` rad or m for a joint
    without limits); postures whose own weight the effort limits cannot
    hold are passed over while any other is left.
``path.amplitude``
    The paper's 8 : 4 : 1 figure-eight scaled to :data:`AMPLITUDE_FRACTION`
    of the arm's reach, the longest lever arm of a revolute joint at
    ``q_rest`` (the largest column norm of J among revolute joints: the
    distance from that axis to the end effector). The reference is then
    resolved and checked as ``mmgen compare`` checks it
    (:func:`mmgen.study.conditions.check_reference`: joint limits,
    singularities, fk error); a refused path is halved, at most
    :data:`HALVINGS` times, before the robot is refused.
``initial.offset``
    The scenario's offsets (the paper's 1-2 cm or 0.01-0.02 rad) repeated
    over the n joints, each turned to the side within the joint's limits.
``payload.mass``, ``payload.design_mass``, ``disturbance.amplitude``
    The scenario's values scaled by what the effort limits leave at
    ``q_rest`` (:func:`holding_capacity`) against what they leave on the
    mobile manipulator at the paper's q_rest: the heaviest payload the
    actuators hold, ``min_i (effort_i - |g_i|) / |dg_i/dm|`` (kg, against
    :data:`PAPER_HOLD_MASS`), for the two masses, and the largest
    end-effector force, ``min_i (effort_i - |g_i|) / |J_i|`` (N, against
    :data:`PAPER_HOLD_FORCE`), for the disturbance. The paper's robot thus
    gets its 2 kg, 2.5 kg and 5 N back, 0.126, 0.158 and 0.067 of what it
    holds; a scenario without payload or disturbance (``nominal``) keeps
    none. A robot without effort limits scales them by its moving mass
    against :data:`PAPER_MOVING_MASS` instead. A file that sets only
    ``payload.mass`` gets ``max(scaled 2.5 kg, mass)`` as its design
    payload, as :func:`mmgen.study.scenario.scenario_from_dict` gives it
    ``max(2.5 kg, mass)`` on the paper's robot.
``name``
    ``<scenario>-<robot>``, so the results of each robot get a folder of
    their own.

Everything else (duration, rates, uncertainty, friction, noise, limits,
the paper's gains, which are scalars and so fit any number of joints, the
design margin) is kept. The rules are deterministic: the postures come
from :data:`POSTURE_SEED`.
"""

from __future__ import annotations

import dataclasses
import logging
from dataclasses import dataclass

import numpy as np

from ..errors import SpecError
from ..model import load_spec
from ..robot import Robot
from ..sim import resolve
from .scenario import NAME_RE, PAPER, Scenario

__all__ = ["adapt_scenario", "is_paper_robot", "holding_capacity", "load_scales", "most_manipulable", "reach",
           "Capacity", "PAPER_ROBOT", "PAPER_HOLD_MASS", "PAPER_HOLD_FORCE", "PAPER_MOVING_MASS", "POSTURES",
           "POSTURE_SEED", "CENTRAL", "AMPLITUDE_FRACTION", "PAPER_SHAPE", "HALVINGS"]

log = logging.getLogger(__name__)

#: The robot the paper's numbers were made for; scenarios run on it unchanged.
PAPER_ROBOT = "mobile_manipulator"
#: What the mobile manipulator's effort limits leave at the paper's q_rest (:func:`holding_capacity`): the
#: heaviest payload, kg, set by theta3 (60 N m, of which 9.435 N m hold the arm itself and 3.188 N m per kg of
#: payload), and the largest end-effector force, N, set by theta3 again (50.565 N m left, a 0.6757 m lever arm).
#: The paper's 2 kg, 2.5 kg and 5 N are 0.1261, 0.1576 and 0.0668 of them; tests/test_own_robot.py recomputes both.
PAPER_HOLD_MASS = 15.861261268080597
PAPER_HOLD_FORCE = 74.83452300893356
#: Without effort limits: the mobile manipulator's moving mass, kg (its payload and disturbance scale with the
#: moving mass and its weight instead).
PAPER_MOVING_MASS = 50.0
#: Seeded postures searched for the most manipulable one (the midpoint of the ranges is tried too).
POSTURES = 256
POSTURE_SEED = 0
#: The share of each joint's range the postures are drawn from, centred (keeps them away from the end stops).
CENTRAL = 0.6
#: Half-width of the range drawn for a joint without position limits, rad or m.
UNLIMITED_HALF_RANGE = 1.0
#: The path's x amplitude as a share of the reach, and the paper's shape (0.8 : 0.4 : 0.1 m).
AMPLITUDE_FRACTION = 0.25
PAPER_SHAPE = (1.0, 0.5, 0.125)
#: A refused path is halved at most this many times before the robot is refused.
HALVINGS = 5
#: A Jacobian column or payload torque below this (relative to the largest) does not load the joint.
_TINY = 1e-9


@dataclass(frozen=True)
class Capacity:
    """What a robot's actuators can hold at one posture.

    Attributes
    ----------
    mass : float
        kg: the heaviest payload the effort limits hold (0 if they cannot hold the arm itself).
    force : float
        N: the largest end-effector force in the worst direction they hold.
    mass_joint, force_joint : str or None
        The joint that sets each (None: no joint with an effort limit carries it).
    rule : {"effort", "mass"}
        ``effort``: from the effort limits; ``mass``: the robot has none, and ``mass`` and ``force`` are
        its moving mass (kg) and weight (N) instead.
    overloaded : tuple of str
        Joints whose effort limit is below the gravity force of the arm itself at the posture.
    """

    mass: float
    force: float
    mass_joint: str | None
    force_joint: str | None
    rule: str
    overloaded: tuple = ()


def is_paper_robot(robot: Robot) -> bool:
    """Whether ``robot`` is the built-in mobile manipulator (read from any path), which needs no adaptation.

    Parameters
    ----------
    robot : Robot
    """
    paper = load_spec(PAPER_ROBOT)
    return dataclasses.replace(robot.spec, source="") == dataclasses.replace(paper, source="")


def _efforts(robot: Robot) -> np.ndarray:
    return np.array([np.inf if j.limits.effort is None else j.limits.effort for j in robot.spec.joints])


def _ranges(robot: Robot) -> tuple[np.ndarray, np.ndarray]:
    lo = np.array([-UNLIMITED_HALF_RANGE if j.limits.lower is None else j.limits.lower for j in robot.spec.joints])
    hi = np.array([UNLIMITED_HALF_RANGE if j.limits.upper is None else j.limits.upper for j in robot.spec.joints])
    return lo, hi


def holding_capacity(robot: Robot, q) -> Capacity:
    """The heaviest payload and largest end-effector force the effort limits hold at ``q``.

    Per joint i with an effort limit, ``left_i = effort_i - |g_i(q)|`` is
    what the arm's own weight leaves; the payload's gravity force per kg,
    ``h_i = g_i(q, payload 1 kg) - g_i(q)``, is exact for the robot's payload
    point and gravity; a force F at the end effector loads the joint by at
    most ``|J_i| |F|``. Then ``mass = min_i left_i / |h_i|`` and
    ``force = min_i left_i / |J_i|`` over the joints they load (a bound
    from below: the signs of g and h may help).

    Parameters
    ----------
    robot : Robot
    q : (n,) array
        Posture, m or rad.

    Returns
    -------
    Capacity
        With ``rule = "mass"`` (moving mass, kg, and weight, N) when no joint the payload or the force loads
        has an effort limit.
    """
    reg = robot.registry("inputs")
    p = robot.params
    q = np.asarray(q, dtype=float)
    g = np.array(reg["g"].function(q, p)).ravel()
    h = np.array(reg["g"].function(q, robot.layout.with_payload(p, 1.0))).ravel() - g
    col = np.linalg.norm(np.array(reg["jacobian"].function(q, p)), axis=0)
    effort = _efforts(robot)
    limited = np.isfinite(effort)
    left = effort - np.abs(g)
    names = robot.joint_names
    overloaded = tuple(names[i] for i in np.flatnonzero(limited & (left < 0)))
    out = {}
    for what, load in (("mass", np.abs(h)), ("force", col)):
        use = limited & (load > _TINY * max(1.0, float(np.max(load, initial=0.0))))
        if not use.any():
            out[what] = None
            continue
        per = np.where(use, np.maximum(left, 0.0) / np.where(use, load, 1.0), np.inf)
        i = int(np.argmin(per))
        out[what] = (float(per[i]), names[i])
    if out["mass"] is None or out["force"] is None:
        d = robot.layout.decode(p)
        moving = float(sum(b.mass for b in d.links.values()))
        return Capacity(moving, moving * float(np.linalg.norm(d.gravity)), None, None, "mass", overloaded)
    return Capacity(out["mass"][0], out["force"][0], out["mass"][1], out["force"][1], "effort", overloaded)


def load_scales(robot: Robot, q) -> tuple[float, float]:
    """How much more payload and force ``robot`` holds at ``q`` than the mobile manipulator at the paper's q_rest.

    The factors that turn the paper's payload masses (kg) and disturbance amplitudes (N) into this robot's:
    :func:`holding_capacity` against :data:`PAPER_HOLD_MASS` and :data:`PAPER_HOLD_FORCE`, or, for a robot
    without effort limits, its moving mass and weight against the mobile manipulator's. 1 and 1 on the paper's
    robot at its q_rest. A sweep over payloads or disturbance amplitudes scales its values by them.

    Parameters
    ----------
    robot : Robot
    q : (n,) array
        Posture, m or rad.

    Returns
    -------
    mass_scale, force_scale : float
    """
    cap = holding_capacity(robot, q)
    if cap.rule == "effort":
        return cap.mass / PAPER_HOLD_MASS, cap.force / PAPER_HOLD_FORCE
    # Weight against weight: the same share of the mass wherever gravity points or how strong it is.
    return cap.mass / PAPER_MOVING_MASS, cap.force / (PAPER_MOVING_MASS * 9.81)


def most_manipulable(robot: Robot, count: int = POSTURES, seed: int = POSTURE_SEED) -> tuple[np.ndarray, int]:
    """The most manipulable of ``count`` seeded postures and the midpoint of the joint ranges.

    Manipulability is ``sqrt(det(J J^T))`` of the 3 x n position Jacobian
    (the volume of the end effector's velocity ellipsoid per unit joint
    rate). Postures are drawn uniformly in the central :data:`CENTRAL` of
    each joint's range (``[-1, 1]`` for a joint without limits); a posture
    in which a joint's effort limit is below the arm's own gravity force
    is taken only when every posture is.

    Parameters
    ----------
    robot : Robot
    count : int
        Seeded postures besides the midpoint.
    seed : int

    Returns
    -------
    q : (n,) array
        m or rad.
    considered : int
        Postures compared (``count + 1``).
    """
    n = robot.n
    lo, hi = _ranges(robot)
    mid, half = (lo + hi) / 2, CENTRAL * (hi - lo) / 2
    rng = np.random.default_rng(seed)
    Q = np.vstack([mid, mid + half * rng.uniform(-1.0, 1.0, (count, n))])
    reg, p = robot.registry("inputs"), robot.params
    k = len(Q)
    J = np.array(reg["jacobian"].function.map(k)(Q.T, p)).reshape(3, k, n).transpose(1, 0, 2)
    G = np.array(reg["g"].function.map(k)(Q.T, p)).T  # (k, n)
    w = np.sqrt(np.maximum(np.linalg.det(J @ J.transpose(0, 2, 1)), 0.0))
    holds = (np.abs(G) <= _efforts(robot)[None, :]).all(axis=1)
    if holds.any():
        w = np.where(holds, w, -1.0)
    return Q[int(np.argmax(w))], k  # argmax takes the first of equals: the midpoint wins a tie


def reach(robot: Robot, q) -> float:
    """The arm's reach at ``q``, m: the longest lever arm of a revolute joint.

    That is the largest norm of a revolute joint's column of the position
    Jacobian, the distance from its axis to the end effector. A robot
    without revolute joints (every joint prismatic) gets the smallest
    half-range of its joints instead.

    Parameters
    ----------
    robot : Robot
    q : (n,) array
        m or rad.
    """
    reg = robot.registry("inputs")
    col = np.linalg.norm(np.array(reg["jacobian"].function(np.asarray(q, dtype=float), robot.params)), axis=0)
    revolute = np.array([u == "rad" for u in robot.joint_units])
    if revolute.any() and float(np.max(col[revolute])) > 0:
        return float(np.max(col[revolute]))
    lo, hi = _ranges(robot)
    return float(np.min((hi - lo) / 2))


def _offset(robot: Robot, q_rest: np.ndarray, base: tuple) -> tuple:
    """The scenario's initial offsets repeated over the joints, each on the side within the joint's limits."""
    out = []
    for i, j in enumerate(robot.spec.joints):
        v = base[i % len(base)]
        lo = -np.inf if j.limits.lower is None else j.limits.lower
        hi = np.inf if j.limits.upper is None else j.limits.upper
        if not lo <= q_rest[i] + v <= hi:
            v = -v
        if not lo <= q_rest[i] + v <= hi:
            v = 0.0
        out.append(float(v))
    return tuple(out)


def _fmt(v, digits: int = 3) -> str:
    return "[" + ", ".join(f"{x:.{digits}g}" for x in v) + "]"


def _fitted_path(sc: Scenario, robot: Robot, path):
    """The path, its amplitude halved until compare's reference checks accept it, and why each try was refused."""
    from .conditions import check_reference
    first, refused = path.amplitude, []
    for k in range(HALVINGS + 1):
        ref = resolve(robot.registry("inputs"), robot.params, path, sc.dt)
        try:
            check_reference(dataclasses.replace(sc, path=path), robot, ref)
        except SpecError as exc:
            if exc.field == "path.q_rest" or k == HALVINGS:
                why = exc.rule if exc.field == "path.q_rest" else \
                    f"{exc.rule} (amplitude {_fmt(path.amplitude)} m, halved {k} times from {_fmt(first)} m)"
                raise SpecError(sc.source, exc.field, f"scenario {sc.name!r} adapted to robot {robot.name!r}: {why}; "
                                                      "set path.amplitude and path.q_rest in a scenario file") from None
            log.info("robot %s: %s; halving the path amplitude", robot.name, exc.rule)
            refused.append(f"{_fmt(path.amplitude)} m: {exc.rule}")
            path = dataclasses.replace(path, amplitude=tuple(a / 2 for a in path.amplitude))
            continue
        return path, refused
    raise AssertionError("unreachable")


def adapt_scenario(sc: Scenario, robot: Robot, explicit=frozenset()) -> tuple[Scenario, list[str]]:
    """``sc`` sized for ``robot``: every paper number the scenario does not set, by the rules of this module.

    On the built-in mobile manipulator (:func:`is_paper_robot`) the scenario
    is returned unchanged: the paper's numbers are its own.

    Parameters
    ----------
    sc : Scenario
    robot : Robot
        The robot it will run on.
    explicit : set of str
        Fields the scenario file sets (``"payload.mass"``, ``"path.amplitude"``, ...; see
        :func:`mmgen.study.scenario.load_scenario_fields`); they are kept. Empty for a built-in scenario.

    Returns
    -------
    scenario : Scenario
        With ``robot`` set to the description's source.
    notes : list of str
        What was adapted and why, one line each (empty when nothing was): for the user to read before the run.

    Raises
    ------
    SpecError
        ``end_effector`` when no posture moves the end effector in 3 directions (the path is 3-D); the field of
        :func:`mmgen.study.conditions.check_reference` when no path of the scenario's shape passes its checks on
        this robot, halved :data:`HALVINGS` times, or the start posture is beyond a joint's limits (naming the
        robot and the check).
    """
    if is_paper_robot(robot):
        return sc, []
    explicit = frozenset(explicit)
    n = robot.n
    log.info("adapting scenario %r to robot %r (%d joints)", sc.name, robot.name, n)
    kw: dict = {"robot": str(robot.spec.source)}
    lines: list[str] = []
    if "name" not in explicit:
        name = f"{sc.name}-{robot.name}"[:64]
        kw["name"] = name if NAME_RE.fullmatch(name) else sc.name
    q_rest = np.asarray(sc.path.q_rest, dtype=float)
    if "path.q_rest" not in explicit:
        q_rest, considered = most_manipulable(robot)
        J = np.array(robot.registry("inputs")["jacobian"].function(q_rest, robot.params))
        sv = np.linalg.svd(J, compute_uv=False)
        if not sv[-1] > _TINY * max(sv[0], 1.0):
            # No posture moves the end effector in 3 directions (a frame on a joint's axis, or fewer than 3
            # joints before it): no figure-eight fits, whatever its size.
            raise SpecError(robot.spec.source, "end_effector",
                            f"robot {robot.name!r}: its end effector moves in fewer than 3 directions in every one of "
                            f"the {considered} postures tried (the position Jacobian has rank "
                            f"{int(np.sum(sv > _TINY * max(sv[0], 1.0)))}), so it cannot follow the 3-D path of "
                            f"scenario {sc.name!r}; choose an end effector that more joints move (--ee)")
        lines.append(f"  path.q_rest {_fmt(q_rest)} m or rad: the most manipulable of {considered} seeded postures "
                     "(largest sqrt(det(J J^T)))")
    elif len(q_rest) != n:
        raise SpecError(sc.source, "path.q_rest", f"must have {n} entries (one per joint of robot {robot.name!r}), "
                                                  f"got {len(q_rest)}")
    path = dataclasses.replace(sc.path, q_rest=tuple(float(v) for v in q_rest))
    if "path.amplitude" not in explicit:
        L = reach(robot, q_rest)
        path = dataclasses.replace(path, amplitude=tuple(AMPLITUDE_FRACTION * L * s for s in PAPER_SHAPE))
        path, refused = _fitted_path(sc, robot, path)
        k = len(refused)
        lines.append(f"  path.amplitude {_fmt(path.amplitude)} m: {AMPLITUDE_FRACTION / 2**k:g} x its reach {L:.3g} m "
                     "(the longest lever arm of a revolute joint at q_rest) in the paper's 8:4:1 shape"
                     + (f" ({AMPLITUDE_FRACTION:g} x halved {k} time{'s' if k > 1 else ''} until the reference passed "
                        "the limit and singularity checks)" if k else ""))
        lines += [f"    refused: {r}" for r in refused]
    kw["path"] = path
    if "initial.offset" not in explicit:
        kw["initial_offset"] = _offset(robot, q_rest, tuple(sc.initial_offset) or (0.0,))
        lines.append(f"  initial.offset {_fmt(kw['initial_offset'])} m or rad: the scenario's "
                     f"{_fmt(sc.initial_offset)} repeated over {n} joints, each to the side within its limits")
    cap = holding_capacity(robot, q_rest)
    s_mass, s_force = load_scales(robot, q_rest)
    if cap.rule == "effort":
        why = (f"scaled by what the effort limits leave at q_rest: {cap.mass:.3g} kg (joint {cap.mass_joint}) and "
               f"{cap.force:.3g} N (joint {cap.force_joint}), against {PAPER_HOLD_MASS:.3g} kg and "
               f"{PAPER_HOLD_FORCE:.3g} N on the {PAPER_ROBOT} at the paper's q_rest")
    else:
        why = (f"scaled by the moving mass {cap.mass:.3g} kg against the {PAPER_ROBOT}'s {PAPER_MOVING_MASS:g} kg "
               "(the robot gives no effort limits to size them by)")
    if cap.overloaded:
        why += (f"; the effort limits of {', '.join(cap.overloaded)} do not hold the arm itself at q_rest, so "
                "nothing is left for a payload or a force")
    base = {"payload.mass": sc.payload_mass, "payload.design_mass": sc.payload_design_mass,
            "disturbance.amplitude": sc.disturbance_amplitude}
    if "payload.mass" in explicit:
        # The file's payload with the paper's design envelope: scenario_from_dict's rule, max(2.5 kg, mass), scaled.
        base["payload.design_mass"] = PAPER.payload_design_mass
    values = {"payload.mass": s_mass * base["payload.mass"], "disturbance.amplitude": s_force *
              base["disturbance.amplitude"]}
    mass = sc.payload_mass if "payload.mass" in explicit else values["payload.mass"]
    values["payload.design_mass"] = max(s_mass * base["payload.design_mass"], mass)
    attr = {"payload.mass": "payload_mass", "payload.design_mass": "payload_design_mass",
            "disturbance.amplitude": "disturbance_amplitude"}
    unit = {"payload.mass": "kg", "payload.design_mass": "kg", "disturbance.amplitude": "N"}
    set_here = [k for k in attr if k not in explicit]
    for k in set_here:
        kw[attr[k]] = values[k]
    if set_here:
        lines.append(f"  {', '.join(f'{k} {values[k]:.3g} {unit[k]}' for k in set_here)}: the scenario's "
                     f"{', '.join(f'{base[k]:g} {unit[k]}' for k in set_here)} {why}")
    kept = sorted(explicit & {"path.q_rest", "path.amplitude", "initial.offset", "payload.mass",
                              "payload.design_mass", "disturbance.amplitude", "name"})
    if kept:
        lines.append(f"  kept as the scenario file sets them: {', '.join(kept)}")
    out = dataclasses.replace(sc, **kw)
    head = (f"scenario {sc.name!r} adapted to robot {robot.name!r} ({n} joints), as {out.name!r} (the paper's numbers "
            f"are for the {PAPER_ROBOT}):")
    notes = [head] + lines
    for line in notes:
        log.debug("%s", line)
    return out, notes
