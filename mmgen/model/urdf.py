"""URDF import (serial chains) and export.

Import accepts ``revolute``, ``continuous``, ``prismatic`` and ``fixed``
joints. Fixed joints are merged: the child's inertia is added to its parent
link (parallel-axis theorem) and the fixed transform is folded into the next
joint's origin. The end effector is the origin of the last link of the chain
(after any trailing fixed joints). Branching trees, ``mimic``, ``floating``
and ``planar`` joints are refused.

URDF requires ``effort`` and ``velocity`` on every limit; an exported robot
that has none writes 0, and an imported 0 is read as "not given". Likewise
``lower = upper = 0`` (URDF's default) is read as "no position limits".
"""

from __future__ import annotations

import dataclasses
import logging
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from ..errors import SpecError
from .geometry import combine_inertias, matrix_to_rpy, rpy_to_matrix
from .spec import ROBOT_NAME_RULE, EndEffector, Friction, Inertia, Joint, Limits, Link, Payload, RobotSpec, validate
from .toml_reader import read_source

log = logging.getLogger(__name__)

__all__ = ["load_urdf", "parse_urdf", "to_urdf", "ee_link_name"]

_ACCEPTED = {"revolute", "continuous", "prismatic", "fixed"}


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


def _origin(src: str, where: str, el: ET.Element | None) -> np.ndarray:
    """4x4 transform of an ``<origin>`` element (identity when absent)."""
    T = np.eye(4)
    if el is None:
        return T
    T[:3, :3] = rpy_to_matrix(_floats(src, f"{where}/origin@rpy", el.get("rpy"), (0.0, 0.0, 0.0)))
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
    taken = {spec.base} | {j.name for j in spec.joints} | {j.link.name for j in spec.joints}
    name, k = f"{spec.name}_end_effector", 1
    while name in taken or f"{name}_joint" in taken:
        k += 1
        name = f"{spec.name}_end_effector_{k}"
    return name


def _topology(source: str, root: ET.Element) -> tuple[dict, dict, str]:
    """Links by name, joints by parent link, and the root link; refuses what a chain cannot be."""
    links = {}
    for el in root.findall("link"):
        nm = el.get("name")
        if not nm:
            raise SpecError(source, "link@name", "every <link> needs a name")
        if nm in links:
            raise SpecError(source, f"link[@name='{nm}']", "duplicate link name")
        links[nm] = el
    joints_by_parent: dict[str, list[ET.Element]] = {}
    children = set()
    for el in root.findall("joint"):
        nm = el.get("name", "")
        where = f"joint[@name='{nm}']"
        jt = el.get("type")
        if el.find("mimic") is not None:
            raise SpecError(source, f"{where}/mimic",
                            "mimic joints are not supported (every joint is a degree of freedom)")
        if jt not in _ACCEPTED:
            raise SpecError(source, f"{where}@type",
                            f"joint type {jt!r} is not supported; a serial chain of "
                            f"{', '.join(sorted(_ACCEPTED))} joints is required")
        p, c = el.find("parent"), el.find("child")
        if p is None or c is None or p.get("link") not in links or c.get("link") not in links:
            raise SpecError(source, where, "parent and child must name existing links")
        joints_by_parent.setdefault(p.get("link"), []).append(el)
        if c.get("link") in children:
            raise SpecError(source, where, f"link {c.get('link')!r} has two parent joints")
        children.add(c.get("link"))
    roots = [nm for nm in links if nm not in children]
    if len(roots) != 1:
        raise SpecError(source, "<tree>", f"expected exactly one root link, found {roots}")
    for parent, js in joints_by_parent.items():
        if len(js) > 1:
            raise SpecError(source, f"link[@name='{parent}']",
                            f"branches into {len(js)} joints ({', '.join(j.get('name') for j in js)}): "
                            "only serial chains are supported")
    return links, joints_by_parent, roots[0]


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


def _walk_chain(source: str, links: dict, joints_by_parent: dict, root: str) -> tuple[list[Joint], np.ndarray]:
    """The moving joints from the root outwards, fixed joints folded in.

    Also returns the transform from the last moving link to the chain's tip
    (the end effector).
    """
    joints: list[Joint] = []
    # Transform from the current moving link frame to the frame where the
    # next joint's origin is expressed (accumulates fixed joints).
    pending = np.eye(4)
    # Bodies (m, com, I) fixed to the current moving link, in its frame.
    bodies: list = []
    cur, cur_is_world, link_name = root, True, None
    while cur in joints_by_parent:
        el = joints_by_parent[cur][0]
        nm = el.get("name", "")
        where = f"joint[@name='{nm}']"
        child = el.find("child").get("link")
        T = pending @ _origin(source, where, el.find("origin"))
        cm, cc, cI = _inertial(source, links[child])
        if el.get("type") == "fixed":
            # Fold the child into the current frame.
            R = T[:3, :3]
            if not cur_is_world:
                bodies.append((cm, R @ cc + T[:3, 3], R @ cI @ R.T))
            pending, cur = T, child
            continue
        if joints:
            joints[-1] = dataclasses.replace(joints[-1], link=_flush(bodies, link_name))
        axis_el = el.find("axis")
        axis = _floats(source, f"{where}/axis@xyz", axis_el.get("xyz") if axis_el is not None else None,
                       (1.0, 0.0, 0.0))
        jt = "prismatic" if el.get("type") == "prismatic" else "revolute"
        joints.append(Joint(name=nm, type=jt, axis=tuple(float(a) for a in axis),
                            link=Link(child, 0.0), xyz=tuple(float(x) for x in T[:3, 3]),
                            rpy=matrix_to_rpy(T[:3, :3]), limits=_limits(source, where, el),
                            friction=_friction(source, where, el)))
        bodies, link_name, pending = [(cm, cc, cI)], child, np.eye(4)
        cur, cur_is_world = child, False
    if joints:
        joints[-1] = dataclasses.replace(joints[-1], link=_flush(bodies, link_name))
    return joints, pending


def parse_urdf(text: str, source: str = "<string>") -> RobotSpec:
    """Build a validated :class:`RobotSpec` from URDF text (see module docstring).

    Parameters
    ----------
    text : str
        URDF (XML) text with a ``<robot>`` root.
    source : str
        File name named in error messages and recorded as the spec's ``source``.

    Returns
    -------
    RobotSpec
        Its payload is empty; the end effector is the tip of the chain.

    Raises
    ------
    SpecError
        On malformed XML, a structure that is not a serial chain, an unsupported joint or an invalid field.
    """
    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        raise SpecError(source, "<syntax>", f"not well-formed XML: {exc}") from None
    except RecursionError:
        raise SpecError(source, "<syntax>", "elements nested too deeply") from None
    if root.tag != "robot":
        raise SpecError(source, "<root>", f"the root element must be <robot>, got <{root.tag}>")
    links, joints_by_parent, base = _topology(source, root)
    joints, tip = _walk_chain(source, links, joints_by_parent, base)
    ee = EndEffector(xyz=tuple(float(x) for x in tip[:3, 3]), rpy=matrix_to_rpy(tip[:3, :3]))
    spec = RobotSpec(name=_name(source, root.get("name", "robot")), joints=tuple(joints), end_effector=ee,
                     payload=Payload(), base=base, source=source)
    names = [j.name for j in joints]

    def path_of(i: int, field: str) -> str:
        if i < 0:
            return field
        if field.startswith("link."):
            return f"link[@name='{joints[i].link.name}']/{field[5:]}"
        return f"joint[@name='{names[i]}']/{field}"

    return validate(spec, path_of)


def load_urdf(path: str | Path) -> RobotSpec:
    """Load a serial-chain URDF file.

    Parameters
    ----------
    path : str or Path
        The URDF file, read as UTF-8.

    Returns
    -------
    RobotSpec

    Raises
    ------
    SpecError
        If the file cannot be read or is not an accepted serial chain (see :func:`parse_urdf`).
    """
    return parse_urdf(read_source(path), str(path))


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
    parent = spec.base
    for j in spec.joints:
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
        jtype = "continuous" if (j.type == "revolute" and unlimited) else j.type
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
        parent = lk.name
    ee_name = ee_link_name(spec)
    ee_el = ET.SubElement(root, "link", name=ee_name)
    if spec.payload.mass > 0:
        inert = ET.SubElement(ee_el, "inertial")
        ET.SubElement(inert, "origin", xyz=_fmt(spec.payload.offset), rpy="0.0 0.0 0.0")
        ET.SubElement(inert, "mass", value=repr(float(spec.payload.mass)))
        ET.SubElement(inert, "inertia", ixx="0.0", ixy="0.0", ixz="0.0", iyy="0.0", iyz="0.0", izz="0.0")
    jel = ET.SubElement(root, "joint", name=f"{ee_name}_joint", type="fixed")
    ET.SubElement(jel, "parent", link=parent)
    ET.SubElement(jel, "child", link=ee_name)
    ET.SubElement(jel, "origin", xyz=_fmt(spec.end_effector.xyz), rpy=_fmt(spec.end_effector.rpy))
    ET.indent(root)
    return '<?xml version="1.0"?>\n' + ET.tostring(root, encoding="unicode") + "\n"

