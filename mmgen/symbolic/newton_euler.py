"""Symbolic rigid-body model: recursive Newton–Euler in sympy.

The derivation is generic over any serial chain of revolute and prismatic
joints with arbitrary origins and axes (nothing here knows the built-in
robot). Everything follows from one routine, :func:`_newton_euler`:

* ``tau = RNEA(q, qd, qdd)`` with gravity;
* ``M(q)`` column by column as ``RNEA(q, 0, e_j)`` without gravity, which
  only touches the links the joint moves (composite-rigid-body economy for
  free, because sympy drops the zero terms);
* ``g(q) = RNEA(q, 0, 0)`` and the velocity terms ``Cqd = RNEA(q, qd, 0)``
  without gravity;
* ``C(q, qd)`` from the Christoffel symbols of ``M`` so that ``Mdot - 2C``
  is skew-symmetric (the paper's Property 2); ``C qd`` equals ``Cqd``, which
  the tests check, since the two come from different derivations.

Kinetic energy is summed over the bodies' own velocities (not as
``qd^T M qd``), so that energy conservation is an independent check.

Expression swell is contained without a blanket ``simplify``: constant
rotations are cleaned to exact 0 and +-1, joint rotations are built from one
``sin``/``cos`` pair per joint (Rodrigues' formula on an exact axis), zero
velocities and accelerations vanish structurally, and common
subexpressions are eliminated when translating to CasADi.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
import sympy as sp

from ..model.geometry import rpy_to_matrix
from ..model.params import ParamLayout, gravity_param, joint_param, layout, link_param, payload_param
from ..model.spec import FRICTION_KEYS, FRICTION_SMOOTHING, RobotSpec

__all__ = ["SymbolicModel", "derive", "ParamMode", "PARAM_MODES"]

#: How the runtime parameters enter the generated code: ``inputs`` (one
#: vector ``p`` passed at run time) or ``baked`` (numeric constants).
ParamMode = Literal["inputs", "baked"]
PARAM_MODES = ("inputs", "baked")

_CLEAN_TOL = 1e-14


def _num(v: float) -> sp.Expr:
    """A sympy number: exact when ``v`` is (numerically) an integer."""
    r = round(v)
    if abs(v - r) <= _CLEAN_TOL:
        return sp.Integer(int(r))
    return sp.Float(v, 17)


def _const_vec(v) -> sp.Matrix:
    return sp.Matrix([_num(float(x)) for x in v])


def _const_mat(m) -> sp.Matrix:
    m = np.asarray(m, dtype=float)
    return sp.Matrix(3, 3, [_num(float(x)) for x in m.ravel()])


def _skew(a: sp.Matrix) -> sp.Matrix:
    return sp.Matrix([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])


def _axis_rotation(axis: sp.Matrix, c: sp.Expr, s: sp.Expr) -> sp.Matrix:
    """Rodrigues: rotation by the angle with cosine c and sine s about a unit axis."""
    K = _skew(axis)
    return sp.eye(3) + s * K + (1 - c) * (K * K)


@dataclass
class _Body:
    """Inertial data of one body fixed in a link frame (sympy entries)."""

    mass: sp.Expr
    com: sp.Matrix          # (3, 1), m
    inertia: sp.Matrix      # (3, 3) about the com, kg m^2 (zero for a point mass)


@dataclass
class SymbolicModel:
    """The sympy expressions of a robot's dynamics.

    Attributes
    ----------
    q, qd, qdd : sympy.Matrix, (n, 1)
        Joint positions (m or rad), velocities, accelerations.
    param_symbols : list of sympy.Symbol
        The runtime parameters in ``inputs`` mode, empty in ``baked`` mode.
    M : sympy.Matrix (n, n)
        Mass matrix.
    C : sympy.Matrix (n, n)
        Coriolis/centrifugal matrix from Christoffel symbols.
    g : sympy.Matrix (n, 1)
        Gravity vector.
    Cqd : sympy.Matrix (n, 1)
        Newton–Euler velocity terms, equal to ``C qd``.
    tau : sympy.Matrix (n, 1)
        Inverse dynamics ``M qdd + C qd + g``, from Newton–Euler directly.
    fk : sympy.Matrix (3, 1)
        End-effector position in the world frame, m.
    J : sympy.Matrix (3, n)
        Its Jacobian ``d fk / d q``.
    T, V : sympy.Expr
        Kinetic (J) and potential energy (J, zero at the world origin).
    friction : sympy.Matrix (n, 1)
        Joint friction forces ``tau_f(qd)`` (they oppose motion: the plant
        applies ``tau - tau_f``).
    mode : {"inputs", "baked"}
        How the runtime parameters enter the expressions (see :data:`ParamMode`).
    layout : ParamLayout
        Layout of the parameter vector; ``param_symbols`` follow its order.
    derive_seconds : float
        Wall-clock time the derivation took, s.
    extras : dict
        Further named expressions or data attached to the model; :func:`derive` leaves it empty.
    """

    q: sp.Matrix
    qd: sp.Matrix
    qdd: sp.Matrix
    param_symbols: list
    M: sp.Matrix
    C: sp.Matrix
    g: sp.Matrix
    Cqd: sp.Matrix
    tau: sp.Matrix
    fk: sp.Matrix
    J: sp.Matrix
    T: sp.Expr
    V: sp.Expr
    friction: sp.Matrix
    mode: str
    layout: ParamLayout
    derive_seconds: float = 0.0
    extras: dict = field(default_factory=dict)


class _Chain:
    """Kinematic skeleton of a robot with its parameters as sympy objects."""

    def __init__(self, spec: RobotSpec, q: sp.Matrix, value):
        self.n = spec.n
        self.types = [j.type for j in spec.joints]
        self.axes = [_const_vec(j.axis) for j in spec.joints]
        self.R: list[sp.Matrix] = []   # parent -> child rotation, R_{i-1,i}
        self.p: list[sp.Matrix] = []   # child origin in parent frame
        for i, j in enumerate(spec.joints):
            Ro = _const_mat(rpy_to_matrix(j.rpy))
            po = _const_vec(j.xyz)
            if j.type == "revolute":
                R = Ro * _axis_rotation(self.axes[i], sp.cos(q[i]), sp.sin(q[i]))
                p = po
            else:
                R = Ro
                p = po + Ro * self.axes[i] * q[i]
            self.R.append(R)
            self.p.append(p)
        # Bodies fixed to each link.
        self.bodies: list[list[_Body]] = []
        for j in spec.joints:
            lk = j.link
            if lk.massless:
                self.bodies.append([])
                continue
            n = lk.name
            I = sp.Matrix(3, 3, lambda r, c, n=n: value(link_param(n, _IKEY[(min(r, c), max(r, c))])))
            self.bodies.append([_Body(value(link_param(n, "mass")),
                                      sp.Matrix([value(link_param(n, f"com_{a}")) for a in "xyz"]), I)])
        R_ee = _const_mat(rpy_to_matrix(spec.end_effector.rpy))
        self.ee = _const_vec(spec.end_effector.xyz)
        off = sp.Matrix([value(payload_param(f"offset_{a}")) for a in "xyz"])
        self.bodies[-1].append(_Body(value(payload_param("mass")), self.ee + R_ee * off, sp.zeros(3, 3)))
        self.gravity = sp.Matrix([value(gravity_param(a)) for a in "xyz"])
        self.friction = [[value(joint_param(j.name, k)) for k in FRICTION_KEYS] for j in spec.joints]


_IKEY = {(0, 0): "ixx", (1, 1): "iyy", (2, 2): "izz", (0, 1): "ixy", (0, 2): "ixz", (1, 2): "iyz"}


def _newton_euler(ch: _Chain, qd, qdd, gravity: sp.Matrix | None) -> sp.Matrix:
    """Recursive Newton–Euler in link frames; returns the joint forces (n, 1).

    ``qd`` and ``qdd`` are sequences of sympy expressions (zeros allowed);
    ``gravity`` None means no gravity. Gravity enters as an upward
    acceleration of the base, ``a_0 = -g``.
    """
    n = ch.n
    zero = sp.zeros(3, 1)
    w, wd = zero, zero
    a = -gravity if gravity is not None else zero
    W, WD, A = [], [], []
    for i in range(n):
        Rt = ch.R[i].T
        z = ch.axes[i]
        a = Rt * (a + wd.cross(ch.p[i]) + w.cross(w.cross(ch.p[i])))
        w_in = Rt * w
        if ch.types[i] == "revolute":
            w = w_in + z * qd[i]
            wd = Rt * wd + w_in.cross(z * qd[i]) + z * qdd[i]
        else:
            w = w_in
            wd = Rt * wd
            a = a + 2 * w.cross(z * qd[i]) + z * qdd[i]
        W.append(w)
        WD.append(wd)
        A.append(a)
    tau = [sp.Integer(0)] * n
    f_next, n_next = zero, zero
    for i in reversed(range(n)):
        f, nm = zero, zero
        for b in ch.bodies[i]:
            ac = A[i] + WD[i].cross(b.com) + W[i].cross(W[i].cross(b.com))
            F = b.mass * ac
            N = b.inertia * WD[i] + W[i].cross(b.inertia * W[i])
            f = f + F
            nm = nm + N + b.com.cross(F)
        if i + 1 < n:
            Rf = ch.R[i + 1] * f_next
            f = f + Rf
            nm = nm + ch.R[i + 1] * n_next + ch.p[i + 1].cross(Rf)
        tau[i] = (ch.axes[i].T * (nm if ch.types[i] == "revolute" else f))[0]
        f_next, n_next = f, nm
    return sp.Matrix(tau)


def _kinematics(ch: _Chain, qd):
    """World poses of link frames and body velocities for energy and fk."""
    R0 = sp.eye(3)
    p0 = sp.zeros(3, 1)
    w = sp.zeros(3, 1)
    v = sp.zeros(3, 1)
    frames, vels = [], []
    for i in range(ch.n):
        Rt = ch.R[i].T
        z = ch.axes[i]
        v = Rt * (v + w.cross(ch.p[i]))
        w = Rt * w
        if ch.types[i] == "revolute":
            w = w + z * qd[i]
        else:
            v = v + z * qd[i]
        p0 = p0 + R0 * ch.p[i]
        R0 = R0 * ch.R[i]
        frames.append((R0, p0))
        vels.append((w, v))
    return frames, vels


class _DagDiff:
    """Derivatives of sympy expressions, memoised over the expression DAG.

    ``sympy.diff`` recomputes ``free_symbols`` and walks shared subtrees once
    per path to them, which costs minutes on a 6-DOF arm with tilted axes.
    Newton–Euler output only holds Add, Mul, integer Pow, sin and cos of
    symbols, so a product-rule walk that visits each distinct node once per
    variable does the same job in well under a second.
    """

    def __init__(self, variables):
        self.vars = set(variables)
        self._dep: dict = {}
        self._d: dict = {}

    def depends(self, e) -> frozenset:
        """The differentiation variables that ``e`` contains (memoised)."""
        hit = self._dep.get(e)
        if hit is None:
            if e.is_Symbol:
                hit = frozenset((e,)) & self.vars
            elif not e.args:
                hit = frozenset()
            else:
                hit = frozenset().union(*(self.depends(a) for a in e.args))
            self._dep[e] = hit
        return hit

    def __call__(self, e, x):
        if x not in self.depends(e):
            return sp.Integer(0)
        key = (e, x)
        hit = self._d.get(key)
        if hit is not None:
            return hit
        if e.is_Symbol:
            d = sp.Integer(1)
        elif e.is_Add:
            d = sp.Add(*[self(a, x) for a in e.args])
        elif e.is_Mul:
            terms = []
            for i, a in enumerate(e.args):
                da = self(a, x)
                if da != 0:
                    terms.append(sp.Mul(*e.args[:i], da, *e.args[i + 1:]))
            d = sp.Add(*terms)
        elif e.is_Pow and e.exp.is_Number:
            d = e.exp * e.base ** (e.exp - 1) * self(e.base, x)
        elif isinstance(e, sp.sin):
            d = sp.cos(e.args[0]) * self(e.args[0], x)
        elif isinstance(e, sp.cos):
            d = -sp.sin(e.args[0]) * self(e.args[0], x)
        else:  # anything else the derivation might one day produce
            d = e.diff(x)
        self._d[key] = d
        return d


def _mass_matrix(ch: _Chain) -> sp.Matrix:
    """M column by column as RNEA(q, 0, e_j) without gravity."""
    n = ch.n
    zeros = [sp.Integer(0)] * n
    M = sp.zeros(n, n)
    for j in range(n):
        col = _newton_euler(ch, zeros, [sp.Integer(int(k == j)) for k in range(n)], None)
        for i in range(j, n):
            # Lower triangle from column j; the upper one mirrors it, because M
            # is symmetric (the tests check rnea columns against it).
            M[i, j] = col[i]
            M[j, i] = col[i]
    return M


def _christoffel(M: sp.Matrix, q: sp.Matrix, qd: sp.Matrix) -> sp.Matrix:
    """C_kj = sum_i 1/2 (dM_kj/dq_i + dM_ki/dq_j - dM_ij/dq_k) qd_i (first kind)."""
    n = M.shape[0]
    dM = {}
    diff = _DagDiff(list(q))
    for i in range(n):
        for j in range(i, n):
            for k in range(n):
                d = diff(M[i, j], q[k])
                dM[i, j, k] = dM[j, i, k] = d
    C = sp.zeros(n, n)
    for k in range(n):
        for j in range(n):
            C[k, j] = sp.Add(*[sp.Rational(1, 2) * (dM[k, j, i] + dM[k, i, j] - dM[i, j, k]) * qd[i]
                               for i in range(n)])
    return C


def _end_effector(spec: RobotSpec, ch: _Chain, frames) -> tuple[sp.Matrix, sp.Matrix]:
    """Fk (3, 1) and its geometric position Jacobian (3, n)."""
    R_n, p_n = frames[-1]
    fk = p_n + R_n * ch.ee
    cols = []
    for i in range(ch.n):
        Ri, pi = frames[i]
        zi = Ri * ch.axes[i]  # joint axis in the world (child frame = joint frame moved)
        cols.append(zi.cross(fk - pi) if spec.joints[i].type == "revolute" else zi)
    return fk, sp.Matrix.hstack(*cols)


def _energies(ch: _Chain, frames, vels) -> tuple[sp.Expr, sp.Expr]:
    """Kinetic and potential energy summed over the bodies (not from M)."""
    T = sp.Integer(0)
    V = sp.Integer(0)
    for i in range(ch.n):
        (Ri, pi), (w, v) = frames[i], vels[i]
        for b in ch.bodies[i]:
            vc = v + w.cross(b.com)
            T += sp.Rational(1, 2) * (b.mass * (vc.T * vc)[0] + (w.T * b.inertia * w)[0])
            V += -b.mass * (ch.gravity.T * (pi + Ri * b.com))[0]
    return T, V


def _friction(ch: _Chain, qd: sp.Matrix) -> sp.Matrix:
    fric = []
    for i in range(ch.n):
        visc, coul, stat, vs = ch.friction[i]
        fric.append(visc * qd[i] + (coul + (stat - coul) * sp.exp(-(qd[i] / vs) ** 2))
                    * sp.tanh(qd[i] / FRICTION_SMOOTHING))
    return sp.Matrix(fric)


def derive(spec: RobotSpec, mode: ParamMode = "inputs") -> SymbolicModel:
    """Derive the symbolic dynamics of a serial chain.

    Parameters
    ----------
    spec : RobotSpec
    mode : {"inputs", "baked"}
        ``inputs``: inertial parameters, payload, gravity and friction are
        symbols (see :mod:`mmgen.model.params`); ``baked``: they are numbers.

    Returns
    -------
    SymbolicModel
    """
    if mode not in PARAM_MODES:
        raise ValueError(f"parameter mode must be 'inputs' or 'baked', got {mode!r}")
    t0 = time.perf_counter()
    lay = layout(spec)
    n = spec.n
    names = [j.name for j in spec.joints]
    # sp.Symbol, not sp.symbols: the latter parses its string (commas, spaces
    # and colons would split or expand a name).
    q = sp.Matrix([sp.Symbol(f"q_{m}", real=True) for m in names])
    qd = sp.Matrix([sp.Symbol(f"qd_{m}", real=True) for m in names])
    qdd = sp.Matrix([sp.Symbol(f"qdd_{m}", real=True) for m in names])
    if mode == "inputs":
        params = [sp.Symbol(nm, real=True) for nm in lay.names]
        table = dict(zip(lay.names, params))
    else:
        params = []
        table = {nm: _num(v) for nm, v in zip(lay.names, lay.values)}
    ch = _Chain(spec, q, table.__getitem__)

    zeros = [sp.Integer(0)] * n
    tau = _newton_euler(ch, list(qd), list(qdd), ch.gravity)
    g = _newton_euler(ch, zeros, zeros, ch.gravity)
    Cqd = _newton_euler(ch, list(qd), zeros, None)
    M = _mass_matrix(ch)
    C = _christoffel(M, q, qd)
    frames, vels = _kinematics(ch, list(qd))
    fk, J = _end_effector(spec, ch, frames)
    T, V = _energies(ch, frames, vels)
    return SymbolicModel(q=q, qd=qd, qdd=qdd, param_symbols=params, M=M, C=C, g=g, Cqd=Cqd, tau=tau,
                         fk=fk, J=J, T=T, V=V, friction=_friction(ch, qd), mode=mode, layout=lay,
                         derive_seconds=time.perf_counter() - t0)
