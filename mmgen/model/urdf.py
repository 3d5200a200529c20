"""URDF import (kinematic trees) and export.

Import accepts trees of ``revolute``, ``continuous``, ``prismatic`` and
``fixed`` joints, as Pinocchio reads them:

* fixed joints (and whole fixed subtrees) are folded into their moving
  ancestor: inertias merge by the parallel-axis theorem, and every folded
  link stays available as a named :class:`~mmgen.model.spec.Frame`;
* the end effector is a named link or frame (``ee=``), by default the tip
  of the chain: the last moving link, followed down while it has exactly
  one fixed child link;
* ``root=``/``tip=`` keep one sub-chain, locking the other joints at 0
  (mimic joints of a kept joint stay coupled);
* ``mimic`` joints become coupled coordinates (``RobotSpec.mimics``:
  ``q = multiplier * q_leader + offset``, Pinocchio's convention; a mimic of
  a mimic is composed down to the joint it finally follows); ``mimic="lock"``
  locks them instead at the value they take with their leader at 0 (their
  offset), and ``mimic="error"`` refuses them; a mimic joint whose leader is
  locked is locked too. ``floating`` and ``planar`` joints and closed loops
  are refused, naming the joint;
* rounded constants (``1.5708`` for pi/2) snap to exact values within
  :data:`SNAP_TOL`, recorded in ``RobotSpec.adjustments``; a near-zero
  cosine would otherwise make every product of the derivation dense.

URDF requires ``effort`` and ``velocity`` on every limit; an exported robot
that has none writes 0, and an imported 0 is read as "not given". Likewise
``lower = upper = 0`` (URDF's default) is read as "no position limits".
"""

from __future__ import annotations

import dataclasses
import logging
import math
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from ..errors import SpecError
from .geometry import combine_inertias, matrix_to_rpy, rpy_to_matrix
from .spec import (
    ROBOT_NAME_RULE,
    EndEffector,
    Frame,
    Friction,
    Inertia,
    Joint,
    Limits,
    Link,
    Mimic,
    Payload,
    RobotSpec,
    validate,
)
from .toml_reader import read_source

log = logging.getLogger(__name__)

__all__ = ["load_urdf", "parse_urdf", "to_urdf", "ee_link_name", "snap_angle", "SNAP_TOL", "MIMIC_MODES"]

#: What the loader does with ``<mimic>`` joints (see :func:`parse_urdf`).
MIMIC_MODES = ("couple", "lock", "error")

_ACCEPTED = {"revolute", "continuous", "prismatic", "fixed", "floating", "planar"}
_REFUSED = {
    "spherical": "URDF has no spherical joint type; write it in a TOML description (type = \"spherical\")",
}
#: URDF joint type -> mmgen joint type (:mod:`mmgen.model.joints`), as Pinocchio reads them.
_KINDS = {"revolute": "revolute", "continuous": "revolute", "prismatic": "prismatic",
          "floating": "free-flyer", "planar": "planar"}

#: The joint that ``root_joint=`` adds above the file's root link, and the world it hangs from
#: (Pinocchio's names for both).
ROOT_JOINT_NAME = "root_joint"
WORLD_NAME = "universe"
#: What ``root_joint=`` accepts: the URDF as written, or a free-flyer or planar joint above its root.
ROOT_JOINTS = ("fixed", "free-flyer", "planar")

#: Default snapping tolerance, rad (and for axis components): files print pi/2
#: as 1.5708 (3.7e-6 from it) or 1.57079632679.
SNAP_TOL = 1e-5


def _floats(src: str, where: str, text: str | None, default: tuple[float, ...]) -> np.ndarray:
    if text is None:
        return np.array(default, dtype=float)
    try:
        vals = [float(t) for t in text.split()]
    except ValueError:
        raise SpecError(src, where, f"must be numbers, got {text!r}") from None
    if len(vals) != len(default):
        raise SpecError(src, where, f"must have {len(default)} numbers, got {text!r}")
    if not np.all(np.isfinite(vals)):
        raise SpecError(src, where, f"must be finite, got {text!r}")
    return np.array(vals)


def _attr_float(src: str, where: str, el: ET.Element, key: str, default: float | None) -> float | None:
    v = el.get(key)
    if v is None:
        if default is None:
            return None
        return default
    return float(_floats(src, f"{where}@{key}", v, (0.0,))[0])


def _origin(src: str, where: str, el: ET.Element | None, snap: "_Snapper | None" = None) -> np.ndarray:
    """4x4 transform of an ``<origin>`` element (identity when absent).

    With ``snap``, each angle is snapped as written, before any composition, so
    that folded fixed joints leave no residue in the translations either.
    """
    T = np.eye(4)
    if el is None:
        return T
    rpy = _floats(src, f"{where}/origin@rpy", el.get("rpy"), (0.0, 0.0, 0.0))
    if snap is not None:
        rpy = snap.angles(f"{where}/origin@rpy", rpy)
    T[:3, :3] = rpy_to_matrix(rpy)
    T[:3, 3] = _floats(src, f"{where}/origin@xyz", el.get("xyz"), (0.0, 0.0, 0.0))
    return T


def _inertial(src: str, link: ET.Element) -> tuple[float, np.ndarray, np.ndarray]:
    """Mass, COM and inertia about the COM in the link frame."""
    where = f"link[@name='{link.get('name')}']/inertial"
    el = link.find("inertial")
    if el is None:
        return 0.0, np.zeros(3), np.zeros((3, 3))
    T = _origin(src, where, el.find("origin"))
    m_el = el.find("mass")
    if m_el is None or m_el.get("value") is None:
        raise SpecError(src, f"{where}/mass", "required element or its value attribute is missing")
    mass = _attr_float(src, f"{where}/mass", m_el, "value", None)
    i_el = el.find("inertia")
    if i_el is None:
        raise SpecError(src, f"{where}/inertia", "required element is missing")
    vals = {k: _attr_float(src, f"{where}/inertia", i_el, k, 0.0)
            for k in ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")}
    I = Inertia(**vals).matrix()
    R = T[:3, :3]
    return mass, T[:3, 3], R @ I @ R.T


def _name(source: str, s: str) -> str:
    """The robot name as a C identifier (it prefixes C symbols); a changed name is logged once.

    Characters other than ASCII letters and digits become ``_``; runs of
    ``_`` collapse and leading or trailing ones go (CasADi rejects them); a
    leading digit gets ``robot_`` before it; the result is cut to 48.
    """
    out = re.sub(r"[^A-Za-z0-9]+", "_", s).strip("_")
    out = out if out and not out[0].isdigit() else f"robot_{out}".rstrip("_")
    out = out[:48].rstrip("_")
    if out != s:
        log.warning("%s: robot@name %r is used as %r (the name prefixes C symbols: %s)", source, s, out,
                    ROBOT_NAME_RULE)
    return out


def ee_link_name(spec: RobotSpec) -> str:
    """Name of the end-effector link :func:`to_urdf` writes: ``<robot>_end_effector``, made unique.

    Parameters
    ----------
    spec : RobotSpec
    """
    joints = [b.joint for b in spec.tree]
    taken = ({spec.base} | {j.name for j in joints} | {j.link.name for j in joints}
             | {f.name for f in spec.frames if f.name != spec.end_effector.frame})
    name, k = f"{spec.name}_end_effector", 1
    while name in taken or f"{name}_joint" in taken:
        k += 1
        name = f"{spec.name}_end_effector_{k}"
    return name


def _topology(source: str, root: ET.Element, mimic: str) -> tuple[dict, dict, dict, str]:
    """Links by name, child joints by parent link, the parent joint of each link, and the root link.

    Refuses what mmgen cannot represent, naming the joint and the feature.
    """
    links = {}
    for el in root.findall("link"):
        nm = el.get("name")
        if not nm:
            raise SpecError(source, "link@name", "every <link> needs a name")
        if nm in links:
            raise SpecError(source, f"link[@name='{nm}']", "duplicate link name")
        links[nm] = el
    joints_by_parent: dict[str, list[ET.Element]] = {}
    parent_joint: dict[str, ET.Element] = {}
    names = set()
    for el in root.findall("joint"):
        nm = el.get("name", "")
        where = f"joint[@name='{nm}']"
        if nm in names:
            raise SpecError(source, where, "duplicate joint name")
        names.add(nm)
        jt = el.get("type")
        if jt in _REFUSED:
            raise SpecError(source, f"{where}@type", f"{jt} joints are not supported: {_REFUSED[jt]}")
        if jt not in _ACCEPTED:
            raise SpecError(source, f"{where}@type",
                            f"joint type {jt!r} is not supported; accepted: {', '.join(sorted(_ACCEPTED))}")
        p, c = el.find("parent"), el.find("child")
        if p is None or c is None or p.get("link") not in links or c.get("link") not in links:
            raise SpecError(source, where, "parent and child must name existing links")
        child = c.get("link")
        if child in parent_joint:
            raise SpecError(source, where, f"link {child!r} has two parent joints "
                            f"({parent_joint[child].get('name')!r} too): closed kinematic loops are not supported")
        parent_joint[child] = el
        joints_by_parent.setdefault(p.get("link"), []).append(el)
    if not links:
        raise SpecError(source, "<tree>", "the file has no <link> elements")
    roots = [nm for nm in links if nm not in parent_joint]
    if len(roots) != 1:
        raise SpecError(source, "<tree>", f"expected exactly one root link, found {roots or 'none (a loop)'}")
    # Pinocchio visits a link's child joints in the order urdfdom stores them: sorted by name (a
    # std::map, bytewise), not in file order. The same order numbers the joints the same way.
    for kids in joints_by_parent.values():
        kids.sort(key=lambda el: el.get("name", "").encode())
    return links, joints_by_parent, parent_joint, roots[0]


def snap_angle(v: float, tol: float) -> float:
    """``v`` moved to the nearest multiple of pi/2 when it is within ``tol`` of it.

    Parameters
    ----------
    v : float
        Angle, rad.
    tol : float
        Tolerance, rad.

    Returns
    -------
    float
    """
    k = round(v / (math.pi / 2))
    exact = k * (math.pi / 2)
    return exact if abs(v - exact) <= tol else v


def _snap_axis(axis: np.ndarray, tol: float) -> np.ndarray:
    """Axis components within ``tol`` of 0 become 0, then the axis is normalised again."""
    out = np.where(np.abs(axis) <= tol, 0.0, axis)
    n = np.linalg.norm(out)
    if n == 0.0:
        return axis
    out = out / n
    return np.where(np.abs(np.abs(out) - 1.0) <= tol, np.sign(out), out)


class _Snapper:
    """Snaps rounded constants (``1.5708`` for pi/2) and records the largest change."""

    def __init__(self, tol: float | None):
        self.tol = tol
        self.changes: list[tuple[str, float]] = []

    def rpy(self, where: str, R: np.ndarray) -> tuple[float, float, float]:
        rpy = matrix_to_rpy(R)
        if not self.tol:
            return rpy
        out = tuple(snap_angle(v, self.tol) for v in rpy)
        self._note(where, max(abs(a - b) for a, b in zip(rpy, out)))
        return out

    def angles(self, where: str, rpy) -> np.ndarray:
        if not self.tol:
            return np.asarray(rpy, dtype=float)
        out = np.array([snap_angle(float(v), self.tol) for v in rpy])
        self._note(where, float(np.max(np.abs(out - np.asarray(rpy, dtype=float)))))
        return out

    def axis(self, where: str, axis: np.ndarray) -> np.ndarray:
        if not self.tol:
            return axis
        out = _snap_axis(axis, self.tol)
        self._note(where, float(np.max(np.abs(out - axis / np.linalg.norm(axis)))))
        return out

    def _note(self, where: str, d: float) -> None:
        if d > 1e-15:
            self.changes.append((where, d))


def _limits(source: str, where: str, el: ET.Element) -> Limits:
    lim_el = el.find("limit")
    if lim_el is None:
        return Limits()
    lo = _attr_float(source, f"{where}/limit", lim_el, "lower", 0.0)
    hi = _attr_float(source, f"{where}/limit", lim_el, "upper", 0.0)
    eff = _attr_float(source, f"{where}/limit", lim_el, "effort", 0.0)
    vel = _attr_float(source, f"{where}/limit", lim_el, "velocity", 0.0)
    if el.get("type") == "continuous" or (lo == 0.0 and hi == 0.0):
        lo = hi = None
    for key, v in (("effort", eff), ("velocity", vel)):
        if v < 0:
            # The TOML reader's rule: a limit is positive when given.
            raise SpecError(source, f"{where}/limit@{key}", f"must be positive (0: not given), got {v}")
    return Limits(lo, hi, eff if eff > 0 else None, vel if vel > 0 else None)


def _friction(source: str, where: str, el: ET.Element) -> Friction:
    dyn = el.find("dynamics")
    if dyn is None:
        return Friction()
    damp = _attr_float(source, f"{where}/dynamics", dyn, "damping", 0.0)
    fric = _attr_float(source, f"{where}/dynamics", dyn, "friction", 0.0)
    return Friction(viscous=damp, coulomb=fric, static=fric)


def _flush(bodies, name: str) -> Link:
    m, c, I = combine_inertias(bodies)
    return Link(name=name, mass=m, com=tuple(float(x) for x in c), inertia=Inertia.from_matrix(I))


def _path_to(parent_joint: dict, root: str, tip: str) -> set[str]:
    """Names of the joints on the path from link ``root`` down to link ``tip``."""
    out, cur = set(), tip
    while cur != root:
        el = parent_joint.get(cur)
        if el is None:
            raise ValueError(cur)
        out.add(el.get("name"))
        cur = el.find("parent").get("link")
    return out


def _walk_tree(source: str, links: dict, joints_by_parent: dict, root: str, keep, lock_value, snap: _Snapper,
               root_joint: str = "fixed"):
    """The moving joints in depth-first order, children sorted by joint name (Pinocchio's numbering).

    Fixed and locked joints are folded in. ``keep(el)`` tells whether a
    moving joint stays a moving joint; the others are folded at
    ``lock_value(name)``. With a ``root_joint`` other than ``"fixed"``, the
    root link moves on that joint (:data:`ROOT_JOINT_NAME`, first). Returns
    the joints, the frames (one per folded link, in its moving ancestor's
    frame), the names of the locked joints, and the fixed child links of
    every link.
    """
    joints: list[Joint] = []
    frames: list[Frame] = []
    locked: list[str] = []
    fixed_children: dict[str, list[str]] = {}
    bodies: dict[str, list] = {}  # moving link -> bodies (m, com, I) fixed to it, in its frame
    anchor0 = None
    if root_joint != "fixed":
        joints.append(Joint(name=ROOT_JOINT_NAME, type=root_joint, axis=(0.0, 0.0, 1.0), link=Link(root, 0.0)))
        bodies[root] = [_inertial(source, links[root])]
        anchor0 = root
    # Stack of joints still to visit: (joint element, parent link, its moving ancestor link or
    # None for the world, transform ancestor -> parent link). Children go on in reverse
    # order, so that they come off in that order.
    stack = [(el, root, anchor0, np.eye(4)) for el in reversed(joints_by_parent.get(root, []))]
    while stack:
        el, link, anchor, T_al = stack.pop()
        nm = el.get("name", "")
        where = f"joint[@name='{nm}']"
        child = el.find("child").get("link")
        T = T_al @ _origin(source, where, el.find("origin"), snap)
        jt = el.get("type")
        cm, cc, cI = _inertial(source, links[child])
        if jt != "fixed" and keep(el):
            axis_el = el.find("axis")
            axis = _floats(source, f"{where}/axis@xyz", axis_el.get("xyz") if axis_el is not None else None,
                           (1.0, 0.0, 0.0))
            if np.linalg.norm(axis) == 0.0:
                raise SpecError(source, f"{where}/axis@xyz", "axis must not be the zero vector")
            axis = snap.axis(f"{where}/axis@xyz", axis / np.linalg.norm(axis))
            kind = _KINDS[jt]
            lim, fric = _limits(source, where, el), _friction(source, where, el)
            if kind == "planar":
                if axis_el is not None and not np.allclose(axis, (0.0, 0.0, 1.0)):
                    # Pinocchio's planar joint moves in the xy plane of its frame.
                    raise SpecError(source, f"{where}/axis@xyz",
                                    "a planar joint moves in the xy plane of its frame: its axis (the plane's "
                                    f"normal) must be 0 0 1, got {axis_el.get('xyz')!r}; rotate the joint origin")
            if kind in ("planar", "free-flyer"):
                # Limits and damping of several coordinates have no one meaning; Pinocchio drops them too.
                lim, fric, axis = Limits(), Friction(), np.array([0.0, 0.0, 1.0])
            joints.append(Joint(name=nm, type=kind, axis=tuple(float(a) for a in axis),
                                link=Link(child, 0.0), xyz=tuple(float(x) for x in T[:3, 3]),
                                rpy=snap.rpy(f"{where}/origin@rpy", T[:3, :3]),
                                limits=lim, friction=fric, parent=anchor))
            bodies[child] = [(cm, cc, cI)]
            child_anchor, T_child = child, np.eye(4)
        else:
            if jt != "fixed":
                # A locked joint: folded at its lock value (a mimic joint's with its leader at 0, else 0).
                locked.append(nm)
                T = T @ _joint_motion(source, where, el, lock_value(nm))
            fixed_children.setdefault(link, []).append(child)
            R = T[:3, :3]
            if anchor is not None:
                bodies[anchor].append((cm, R @ cc + T[:3, 3], R @ cI @ R.T))
            frames.append(Frame(name=child, link=anchor or root, xyz=tuple(float(x) for x in T[:3, 3]),
                                rpy=snap.rpy(f"{where}/origin@rpy", R)))
            child_anchor, T_child = anchor, T
        stack.extend((c, child, child_anchor, T_child) for c in reversed(joints_by_parent.get(child, [])))
    joints = [dataclasses.replace(j, link=_flush(bodies[j.link.name], j.link.name)) for j in joints]
    return joints, frames, locked, fixed_children


def _mimics(source: str, xml: ET.Element) -> dict[str, tuple[str, float, float]]:
    """Every mimic joint of the file -> (the non-mimic joint it follows, multiplier, offset), composed.

    ``q = a2 (a1 q0 + b1) + b2`` for a mimic of a mimic; a loop of mimic
    joints or a missing leader is a SpecError. A ``<mimic>`` on a fixed joint
    is ignored; a mimic joint of a fixed joint is locked (its leader never moves).
    """
    by_name = {el.get("name", ""): el for el in xml.findall("joint")}
    direct = {}
    for nm, el in by_name.items():
        m = el.find("mimic")
        if m is None or el.get("type") == "fixed":
            continue  # a fixed joint does not move, whatever it would follow
        where = f"joint[@name='{nm}']/mimic"
        leader = m.get("joint")
        if leader not in by_name:
            raise SpecError(source, f"{where}@joint", f"{leader!r} is not a joint of the file")
        direct[nm] = (leader, _attr_float(source, where, m, "multiplier", 1.0),
                      _attr_float(source, where, m, "offset", 0.0))
    out = {}
    for nm in direct:
        leader, a, b = direct[nm]
        seen = {nm}
        while leader in direct:
            if leader in seen:
                raise SpecError(source, f"joint[@name='{nm}']/mimic@joint", "mimic joints follow each other in a loop")
            seen.add(leader)
            l2, a2, b2 = direct[leader]
            leader, a, b = l2, a * a2, a * b2 + b
        out[nm] = (leader, a, b)
    return out


def _joint_motion(source: str, where: str, el: ET.Element, value: float) -> np.ndarray:
    """4x4 transform of a revolute or prismatic joint at position ``value`` (a floating or planar one: neutral)."""
    if el.get("type") in ("floating", "planar"):
        return np.eye(4)
    axis_el = el.find("axis")
    axis = _floats(source, f"{where}/axis@xyz", axis_el.get("xyz") if axis_el is not None else None, (1.0, 0.0, 0.0))
    axis = axis / np.linalg.norm(axis)
    T = np.eye(4)
    if el.get("type") == "prismatic":
        T[:3, 3] = axis * value
    else:
        K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
        T[:3, :3] = np.eye(3) + math.sin(value) * K + (1 - math.cos(value)) * K @ K
    return T


def _default_ee(source: str, robot: str, joints: list[Joint], fixed_children: dict) -> str:
    """The tip of a chain: the last moving link, followed down while it has exactly one fixed child link.

    Where several fixed links hang there, the one :func:`to_urdf` writes
    (``<robot>_end_effector``) is taken, so that an exported robot reads back the same.
    """
    parents = [j.parent for j in joints]
    chain = all(p == (joints[i - 1].link.name if i else None) for i, p in enumerate(parents))
    exported = [k for kids in fixed_children.values() for k in kids if k.startswith(f"{robot}_end_effector")]
    if not chain and len(exported) == 1:
        return exported[0]  # mmgen's own export of a tree
    if not chain:
        leaves = [j.link.name for j in joints if j.link.name not in parents]
        raise SpecError(source, "<end effector>",
                        f"the moving joints form a tree with {len(leaves)} tips ({', '.join(leaves[:8])}"
                        f"{', ...' if len(leaves) > 8 else ''}): "
                        "name the end-effector link or frame with ee=..., or a sub-chain with tip=...")
    cur = joints[-1].link.name
    while True:
        kids = fixed_children.get(cur, ())
        mine = [k for k in kids if k.startswith(f"{robot}_end_effector")]
        if len(kids) == 1 or len(mine) == 1:
            cur = kids[0] if len(kids) == 1 else mine[0]
        else:
            return cur


def parse_urdf(text: str, source: str = "<string>", *, ee: str | None = None, root: str | None = None,
               tip: str | None = None, mimic: str = "couple", snap: float | None = SNAP_TOL,
               frames=(), root_joint: str = "fixed") -> RobotSpec:
    """Build a validated :class:`RobotSpec` from URDF text (see the module docstring).

    Parameters
    ----------
    text : str
        URDF (XML) text with a ``<robot>`` root.
    source : str
        File name named in error messages and recorded as the spec's ``source``.
    ee : str or None
        The end-effector link or frame (a link reached by fixed joints). Default: ``tip``, else the
        tip of the chain (the last moving link followed down its line of fixed links); a tree of
        moving joints needs it named.
    root, tip : str or None
        Keep only the sub-chain from link ``root`` (the file's root by default; it becomes the base)
        down to link ``tip``: joints off that path are locked at 0 and their links kept as fixed bodies.
    mimic : {"couple", "lock", "error"}
        ``couple`` (the default) keeps mimic joints as coupled coordinates (``RobotSpec.mimics``);
        ``lock`` locks them at their offset (their links kept as fixed bodies); ``error`` refuses them.
        A mimic joint with multiplier 0 is locked at its offset in every mode (it cannot move).
    snap : float or None
        Tolerance (rad, and for unit-axis components) within which joint-origin angles snap to
        multiples of pi/2 and axis components to 0 or +-1; None or 0 turns snapping off. The
        changes are recorded in ``RobotSpec.adjustments``.
    frames : sequence of str
        Links or frames whose poses and 6 x nv Jacobians are generated besides the end
        effector's (``frames_pose``, ``frames_jacobian``).
    root_joint : {"fixed", "free-flyer", "planar"}
        ``fixed`` (the default, Pinocchio's too): the root link is the fixed base, as the file writes
        it. ``free-flyer`` or ``planar``: the root link moves on a joint of that type named
        ``root_joint`` from the world ``universe`` (``pin.buildModelFromUrdf(path,
        pin.JointModelFreeFlyer())``); its coordinates come first in q. A tree with a moving root
        has its end effector on the root link unless ``ee`` or ``tip`` names another.

    Returns
    -------
    RobotSpec
        Its payload is empty.

    Raises
    ------
    SpecError
        On malformed XML, an unsupported structure or joint, a name that is not found, or an invalid field.
    """
    if mimic not in MIMIC_MODES:
        raise ValueError(f"mimic must be one of {', '.join(MIMIC_MODES)}, got {mimic!r}")
    if root_joint not in ROOT_JOINTS:
        raise ValueError(f"root_joint must be one of {', '.join(ROOT_JOINTS)}, got {root_joint!r}")
    if isinstance(frames, str):
        raise TypeError("frames must be a sequence of names, not one string")
    requested = tuple(str(f) for f in frames)
    try:
        xml = ET.fromstring(text)
    except ET.ParseError as exc:
        raise SpecError(source, "<syntax>", f"not well-formed XML: {exc}") from None
    except RecursionError:
        raise SpecError(source, "<syntax>", "elements nested too deeply") from None
    if xml.tag != "robot":
        raise SpecError(source, "<root>", f"the root element must be <robot>, got <{xml.tag}>")
    links, joints_by_parent, parent_joint, file_root = _topology(source, xml, mimic)
    base = file_root if root is None else root
    for what, nm in (("root", root), ("tip", tip), ("ee", ee)):
        if nm is not None and nm not in links:
            raise SpecError(source, f"<{what}>", f"no link {nm!r} in the file")
    keep_only = None
    if tip is not None:
        try:
            keep_only = _path_to(parent_joint, base, tip)
        except ValueError:
            raise SpecError(source, "<tip>", f"link {tip!r} is not below the root {base!r}") from None

    follows = _mimics(source, xml)
    moving = {el.get("name", "") for el in xml.findall("joint") if el.get("type") != "fixed"}
    kept = moving if keep_only is None else moving & keep_only
    if mimic == "error":
        # Only mimic joints that would be kept refuse the file: off a chosen sub-chain they are
        # locked like every other joint there.
        for nm in sorted(follows.keys() & kept):
            raise SpecError(source, f"joint[@name='{nm}']/mimic",
                            "mimic joints are refused (mimic='error'); load with mimic='couple' (the default) "
                            "to keep them as coupled coordinates, or mimic='lock' to lock them at their offset")
    # A mimic joint stays coupled while the joint it follows moves (and it can move itself), off a
    # chosen sub-chain too: it moves with a joint that is kept.
    leaders = {nm for nm in kept if nm not in follows}
    kept = leaders | ({nm for nm, (ld, a, _) in follows.items() if ld in leaders and a != 0.0}
                      if mimic == "couple" else set())
    for nm in sorted(follows.keys() - kept):
        ld, a, _ = follows[nm]
        if mimic == "couple" and (a == 0.0 or ld not in moving):
            log.info("%s: mimic joint %r locked at its offset (%s)", source, nm,
                     "multiplier 0" if a == 0.0 else f"it follows the fixed joint {ld!r}")

    def keep(el):
        return el.get("name", "") in kept

    def lock_value(nm: str) -> float:
        return follows[nm][2] if nm in follows else 0.0

    if root_joint != "fixed":
        for el in xml.findall("joint"):
            if el.get("name") == ROOT_JOINT_NAME:
                raise SpecError(source, f"joint[@name='{ROOT_JOINT_NAME}']",
                                f"root_joint={root_joint!r} adds a joint named {ROOT_JOINT_NAME!r}, which the "
                                "file has already")
        if WORLD_NAME in links:
            raise SpecError(source, f"link[@name='{WORLD_NAME}']",
                            f"root_joint={root_joint!r} hangs the robot from a world named {WORLD_NAME!r}, "
                            "which the file uses as a link name")
    snapper = _Snapper(snap)
    joints, frames, locked, fixed_children = _walk_tree(source, links, joints_by_parent, base, keep, lock_value,
                                                        snapper, root_joint)
    if not joints:
        raise SpecError(source, "<tree>", "no revolute, continuous, prismatic, floating or planar joint: "
                                          "nothing moves (a root_joint='free-flyer' makes the whole file move)")
    robot = _name(source, xml.get("name", "robot"))
    # The end effector is checked after the file's own rules (validate below): a file that breaks a rule
    # says so whether or not it also needs ee=, and naming the end effector never uncovers a second error.
    ee_error = None
    try:
        ee_link = ee if ee is not None else (tip if tip is not None else _default_ee(source, robot, joints,
                                                                                       fixed_children))
    except SpecError as exc:
        if root_joint != "fixed":
            # A floating tree (a legged robot, a humanoid): the base itself, whose pose is the root joint's.
            ee_link = base
        else:
            ee_error, ee_link = exc, joints[-1].link.name
    moving = {j.link.name for j in joints}
    end = EndEffector(link=joints[-1].link.name, frame=joints[-1].link.name)  # provisional, until checked
    if ee_error is None and ee_link in moving:
        end = EndEffector(link=ee_link, frame=ee_link)
    elif ee_error is None:
        f = next((f for f in frames if f.name == ee_link), None)
        if f is None or f.link not in moving:
            ee_error = SpecError(source, "<ee>", f"{ee_link!r} is not fixed to a moving link below {base!r}")
        else:
            end = EndEffector(xyz=f.xyz, rpy=f.rpy, link=f.link, frame=f.name)
    damped = [j.name for j in joints if j.name in follows and j.friction != Friction()]
    if damped:
        log.warning("%s: the <dynamics> of mimic joints are not modelled (their leader's friction applies): %s",
                    source, ", ".join(damped))
    # The chain of old: parents given only where the tree branches; mimic joints name theirs.
    out, mimics = [], []
    for j in joints:
        if j.name in follows:
            leader, a, b = follows[j.name]
            mimics.append(Mimic(joint=dataclasses.replace(j, parent=j.parent or base), leader=leader,
                                multiplier=float(a), offset=float(b)))
            continue
        prev = out[-1].link.name if out else None
        out.append(dataclasses.replace(j, parent=None if j.parent == prev else (j.parent or base)))
    spec = RobotSpec(name=robot, joints=tuple(out), end_effector=end,
                     payload=Payload(), base=base if root_joint == "fixed" else WORLD_NAME, source=source,
                     frames=tuple(frames),
                     adjustments=tuple(snapper.changes), locked=tuple(locked),
                     requested_frames=requested, mimics=tuple(mimics))
    names = [j.name for j in out]

    def path_of(i: int, field: str) -> str:
        if i < 0:
            return field
        if field.startswith("link."):
            return f"link[@name='{out[i].link.name}']/{field[5:]}"
        return f"joint[@name='{names[i]}']/{field}"

    def mimic_path_of(k: int, field: str) -> str:
        j = mimics[k].joint
        if field.startswith("joint.link."):
            return f"link[@name='{j.link.name}']/{field[11:]}"
        if field.startswith("joint."):
            return f"joint[@name='{j.name}']/{field[6:]}"
        return f"joint[@name='{j.name}']/mimic@" + {"leader": "joint"}.get(field, field)

    if snapper.changes:
        where, d = max(snapper.changes, key=lambda c: c[1])
        log.info("%s: snapped %d rounded constants to exact values (largest change %.3g at %s)",
                 source, len(snapper.changes), d, where)
    spec = validate(spec, path_of, mimic_path_of)
    if ee_error is not None:
        raise ee_error
    return spec


def load_urdf(path: str | Path, **options) -> RobotSpec:
    """Load a URDF file.

    Parameters
    ----------
    path : str or Path
        The URDF file, read as UTF-8.
    **options
        ``ee``, ``root``, ``tip``, ``mimic``, ``snap`` and ``frames``, as for :func:`parse_urdf`.

    Returns
    -------
    RobotSpec

    Raises
    ------
    SpecError
        If the file cannot be read or is not accepted (see :func:`parse_urdf`).
    """
    return parse_urdf(read_source(path), str(path), **options)


def _fmt(v) -> str:
    return " ".join(repr(float(x)) for x in v)


def to_urdf(spec: RobotSpec) -> str:
    """An equivalent URDF document.

    The end effector becomes a fixed joint ``<name>_end_effector_joint`` to a
    link ``<name>_end_effector``; the payload, when its mass is positive, is
    that link's inertial (a point mass), so Pinocchio and other tools see the
    same dynamics as mmgen. Returns the document as a string.

    Parameters
    ----------
    spec : RobotSpec
        The description to write.

    Returns
    -------
    str
        The URDF document, with its XML declaration.
    """
    root = ET.Element("robot", name=spec.name)
    ET.SubElement(root, "link", name=spec.base)
    tree = spec.tree
    mimic_of = {m.joint.name: m for m in spec.mimics}
    for b in tree:
        j = b.joint
        parent = tree[b.parent].joint.link.name if b.parent >= 0 else spec.base
        lk = j.link
        link_el = ET.SubElement(root, "link", name=lk.name)
        if not lk.massless:
            inert = ET.SubElement(link_el, "inertial")
            ET.SubElement(inert, "origin", xyz=_fmt(lk.com), rpy="0.0 0.0 0.0")
            ET.SubElement(inert, "mass", value=repr(float(lk.mass)))
            ET.SubElement(inert, "inertia", **{k: repr(float(getattr(lk.inertia, k)))
                                                for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")})
        lim = j.limits
        unlimited = lim.lower is None or lim.upper is None
        jtype = "continuous" if (j.type in ("revolute", "continuous") and unlimited) else j.type
        jtype = {"free-flyer": "floating", "continuous": "revolute"}.get(jtype, jtype)
        if jtype not in _ACCEPTED:
            raise ValueError(f"joint {j.name!r}: URDF has no {j.type} joint type; this robot cannot be written as "
                             "URDF")
        jel = ET.SubElement(root, "joint", name=j.name, type=jtype)
        ET.SubElement(jel, "parent", link=parent)
        ET.SubElement(jel, "child", link=lk.name)
        ET.SubElement(jel, "origin", xyz=_fmt(j.xyz), rpy=_fmt(j.rpy))
        ET.SubElement(jel, "axis", xyz=_fmt(j.axis))
        lattrs = {"effort": repr(float(lim.effort or 0.0)), "velocity": repr(float(lim.velocity or 0.0))}
        if not unlimited:
            lattrs.update(lower=repr(float(lim.lower)), upper=repr(float(lim.upper)))
        ET.SubElement(jel, "limit", **lattrs)
        if j.friction.viscous or j.friction.coulomb:
            ET.SubElement(jel, "dynamics", damping=repr(float(j.friction.viscous)),
                          friction=repr(float(j.friction.coulomb)))
        if b.mimic:
            m = mimic_of[j.name]
            ET.SubElement(jel, "mimic", joint=m.leader, multiplier=repr(float(m.multiplier)),
                          offset=repr(float(m.offset)))
    ee_name = ee_link_name(spec)
    ee_el = ET.SubElement(root, "link", name=ee_name)
    if spec.payload.mass > 0:
        inert = ET.SubElement(ee_el, "inertial")
        ET.SubElement(inert, "origin", xyz=_fmt(spec.payload.offset), rpy="0.0 0.0 0.0")
        ET.SubElement(inert, "mass", value=repr(float(spec.payload.mass)))
        ET.SubElement(inert, "inertia", ixx="0.0", ixy="0.0", ixz="0.0", iyy="0.0", iyz="0.0", izz="0.0")
    jel = ET.SubElement(root, "joint", name=f"{ee_name}_joint", type="fixed")
    ET.SubElement(jel, "parent", link=tree[spec.ee_index].joint.link.name)
    ET.SubElement(jel, "child", link=ee_name)
    ET.SubElement(jel, "origin", xyz=_fmt(spec.end_effector.xyz), rpy=_fmt(spec.end_effector.rpy))
    taken = {b.joint.name for b in tree} | {f"{ee_name}_joint"}
    for f in spec.frames:
        if f.name == ee_name:
            continue  # the end-effector link above is this frame (a robot that mmgen exported before)
        # Massless links on fixed joints: Pinocchio and RViz see the same named frames.
        ET.SubElement(root, "link", name=f.name)
        jn, k = f"{f.name}_fixed", 1
        while jn in taken:
            k += 1
            jn = f"{f.name}_fixed_{k}"
        taken.add(jn)
        fel = ET.SubElement(root, "joint", name=jn, type="fixed")
        ET.SubElement(fel, "parent", link=f.link)
        ET.SubElement(fel, "child", link=f.name)
        ET.SubElement(fel, "origin", xyz=_fmt(f.xyz), rpy=_fmt(f.rpy))
    ET.indent(root)
    return '<?xml version="1.0"?>\n' + ET.tostring(root, encoding="unicode") + "\n"

