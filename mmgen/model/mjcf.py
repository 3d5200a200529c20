"""MJCF export: the same rigid-body dynamics for MuJoCo.

:func:`to_mjcf` writes a robot's kinematic tree, inertias, payload and
gravity as a MuJoCo model (MJCF), so that MuJoCo integrates the dynamics
mmgen derives: ``mujoco.MjModel.from_xml_string(robot.to_mjcf())``.

What is written and what is not, so that the two models are the same ODE:

* every moving body with its inertial (mass, centre of mass, principal
  moments and axes of the inertia about it, in the link frame); the
  payload's point mass is merged into the end-effector body's inertial by
  the parallel-axis theorem;
* a massless link with exactly one child (the x and y stages of a planar
  base) carries no MuJoCo body of its own, which MuJoCo refuses for moving
  bodies: its joint becomes an earlier joint of the child's body, moved into
  that body's frame, which is the same kinematics;
* ``revolute`` and ``continuous`` joints as hinges, ``prismatic`` as slides,
  about the joint's axis, with no range, armature or spring;
* each joint's viscous friction as MuJoCo's joint ``damping`` (the same force,
  ``-viscous * qd``); its Coulomb and static friction are not written, since
  mmgen's model of them is smooth (``tanh``) and MuJoCo's friction loss is a
  constraint: a robot that has them is exported without them, with a warning;
  compare it with mmgen's plant with its Coulomb and static levels set to
  zero (``plant(friction=False)`` drops the viscous friction too);
* gravity, the step ``dt`` and MuJoCo's classical RK4 integrator; contacts
  and every other constraint disabled (the model has no geometry anyway).

Refused, naming the joint or link: joints of several coordinates (MuJoCo's
free joint orders its quaternion and velocity differently from Pinocchio's
free-flyer), mimic joints (MuJoCo couples them by a soft equality
constraint, not by the kinematics), and moving bodies MuJoCo does not take
although mmgen does: a massless link with no child or with several, a link
with inertia but no mass, and an inertia with a zero principal moment (a
point mass, a thin rod). Principal moments that break the triangle
inequality ``A + B >= C`` by round-off only (a flat plate) are written with
``C = A + B``.
"""

from __future__ import annotations

import logging
import math
import xml.etree.ElementTree as ET

import numpy as np

from .geometry import rpy_to_matrix
from .spec import RobotSpec

log = logging.getLogger(__name__)

__all__ = ["to_mjcf", "MJCF_JOINTS", "TRIANGLE_TOL"]

#: mmgen joint type -> MuJoCo joint type.
MJCF_JOINTS = {"revolute": "hinge", "continuous": "hinge", "prismatic": "slide"}


def _num(x: float) -> str:
    # repr keeps every bit of the double: MuJoCo reads the same numbers mmgen uses.
    return repr(float(x) + 0.0)


def _vec(v) -> str:
    return " ".join(_num(x) for x in v)


def _quat(R: np.ndarray) -> tuple[float, float, float, float]:
    """The unit quaternion (w, x, y, z) of a rotation matrix (Shepperd's method: the largest pivot)."""
    t = np.trace(R)
    cands = [t, R[0, 0], R[1, 1], R[2, 2]]
    k = int(np.argmax(cands))
    if k == 0:
        s = 2.0 * math.sqrt(1.0 + t)
        q = (0.25 * s, (R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s)
    else:
        i, j, m = k - 1, k % 3, (k + 1) % 3
        s = 2.0 * math.sqrt(1.0 + R[i, i] - R[j, j] - R[m, m])
        v = [0.0, 0.0, 0.0]
        v[i] = 0.25 * s
        v[j] = (R[j, i] + R[i, j]) / s
        v[m] = (R[m, i] + R[i, m]) / s
        q = ((R[m, j] - R[j, m]) / s, *v)
    return tuple(float(x) for x in q)


def _placement(xyz, rpy) -> tuple[np.ndarray, np.ndarray]:
    return rpy_to_matrix(rpy), np.asarray(xyz, dtype=float)


def _inertial(spec: RobotSpec, i: int) -> tuple[float, np.ndarray, np.ndarray]:
    """Body ``i``'s mass (kg), centre of mass (link frame, m) and inertia about it (kg m^2), payload included."""
    lk = spec.tree[i].joint.link
    m, c, I = float(lk.mass), np.asarray(lk.com, float), lk.inertia.matrix()
    pl = spec.payload
    if i != spec.ee_index or pl.mass <= 0:
        return m, c, I
    R_ee, p_ee = _placement(spec.end_effector.xyz, spec.end_effector.rpy)
    pm, pc = float(pl.mass), p_ee + R_ee @ np.asarray(pl.offset, float)
    mt = m + pm
    ct = (m * c + pm * pc) / mt

    def shift(mass, d):
        return mass * (float(d @ d) * np.eye(3) - np.outer(d, d))
    return mt, ct, I + shift(m, c - ct) + shift(pm, pc - ct)


#: Principal moments may break ``A + B >= C`` by this fraction of the largest before export refuses them.
TRIANGLE_TOL = 1e-9


def _principal(spec: RobotSpec, link: str, m: float, I: np.ndarray) -> tuple[np.ndarray, tuple]:
    """MuJoCo's ``diaginertia`` and ``quat`` of an inertia about the centre of mass, or ValueError naming ``link``."""
    where = f"{spec.source}: link {link!r}"
    if not m > 0:
        raise ValueError(f"{where} has no mass but an inertia; MuJoCo needs a positive mass on every moving body")
    d, V = np.linalg.eigh(I)
    if np.linalg.det(V) < 0:
        V[:, 0] = -V[:, 0]
    big = float(d.max())
    if not big > 0 or float(d.min()) <= 1e-12 * big:
        raise ValueError(f"{where}: principal moments {_vec(d)} kg m^2 (a point mass or a thin rod); MuJoCo needs "
                         "every moving body's inertia positive definite, so it cannot be exported to MJCF")
    d = d.copy()
    for k in range(3):
        i, j = (k + 1) % 3, (k + 2) % 3
        over = d[k] - d[i] - d[j]
        if over > TRIANGLE_TOL * big:
            raise ValueError(f"{where}: principal moments {_vec(d)} kg m^2 break A + B >= C; not a rigid body's")
        if over > 0:
            d[k] = d[i] + d[j]  # a flat plate whose round-off broke the inequality
    return d, _quat(V)


def to_mjcf(spec: RobotSpec, dt: float = 1e-3) -> str:
    """An MJCF document with the same rigid-body dynamics (see the module docstring).

    Parameters
    ----------
    spec : RobotSpec
        A tree of revolute, continuous, prismatic joints (and folded fixed ones) on a fixed base.
    dt : float
        MuJoCo's time step (``option/timestep``), s; its integrator is RK4.

    Returns
    -------
    str
        The document. Body names are the link names, joint names the joint names. MuJoCo orders
        ``qpos`` and ``qvel`` depth-first through the document: the same order as mmgen's ``q`` for a
        serial chain; on a branched tree find a joint's coordinate by name
        (``model.joint(name).qposadr``).

    Raises
    ------
    ValueError
        For a joint or link MJCF cannot carry as mmgen models it (named, with the rule; see the module
        docstring), or ``dt <= 0``.
    """
    if not (dt > 0 and math.isfinite(dt)):
        raise ValueError(f"dt must be a positive number of seconds, got {dt!r}")
    tree = spec.tree
    for b in tree:
        j = b.joint
        if b.mimic:
            raise ValueError(f"{spec.source}: joint {j.name!r} is a mimic joint; MuJoCo couples joints by a soft "
                             "equality constraint, not the same dynamics, so it is not exported to MJCF")
        if j.type not in MJCF_JOINTS:
            raise ValueError(f"{spec.source}: joint {j.name!r} is {j.type}; MJCF export takes "
                             f"{', '.join(sorted(MJCF_JOINTS))} joints (one coordinate each)")
    dry = [b.joint.name for b in tree if b.joint.friction.coulomb or b.joint.friction.static]
    if dry:
        log.warning("%s: MJCF has no smooth Coulomb friction; exported without the Coulomb and static friction of "
                    "joint(s) %s (their viscous friction is MuJoCo's damping)", spec.source, ", ".join(dry))
    children: dict[int, list[int]] = {i: [] for i in range(-1, len(tree))}
    for i, b in enumerate(tree):
        children[b.parent].append(i)
    # A massless link with one child folds into it; every other body is a MuJoCo body.
    # (The end-effector link folds too unless it holds the payload's mass.)
    holds = spec.payload.mass > 0
    folds = {i for i, b in enumerate(tree) if b.joint.link.massless and len(children[i]) == 1
             and not (i == spec.ee_index and holds)}
    for i, b in enumerate(tree):
        if i not in folds and b.joint.link.massless and not (i == spec.ee_index and holds):
            raise ValueError(f"{spec.source}: link {b.joint.link.name!r} is massless and carries "
                             f"{len(children[i])} moving links; MuJoCo refuses a moving body of zero mass")

    root = ET.Element("mujoco", model=spec.name)
    ET.SubElement(root, "compiler", angle="radian", autolimits="false")
    opt = ET.SubElement(root, "option", timestep=_num(dt), integrator="RK4", gravity=_vec(spec.gravity))
    ET.SubElement(opt, "flag", contact="disable", constraint="disable")
    world = ET.SubElement(root, "worldbody")

    def emit(parent_el, i: int, pending: list[int]) -> None:
        """Write body ``i`` under ``parent_el``; ``pending``: the folded massless bodies above it, outermost first."""
        if i in folds:
            emit(parent_el, children[i][0], pending + [i])
            return
        chain = pending + [i]
        # Body frame B = T_1 ... T_m (the joint origins); joint k moves in B's frame as
        # S_k^-1 Q_k S_k with S_k = T_{k+1} ... T_m: an axis R_S^T a through the point -R_S^T t_S.
        R_B, t_B = np.eye(3), np.zeros(3)
        for k in chain:
            R, t = _placement(tree[k].joint.xyz, tree[k].joint.rpy)
            R_B, t_B = R_B @ R, R_B @ t + t_B
        el = ET.SubElement(parent_el, "body", name=tree[i].joint.link.name, pos=_vec(t_B), quat=_vec(_quat(R_B)))
        R_S, t_S = np.eye(3), np.zeros(3)
        moves = []
        for k in reversed(chain):
            j = tree[k].joint
            moves.append((j, R_S.T @ np.asarray(j.axis, float), -(R_S.T @ t_S)))
            R, t = _placement(j.xyz, j.rpy)
            R_S, t_S = R @ R_S, R @ t_S + t
        m, c, I = _inertial(spec, i)
        d, quat = _principal(spec, tree[i].joint.link.name, m, I)
        ET.SubElement(el, "inertial", pos=_vec(c), mass=_num(m), diaginertia=_vec(d), quat=_vec(quat))
        for j, axis, pos in reversed(moves):
            ET.SubElement(el, "joint", name=j.name, type=MJCF_JOINTS[j.type], axis=_vec(axis), pos=_vec(pos),
                          limited="false", damping=_num(j.friction.viscous), armature="0", frictionloss="0")
        for c_ in children[i]:
            emit(el, c_, [])

    for i in children[-1]:
        emit(world, i, [])
    ET.indent(root)
    return ET.tostring(root, encoding="unicode") + "\n"
