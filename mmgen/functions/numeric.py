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

Speed: on the thread that made it, a method called with float64 arrays of
the right shape and the default parameters takes a fast path, written
for it once (:func:`_fast_method`): the inputs are copied into bound
buffers through memoryviews, the function runs, and the one allocation is
the returned copy. Anything else (another thread, lists, other dtypes, a
parameter vector) takes the checked path, which gives the same numbers.
:meth:`Dynamics.batch` evaluates many states in one call.
"""

from __future__ import annotations

import threading
import warnings
from typing import Mapping

import casadi as ca
import numpy as np

from .dynamics import DERIVATIVE_FUNCTIONS, DYNAMICS, FLOATING_FUNCTIONS, FRAME_FUNCTIONS, STEP_FUNCTIONS, FunctionDef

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
    if n == 1 and a.shape == ():  # a scalar input (dt) given as a number
        a = a.reshape(1)
    if a.shape != (n,):
        raise ValueError(f"{what} must have shape ({n},), got {a.shape}")
    return a


def _checked_call(d: FunctionDef, defaults: np.ndarray, fast: "FastFunction", args, p):
    """The checked path of one method: arguments counted, shapes validated, then ``fast`` evaluated."""
    state = [k for k in d.inputs if k != "p"]
    if len(args) == len(state) + 1 and p is None:  # p given positionally
        *args, p = args
    if len(args) != len(state):
        raise TypeError(f"{d.name}() takes {', '.join(state)} and optionally p, got {len(args)} arguments")
    # Each state input's own size: nq for q, nv for the velocities and forces.
    vals = [_vec(a, fast.in_sizes[i], k) for i, (a, k) in enumerate(zip(args, state))]
    res = fast(*vals, defaults if p is None else _vec(p, defaults.size, "p"))
    return res[0] if len(d.outputs) == 1 else tuple(res)


#: How a method's docstring gives the inputs other than the (nv,) velocities and forces.
_IN_DOC = {"q": "(nq,) array", "x": "(nq + nv,) array, the state (q, qd)", "dt": "float, s"}


def _method(d: FunctionDef):
    """A Dynamics method for one table row: checks shapes, then calls the buffer."""
    state = [k for k in d.inputs if k != "p"]

    def call(self, *args, p=None):
        if d.name not in self._functions:
            raise AttributeError(f"{d.name}: this robot has no such function (the frames_* functions exist "
                                 "when frames are requested: load_robot(..., frames=[...]); com, com_jacobian "
                                 "and centroidal for a floating base: load_robot(..., root_joint='free-flyer'); "
                                 "rnea_derivatives on request: robot.dynamics(derivatives=True); step_rk4 and "
                                 "the other steps: robot.dynamics(steps=True))")
        fast = self._local.__dict__.get("fast") or self._thread_buffers()
        return _checked_call(d, self.params, fast[d.name], args, p)

    # "n" in the table is the velocity size nv; q has nq entries (both n for one-coordinate joints).
    dim = {"n": "nv", "2n": "2 nv", "x": "nq + nv"}.get
    outs = ", ".join(f"{o[0]} ({dim(o[1], o[1])}, {dim(o[2], o[2])})".replace(", 1)", ",)") for o in d.outputs)
    call.__name__ = call.__qualname__ = d.name
    call.__doc__ = (f"{d.doc}\n\n        Parameters\n        ----------\n"
                    + "".join(f"        {k} : {_IN_DOC.get(k, '(nv,) array')}\n" for k in state)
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

    Parameters
    ----------
    functions : mapping of str -> casadi.Function
        The functions the methods call.
    n, params, mode, backend
        As the attributes below.
    differentiable : mapping of str -> casadi.Function or None
        What :attr:`functions` gives users, when it is not ``functions`` itself: the same functions
        loaded from libraries that also hold their derivatives (compiled backend).

    Attributes
    ----------
    n : int
        Number of joints.
    params : (np,) array
        Default parameter vector (empty in ``baked`` mode).
    mode : {"inputs", "baked"}
    backend : {"casadi", "c"}
    functions : mapping of str -> casadi.Function
        The functions behind the methods, for use inside other CasADi graphs (``casadi.Opti``,
        ``nlpsol``, ``integrator``, ``Function.map``), which differentiates them. With
        ``backend="casadi"`` the SX functions (derivatives to any order); with ``"c"``
        compiled ``casadi.external`` functions whose libraries hold their first and second
        derivatives as compiled C (:class:`mmgen.codegen.build.DifferentiableFunctions`: each is
        built on first access). Both carry the options of
        :func:`mmgen.functions.routing.routing_options` (when CasADi takes forward directions
        through the Jacobian).
    """

    def __init__(self, functions: Mapping[str, ca.Function], n: int, params: np.ndarray,
                 mode: str, backend: str, differentiable: Mapping[str, ca.Function] | None = None):
        # The methods call ``functions``; users get ``differentiable`` where it differs (the same
        # functions, loaded from libraries that also hold their derivatives).
        self._functions = dict(functions)
        self.functions = self._functions if differentiable is None else differentiable
        self.n = n
        self.params = np.asarray(params, dtype=float).copy()
        self.params.setflags(write=False)  # the fast path relies on the defaults never changing
        self.mode = mode
        self.backend = backend
        # One set of bound buffers per thread: two threads sharing one set
        # would overwrite each other's inputs and outputs mid-call.
        self._local = threading.local()
        self._thread_buffers()
        owner = threading.get_ident()
        for d in DYNAMICS + FRAME_FUNCTIONS + FLOATING_FUNCTIONS + DERIVATIVE_FUNCTIONS + STEP_FUNCTIONS:
            if d.name in self._functions:
                # Instance attributes shadow the (documented, checked) class methods.
                setattr(self, d.name, _fast_method(self, d, owner))

    def _thread_buffers(self) -> dict:
        self._local.fast = {k: FastFunction(f) for k, f in self._functions.items()}
        return self._local.fast

    def batch(self, name: str, *states, p=None):
        """Evaluate function ``name`` at many states in one call.

        Parameters
        ----------
        name : str
            A method name (``"M"``, ``"rnea"``, ...).
        *states : (N, n) arrays
            The state inputs of that function (e.g. ``q`` for ``M``; ``q, qd, qdd`` for
            ``rnea``), one row per state.
        p : (np,) array, (N, np) array or None
            One parameter vector for all states, one per state, or None for the defaults.

        Returns
        -------
        array or tuple of arrays
            Each output stacked over the states: (N,) for scalars, (N, rows) for vectors,
            (N, rows, cols) for matrices.
        """
        f = self._functions[name]
        kinds = [f.name_in(i) for i in range(f.n_in())]
        nstate = len(kinds) - 1
        if len(states) != nstate:
            raise TypeError(f"batch({name!r}) takes {', '.join(kinds[:-1])} (and p), got {len(states)} arrays")
        arrs = [np.ascontiguousarray(a, dtype=float) for a in states]
        N = arrs[0].shape[0] if arrs and arrs[0].ndim == 2 else -1
        for i, (a, k) in enumerate(zip(arrs, kinds)):
            size = f.numel_in(i)  # nq for q, nv for the velocities
            if a.ndim != 2 or a.shape != (N, size):
                raise ValueError(f"{k} must have shape (N, {size}) with the same N for every input, got {a.shape}")
        pp = self.params if p is None else np.asarray(p, dtype=float)
        if pp.shape not in ((self.params.size,), (N, self.params.size)):
            raise ValueError(f"p must have shape ({self.params.size},) or ({N}, {self.params.size}), got {pp.shape}")
        # One FunctionBuffer bound to a row of inputs and of outputs, moved along the rows: a
        # mapped CasADi function measured about 10 us per state in conversions, this well under 1.
        buf, ev = f.buffer()
        ins = [np.zeros(f.numel_in(i)) for i in range(f.n_in())]
        for i, a in enumerate(ins):
            buf.set_arg(i, memoryview(a))
        shapes = [(f.size1_out(i), f.size2_out(i)) for i in range(f.n_out())]
        res = [np.zeros(r * c) for r, c in shapes]
        for i, r in enumerate(res):
            buf.set_res(i, memoryview(r))
        stacked = [np.empty((N, r * c)) for r, c in shapes]
        vin = [memoryview(a) for a in ins]
        per_state = pp.ndim == 2
        ins[-1][:] = pp if not per_state else 0.0
        for k in range(N):
            for v, a in zip(vin, arrs):
                v[:] = a[k]
            if per_state:
                ins[-1][:] = pp[k]
            ev()
            for st, r in zip(stacked, res):
                st[k] = r
        out = []
        for (rows, cols), st in zip(shapes, stacked):
            if rows == 1 and cols == 1:
                out.append(st.reshape(N))
            elif cols == 1:
                out.append(st)
            else:  # column-major per state
                out.append(st.reshape(N, cols, rows).transpose(0, 2, 1).copy())
        return out[0] if len(out) == 1 else tuple(out)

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


for _d in DYNAMICS + FRAME_FUNCTIONS + FLOATING_FUNCTIONS + DERIVATIVE_FUNCTIONS + STEP_FUNCTIONS:
    setattr(Dynamics, _d.name, _method(_d))
del _d


def _fast_method(dyn: Dynamics, d: FunctionDef, owner: int):
    """The fast path of one method for the thread ``owner`` (see the module docstring).

    Its own FunctionBuffer (not the thread's), so the checked path stays independent.
    """
    f = dyn._functions[d.name]
    # The checked path owns what it needs (not dyn: the closures live in dyn's own __dict__, and
    # a reference back would make a cycle that keeps dyn and its loaded library alive until the
    # cyclic collector runs). It serves other threads from buffers of their own.
    defaults, local = dyn.params, threading.local()

    def slow(*args, p=None):
        ff = local.__dict__.get("f")
        if ff is None:
            ff = local.f = FastFunction(f)
        return _checked_call(d, defaults, ff, args, p)

    slow.__doc__ = getattr(Dynamics, d.name).__doc__
    state = [k for k in d.inputs if k != "p"]
    buf, ev = f.buffer()
    args = [np.zeros(f.numel_in(i)) for i in range(f.n_in())]
    for i, a in enumerate(args):
        buf.set_arg(i, memoryview(a))
    args[-1][:] = dyn.params
    views = [memoryview(a) for a in args[:-1]]
    vp = memoryview(args[-1])
    defaults = dyn.params
    # Whether the bound parameter buffer holds the defaults (a call with p writes p there).
    at_defaults = [True]

    def set_p(p) -> None:
        if p is None:
            if not at_defaults[0]:
                vp[:] = defaults
                at_defaults[0] = True
        else:
            at_defaults[0] = False
            vp[:] = p
    outs = []
    for i in range(f.n_out()):
        r, c = f.size1_out(i), f.size2_out(i)
        # CasADi writes column-major: a C-order (c, r) array holds the transpose.
        o = np.zeros((c, r)) if c > 1 else np.zeros(r)
        buf.set_res(i, memoryview(o.reshape(-1)))
        outs.append((o, r, c))
    # The buffer reads and writes these arrays through raw pointers: the closures below must
    # keep every one of them (and the buffer) alive.
    keep = (buf, args, outs)
    ident = threading.get_ident
    # 0: scalar, 1: vector, 2: matrix.
    kind = [0 if (r == 1 and c == 1) else (1 if c == 1 else 2) for _, r, c in outs]

    def result():
        res = []
        for (o, _, _), k in zip(outs, kind):
            res.append(float(o[0]) if k == 0 else (o.copy() if k == 1 else o.T.copy()))
        return tuple(res)

    if len(state) == 1 and len(outs) == 1 and kind[0] != 0:
        (o, _, _), = outs
        v0, = views
        # M is symmetric, so its column-major buffer needs no transpose; other matrices do.
        out = o if (kind[0] == 1 or d.name == "M") else o.T

        def call(x, p=None):
            # A memoryview takes only a float64 buffer of the same shape; anything else raises
            # and goes the checked way, which converts or names the problem.
            if ident() == owner:
                try:
                    v0[:] = x
                    if p is not None or not at_defaults[0]:
                        set_p(p)
                except (TypeError, ValueError):
                    return slow(x, p=p)
                ev()
                return out.copy()
            return slow(x, p=p)
    elif len(outs) == 1 and kind[0] == 1:  # vector out (rnea, fd, Cqd, ...): the common case, unrolled
        (o, _, _), = outs
        nv = len(views)

        def call(*xs, p=None):
            if len(xs) == nv and ident() == owner:
                try:
                    for v, x in zip(views, xs):
                        v[:] = x
                    if p is not None or not at_defaults[0]:
                        set_p(p)
                except (TypeError, ValueError):
                    return slow(*xs, p=p)
                ev()
                return o.copy()
            return slow(*xs, p=p)
    else:
        single = len(outs) == 1

        def call(*xs, p=None):
            if len(xs) == len(state) and ident() == owner:
                try:
                    for v, x in zip(views, xs):
                        v[:] = x
                    if p is not None or not at_defaults[0]:
                        set_p(p)
                except (TypeError, ValueError):
                    return slow(*xs, p=p)
                ev()
                res = result()
                return res[0] if single else res
            return slow(*xs, p=p)
    call.__name__ = call.__qualname__ = d.name
    call.__doc__ = slow.__doc__
    call._buffers = keep
    return call
