"""Joint models: what a joint type means, in one place per type (Pinocchio's ``JointModel``).

A joint model knows, for its type:

* ``nq`` and ``nv``: its configuration and velocity sizes (a unit quaternion
  has 4 numbers for 3 rotational velocities);
* its placement from its coordinates: the rotation ``E`` and origin ``p`` of
  the child frame in the parent frame, given the joint frame ``(R0, p0)``
  (:meth:`JointModel.placement`, on sympy expressions);
* its motion subspace ``S``: ``nv`` spatial motion vectors (angular, linear)
  in the child frame, constant in that frame for every type here (so the
  joint's own ``Sdot`` is ``v x S``, which the algorithms add themselves);
* its configuration space as a Lie group: :meth:`JointModel.integrate`
  ``q (+) v``, :meth:`JointModel.difference` ``q1 (-) q0``, the Lie bracket
  of two velocities (for RK4 on the manifold, see :mod:`mmgen.sim.rk4`),
  the neutral configuration and a random valid one.

The recursive algorithms (:mod:`mmgen.symbolic.recursive`) are written once
against this interface; none of them asks for a joint's type.

Conventions are Pinocchio's, so that a configuration or velocity moves
between the two without conversion:

=============  ==  ==  ==========================================  =============================
type           nq  nv  q                                           v
=============  ==  ==  ==========================================  =============================
revolute       1   1   angle about ``axis``, rad                   rate, rad/s
continuous     1   1   the same, unbounded                         rad/s
prismatic      1   1   displacement along ``axis``, m              m/s
translation    3   3   (x, y, z) in the joint frame, m             m/s, joint frame
planar         4   3   (x, y, cos th, sin th), in the joint        (vx, vy, wz): m/s, rad/s,
                       frame's xy plane                            child (local) frame
spherical      4   3   unit quaternion (qx, qy, qz, qw)            angular velocity, rad/s, local
free-flyer     7   6   (x, y, z, qx, qy, qz, qw): origin (m) in    (linear, angular) velocity,
                       the parent frame, orientation quaternion    m/s and rad/s, local frame
=============  ==  ==  ==========================================  =============================

``integrate`` and ``difference`` are those of the Lie groups R^n, SE(2),
SO(3) and SE(3) with velocities in the local frame (``q (+) v = q exp(v)``),
as ``pin.integrate`` and ``pin.difference`` compute them.

A new joint type is one subclass of :class:`JointModel` passed to
:func:`register_joint_model`; nothing else in mmgen changes.

The numeric methods take plain float sequences; :meth:`JointModel.integrate`
also accepts CasADi SX entries (``ops=CASADI_OPS``), which the compiled
closed-loop step uses.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

__all__ = ["JointModel", "JOINT_MODELS", "register_joint_model", "joint_model", "NUMERIC_OPS", "CASADI_OPS",
           "Revolute", "Continuous", "Prismatic", "Translation", "Planar", "Spherical", "FreeFlyer",
           "quat_to_matrix"]


# --------------------------------------------------------------------------
# scalar operations for numbers and CasADi

class _NumOps:
    """Scalar functions on floats (the numeric path)."""

    sin = staticmethod(math.sin)
    cos = staticmethod(math.cos)
    sqrt = staticmethod(math.sqrt)
    atan2 = staticmethod(math.atan2)

    @staticmethod
    def select(cond, a, b):
        return a if cond else b


class _CasOps:
    """Scalar functions on CasADi expressions (the generated step); ``select`` is ``if_else``."""

    def __getattr__(self, name):
        import casadi as ca
        if name == "select":
            return lambda cond, a, b: ca.if_else(cond, a, b)
        return getattr(ca, name)


NUMERIC_OPS = _NumOps()
CASADI_OPS = _CasOps()

#: Below this rotation angle (rad) the exponential and logarithm use Taylor series (as Pinocchio does),
#: whose truncation error there is below 1e-17.
_SMALL = 1e-4


def _cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def quat_to_matrix(x, y, z, w) -> list:
    """Rotation matrix of the unit quaternion ``(x, y, z, w)`` (Eigen's formula, which assumes a unit norm).

    Parameters
    ----------
    x, y, z, w : float or expression

    Returns
    -------
    list of 3 lists of 3
        Row-major (3, 3).
    """
    tx, ty, tz = 2 * x, 2 * y, 2 * z
    twx, twy, twz = tx * w, ty * w, tz * w
    txx, txy, txz = tx * x, ty * x, tz * x
    tyy, tyz, tzz = ty * y, tz * y, tz * z
    return [[1 - (tyy + tzz), txy - twz, txz + twy],
            [txy + twz, 1 - (txx + tzz), tyz - twx],
            [txz - twy, tyz + twx, 1 - (txx + tyy)]]


def _quat_mul(a, b):
    """Hamilton product of quaternions stored (x, y, z, w)."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return [aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz]


def _exp3(w, ops):
    """Quaternion (x, y, z, w) of the rotation vector ``w`` (rad)."""
    t2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2]
    small = t2 < _SMALL ** 2
    t = ops.sqrt(ops.select(small, 1.0, t2))  # guarded: sqrt is not differentiable at 0
    # sin(t/2)/t and cos(t/2), Taylor below _SMALL.
    s = ops.select(small, 0.5 - t2 / 48.0, ops.sin(0.5 * t) / t)
    c = ops.select(small, 1.0 - t2 / 8.0, ops.cos(0.5 * t))
    return [s * w[0], s * w[1], s * w[2], c]


def _log3(q, ops):
    """Rotation vector (rad) of a unit quaternion, angle in [0, pi]."""
    sgn = ops.select(q[3] < 0, -1.0, 1.0)  # q and -q are one rotation: take the one with w >= 0
    x, y, z, w = (sgn * a for a in q)
    n2 = x * x + y * y + z * z
    small = n2 < _SMALL ** 2
    nv = ops.sqrt(ops.select(small, 1.0, n2))  # guarded: sqrt is not differentiable at 0
    # w is near 1 where small; the guard keeps 2 / w finite on the other branch at w = 0 (t = pi).
    ws = ops.select(small, w, 1.0)
    k = ops.select(small, 2.0 / ws * (1.0 + n2 / (3.0 * ws * ws)), 2.0 * ops.atan2(nv, w) / nv)
    return [k * x, k * y, k * z]


def _rot(M, v):
    return [M[r][0] * v[0] + M[r][1] * v[1] + M[r][2] * v[2] for r in range(3)]


def _rot_t(M, v):
    return [M[0][r] * v[0] + M[1][r] * v[1] + M[2][r] * v[2] for r in range(3)]


def _V3(w, ops):
    """(a, b) with the SE(3) left Jacobian V = I + a [w] + b [w]^2."""
    t2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2]
    small = t2 < _SMALL ** 2
    t = ops.sqrt(ops.select(small, 1.0, t2))
    a = ops.select(small, 0.5 - t2 / 24.0, (1.0 - ops.cos(t)) / ops.select(small, 1.0, t2))
    b = ops.select(small, 1.0 / 6.0 - t2 / 120.0, (t - ops.sin(t)) / (t * ops.select(small, 1.0, t2)))
    return a, b


def _random_quat(rng) -> list:
    """A uniformly distributed unit quaternion (x, y, z, w)."""
    g = rng.standard_normal(4)
    g /= np.linalg.norm(g)
    return [float(x) for x in g]


# --------------------------------------------------------------------------
# the interface

class JointModel:
    """One joint type. Subclasses set :attr:`name`, :attr:`nq`, :attr:`nv` and the methods below.

    Attributes
    ----------
    name : str
        The type's name in TOML files (``type = "..."``) and in ``Joint.type``.
    nq, nv : int
        Configuration and velocity sizes.
    one_dof : bool
        Whether the joint is moved by one coordinate along or about ``Joint.axis``
        (the types that take an axis, limits, friction and mimic joints).
    abelian : bool
        Whether the configuration space is a vector space (``integrate`` is ``q + v``,
        the Lie bracket is zero): RK4 then needs no manifold correction.
    bounded : bool
        Whether URDF position limits apply.
    v_units : tuple of str
        ``"m"`` or ``"rad"`` per velocity: the position unit each entry of v is the rate of
        (one-coordinate types: taken from the joint type by :meth:`RobotSpec.v_units`).
    q_labels, v_labels : tuple of str
        A short name per entry of q and of v (``"qw"``, ``"wz"``), for ``<joint>[<label>]`` names
        in documentation and headers (several-coordinate types only).
    """

    name: str = ""
    nq: int = 1
    nv: int = 1
    one_dof: bool = False
    abelian: bool = True
    bounded: bool = False
    v_units: tuple = ()
    q_labels: tuple = ()
    v_labels: tuple = ()

    # -- symbolic (sympy, through a Program-like ``prog`` with let/vec/mat) -----

    def placement(self, prog, R0, p0, axis, q) -> tuple[list, list]:
        """The child frame in the parent frame: ``E = R0 Rj(q)`` and ``p = p0 + R0 pj(q)``.

        Parameters
        ----------
        prog : Program
            Where intermediate quantities are assigned (``let``, ``vec``, ``mat``).
        R0 : (3, 3) nested list
            Rotation of the joint frame in the parent frame (exact numbers).
        p0 : (3,) list
            Origin of the joint frame in the parent frame, m.
        axis : (3,) list
            The joint axis (one-dof types), joint frame.
        q : list of nq sympy symbols

        Returns
        -------
        (E, p) : (3, 3) nested list and (3,) list
        """
        raise NotImplementedError

    def subspace(self, axis) -> list[tuple[list, list, bool]]:
        """The motion subspace: nv columns ``(angular, linear, invariant)`` in the child frame.

        ``invariant`` says that the column is also the same in the joint frame
        before the motion (``Rj(q) s = s`` for every q), so that the algorithms
        may take it from the parent's rotation, which is often cheaper.

        Parameters
        ----------
        axis : (3,) list of sympy numbers

        Returns
        -------
        list of (list, list, bool)
        """
        raise NotImplementedError

    # -- numeric -------------------------------------------------------------

    def neutral(self) -> list[float]:
        """The neutral configuration (Pinocchio's ``neutral``), nq floats."""
        return [0.0] * self.nq

    def random(self, rng: np.random.Generator, lower=None, upper=None) -> list[float]:
        """A random valid configuration: uniform in [lower, upper] for bounded coordinates.

        Parameters
        ----------
        rng : numpy.random.Generator
        lower, upper : float or None
            Position limits of a one-dof joint (default: -pi, pi for angles, -1, 1 m otherwise).
        """
        lo = -math.pi if lower is None else lower
        hi = math.pi if upper is None else upper
        return [float(rng.uniform(lo, hi)) for _ in range(self.nq)]

    def integrate(self, q: Sequence, v: Sequence, ops=NUMERIC_OPS) -> list:
        """``q (+) v``: move from ``q`` along the velocity ``v`` for unit time (Pinocchio's ``integrate``).

        Parameters
        ----------
        q : nq numbers or expressions
        v : nv numbers or expressions
        ops : NUMERIC_OPS or CASADI_OPS

        Returns
        -------
        list of nq
        """
        return [a + b for a, b in zip(q, v)]

    def difference(self, q0: Sequence, q1: Sequence, ops=NUMERIC_OPS) -> list:
        """``q1 (-) q0``: the velocity that :meth:`integrate` takes from q0 to q1 in unit time.

        Parameters
        ----------
        q0, q1 : nq numbers or expressions
        ops : NUMERIC_OPS or CASADI_OPS

        Returns
        -------
        list of nv
        """
        return [b - a for a, b in zip(q0, q1)]

    def bracket(self, x: Sequence, y: Sequence) -> list:
        """The Lie bracket ``[x, y]`` of two velocities (zero for a vector space).

        Parameters
        ----------
        x, y : nv numbers or expressions

        Returns
        -------
        list of nv
        """
        return [0.0] * self.nv

    def normalize(self, q: Sequence) -> list[float]:
        """``q`` projected back onto the configuration space (unit quaternions), nq floats.

        Parameters
        ----------
        q : nq floats
        """
        return [float(x) for x in q]


JOINT_MODELS: dict[str, JointModel] = {}


def register_joint_model(model: JointModel) -> JointModel:
    """Add a joint type; its :attr:`JointModel.name` becomes a valid ``Joint.type``.

    Parameters
    ----------
    model : JointModel

    Returns
    -------
    JointModel
        ``model``, so that a module can write ``MY = register_joint_model(MyJoint())``.

    Raises
    ------
    ValueError
        If the name is empty or taken by another model.
    """
    if not model.name or not isinstance(model.name, str):
        raise ValueError("a joint model needs a name")
    if model.name in JOINT_MODELS and JOINT_MODELS[model.name] is not model:
        raise ValueError(f"joint type {model.name!r} is registered already")
    if model.nq < model.nv or model.nv < 1:
        raise ValueError(f"joint type {model.name!r}: need nq >= nv >= 1, got nq {model.nq}, nv {model.nv}")
    if not model.one_dof and len(model.v_units) != model.nv:
        raise ValueError(f"joint type {model.name!r}: v_units needs one unit per velocity ({model.nv})")
    for what, size in (("q_labels", model.nq), ("v_labels", model.nv)):
        labels = getattr(model, what)
        if labels and len(labels) != size:
            raise ValueError(f"joint type {model.name!r}: {what} needs {size} entries, got {len(labels)}")
    JOINT_MODELS[model.name] = model
    return model


def joint_model(name: str) -> JointModel:
    """The model of a joint type.

    Parameters
    ----------
    name : str

    Raises
    ------
    KeyError
        For an unknown type.
    """
    return JOINT_MODELS[name]


def _rodrigues(prog, axis, qi):
    """Rot(axis, qi) = 1 + s K + (1 - c) K^2 with c, s assigned once."""
    import sympy as sp
    zero, one = sp.Integer(0), sp.Integer(1)
    c, s = prog.let(sp.cos(qi)), prog.let(sp.sin(qi))
    K = [[zero, -axis[2], axis[1]], [axis[2], zero, -axis[0]], [-axis[1], axis[0], zero]]
    K2 = [[sum(K[r][a] * K[a][k] for a in range(3)) for k in range(3)] for r in range(3)]
    return [[(one if r == k else zero) + s * K[r][k] + (1 - c) * K2[r][k] for k in range(3)] for r in range(3)]


def _mm(A, B):
    return [[sum(A[r][a] * B[a][k] for a in range(3)) for k in range(3)] for r in range(3)]


def _mv(A, v):
    return [sum(A[r][a] * v[a] for a in range(3)) for r in range(3)]


def _unit(k: int) -> list:
    import sympy as sp
    return [sp.Integer(1 if a == k else 0) for a in range(3)]


def _zero3() -> list:
    import sympy as sp
    return [sp.Integer(0)] * 3


class Revolute(JointModel):
    """Rotation about ``axis`` by q (rad)."""

    name, nq, nv, one_dof, bounded = "revolute", 1, 1, True, True

    def placement(self, prog, R0, p0, axis, q):
        return prog.mat(_mm(R0, _rodrigues(prog, axis, q[0]))), p0

    def subspace(self, axis):
        return [(axis, _zero3(), True)]


class Continuous(Revolute):
    """A revolute joint without position limits (URDF ``continuous``); q stays an angle."""

    name, bounded = "continuous", False


class Prismatic(JointModel):
    """Translation along ``axis`` by q (m)."""

    name, nq, nv, one_dof, bounded = "prismatic", 1, 1, True, True

    def placement(self, prog, R0, p0, axis, q):
        d = _mv(R0, axis)
        return R0, prog.vec([p0[a] + d[a] * q[0] for a in range(3)])

    def subspace(self, axis):
        return [(_zero3(), axis, True)]

    def random(self, rng, lower=None, upper=None):
        return [float(rng.uniform(-1.0 if lower is None else lower, 1.0 if upper is None else upper))]


class Translation(JointModel):
    """Free translation in the joint frame (Pinocchio's ``JointModelTranslation``): q = (x, y, z), m."""

    name, nq, nv, v_units = "translation", 3, 3, ("m", "m", "m")
    q_labels, v_labels = ("x", "y", "z"), ("vx", "vy", "vz")

    def placement(self, prog, R0, p0, axis, q):
        d = _mv(R0, list(q))
        return R0, prog.vec([p0[a] + d[a] for a in range(3)])

    def subspace(self, axis):
        return [(_zero3(), _unit(k), True) for k in range(3)]

    def random(self, rng, lower=None, upper=None):
        return [float(x) for x in rng.uniform(-1.0, 1.0, 3)]


class Planar(JointModel):
    """Motion in the joint frame's xy plane (Pinocchio's ``JointModelPlanar``).

    q = (x, y, cos th, sin th) with (x, y) in the joint frame (m); v = (vx, vy, wz) in the child frame.
    """

    name, nq, nv, abelian, v_units = "planar", 4, 3, False, ("m", "m", "rad")
    q_labels, v_labels = ("x", "y", "cos", "sin"), ("vx", "vy", "wz")

    def placement(self, prog, R0, p0, axis, q):
        import sympy as sp
        x, y, c, s = q
        zero, one = sp.Integer(0), sp.Integer(1)
        Rj = [[c, -s, zero], [s, c, zero], [zero, zero, one]]
        d = _mv(R0, [x, y, zero])
        return prog.mat(_mm(R0, Rj)), prog.vec([p0[a] + d[a] for a in range(3)])

    def subspace(self, axis):
        return [(_zero3(), _unit(0), False), (_zero3(), _unit(1), False), (_unit(2), _zero3(), True)]

    def neutral(self):
        return [0.0, 0.0, 1.0, 0.0]

    def random(self, rng, lower=None, upper=None):
        th = float(rng.uniform(-math.pi, math.pi))
        return [float(rng.uniform(-1.0, 1.0)), float(rng.uniform(-1.0, 1.0)), math.cos(th), math.sin(th)]

    def integrate(self, q, v, ops=NUMERIC_OPS):
        x, y, c, s = q
        vx, vy, w = v
        small = w * w < _SMALL ** 2
        ws = ops.select(small, 1.0, w)
        sw = ops.sin(w)
        cw = ops.cos(w)
        a = ops.select(small, 1.0 - w * w / 6.0, sw / ws)          # sin(w)/w
        b = ops.select(small, w / 2.0 - w * w * w / 24.0, (1.0 - cw) / ws)  # (1 - cos w)/w
        dx, dy = a * vx - b * vy, b * vx + a * vy
        c1, s1 = c * cw - s * sw, s * cw + c * sw
        # Pinocchio renormalises the complex number (first order) after the product.
        k = (3.0 - (c1 * c1 + s1 * s1)) / 2.0
        return [x + c * dx - s * dy, y + s * dx + c * dy, k * c1, k * s1]

    def difference(self, q0, q1, ops=NUMERIC_OPS):
        x0, y0, c0, s0 = q0
        x1, y1, c1, s1 = q1
        c, s = c0 * c1 + s0 * s1, c0 * s1 - s0 * c1
        th = ops.atan2(s, c)
        dx, dy = x1 - x0, y1 - y0
        px, py = c0 * dx + s0 * dy, -s0 * dx + c0 * dy
        small = th * th < _SMALL ** 2
        ts = ops.select(small, 1.0, th)
        a = ops.select(small, 1.0 - th * th / 6.0, ops.sin(th) / ts)
        b = ops.select(small, th / 2.0 - th * th * th / 24.0, (1.0 - ops.cos(th)) / ts)
        d = a * a + b * b
        return [(a * px + b * py) / d, (-b * px + a * py) / d, th]

    def bracket(self, x, y):
        # se(2): [(v1, w1), (v2, w2)] = (w1 J v2 - w2 J v1, 0), J the rotation by +90 degrees.
        return [-x[2] * y[1] + y[2] * x[1], x[2] * y[0] - y[2] * x[0], 0.0 * x[2]]

    def normalize(self, q):
        n = math.hypot(q[2], q[3])
        return [float(q[0]), float(q[1]), q[2] / n, q[3] / n]


class Spherical(JointModel):
    """A ball joint (Pinocchio's ``JointModelSpherical``): q a unit quaternion (x, y, z, w), v local, rad/s."""

    name, nq, nv, abelian, v_units = "spherical", 4, 3, False, ("rad", "rad", "rad")
    q_labels, v_labels = ("qx", "qy", "qz", "qw"), ("wx", "wy", "wz")

    def placement(self, prog, R0, p0, axis, q):
        return prog.mat(_mm(R0, [prog.vec(r) for r in quat_to_matrix(*q)])), p0

    def subspace(self, axis):
        return [(_unit(k), _zero3(), False) for k in range(3)]

    def neutral(self):
        return [0.0, 0.0, 0.0, 1.0]

    def random(self, rng, lower=None, upper=None):
        return _random_quat(rng)

    def integrate(self, q, v, ops=NUMERIC_OPS):
        return _quat_step(list(q), list(v), ops, False)

    def difference(self, q0, q1, ops=NUMERIC_OPS):
        x, y, z, w = q0
        return _log3(_quat_mul([-x, -y, -z, w], list(q1)), ops)

    def bracket(self, x, y):
        return _cross(x, y)

    def normalize(self, q):
        n = math.sqrt(sum(float(a) * float(a) for a in q))
        return [float(a) / n for a in q]


def _quat_step(q0, v, ops, same_side: bool):
    """``q0 exp(v)`` as Pinocchio's ``integrate`` writes it.

    The norm is renormalised to first order, ``q (3 - |q|^2) / 2``; with
    ``same_side`` the sign is chosen on q0's side (a positive dot product with
    q0), as Pinocchio's SE(3) (not its SO(3)) does.
    """
    q = _quat_mul(q0, _exp3(v, ops))
    dot = q[0] * q0[0] + q[1] * q0[1] + q[2] * q0[2] + q[3] * q0[3]
    k = (3.0 - (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])) / 2.0
    if same_side:
        k = ops.select(dot < 0, -k, k)
    return [k * a for a in q]


class FreeFlyer(JointModel):
    """Six degrees of freedom (Pinocchio's ``JointModelFreeFlyer``).

    q = (x, y, z, qx, qy, qz, qw): the child origin in the parent (joint) frame, m, and the orientation as
    a unit quaternion; v = (linear, angular) velocity of the child frame in its own axes, m/s and rad/s.
    """

    name, nq, nv, abelian, v_units = "free-flyer", 7, 6, False, ("m", "m", "m", "rad", "rad", "rad")
    q_labels, v_labels = ("x", "y", "z", "qx", "qy", "qz", "qw"), ("vx", "vy", "vz", "wx", "wy", "wz")

    def placement(self, prog, R0, p0, axis, q):
        R = [prog.vec(r) for r in quat_to_matrix(*q[3:])]
        d = _mv(R0, list(q[:3]))
        return prog.mat(_mm(R0, R)), prog.vec([p0[a] + d[a] for a in range(3)])

    def subspace(self, axis):
        return [(_zero3(), _unit(k), False) for k in range(3)] + [(_unit(k), _zero3(), False) for k in range(3)]

    def neutral(self):
        return [0.0] * 6 + [1.0]

    def random(self, rng, lower=None, upper=None):
        return [float(x) for x in rng.uniform(-1.0, 1.0, 3)] + _random_quat(rng)

    def integrate(self, q, v, ops=NUMERIC_OPS):
        lin, w = list(v[:3]), list(v[3:])
        a, b = _V3(w, ops)
        wxl = _cross(w, lin)
        wxwxl = _cross(w, wxl)
        dp = [lin[k] + a * wxl[k] + b * wxwxl[k] for k in range(3)]   # V(w) lin, child frame
        R = quat_to_matrix(*q[3:])
        Rd = _rot(R, dp)
        quat = _quat_step(list(q[3:]), w, ops, True)
        return [q[0] + Rd[0], q[1] + Rd[1], q[2] + Rd[2], *quat]

    def difference(self, q0, q1, ops=NUMERIC_OPS):
        R0 = quat_to_matrix(*q0[3:])
        dp = _rot_t(R0, [q1[k] - q0[k] for k in range(3)])
        x, y, z, w = q0[3:]
        om = _log3(_quat_mul([-x, -y, -z, w], list(q1[3:])), ops)
        # V(om)^-1 = 1 - [om]/2 + c [om]^2, c = 1/t^2 - (1 + cos t) / (2 t sin t).
        t2 = om[0] * om[0] + om[1] * om[1] + om[2] * om[2]
        small = t2 < _SMALL ** 2
        t2s = ops.select(small, 1.0, t2)
        t = ops.sqrt(t2s)
        c = ops.select(small, 1.0 / 12.0 + t2 / 720.0, 1.0 / t2s - (1.0 + ops.cos(t)) / (2.0 * t * ops.sin(t)))
        oxp = _cross(om, dp)
        oxoxp = _cross(om, oxp)
        return [dp[k] - 0.5 * oxp[k] + c * oxoxp[k] for k in range(3)] + om

    def bracket(self, x, y):
        # se(3) with (linear, angular): [(v1, w1), (v2, w2)] = (w1 x v2 - w2 x v1, w1 x w2).
        a, b = _cross(x[3:], y[:3]), _cross(y[3:], x[:3])
        return [a[k] - b[k] for k in range(3)] + _cross(x[3:], y[3:])

    def normalize(self, q):
        n = math.sqrt(sum(float(a) * float(a) for a in q[3:]))
        return [float(a) for a in q[:3]] + [float(a) / n for a in q[3:]]


for _m in (Revolute(), Continuous(), Prismatic(), Translation(), Planar(), Spherical(), FreeFlyer()):
    register_joint_model(_m)
