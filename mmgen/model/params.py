"""The runtime parameter vector ``p`` of every generated function.

In ``inputs`` mode the inertial parameters, payload, gravity and friction
coefficients are not baked into the code: they form one vector ``p`` whose
layout (names and order) is fixed by the robot's structure, so editing or
perturbing any of them needs no new derivation. Layout, in order:

* for each link with inertia, in tree order (``RobotSpec.tree``: the links of
  mimic joints too): ``link.<link>.mass`` (kg),
  ``link.<link>.com_x|y|z`` (m, link frame),
  ``link.<link>.ixx|iyy|izz|ixy|ixz|iyz`` (kg m^2, about the COM);
* ``payload.mass`` (kg), ``payload.offset_x|y|z`` (m, end-effector frame);
* ``gravity.x|y|z`` (m/s^2, world frame);
* for each joint of one coordinate: ``joint.<joint>.viscous``, ``.coulomb``, ``.static``,
  ``.stribeck_velocity`` (see :class:`mmgen.model.spec.Friction`).

The namespaces (``link.``, ``joint.``, ``payload.``, ``gravity.``) make the
names unique by construction. Joint and link names keep their spelling,
which may contain ``.`` (``link.joint_8.0.mass``); a name still reads back
one way (:func:`param_parts`): the namespace is before the first ``.``, the
key after the last one (no key contains ``.``), the link or joint is what
lies between. So two links cannot give the same parameter name, and no
link or joint collides with the payload, gravity or friction entries. In C
the names become macros through :func:`mmgen.model.names.c_macro`
(``<ROBOT>_P_LINK_JOINT_8_0_MASS``), which :func:`mmgen.model.spec.validate`
keeps unique.
The names of mmgen 0.1 (``forearm.mass``, ``gravity_z``, ``theta4.viscous``)
are still accepted by :meth:`ParamLayout.index`, with a DeprecationWarning.

:meth:`ParamLayout.decode` is the one reader of a vector: every stage that
needs a link's inertia or a joint's friction from ``p`` goes through it.
"""

from __future__ import annotations

import dataclasses
import warnings
from dataclasses import dataclass

import numpy as np

from .joints import joint_model
from .names import c_macro
from .spec import FRICTION_KEYS, Friction, Inertia, Link, Payload, RobotSpec, validate

__all__ = ["ParamLayout", "layout", "Decoded", "Body", "INERTIA_KEYS", "LINK_KEYS", "link_param", "joint_param",
           "payload_param", "gravity_param", "param_parts"]

INERTIA_KEYS = ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")


def link_param(link: str, key: str) -> str:
    """Name of a link's inertial parameter, e.g. ``link.forearm.mass``.

    Parameters
    ----------
    link : str
        Link name.
    key : str
        One of :data:`LINK_KEYS`.
    """
    return f"link.{link}.{key}"


def joint_param(joint: str, key: str) -> str:
    """Name of a joint's friction parameter, e.g. ``joint.theta4.viscous``.

    Parameters
    ----------
    joint : str
        Joint name.
    key : str
        One of the friction coefficients (``viscous``, ``coulomb``, ``static``, ``stribeck_velocity``).
    """
    return f"joint.{joint}.{key}"


def payload_param(key: str) -> str:
    """Name of a payload parameter: ``payload.mass`` or ``payload.offset_x|y|z``.

    Parameters
    ----------
    key : str
        ``mass`` or ``offset_x``, ``offset_y``, ``offset_z``.
    """
    return f"payload.{key}"


def gravity_param(axis: str) -> str:
    """Name of a gravity component: ``gravity.x|y|z``.

    Parameters
    ----------
    axis : {"x", "y", "z"}
    """
    return f"gravity.{axis}"


LINK_KEYS = ("mass", "com_x", "com_y", "com_z") + INERTIA_KEYS


def param_parts(name: str) -> tuple[str, str | None, str]:
    """A parameter name read back: (namespace, link or joint name or None, key).

    The namespace is before the first ``.`` and the key after the last one;
    a link or joint name, which may itself contain ``.``, is what lies
    between: ``link.joint_8.0.mass`` -> ``("link", "joint_8.0", "mass")``,
    ``gravity.z`` -> ``("gravity", None, "z")``.

    Parameters
    ----------
    name : str
        A parameter name of a layout.

    Returns
    -------
    tuple of (str, str or None, str)

    Raises
    ------
    ValueError
        If ``name`` has no ``.``, or a ``link.`` or ``joint.`` name has no owner between the two.
    """
    head, dot, rest = name.partition(".")
    if not dot or not rest:
        raise ValueError(f"{name!r} is not a parameter name (namespace.key or namespace.owner.key)")
    if head not in ("link", "joint"):
        return head, None, rest
    owner, dot, key = rest.rpartition(".")
    if not dot or not owner or not key:
        raise ValueError(f"{name!r} is not a parameter name ({head}.<name>.<key>)")
    return head, owner, key


@dataclass(frozen=True)
class Body:
    """Inertial data of one link read from a parameter vector.

    Attributes
    ----------
    mass : float, kg
    com : (3,) array, m, link frame
    inertia : (3, 3) array, kg m^2, about the centre of mass, link-frame axes
    """

    mass: float
    com: np.ndarray
    inertia: np.ndarray


@dataclass(frozen=True)
class Decoded:
    """A parameter vector read back into named quantities.

    Attributes
    ----------
    links : dict of str -> Body
        Links with mass, by link name, in chain order.
    payload_mass : float, kg
    payload_offset : (3,) array, m, end-effector frame
    gravity : (3,) array, m/s^2, world frame
    friction : dict of str -> Friction
        By joint name.
    """

    links: dict
    payload_mass: float
    payload_offset: np.ndarray
    gravity: np.ndarray
    friction: dict


@dataclass(frozen=True)
class ParamLayout:
    """Names, units and default values of the parameter vector.

    Attributes
    ----------
    names : tuple of str, length np
    values : (np,) array
        The defaults taken from the robot description.
    groups : dict of str -> tuple of int
        Indices by kind: ``"mass"``, ``"com"``, ``"inertia"``, ``"payload"``,
        ``"gravity"``, ``"friction"``; ``"inertial"`` is mass + com + inertia
        of the links (what a parameter-uncertainty study scales).
    links : tuple of str
        Names of the links with mass, in chain order.
    joints : tuple of str
        Joint names, in chain order.
    """

    names: tuple[str, ...]
    values: np.ndarray
    groups: dict
    links: tuple[str, ...] = ()
    joints: tuple[str, ...] = ()

    def __len__(self) -> int:
        return len(self.names)

    def index(self, name: str) -> int:
        """Position of a parameter by name (KeyError lists close names).

        Parameters
        ----------
        name : str
            A parameter name, e.g. ``"link.forearm.mass"`` or ``"gravity.z"``
            (the 0.1 names ``"forearm.mass"``, ``"gravity_z"`` still work, with
            a DeprecationWarning).

        Returns
        -------
        int

        Raises
        ------
        KeyError
            If there is no such parameter.
        """
        try:
            return self.names.index(name)
        except ValueError:
            pass
        old = self._old_name(name)
        if old is not None:
            warnings.warn(f"parameter name {name!r} is deprecated; use {old!r}", DeprecationWarning, stacklevel=2)
            return self.names.index(old)
        near = [n for n in self.names if name.partition(".")[0] in n][:8]
        raise KeyError(f"no parameter {name!r}; some that exist: {near or self.names[:8]}")

    def _old_name(self, name: str) -> str | None:
        """The 0.2 name of a 0.1 parameter name, if it has one."""
        if name.startswith("gravity_") and gravity_param(name[-1]) in self.names:
            return gravity_param(name[-1])
        for new in (f"link.{name}", f"joint.{name}"):
            if new in self.names:
                return new
        return None

    @property
    def payload_index(self) -> int:
        """Position of ``payload.mass`` (the plant changes it along a run)."""
        return self.index("payload.mass")

    def unit(self, name: str) -> str:
        """SI unit of a parameter, as text (``"kg"``, ``"m"``, ...).

        Parameters
        ----------
        name : str
            A parameter name. Friction coefficients give both units, prismatic first
            (e.g. ``"N s/m | N m s/rad"``); an unknown kind gives ``""``.

        Returns
        -------
        str
        """
        key = name.rpartition(".")[2]  # the key follows the last "." (a link name may hold one)
        if key == "mass" or name == "payload.mass":
            return "kg"
        if key.startswith("com_") or key.startswith("offset_"):
            return "m"
        if key in INERTIA_KEYS:
            return "kg m^2"
        if name.startswith("gravity."):
            return "m/s^2"
        return {"viscous": "N s/m | N m s/rad", "coulomb": "N | N m", "static": "N | N m",
                "stribeck_velocity": "m/s | rad/s"}.get(key, "")

    def decode(self, p=None) -> Decoded:
        """Read a parameter vector into named quantities.

        Parameters
        ----------
        p : (np,) array or None
            None means the defaults.

        Returns
        -------
        Decoded
        """
        p = self.values if p is None else np.asarray(p, dtype=float)
        if p.shape != (len(self),):
            raise ValueError(f"p must have shape ({len(self)},), got {p.shape}")
        v = dict(zip(self.names, p.tolist()))
        links = {}
        for nm in self.links:
            links[nm] = Body(mass=v[link_param(nm, "mass")],
                             com=np.array([v[link_param(nm, f"com_{a}")] for a in "xyz"]),
                             inertia=Inertia(*(v[link_param(nm, k)] for k in INERTIA_KEYS)).matrix())
        return Decoded(links=links, payload_mass=v[payload_param("mass")],
                       payload_offset=np.array([v[payload_param(f"offset_{a}")] for a in "xyz"]),
                       gravity=np.array([v[gravity_param(a)] for a in "xyz"]),
                       friction={j: Friction(*(v[joint_param(j, k)] for k in FRICTION_KEYS)) for j in self.joints})

    def with_payload(self, p, mass: float) -> np.ndarray:
        """A copy of ``p`` carrying payload mass ``mass``.

        Parameters
        ----------
        p : (np,) array
        mass : float
            kg.
        """
        out = np.array(p, dtype=float)
        out[self.payload_index] = mass
        return out

    def scale_inertial(self, p, mass_factors, inertia_factors) -> np.ndarray:
        """A copy of ``p`` with each link's mass and inertia tensor scaled.

        Parameters
        ----------
        p : (np,) array
        mass_factors, inertia_factors : sequence of float, one per link in :attr:`links`
            Tensors are scaled whole, so they stay physically possible;
            centres of mass (geometry) are kept.

        Returns
        -------
        (np,) array
        """
        out = np.array(p, dtype=float)
        for nm, fm, fi in zip(self.links, mass_factors, inertia_factors, strict=True):
            out[self.index(link_param(nm, "mass"))] *= fm
            for k in INERTIA_KEYS:
                out[self.index(link_param(nm, k))] *= fi
        return out

    def apply(self, spec: RobotSpec, p: np.ndarray) -> RobotSpec:
        """A copy of ``spec`` carrying the values of parameter vector ``p``.

        The result is validated, so an impossible vector (negative mass, an
        inertia that no body has) raises :class:`mmgen.SpecError`.

        Parameters
        ----------
        spec : RobotSpec
            The description this layout was made from.
        p : (np,) array
            Parameter vector: link inertias, payload, gravity and friction are taken from it.

        Returns
        -------
        RobotSpec

        Raises
        ------
        ValueError
            If ``p`` does not have shape (np,).
        SpecError
            If the resulting description is invalid.
        """
        d = self.decode(p)

        def link(lk: Link) -> Link:
            if lk.massless:
                return lk
            b = d.links[lk.name]
            return Link(name=lk.name, mass=b.mass, com=tuple(b.com.tolist()), inertia=Inertia.from_matrix(b.inertia))

        joints = tuple(dataclasses.replace(j, link=link(j.link), friction=d.friction.get(j.name, j.friction))
                       for j in spec.joints)
        mimics = tuple(dataclasses.replace(m, joint=dataclasses.replace(m.joint, link=link(m.joint.link)))
                       for m in spec.mimics)
        new = dataclasses.replace(spec, joints=joints, mimics=mimics,
                                  payload=Payload(d.payload_mass, tuple(d.payload_offset.tolist())),
                                  gravity=tuple(d.gravity.tolist()))
        return validate(new, warn=False)  # the loader warned of point masses once


def layout(spec: RobotSpec) -> ParamLayout:
    """The parameter layout of a robot (see the module docstring).

    Parameters
    ----------
    spec : RobotSpec
        The description; its values become the layout's defaults.

    Returns
    -------
    ParamLayout
    """
    names: list[str] = []
    values: list[float] = []
    groups: dict[str, list[int]] = {k: [] for k in
                                    ("mass", "com", "inertia", "payload", "gravity", "friction")}

    def add(name: str, value: float, group: str) -> None:
        groups[group].append(len(names))
        names.append(name)
        values.append(float(value))

    links = []
    for b in spec.tree:
        lk = b.joint.link
        if lk.massless:
            continue
        links.append(lk.name)
        add(link_param(lk.name, "mass"), lk.mass, "mass")
        for a, c in zip("xyz", lk.com):
            add(link_param(lk.name, f"com_{a}"), c, "com")
        for k in INERTIA_KEYS:
            add(link_param(lk.name, k), getattr(lk.inertia, k), "inertia")
    add(payload_param("mass"), spec.payload.mass, "payload")
    for a, c in zip("xyz", spec.payload.offset):
        add(payload_param(f"offset_{a}"), c, "payload")
    for a, c in zip("xyz", spec.gravity):
        add(gravity_param(a), c, "gravity")
    rubbing = [j for j in spec.joints if joint_model(j.type).one_dof]  # friction is modelled for these only
    for j in rubbing:
        for k in FRICTION_KEYS:
            add(joint_param(j.name, k), getattr(j.friction, k), "friction")
    if len(set(names)) != len(names):  # cannot happen with valid names; never merge silently
        dup = sorted({n for n in names if names.count(n) > 1})
        raise ValueError(f"parameter names are not unique: {dup}")
    macros: dict[str, str] = {}
    for nm in names:  # nor can this (validate refuses names with the same C key); the header needs it
        other = macros.setdefault(c_macro(nm), nm)
        if other != nm:
            raise ValueError(f"parameters {other!r} and {nm!r} would have the same C macro {c_macro(nm)}")
    g = {k: tuple(v) for k, v in groups.items()}
    g["inertial"] = tuple(sorted(g["mass"] + g["com"] + g["inertia"]))
    return ParamLayout(names=tuple(names), values=np.array(values), groups=g, links=tuple(links),
                       joints=tuple(j.name for j in rubbing))
