"""The runtime parameter vector ``p`` of every generated function.

In ``inputs`` mode the inertial parameters, payload, gravity and friction
coefficients are not baked into the code: they form one vector ``p`` whose
layout (names and order) is fixed by the robot's structure, so editing or
perturbing any of them needs no new derivation. Layout, in order:

* for each link with mass, in chain order: ``<link>.mass`` (kg),
  ``<link>.com_x|y|z`` (m, link frame), ``<link>.ixx|iyy|izz|ixy|ixz|iyz``
  (kg m^2, about the COM);
* ``payload.mass`` (kg), ``payload.offset_x|y|z`` (m, end-effector frame);
* ``gravity_x|y|z`` (m/s^2, world frame);
* for each joint: ``<joint>.viscous``, ``<joint>.coulomb``, ``<joint>.static``,
  ``<joint>.stribeck_velocity`` (see :class:`mmgen.spec.Friction`).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from .spec import Friction, Inertia, Link, Payload, RobotSpec, validate

__all__ = ["ParamLayout", "layout"]

INERTIA_KEYS = ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")
LINK_KEYS = ("mass", "com_x", "com_y", "com_z") + INERTIA_KEYS
FRICTION_KEYS = ("viscous", "coulomb", "static", "stribeck_velocity")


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
    """

    names: tuple[str, ...]
    values: np.ndarray
    groups: dict

    def __len__(self) -> int:
        return len(self.names)

    def index(self, name: str) -> int:
        """Position of a parameter by name (KeyError lists close names)."""
        try:
            return self.names.index(name)
        except ValueError:
            near = [n for n in self.names if name.split(".")[0] in n][:8]
            raise KeyError(f"no parameter {name!r}; some that exist: {near or self.names[:8]}") from None

    def unit(self, name: str) -> str:
        key = name.split(".")[-1]
        if key == "mass" or name == "payload.mass":
            return "kg"
        if key.startswith("com_") or key.startswith("offset_"):
            return "m"
        if key in INERTIA_KEYS:
            return "kg m^2"
        if name.startswith("gravity_"):
            return "m/s^2"
        return {"viscous": "N s/m | N m s/rad", "coulomb": "N | N m", "static": "N | N m",
                "stribeck_velocity": "m/s | rad/s"}.get(key, "")

    def apply(self, spec: RobotSpec, p: np.ndarray) -> RobotSpec:
        """A copy of ``spec`` carrying the values of parameter vector ``p``.

        The result is validated, so an impossible vector (negative mass, an
        inertia that no body has) raises :class:`mmgen.SpecError`.
        """
        p = np.asarray(p, dtype=float)
        val = dict(zip(self.names, p.tolist()))
        joints = []
        for j in spec.joints:
            lk = j.link
            if not lk.massless:
                n = lk.name
                lk = Link(name=n, mass=val[f"{n}.mass"],
                          com=tuple(val[f"{n}.com_{a}"] for a in "xyz"),
                          inertia=Inertia(*(val[f"{n}.{k}"] for k in INERTIA_KEYS)))
            fr = Friction(*(val[f"{j.name}.{k}"] for k in FRICTION_KEYS))
            joints.append(dataclasses.replace(j, link=lk, friction=fr))
        new = dataclasses.replace(
            spec, joints=tuple(joints),
            payload=Payload(val["payload.mass"], tuple(val[f"payload.offset_{a}"] for a in "xyz")),
            gravity=tuple(val[f"gravity_{a}"] for a in "xyz"),
        )
        return validate(new)


def layout(spec: RobotSpec) -> ParamLayout:
    """The parameter layout of a robot (see the module docstring)."""
    names: list[str] = []
    values: list[float] = []
    groups: dict[str, list[int]] = {k: [] for k in
                                    ("mass", "com", "inertia", "payload", "gravity", "friction")}

    def add(name: str, value: float, group: str) -> None:
        groups[group].append(len(names))
        names.append(name)
        values.append(float(value))

    for j in spec.joints:
        lk = j.link
        if lk.massless:
            continue
        add(f"{lk.name}.mass", lk.mass, "mass")
        for a, c in zip("xyz", lk.com):
            add(f"{lk.name}.com_{a}", c, "com")
        for k in INERTIA_KEYS:
            add(f"{lk.name}.{k}", getattr(lk.inertia, k), "inertia")
    add("payload.mass", spec.payload.mass, "payload")
    for a, c in zip("xyz", spec.payload.offset):
        add(f"payload.offset_{a}", c, "payload")
    for a, c in zip("xyz", spec.gravity):
        add(f"gravity_{a}", c, "gravity")
    for j in spec.joints:
        for k in FRICTION_KEYS:
            add(f"{j.name}.{k}", getattr(j.friction, k), "friction")
    g = {k: tuple(v) for k, v in groups.items()}
    g["inertial"] = tuple(sorted(g["mass"] + g["com"] + g["inertia"]))
    return ParamLayout(names=tuple(names), values=np.array(values), groups=g)
