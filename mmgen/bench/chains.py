"""Seeded random robots for the scaling benchmark and the tests.

Nothing about them is convenient for a symbolic derivation: joint axes are
tilted unit vectors, joint origins have offsets and rotations on every axis,
centres of mass are off-axis and inertia tensors are full (random principal
moments that obey the triangle inequality, in a random orientation).
Revolute and prismatic joints are mixed; a tree hangs each joint from a
random earlier link.
"""

from __future__ import annotations

import numpy as np

from ..model.spec import Inertia, Joint, Limits, Link, RobotSpec, validate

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


def random_chain(n: int, seed: int = 0, *, tree: bool = False, prismatic: float = 0.2) -> RobotSpec:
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

    Returns
    -------
    RobotSpec
        Named ``chain<n>`` (or ``tree<n>``), validated.
    """
    if n < 1:
        raise ValueError(f"n must be at least 1, got {n}")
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
