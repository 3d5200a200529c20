"""Test helpers around Pinocchio, the independent reference.

The reference itself, :class:`mmgen.bench.pinocchio.PinRef`, is shared with
the benchmarks; a test that builds one is skipped, saying why, when
Pinocchio (PyPI ``pin``) is not installed. Tests that need no Pinocchio
(``random_params``) run either way.
"""

from __future__ import annotations

import numpy as np
import pytest

__all__ = ["PinRef", "random_params"]


def PinRef(*args, **kwargs):
    """:class:`mmgen.bench.pinocchio.PinRef`, or skip the calling test when Pinocchio is missing."""
    pytest.importorskip("pinocchio", reason="Pinocchio (pip install pin, or '.[test]') is the reference here")
    from mmgen.bench.pinocchio import PinRef as _PinRef
    return _PinRef(*args, **kwargs)


def random_params(robot, rng) -> np.ndarray:
    """A random but physical parameter vector: positive masses, inertias that
    real bodies have (random principal moments obeying the triangle
    inequality, random orientation), random centres of mass, payload and
    gravity direction."""
    lay = robot.layout
    p = robot.params.copy()
    v = dict(zip(lay.names, p))
    for b in robot.spec.tree:  # the links of mimic joints too
        lk = b.joint.link
        if lk.massless:
            continue
        n = lk.name
        v[f"link.{n}.mass"] = lk.mass * rng.uniform(0.5, 1.5)
        for a in "xyz":
            v[f"link.{n}.com_{a}"] = rng.uniform(-0.2, 0.2)
        a, b = rng.uniform(0.2, 1.0, 2)
        moments = np.array([a, b, rng.uniform(abs(a - b), a + b)]) * lk.inertia.matrix().trace() / 3
        Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        I = Q @ np.diag(moments) @ Q.T
        entries = {"ixx": (0, 0), "iyy": (1, 1), "izz": (2, 2), "ixy": (0, 1), "ixz": (0, 2), "iyz": (1, 2)}
        for k, (r, c) in entries.items():
            v[f"link.{n}.{k}"] = I[r, c]
    v["payload.mass"] = rng.uniform(0.0, 2.5)
    for a in "xyz":
        v[f"payload.offset_{a}"] = rng.uniform(-0.1, 0.1)
    gdir = rng.normal(size=3)
    for a, gv in zip("xyz", 9.81 * gdir / np.linalg.norm(gdir)):
        v[f"gravity.{a}"] = gv
    return np.array([v[nm] for nm in lay.names])
