"""Numpy-facing evaluation of the dynamics functions.

Every call goes through a ``casadi.FunctionBuffer`` bound once to numpy
arrays: a plain ``casadi.Function`` call with numpy arguments spends tens
of microseconds converting them, the buffer path well under one. The same
path serves both backends (CasADi's virtual machine, and compiled C loaded
with ``casadi.external``), so they return identical types.

Objects here are not thread-safe (each holds its own buffers); create one
per thread.
"""

from __future__ import annotations

from typing import Mapping

import casadi as ca
import numpy as np

__all__ = ["FastFunction", "Dynamics"]


class FastFunction:
    """A casadi.Function called on numpy arrays with minimal overhead.

    Parameters
    ----------
    f : casadi.Function
        Dense inputs and outputs.
    """

    def __init__(self, f: ca.Function):
        self.function = f
        self.name = f.name()
        self._buf, self._eval = f.buffer()
        self.in_sizes = [f.numel_in(i) for i in range(f.n_in())]
        self.out_shapes = [(f.size1_out(i), f.size2_out(i)) for i in range(f.n_out())]
        self._args = [np.zeros(k) for k in self.in_sizes]
        self._res = [np.zeros(r * c) for r, c in self.out_shapes]
        for i, a in enumerate(self._args):
            self._buf.set_arg(i, memoryview(a))
        for i, r in enumerate(self._res):
            self._buf.set_res(i, memoryview(r))

    def __call__(self, *args) -> list[np.ndarray]:
        """Evaluate; inputs are copied into the bound buffers, outputs copied out.

        Outputs are shaped (rows,) for column vectors, a float for 1x1, and
        (rows, cols) otherwise.
        """
        for dst, a in zip(self._args, args):
            dst[:] = a
        self._eval()
        out = []
        for (r, c), res in zip(self.out_shapes, self._res):
            if r == 1 and c == 1:
                out.append(float(res[0]))
            elif c == 1:
                out.append(res.copy())
            else:
                out.append(res.reshape((c, r)).T.copy())
        return out


def _vec(x, n: int, what: str) -> np.ndarray:
    a = np.asarray(x, dtype=float)
    if a.shape != (n,):
        raise ValueError(f"{what} must have shape ({n},), got {a.shape}")
    return a


class Dynamics:
    """Rigid-body dynamics of one robot, numpy in, numpy out.

    Create through :meth:`mmgen.Robot.dynamics`. ``p=None`` everywhere
    means the robot's default parameter vector (:attr:`params`).

    Attributes
    ----------
    n : int
        Number of joints.
    params : (np,) array
        Default parameter vector (empty in ``baked`` mode).
    mode : {"inputs", "baked"}
    backend : {"casadi", "c"}
    functions : dict of str -> casadi.Function
        The functions behind the methods, for code generation or for use
        inside other CasADi graphs.
    """

    def __init__(self, functions: Mapping[str, ca.Function], n: int, params: np.ndarray,
                 mode: str, backend: str):
        self.functions = dict(functions)
        self.n = n
        self.params = np.asarray(params, dtype=float).copy()
        self.mode = mode
        self.backend = backend
        self._fast = {k: FastFunction(f) for k, f in self.functions.items()}

    def _p(self, p) -> np.ndarray:
        if p is None:
            return self.params
        return _vec(p, self.params.size, "p")

    def M(self, q, p=None) -> np.ndarray:
        """Mass matrix, (n, n), kg / kg m / kg m^2, at joint positions ``q`` (n,)."""
        return self._fast["M"](_vec(q, self.n, "q"), self._p(p))[0]

    def C(self, q, qd, p=None) -> np.ndarray:
        """Coriolis matrix (n, n) from Christoffel symbols; ``C(q, qd) @ qd`` is the velocity force."""
        return self._fast["C"](_vec(q, self.n, "q"), _vec(qd, self.n, "qd"), self._p(p))[0]

    def Cqd(self, q, qd, p=None) -> np.ndarray:
        """Coriolis and centrifugal forces ``C(q, qd) qd``, (n,), N or N m (Newton–Euler)."""
        return self._fast["Cqd"](_vec(q, self.n, "q"), _vec(qd, self.n, "qd"), self._p(p))[0]

    def g(self, q, p=None) -> np.ndarray:
        """Gravity forces, (n,), N or N m."""
        return self._fast["g"](_vec(q, self.n, "q"), self._p(p))[0]

    def rnea(self, q, qd, qdd, p=None) -> np.ndarray:
        """Inverse dynamics ``M qdd + C qd + g``, (n,), N or N m."""
        return self._fast["rnea"](_vec(q, self.n, "q"), _vec(qd, self.n, "qd"),
                                  _vec(qdd, self.n, "qdd"), self._p(p))[0]

    def forward(self, q, qd, tau, p=None) -> np.ndarray:
        """Forward dynamics ``M^-1 (tau - C qd - g)``, (n,), m/s^2 or rad/s^2 (no friction)."""
        return self._fast["fd"](_vec(q, self.n, "q"), _vec(qd, self.n, "qd"),
                                _vec(tau, self.n, "tau"), self._p(p))[0]

    def fk(self, q, p=None) -> np.ndarray:
        """End-effector position in the world frame, (3,), m."""
        return self._fast["fk"](_vec(q, self.n, "q"), self._p(p))[0]

    def jacobian(self, q, p=None) -> np.ndarray:
        """End-effector position Jacobian, (3, n)."""
        return self._fast["jacobian"](_vec(q, self.n, "q"), self._p(p))[0]

    def energy(self, q, qd, p=None) -> tuple[float, float]:
        """Kinetic and potential energy ``(T, V)``, J."""
        T, V = self._fast["energy"](_vec(q, self.n, "q"), _vec(qd, self.n, "qd"), self._p(p))
        return T, V

    def friction(self, qd, p=None) -> np.ndarray:
        """Joint friction forces ``tau_f(qd)``, (n,), opposing motion."""
        return self._fast["friction"](_vec(qd, self.n, "qd"), self._p(p))[0]
