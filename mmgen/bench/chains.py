"""Seeded random robots for the scaling benchmark and the tests.

Nothing about them is convenient for a symbolic derivation: joint axes are
tilted unit vectors, joint origins have offsets and rotations on every axis,
centres of mass are off-axis and inertia tensors are full (random principal
moments that obey the triangle inequality, in a random orientation).
Revolute and prismatic joints are mixed; a tree hangs each joint from a
random earlier link.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..model.spec import Inertia, Joint, Limits, Link, Mimic, RobotSpec, validate

__all__ = ["random_chain", "random_inertia"]


def random_inertia(rng: np.random.Generator, scale: float) -> Inertia:
    """A physically possible full inertia tensor of about ``scale`` kg m^2.

    Parameters
    ----------
    rng : numpy.random.Generator
    scale : float
        Mean principal moment, kg m^2.

    Returns
    -------
    Inertia
    """
    a, b = rng.uniform(0.3, 1.0, 2)
    moments = np.array([a, b, rng.uniform(abs(a - b) + 0.05, a + b)]) * scale
    Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    return Inertia.from_matrix(Q @ np.diag(moments) @ Q.T)


def random_chain(n: int, seed: int = 0, *, tree: bool = False, prismatic: float = 0.2, mimic: int = 0) -> RobotSpec:
    """A random robot of ``n`` joints.

    Parameters
    ----------
    n : int
        Number of joints, >= 1.
    seed : int
        Seed of everything random.
    tree : bool
        Hang each joint from a random earlier link (or the base) instead of the previous one.
    prismatic : float
        Probability of a prismatic joint.
    mimic : int
        Number of mimic joints besides the ``n`` joints, each following a
        random earlier joint with a random multiplier (0.3 to 2 in size, either
        sign) and offset; joints may hang below them. Implies ``tree``.

    Returns
    -------
    RobotSpec
        Named ``chain<n>`` (or ``tree<n>``, ``tree<n>m<mimic>``), validated.
    """
    if n < 1:
        raise ValueError(f"n must be at least 1, got {n}")
    if mimic:
        return _random_mimic_tree(n, seed, prismatic, mimic)
    rng = np.random.default_rng([seed, n, int(tree)])
    joints = []
    for i in range(n):
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        kind = "prismatic" if rng.uniform() < prismatic else "revolute"
        parent = None
        if tree and i > 0:
            k = int(rng.integers(-1, i))
            parent = "base" if k < 0 else f"l{k}"
            if k == i - 1:
                parent = None
        mass = float(rng.uniform(0.5, 5.0))
        link = Link(f"l{i}", mass, tuple(rng.uniform(-0.1, 0.1, 3).tolist()),
                    random_inertia(rng, 0.01 * mass))
        joints.append(Joint(f"j{i}", kind, tuple(axis.tolist()), link,
                            xyz=tuple(rng.uniform(-0.3, 0.3, 3).tolist()),
                            rpy=tuple(rng.uniform(-np.pi, np.pi, 3).tolist()),
                            limits=Limits(effort=100.0), parent=parent))
    name = f"{'tree' if tree else 'chain'}{n}"
    return validate(RobotSpec(name=name, joints=tuple(joints), base="base", source=f"<random {name}, seed {seed}>"))


def _random_link(rng: np.random.Generator, name: str) -> Link:
    mass = float(rng.uniform(0.5, 5.0))
    return Link(name, mass, tuple(rng.uniform(-0.1, 0.1, 3).tolist()), random_inertia(rng, 0.01 * mass))


def _random_mimic_tree(n: int, seed: int, prismatic: float, mimic: int) -> RobotSpec:
    """A random tree of ``n`` joints and ``mimic`` mimic joints, in a random interleaved order.

    Each mimic joint follows a joint that comes before it depth-first (children
    in order) and takes its type, as Pinocchio's URDF parser requires of a
    mimic joint's leader (same configuration size).
    """
    rng = np.random.default_rng([seed, n, 2, mimic])
    total = n + mimic
    is_mimic = np.zeros(total, bool)
    is_mimic[1 + rng.choice(total - 1, size=mimic, replace=False)] = True
    made, links = [], ["base"]
    for k in range(total):
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        kind = "prismatic" if rng.uniform() < prismatic else "revolute"
        p = int(rng.integers(0, len(links)))
        made.append(Joint(f"b{k}", kind, tuple(axis.tolist()), _random_link(rng, f"l{k}"),
                          xyz=tuple(rng.uniform(-0.3, 0.3, 3).tolist()),
                          rpy=tuple(rng.uniform(-np.pi, np.pi, 3).tolist()),
                          limits=Limits(effort=100.0), parent=links[p]))
        links.append(f"l{k}")
    names = {}
    for k in range(total):
        names[k] = f"m{int(is_mimic[:k].sum())}" if is_mimic[k] else f"j{k - int(is_mimic[:k].sum())}"
    made = [dataclasses.replace(j, name=names[k]) for k, j in enumerate(made)]

    def build(leader: dict) -> RobotSpec:
        kind_of = {names[k]: made[k].type for k in range(total)}
        joints = tuple(made[k] for k in range(total) if not is_mimic[k])
        mimics = tuple(Mimic(dataclasses.replace(made[k], type=kind_of[leader[k][0]]), *leader[k])
                       for k in range(total) if is_mimic[k])
        name = f"tree{n}m{mimic}"
        return validate(RobotSpec(name=name, joints=joints, base="base", mimics=mimics,
                                  source=f"<random {name}, seed {seed}>"))

    # Depth-first in the order URDF export writes the joints (the tree order).
    tree = build({k: ("j0", 1.0, 0.0) for k in range(total) if is_mimic[k]}).tree
    body = {b.joint.name: i for i, b in enumerate(tree)}
    idx = [body[names[k]] for k in range(total)]
    order, stack = [], [i for i in reversed(range(total)) if tree[i].parent < 0]
    while stack:
        i = stack.pop()
        order.append(i)
        stack.extend(c for c in reversed(range(total)) if tree[c].parent == i)
    leader, before = {}, []
    k_of = {i: k for k, i in enumerate(idx)}
    for i in order:
        k = k_of[i]
        if is_mimic[k]:
            a = float(rng.uniform(0.3, 2.0) * rng.choice([-1.0, 1.0]))
            leader[k] = (names[before[int(rng.integers(0, len(before)))]], a, float(rng.uniform(-0.5, 0.5)))
        else:
            before.append(k)
    return build(leader)
