"""The sympy expressions and the CasADi graphs translated from them agree.

The sympy side is evaluated by sympy's own lambdify (its printer, with the
derivation's intermediate variables handed over as its common
subexpressions), not by mmgen's translator, in both parameter modes.
"""

from __future__ import annotations

import numpy as np
import pytest
from pinref import random_params

TOL = 1e-12


@pytest.mark.parametrize("mode", ["inputs", "baked"])
def test_every_function_agrees_with_sympy(mm_robot, mode, rng):
    m = mm_robot.symbolic(mode)
    exprs = [m.M, m.C, m.Cqd, m.g, m.tau, m.fk, m.J, m.T, m.V, m.friction]
    f = m.lambdify(exprs)
    dyn = mm_robot.dynamics(mode, backend="casadi")
    n = mm_robot.n
    for _ in range(10):
        q, qd, qdd = rng.uniform(-np.pi, np.pi, n), rng.uniform(-2, 2, n), rng.uniform(-5, 5, n)
        p = random_params(mm_robot, rng) if mode == "inputs" else dyn.params
        M, C, h, g, tau, fk, J, T, V, fr = (np.array(v, dtype=float) for v in f(*q, *qd, *qdd, *np.zeros(n), *p))
        pp = None if mode == "baked" else p
        got = {
            "M": (dyn.M(q, pp), M), "C": (dyn.C(q, qd, pp), C), "Cqd": (dyn.Cqd(q, qd, pp), h.ravel()),
            "g": (dyn.g(q, pp), g.ravel()), "rnea": (dyn.rnea(q, qd, qdd, pp), tau.ravel()),
            "fk": (dyn.fk(q, pp), fk.ravel()), "jacobian": (dyn.jacobian(q, pp), J),
            "energy": (np.array(dyn.energy(q, qd, pp)), np.array([T, V])),
            "friction": (dyn.friction(qd, pp), fr.ravel()),
            # fd is a solve, not a sympy expression: compare with solving the sympy M.
            "fd": (dyn.fd(q, qd, tau.ravel(), pp), np.linalg.solve(M, tau.ravel() - h.ravel() - g.ravel())),
        }
        for name, (a, b) in got.items():
            scale = max(np.max(np.abs(b)), 1.0)
            np.testing.assert_allclose(a, b, rtol=0, atol=TOL * scale, err_msg=name)
        np.testing.assert_allclose(got["fd"][0], qdd, rtol=0, atol=1e-10 * np.max(np.abs(qdd)))
