"""Numpy-facing evaluation of the dynamics functions.

Every call goes through a ``casadi.FunctionBuffer`` bound once to numpy
arrays: a plain ``casadi.Function`` call with numpy arguments spends tens
of microseconds converting them, the buffer path well under one. The same
path serves both backends (CasADi's virtual machine, and compiled C loaded
with ``casadi.external``), so they return identical types.

The methods of :class:`Dynamics` are made from the table
:data:`mmgen.functions.dynamics.DYNAMICS`, so a method has the name of the
registry entry and of the C function.

Thread safety: a :class:`Dynamics` object keeps one set of evaluation
buffers per thread (made on a thread's first call), so one object may be
called from several threads at once.
"""

from __future__ import annotations

import threading
import warnings
from typing import Mapping

import casadi as ca
import numpy as np

from .dynamics import DYNAMICS, FunctionDef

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

    def __call__(self, *args) -> list:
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


def _method(d: FunctionDef):
    """A Dynamics method for one table row: checks shapes, then calls the buffer."""
    state = [k for k in d.inputs if k != "p"]
    single = len(d.outputs) == 1

    def call(self, *args, p=None):
        if len(args) == len(state) + 1 and p is None:  # p given positionally
            *args, p = args
        if len(args) != len(state):
            raise TypeError(f"{d.name}() takes {', '.join(state)} and optionally p, got {len(args)} arguments")
        vals = [_vec(a, self.n, k) for a, k in zip(args, state)]
        fast = self._local.__dict__.get("fast") or self._thread_buffers()
        res = fast[d.name](*vals, self._p(p))
        return res[0] if single else tuple(res)

    outs = ", ".join(f"{o[0]} ({o[1]}, {o[2]})".replace(", 1)", ",)") for o in d.outputs)
    call.__name__ = call.__qualname__ = d.name
    call.__doc__ = (f"{d.doc}\n\n        Parameters\n        ----------\n"
                    + "".join(f"        {k} : (n,) array\n" for k in state)
                    + "        p : (np,) array or None\n            Parameter vector; None: the defaults.\n\n"
                    + f"        Returns\n        -------\n        {outs}; units: "
                    + "; ".join(o[3] for o in d.outputs) + "\n        ")
    return call


class Dynamics:
    """Rigid-body dynamics of one robot, numpy in, numpy out.

    Create through :meth:`mmgen.Robot.dynamics`. ``p=None`` everywhere
    means the robot's default parameter vector (:attr:`params`). The
    methods (``M``, ``C``, ``Cqd``, ``g``, ``rnea``, ``fd``, ``fk``,
    ``jacobian``, ``energy``, ``friction``) are those of
    :data:`mmgen.functions.dynamics.DYNAMICS`.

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
        # One set of bound buffers per thread: two threads sharing one set
        # would overwrite each other's inputs and outputs mid-call.
        self._local = threading.local()
        self._thread_buffers()

    def _thread_buffers(self) -> dict:
        self._local.fast = {k: FastFunction(f) for k, f in self.functions.items()}
        return self._local.fast

    def _p(self, p) -> np.ndarray:
        if p is None:
            return self.params
        return _vec(p, self.params.size, "p")

    def forward(self, q, qd, tau, p=None) -> np.ndarray:
        """Deprecated alias of :meth:`fd` (removed in 0.3).

        Parameters
        ----------
        q : (n,) array
            Joint positions, m or rad.
        qd : (n,) array
            Joint velocities, m/s or rad/s.
        tau : (n,) array
            Joint forces and torques, N or N m.
        p : (np,) array or None
            Parameter vector; None: the defaults.

        Returns
        -------
        qdd : (n,) array
            Joint accelerations, m/s^2 or rad/s^2, as returned by :meth:`fd`.
        """
        warnings.warn("Dynamics.forward is deprecated; use Dynamics.fd", DeprecationWarning, stacklevel=2)
        return self.fd(q, qd, tau, p)


for _d in DYNAMICS:
    setattr(Dynamics, _d.name, _method(_d))
del _d
