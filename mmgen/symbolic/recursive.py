"""Symbolic rigid-body dynamics by the recursive algorithms, with intermediate variables.

Every quantity of every algorithm is one assignment of a
:class:`~mmgen.symbolic.program.Program` (a fresh symbol per entry unless it
is a number or a single symbol), so the derived program grows linearly with
the number of bodies, where substituting everything into flat expressions
grows polynomially. Exact zeros of axis-aligned joints and fixed frames
vanish while deriving, because the constants are sympy numbers.

Conventions (Featherstone's spatial algebra, Pinocchio's frames):

* A spatial motion vector is (angular, linear) = (w, v), v the velocity of
  the body point at the frame origin; a force is (moment, force) = (n, f).
* Body i hangs from ``parent[i]`` (-1: the world) through its joint: the joint
  frame sits at ``p0`` (m) with rotation ``R0`` in the parent frame, and the
  joint's model (:mod:`mmgen.model.joints`) places the body frame from the
  joint's coordinates: ``E_i = R0 Rj(q_i)``, ``p_i = p0 + R0 pj(q_i)``
  (revolute: ``Rj = Rot(axis, q)``; free-flyer: a quaternion and a
  translation). The joint moves the body along its motion subspace: nv_i
  columns ``S_i`` (angular, linear), constant in the body frame for every
  joint model, so a body's velocity is ``X v_parent + S_i qd_i`` and its
  joint's own ``Sdot`` is ``v x S``. The algorithms loop over these columns
  and never ask for a joint's type: one-coordinate joints are the case of
  one column, several-coordinate joints (spherical, planar, free-flyer) of
  several, the articulated-body algorithm then inverting the small
  ``S^T IA S`` by ``L D L^T``. Velocities are indexed at the body level
  (every body's columns in tree order), which is the robot's ``v`` unless
  mimic joints couple coordinates.
* A spatial inertia about a frame origin is ``(m, h = m c, Ib)``, with ``Ib``
  the rotational inertia about the origin (not the centre of mass):
  ``I (w', a) = (Ib w' + h x a, m a - h x w')``.

Algorithms:

* ``rnea``: recursive Newton-Euler in body frames (gravity as a base
  acceleration ``-g``), each body applied as given (mass, centre of mass,
  inertia about it, as Pinocchio does); ``g = rnea(q, 0, 0)``,
  ``Cqd = rnea(q, qd, 0)`` without gravity.
* ``M``: composite rigid bodies (CRBA), ``M_ij = S_i . (Ic_j S_j)`` for ``i``
  an ancestor of ``j``, zero for bodies on other branches; twice, with the
  composites carried in body frames (keeps the sparsity of axis-aligned
  joints) and summed in the world frame (cheaper for long chains of tilted
  axes). The CasADi stage compiles the one with fewer operations.
* ``C``: the O(n^2) recursion of Echeandia & Wensing (2021, "Numerical
  methods to compute the Coriolis matrix and Christoffel symbols for
  rigid-body systems") in the world frame, with the body-level factorisation
  ``B(I, v) = 1/2 ((v x*) I - I (v x) + (I v) xbar*)``, which gives the
  Christoffel-consistent C (``Mdot = C + C^T``), as Pinocchio's
  ``computeCoriolisMatrix`` does. For a single body ``B`` reduces to
  ``[[B_ww, 0], [-[P]x, 0]]`` with ``P`` the linear momentum (derived in
  :func:`_body_coriolis`), so only 12 numbers per body are summed.
* ``fd``: the articulated-body algorithm, and ``M`` (either frame)
  factorised as ``L^T D L`` along the tree (Featherstone's LTDL: fill-in
  stays on the ancestor paths) with two triangular solves; the CasADi stage
  compiles the cheapest.
* ``fk``, ``jacobian`` and the frame poses and 6 x nv Jacobians from the
  world placements of the same recursion; the requested frames' classical
  accelerations from a forward pass; for a floating base the centre of mass,
  its Jacobian and the centroidal momentum matrix from the world composites.

One habit keeps the counts low: a sum gets its own symbol before a number
multiplies it, since sympy distributes a numeric factor over a sum (one
multiplication per term instead of one).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
import sympy as sp

from ..model.geometry import rpy_to_matrix
from ..model.joints import joint_model
from ..model.params import ParamLayout, gravity_param, joint_param, layout, link_param, payload_param
from ..model.spec import FRICTION_KEYS, FRICTION_SMOOTHING, RobotSpec
from .program import ONE, ZERO, Program, cross, dot, mm, mtv, mv, skew_mul

__all__ = ["SymbolicModel", "derive", "ParamMode", "PARAM_MODES"]

#: How the runtime parameters enter the generated code: ``inputs`` (one
#: vector ``p`` passed at run time) or ``baked`` (numeric constants).
ParamMode = Literal["inputs", "baked"]
PARAM_MODES = ("inputs", "baked")

#: Constants within this of an integer become that integer (rotation entries
#: computed in floating point, e.g. cos(pi/2) = 6e-17).
_CLEAN_TOL = 1e-14


def _num(v: float) -> sp.Expr:
    """A sympy number: exact when ``v`` is (numerically) an integer."""
    r = round(v)
    if abs(v - r) <= _CLEAN_TOL:
        return sp.Integer(int(r))
    return sp.Float(v, 17)


def _const_vec(v) -> list:
    return [_num(float(x)) for x in v]


def _const_mat(m) -> list:
    m = np.asarray(m, dtype=float)
    return [[_num(float(m[r, c])) for c in range(3)] for r in range(3)]


@dataclass
class SymbolicModel:
    """The derived dynamics: a straight-line program and its outputs.

    Every output entry is a number, an input symbol or an intermediate
    symbol assigned in :attr:`assignments`; :meth:`expanded` substitutes them
    (for small models and tests), :meth:`lambdify` evaluates them with sympy.

    Attributes
    ----------
    q : sympy.Matrix, (nq, 1)
        Joint positions (m or rad; quaternions and planar joints' cos, sin as Pinocchio writes them).
    qd, qdd, tau_in : sympy.Matrix, (nv, 1)
        Joint velocities, accelerations, and the joint forces (N or N m) that
        forward dynamics takes (nv = nq = n for one-coordinate joints).
    param_symbols : list of sympy.Symbol
        The runtime parameters in ``inputs`` mode, empty in ``baked`` mode.
    assignments : list of (sympy.Symbol, sympy.Expr)
        The intermediate variables, in evaluation order.
    M : sympy.Matrix (n, n)
        Mass matrix (CRBA in body frames; see :attr:`M_candidates`).
    C : sympy.Matrix (n, n)
        Christoffel-consistent Coriolis matrix (``Mdot - 2C`` skew-symmetric).
    g : sympy.Matrix (n, 1)
        Gravity forces.
    Cqd : sympy.Matrix (n, 1)
        Newton-Euler velocity terms, equal to ``C qd``.
    tau : sympy.Matrix (n, 1)
        Inverse dynamics ``M qdd + C qd + g`` (Newton-Euler).
    qdd_fd : sympy.Matrix (n, 1)
        Forward dynamics ``M^-1 (tau_in - C qd - g)`` (no friction).
    fk : sympy.Matrix (3, 1)
        End-effector position in the world frame, m.
    J : sympy.Matrix (3, n)
        Its Jacobian ``d fk / d q``.
    R_ee : sympy.Matrix (3, 3)
        End-effector frame orientation in the world frame.
    J6 : sympy.Matrix (6, n)
        Geometric Jacobian of the end-effector frame, LOCAL_WORLD_ALIGNED
        (Pinocchio's convention): rows 0-2 the velocity of the frame origin
        (``J``), rows 3-5 the angular velocity, both in world axes.
    frames : list of (str, sympy.Matrix (3, 3), sympy.Matrix (3, 1), sympy.Matrix (6, n))
        The requested frames (``RobotSpec.requested_frames``): name, rotation,
        position and Jacobian, as for the end effector.
    T, V : sympy.Expr
        Kinetic (J) and potential energy (J, zero at the world origin),
        summed over the bodies (not from M).
    friction : sympy.Matrix (n, 1)
        Joint friction forces ``tau_f(qd)`` (the plant applies ``tau - tau_f``).
    mode : {"inputs", "baked"}
    layout : ParamLayout
        Layout of the parameter vector; ``param_symbols`` follow its order.
    M_candidates : dict of str -> sympy.Matrix (n, n)
        ``M`` by CRBA with composites carried in ``"body frames"`` (keeps the
        sparsity of axis-aligned joints) or summed in the ``"world frame"``
        (cheaper for tilted axes on long chains). The CasADi stage keeps the
        one with fewer operations; :attr:`M` is the body-frame one.
    fd_candidates : dict of str -> sympy.Matrix (n, 1)
        Forward dynamics by each algorithm: ``"crba-ltdl"`` and
        ``"crba-world-ltdl"`` (``M`` of either frame factorised along the
        tree, the bias from Newton-Euler) and ``"aba"`` (articulated bodies).
        The CasADi stage keeps the one with fewer operations.
    fd_method : str
        How ``qdd_fd`` is computed (``"crba-ltdl"``).
    derive_seconds : float
        Wall-clock time of the derivation, s.
    extras : dict
        Further named data. For a robot with a joint of several coordinates (a floating base)
        :func:`derive` puts here ``"com"`` (3, 1: the centre of mass, m, world frame),
        ``"com_jacobian"`` (3, nv) and ``"centroidal"`` (6, nv: the centroidal momentum matrix,
        Pinocchio's ``ccrba``, linear rows first, about the centre of mass, world axes).
    frame_accelerations : list of sympy.Matrix (6, 1)
        Per requested frame: the classical acceleration of its origin (rows 0-2, m/s^2) and its
        angular acceleration (rows 3-5, rad/s^2), world axes, as functions of q, qd and qdd.
    """

    q: sp.Matrix
    qd: sp.Matrix
    qdd: sp.Matrix
    tau_in: sp.Matrix
    param_symbols: list
    assignments: list
    M: sp.Matrix
    C: sp.Matrix
    g: sp.Matrix
    Cqd: sp.Matrix
    tau: sp.Matrix
    qdd_fd: sp.Matrix
    fk: sp.Matrix
    J: sp.Matrix
    R_ee: sp.Matrix
    J6: sp.Matrix
    frames: list
    T: sp.Expr
    V: sp.Expr
    friction: sp.Matrix
    mode: str
    layout: ParamLayout
    M_candidates: dict = field(default_factory=dict)
    fd_candidates: dict = field(default_factory=dict)
    fd_method: str = "crba-ltdl"
    derive_seconds: float = 0.0
    extras: dict = field(default_factory=dict)
    frame_accelerations: list = field(default_factory=list)

    @property
    def inputs(self) -> list:
        """Every input symbol: q, qd, qdd, tau_in, then the parameters."""
        return [*self.q, *self.qd, *self.qdd, *self.tau_in, *self.param_symbols]

    def expanded(self, exprs):
        """``exprs`` with every intermediate symbol replaced by its expression over the inputs.

        Parameters
        ----------
        exprs : sympy expression or Matrix, or a list of them

        Returns
        -------
        The same structure, expanded. Its size is that of a flat derivation:
        use it on small models only.
        """
        prog = Program()
        prog.assignments = self.assignments
        sub = prog.substitution()
        if isinstance(exprs, (list, tuple)):
            return [sp.sympify(e).xreplace(sub) for e in exprs]
        return sp.sympify(exprs).xreplace(sub)

    def lambdify(self, exprs, modules="numpy"):
        """A numeric function of :attr:`inputs` (in that order) built by ``sympy.lambdify``.

        sympy prints the assignments as its own common subexpressions, so the
        evaluation is sympy's (not mmgen's CasADi translation).

        Parameters
        ----------
        exprs : list of sympy expressions or matrices
        modules : str
            As for ``sympy.lambdify``.

        Returns
        -------
        callable
        """
        assignments = self.assignments
        return sp.lambdify(self.inputs, exprs, modules=modules, cse=lambda e: (assignments, e))


@dataclass
class _Body:
    """One body with its joint, in sympy (see the module docstring for the conventions)."""

    name: str
    parent: int
    E: list         # (3, 3) parent -> body rotation
    p: list         # (3,) body origin in the parent frame, m
    m: sp.Expr      # kg
    h: list         # (3,) m c, kg m
    Ib: list        # (3, 3) rotational inertia about the body origin, kg m^2
    # The rigid bodies fixed to this link as given, (m, c, I about c): the link's own and the
    # payload. Newton-Euler applies them as they are (Pinocchio's form, no conversion to
    # (m, h, Ib), which only the composite algorithms need).
    parts: list = field(default_factory=list)
    # The motion subspace: one (angular, linear) column per velocity, body frame, from the joint model.
    S: list = field(default_factory=list)
    # Per column: the column in the parent frame (R0 s) where the joint's own motion keeps it (Rot(axis, q)
    # keeps its axis), else None; such a column is cheaper to carry to the world from the parent.
    S_parent: list = field(default_factory=list)
    dofs: list = field(default_factory=list)   # the body-level velocity index of each column


def _inertia_about_origin(prog: Program, m, c, Ic) -> tuple[list, list]:
    """H = m c and Ib = Ic + m (|c|^2 1 - c c^T) (parallel axes), as assignments."""
    h = prog.vec([m * x for x in c])
    Ib = [[None] * 3 for _ in range(3)]
    for r in range(3):
        for k in range(r, 3):
            if r == k:
                e = Ic[r][r] + sp.Add(*[c[a] * h[a] for a in range(3) if a != r])
            else:
                e = Ic[r][k] - c[r] * h[k]
            Ib[r][k] = Ib[k][r] = prog.let(e)
    return h, Ib


def _add_point_mass(prog: Program, b: _Body, mp, cp) -> None:
    """Merge a point mass ``mp`` at ``cp`` (body frame) into body ``b``."""
    hp = [mp * x for x in cp]
    b.m = prog.let(b.m + mp)
    newh = prog.vec([b.h[a] + hp[a] for a in range(3)])
    for r in range(3):
        for k in range(r, 3):
            if r == k:
                e = b.Ib[r][r] + sp.Add(*[cp[a] * hp[a] for a in range(3) if a != r])
            else:
                e = b.Ib[r][k] - cp[r] * hp[k]
            b.Ib[r][k] = b.Ib[k][r] = prog.let(e)
    b.h = newh


def _nonzero(v) -> bool:
    return any(x != 0 for x in v)


class _Tree:
    """The robot as sympy bodies with joints, its parameters as symbols or numbers.

    Velocities live at two levels: the robot's ``v`` (``spec.nv`` entries) and
    the bodies' (``nd``: every body's joint velocities, mimic joints included,
    in tree order). Without mimic joints the two are the same vector.
    """

    def __init__(self, spec: RobotSpec, prog: Program, q, value):
        bodies = spec.tree
        self.n = len(bodies)          # bodies (mimic joints included)
        self.nc = spec.nv             # velocity coordinates
        self.parent = [b.parent for b in bodies]
        self.coupled = any(b.mimic for b in bodies)
        qoff, voff = spec.q_offsets, spec.v_offsets
        self.bodies: list[_Body] = []
        self.dof_coord: list[int] = []    # per body-level velocity: the coordinate velocity it follows
        self.dof_mult: list = []          # ... times this multiplier
        for i, tb in enumerate(bodies):
            j = tb.joint
            jm = joint_model(j.type)
            axis = _const_vec(j.axis)
            R0 = _const_mat(rpy_to_matrix(j.rpy))
            p0 = _const_vec(j.xyz)
            mult = _num(tb.multiplier)
            if tb.mimic:
                qj = [prog.let(mult * q[qoff[tb.coord]] + _num(tb.offset))]
            else:
                qj = q[qoff[tb.coord]:qoff[tb.coord + 1]]
            E, p = jm.placement(prog, R0, p0, axis, qj)
            S, S_parent, dofs = [], [], []
            for k, (sw, sv, invariant) in enumerate(jm.subspace(axis)):
                S.append((sw, sv))
                S_parent.append((mv(R0, sw), mv(R0, sv)) if invariant else None)
                dofs.append(len(self.dof_coord))
                self.dof_coord.append(voff[tb.coord] + k)
                self.dof_mult.append(mult)
            lk = j.link
            parts = []
            if lk.massless:
                m, h, Ib = ZERO, [ZERO] * 3, [[ZERO] * 3 for _ in range(3)]
            else:
                nm = lk.name
                m = value(link_param(nm, "mass"))
                com = [value(link_param(nm, f"com_{a}")) for a in "xyz"]
                keys = {(0, 0): "ixx", (1, 1): "iyy", (2, 2): "izz", (0, 1): "ixy", (0, 2): "ixz", (1, 2): "iyz"}
                Ic = [[value(link_param(nm, keys[(min(r, k), max(r, k))])) for k in range(3)] for r in range(3)]
                h, Ib = _inertia_about_origin(prog, m, com, Ic)
                parts.append((m, com, Ic))
            self.bodies.append(_Body(j.name, self.parent[i], E, p, m, h, Ib, parts, S, S_parent, dofs))
        self.nd = len(self.dof_coord)
        # The parent of each body-level velocity in the tree of velocities: the previous column of its
        # body, else the last column of the nearest ancestor body (Featherstone's expanded tree).
        self.dof_parent = []
        for b in self.bodies:
            for k in range(len(b.dofs)):
                if k > 0:
                    self.dof_parent.append(b.dofs[k - 1])
                else:
                    lam = b.parent
                    self.dof_parent.append(self.bodies[lam].dofs[-1] if lam >= 0 else -1)
        # End effector and payload: a frame and a point mass on its body.
        self.ee_body = spec.ee_index
        self.ee_R = _const_mat(rpy_to_matrix(spec.end_effector.rpy))
        self.ee_p = _const_vec(spec.end_effector.xyz)
        off = [value(payload_param(f"offset_{a}")) for a in "xyz"]
        cp = [self.ee_p[a] + x for a, x in enumerate(mv(self.ee_R, off))]
        mp = value(payload_param("mass"))
        cp = prog.vec(cp)
        _add_point_mass(prog, self.bodies[self.ee_body], mp, cp)
        self.bodies[self.ee_body].parts.append((mp, cp, None))
        self.gravity = [value(gravity_param(a)) for a in "xyz"]
        # Friction per velocity coordinate: one-coordinate joints have it, the others none.
        self.friction = []
        for j in spec.joints:
            jm = joint_model(j.type)
            if jm.one_dof:
                self.friction.append([value(joint_param(j.name, k)) for k in FRICTION_KEYS])
            else:
                self.friction += [None] * jm.nv

    def ancestors(self, i: int) -> list[int]:
        """i, its parent, ... up to a root."""
        out = []
        while i >= 0:
            out.append(i)
            i = self.parent[i]
        return out

    def columns(self, i: int) -> list[tuple[int, tuple]]:
        """(body-level velocity index, (angular, linear) column) of body i's joint, body frame."""
        b = self.bodies[i]
        return list(zip(b.dofs, b.S))

    def joint_velocity(self, i: int, x) -> tuple[list, list]:
        """``S_i x_i``: body i's joint motion (angular, linear) for body-level velocities ``x``."""
        b = self.bodies[i]
        jw, jv = [ZERO] * 3, [ZERO] * 3
        for d, (sw, sv) in zip(b.dofs, b.S):
            jw = [jw[k] + sw[k] * x[d] for k in range(3)]
            jv = [jv[k] + sv[k] * x[d] for k in range(3)]
        return jw, jv

    def spread(self, prog: Program, x):
        """Coordinate values (velocities, accelerations; None: zero) -> body level: ``multiplier * x[coord]``."""
        if x is None or not self.coupled:
            return x
        return [x[c] if a == ONE else prog.let(a * x[c]) for c, a in zip(self.dof_coord, self.dof_mult)]

    def reduce(self, prog: Program, v) -> list:
        """Body-level forces (nd) -> coordinate forces: ``out[c] = sum of multiplier * v[d]`` over c's velocities."""
        if not self.coupled:
            return v
        out = [ZERO] * self.nc
        for d, x in enumerate(v):
            out[self.dof_coord[d]] = out[self.dof_coord[d]] + self.dof_mult[d] * x
        return [prog.let(x) for x in out]

    def reduce_matrix(self, prog: Program, M, symmetric: bool) -> list:
        """``A^T M A`` for the body-level matrix ``M`` (nd x nd), ``A`` mapping coordinate to body velocities."""
        if not self.coupled:
            return M
        AtM = [self.reduce(prog, [M[i][k] for i in range(self.nd)]) for k in range(self.nd)]  # AtM[k][c]
        out = [[None] * self.nc for _ in range(self.nc)]
        for c in range(self.nc):
            for d in range(c if symmetric else 0, self.nc):  # (A^T M A)[c][d], the upper triangle if symmetric
                out[c][d] = prog.let(sp.Add(*[a * AtM[k][c] for k, a in enumerate(self.dof_mult)
                                              if self.dof_coord[k] == d]))
                if symmetric:
                    out[d][c] = out[c][d]
        return out

    def reduce_columns(self, prog: Program, cols) -> list:
        """Body-level Jacobian columns (nd of 3-vectors) -> coordinate-level ones (``J A``)."""
        if not self.coupled:
            return cols
        per = [self.reduce(prog, [cols[i][r] for i in range(self.nd)]) for r in range(3)]
        return [[per[r][c] for r in range(3)] for c in range(self.nc)]


def _apply_inertia(m, h, Ib, w, a) -> tuple[list, list]:
    """(Ib w + h x a, m a - h x w): a spatial inertia applied to a motion vector."""
    hxa, hxw = cross(h, a), cross(h, w)
    Iw = mv(Ib, w)
    return [Iw[k] + hxa[k] for k in range(3)], [m * a[k] - hxw[k] for k in range(3)]


def _apply_part(prog: Program, m, c, Ic, w, a) -> tuple[list, list]:
    """A body given as (mass, centre of mass, inertia about it; None: a point mass) applied to (w, a).

    ``f = m (a - c x w)`` and ``n = Ic w + c x f``: the same force as
    ``(Ib w + h x a, m a - h x w)`` without converting the inertia to the origin.
    """
    cxw = cross(c, w)
    # The difference gets its own symbol: a numeric m (baked mode) would otherwise be
    # distributed over the sum by sympy, one multiplication per term.
    d = prog.vec([a[k] - cxw[k] for k in range(3)])
    f = prog.vec([m * d[k] for k in range(3)])
    cxf = cross(c, f)
    if Ic is None:
        return prog.vec(cxf), f
    Iw = mv(Ic, w)
    return prog.vec([Iw[k] + cxf[k] for k in range(3)]), f


def _rnea(prog: Program, tree: _Tree, qd, qdd, gravity: bool) -> list:
    """Recursive Newton-Euler in body frames; ``qd``/``qdd`` (body level, nd) None mean zero.

    Returns the joint forces at body level, a list of nd sympy expressions.
    """
    n = tree.n
    zero3 = [ZERO] * 3
    base_a = [-x for x in tree.gravity] if gravity else zero3
    W, V, AW, AV, F, N = [None] * n, [None] * n, [None] * n, [None] * n, [None] * n, [None] * n
    for i, b in enumerate(tree.bodies):
        lam = b.parent
        w0, v0 = (W[lam], V[lam]) if lam >= 0 else (zero3, zero3)
        aw0, av0 = (AW[lam], AV[lam]) if lam >= 0 else (zero3, base_a)
        # Motion transform parent -> body: rotate by E^T after moving the point to the new origin.
        w = mtv(b.E, w0)
        v = mtv(b.E, prog.vec([v0[k] + x for k, x in enumerate(cross(w0, b.p))]))
        aw = mtv(b.E, aw0)
        av = mtv(b.E, prog.vec([av0[k] + x for k, x in enumerate(cross(aw0, b.p))]))
        if qd is not None:
            jw, jv = tree.joint_velocity(i, qd)
            w = prog.vec([w[k] + jw[k] for k in range(3)])
            v = prog.vec([v[k] + jv[k] for k in range(3)])
            # The velocity product v x (S qd) = (w x jw, v x jw + w x jv).
            wxw, vxw, wxv = cross(w, jw), cross(v, jw), cross(w, jv)
            aw = [aw[k] + wxw[k] for k in range(3)]
            av = [av[k] + vxw[k] + wxv[k] for k in range(3)]
        if qdd is not None:
            aj, lj = tree.joint_velocity(i, qdd)
            aw = [aw[k] + aj[k] for k in range(3)]
            av = [av[k] + lj[k] for k in range(3)]
        aw, av = prog.vec(aw), prog.vec(av)
        W[i], V[i], AW[i], AV[i] = w, v, aw, av
        nn, ff, LL, PP = zero3, zero3, zero3, zero3
        # A body of several parts (a link and the payload) is applied as one inertia (m, h, Ib) where
        # its joint has several columns: 17 operations fewer on solo12's rnea (inputs mode). The same
        # holds for one-column bodies (17 fewer on the built-in robot's rnea), but there it would change
        # the built-in robot's generated/ and README tables, kept byte-identical through the joint-model
        # rewrite; make it the rule for every body when generated/ is next regenerated.
        merged = len(b.S) > 1 and len(b.parts) > 1
        if merged:
            nn, ff = _apply_inertia(b.m, b.h, b.Ib, aw, av)
            if qd is not None:
                LL, PP = _apply_inertia(b.m, b.h, b.Ib, w, v)
        for m, c, Ic in () if merged else b.parts:
            pn, pf = _apply_part(prog, m, c, Ic, aw, av)
            nn = [nn[k] + pn[k] for k in range(3)]
            ff = [ff[k] + pf[k] for k in range(3)]
            if qd is not None:
                L, P = _apply_part(prog, m, c, Ic, w, v)
                LL = [LL[k] + L[k] for k in range(3)]
                PP = [PP[k] + P[k] for k in range(3)]
        if qd is not None and b.parts:
            # v x* (I v) once for the summed momenta of the parts.
            LL, PP = prog.vec(LL), prog.vec(PP)
            wxL, vxP, wxP = cross(w, LL), cross(v, PP), cross(w, PP)
            nn = [nn[k] + wxL[k] + vxP[k] for k in range(3)]
            ff = [ff[k] + wxP[k] for k in range(3)]
        N[i], F[i] = prog.vec(nn), prog.vec(ff)
    tau = [ZERO] * tree.nd
    for i in reversed(range(n)):
        b = tree.bodies[i]
        for d, S in tree.columns(i):
            tau[d] = prog.let(_sdot(S, (N[i], F[i])))
        lam = b.parent
        if lam >= 0:
            Ef = prog.vec(mv(b.E, F[i]))  # a symbol each: a numeric p would distribute over the sums
            En = mv(b.E, N[i])
            pxf = cross(b.p, Ef)
            F[lam] = prog.vec([F[lam][k] + Ef[k] for k in range(3)])
            N[lam] = prog.vec([N[lam][k] + En[k] + pxf[k] for k in range(3)])
    return tau


@dataclass
class _World:
    """World placements and joint motion subspaces (Plücker coordinates at the world origin)."""

    R: list       # (n,) of (3, 3) body rotations
    p: list       # (n,) of (3,) body origins, m
    S: list       # (nd,) of ((3,), (3,)) motion subspace columns (angular, linear), by body-level velocity


def _world(prog: Program, tree: _Tree, base_frame: bool = False) -> _World:
    """Placements and motion subspaces, in world coordinates or (``base_frame``) in the base body's.

    ``base_frame`` needs a single root, body 0 (see :func:`_single_root`): its own frame is then the
    coordinate frame, so the base's rotation, inertia and columns cost nothing and every other body's
    placement one level less. Spatial algebra is covariant, so every joint-space result is the same;
    only the gravity vector must be expressed in that frame (``R_base^T g``).
    """
    R, p, S = [None] * tree.n, [None] * tree.n, [None] * tree.nd
    if base_frame and not _single_root(tree):
        raise ValueError("base_frame needs a tree with a single root, body 0")
    for i, b in enumerate(tree.bodies):
        lam = b.parent
        if base_frame and i == 0:
            R[i], p[i] = [[ONE if r == k else ZERO for k in range(3)] for r in range(3)], [ZERO] * 3
            for d, (sw, sv) in zip(b.dofs, b.S):
                S[d] = (prog.vec(sw), prog.vec(sv))
            continue
        if lam < 0:
            R[i], p[i] = b.E, b.p
        else:
            R[i] = prog.mat(mm(R[lam], b.E))
            p[i] = prog.vec([p[lam][k] + x for k, x in enumerate(mv(R[lam], b.p))])
        for d, (sw, sv), sp0 in zip(b.dofs, b.S, b.S_parent):
            if sp0 is not None:
                # Kept by the joint's own motion: R_i s = R_parent R0 s.
                a = prog.vec(sp0[0] if lam < 0 else mv(R[lam], sp0[0]))
                ls = sp0[1] if lam < 0 else mv(R[lam], sp0[1])
            else:
                a = prog.vec(mv(R[i], sw))
                ls = mv(R[i], sv)
            # The linear part is the velocity of the body point at the world origin: p x a + R s_lin.
            if _nonzero(a):
                pxa = cross(p[i], a)
                S[d] = (a, prog.vec([pxa[k] + ls[k] for k in range(3)]))
            else:
                S[d] = (a, prog.vec(ls))
    return _World(R, p, S)


def _single_root(tree: _Tree) -> bool:
    """Whether body 0 is the only body on the world (the frame :func:`_world` can use as coordinates)."""
    return tree.n > 0 and tree.bodies[0].parent < 0 and all(b.parent >= 0 for b in tree.bodies[1:])


def _base_gravity(tree: _Tree, base_frame: bool) -> list:
    """Gravity (3,), m/s^2, in the coordinates of :func:`_world` with the same ``base_frame``."""
    return mtv(tree.bodies[0].E, tree.gravity) if base_frame else list(tree.gravity)


def _world_joint_velocity(world: _World, b: _Body, qd) -> tuple[list, list]:
    """``S_i qd_i`` of body ``b``'s joint in world Plücker coordinates (angular, linear), for body-level ``qd``."""
    jw, jv = [ZERO] * 3, [ZERO] * 3
    for d in b.dofs:
        a, l = world.S[d]
        jw = [jw[k] + a[k] * qd[d] for k in range(3)]
        jv = [jv[k] + l[k] * qd[d] for k in range(3)]
    return jw, jv


def _world_inertia(prog: Program, I, R, p) -> tuple:
    """A spatial inertia ``I = (m, h, Ib)`` carried by the placement (R, p): (m, h, Ib) about the new origin.

    With ``u = R h`` and ``w = u + m p`` (the new ``h``), the parallel-axis
    shift of ``R Ib R^T`` is ``-m [p]^2 - [p][u] - [u][p] = (p . (w + u)) 1 - w p^T - p u^T``.
    """
    m, h, Ib0 = I
    u = prog.vec(mv(R, h))
    w = prog.vec([u[k] + m * p[k] for k in range(3)])
    A = prog.mat(mm(R, Ib0))
    d = prog.let(dot(p, [w[k] + u[k] for k in range(3)]))
    Ib = [[None] * 3 for _ in range(3)]
    for r in range(3):
        for k in range(r, 3):
            e = sp.Add(*[A[r][a] * R[k][a] for a in range(3)]) - w[r] * p[k] - p[r] * u[k]
            if r == k:
                e = e + d
            Ib[r][k] = Ib[k][r] = prog.let(e)
    return m, w, Ib


def _world_body_inertia(prog: Program, b: _Body, R, p) -> tuple:
    """A body's spatial inertia (m, h, Ib) about the world origin, from its parts as given.

    Each part (m, c, I_c) moves as a centre of mass ``c' = R c + p`` and an
    inertia ``R I_c R^T`` about it, then shifts to the origin (parallel axes),
    which is cheaper than carrying ``(m, m c, I about the body origin)``:
    that form costs its own conversion first.
    """
    total = None
    for m, c, Ic in b.parts:
        cw = prog.vec([p[k] + x for k, x in enumerate(mv(R, c))])
        zero = [[ZERO] * 3 for _ in range(3)]
        Iw = zero if Ic is None else _conj(prog, R, Ic, True)
        h, Ib = _inertia_about_origin(prog, m, cw, Iw)
        total = (m, h, Ib) if total is None else _add_inertia(prog, total, (m, h, Ib))
    if total is None:
        return ZERO, [ZERO] * 3, [[ZERO] * 3 for _ in range(3)]
    return total


def _add_inertia(prog: Program, X, Y) -> tuple:
    m = prog.let(X[0] + Y[0])
    h = prog.vec([X[1][k] + Y[1][k] for k in range(3)])
    Ib = [[None] * 3 for _ in range(3)]
    for r in range(3):
        for k in range(r, 3):
            Ib[r][k] = Ib[k][r] = prog.let(X[2][r][k] + Y[2][r][k])
    return m, h, Ib


def _sdot(S, f):
    """Motion . force for spatial vectors given as (angular, linear) pairs."""
    return dot(S[0], f[0]) + dot(S[1], f[1])


def _composites(prog: Program, tree: _Tree, world: _World) -> tuple[list, list]:
    """The bodies' spatial inertias in the world frame, and the composites of their subtrees."""
    bodyI = [_world_body_inertia(prog, b, world.R[i], world.p[i]) for i, b in enumerate(tree.bodies)]
    Ic = list(bodyI)
    for i in reversed(range(tree.n)):
        lam = tree.parent[i]
        if lam >= 0:
            Ic[lam] = _add_inertia(prog, Ic[lam], Ic[i])
    return bodyI, Ic


def _world_forces(prog: Program, tree: _Tree, world: _World, Ic) -> list:
    """The forces ``Ic_j S_j`` of the world-frame composites, per body-level velocity (for the Coriolis recursion)."""
    out = [None] * tree.nd
    for j, b in enumerate(tree.bodies):
        m, h, Ib = Ic[j]
        for d in b.dofs:
            F = _apply_inertia(m, h, Ib, *world.S[d])
            out[d] = (prog.vec(F[0]), prog.vec(F[1]))
    return out


#: Up to this many motion columns, the CRBA reaches a root through projections of its columns (11
#: operations each per column of M) rather than by carrying the force there (about 42, then free picks
#: of its components for unit columns).
_PROJECTED_ROOT_COLUMNS = 3


def _crba(prog: Program, tree: _Tree) -> list:
    """Mass matrix by composite rigid bodies in body frames (body level, nd x nd).

    Composites are carried to the parent frame by the rigid-body transform
    of an inertia; each column's force ``Ic_j S_j`` (a column of ``Ic_j``
    for an axis-aligned joint) climbs the ancestors by force transforms, and
    ``M_ij = S_i . F`` picks one of its components. Body frames keep the
    sparsity of axis-aligned joints and fixed frames, which world axes lose.
    """
    n = tree.n
    Ic = [(b.m, b.h, b.Ib) for b in tree.bodies]
    for i in reversed(range(n)):
        lam = tree.parent[i]
        if lam >= 0:
            b = tree.bodies[i]
            Ic[lam] = _add_inertia(prog, Ic[lam], _world_inertia(prog, Ic[i], b.E, b.p))
    projections: dict[tuple[int, int], tuple[list, list]] = {}

    def proj(i: int, k: int) -> tuple[list, list]:
        """(s_n, s_f) with S_parent[k] . X*_i F = s_n . F_n + s_f . F_f for a force F in body i's frame.

        ``X*_i F = (E F_n + p x E F_f, E F_f)``, so ``s_n = E^T z_n`` and
        ``s_f = E^T (z_n x p + z_f)`` for the parent's motion column ``(z_n, z_f)``.
        """
        if (i, k) not in projections:
            bi, bp = tree.bodies[i], tree.bodies[tree.parent[i]]
            zn, zf = bp.S[k]
            u = prog.vec([x + zf[a] for a, x in enumerate(cross(zn, bi.p))])
            projections[(i, k)] = (prog.vec(mtv(bi.E, zn)), prog.vec(mtv(bi.E, u)))
        return projections[(i, k)]

    M = [[ZERO] * tree.nd for _ in range(tree.nd)]
    for j in range(n):
        b = tree.bodies[j]
        m, h, Ib = Ic[j]
        for dj, S in tree.columns(j):
            Fn, Ff = _apply_inertia(m, h, Ib, *S)
            Fn, Ff = prog.vec(Fn), prog.vec(Ff)
            for dk, Sk in tree.columns(j):
                if dk <= dj:
                    M[dk][dj] = M[dj][dk] = prog.let(_sdot(Sk, (Fn, Ff)))
            i = j
            while tree.parent[i] >= 0:
                bi = tree.bodies[i]
                if tree.parent[tree.parent[i]] < 0 and len(tree.bodies[bi.parent].dofs) <= _PROJECTED_ROOT_COLUMNS:
                    # The last step, into a root: the root's joint seen from body i instead of the force
                    # carried over (11 operations per column instead of about 47). A root of many columns
                    # (a free-flyer's 6 unit columns) is cheaper reached by the force carried over.
                    for k, dp in enumerate(tree.bodies[bi.parent].dofs):
                        sn, sf = proj(i, k)
                        M[dp][dj] = M[dj][dp] = prog.let(dot(sn, Fn) + dot(sf, Ff))
                    break
                Ef = prog.vec(mv(bi.E, Ff))  # a symbol each: a numeric p would distribute over the sums
                En = mv(bi.E, Fn)
                pxf = cross(bi.p, Ef)
                Ff = prog.vec(Ef)
                Fn = prog.vec([En[k] + pxf[k] for k in range(3)])
                i = tree.parent[i]
                for dp, Sp in tree.columns(i):
                    M[dp][dj] = M[dj][dp] = prog.let(_sdot(Sp, (Fn, Ff)))
    return M


def _body_coriolis(prog: Program, Iw, w, v) -> tuple[list, list]:
    """The two nonzero blocks of B(I, v) = 1/2 ((v x*) I - I (v x) + (I v) xbar*) for one body.

    With ``I = [[Ib, [h]], [-[h], m]]``, ``v x = [[W, 0], [V, W]]`` and
    ``(n, f) xbar* = [[-[n], -[f]], [-[f], 0]]`` (so that ``(f xbar*) u = u x* f``),
    and ``(L, P) = I v``, ``P = m v + w x h``::

        (v x*) I - I (v x) = [[W Ib - Ib W - V H - H V, [w x h] + m V],
                              [-[w x h] - m V,           0          ]]

    and ``[P] = m V + [w x h]``, so ``B = [[B_ww, 0], [-[P], 0]]`` with
    ``B_ww = 1/2 (X + X^T - Y - Y^T - [L])``, ``X = W Ib``, ``Y = V [h]``.

    Returns ``(B_ww as a 3 x 3 nested list, P)``.
    """
    m, h, Ib = Iw
    L, P = _apply_inertia(m, h, Ib, w, v)
    L, P = prog.vec(L), prog.vec(P)
    X = skew_mul(w, Ib)
    H = [[ZERO, -h[2], h[1]], [h[2], ZERO, -h[0]], [-h[1], h[0], ZERO]]
    Y = skew_mul(v, H)
    Lx = [[ZERO, -L[2], L[1]], [L[2], ZERO, -L[0]], [-L[1], L[0], ZERO]]
    half = sp.Rational(1, 2)
    # half times a let sum: sympy would distribute the number over the five terms.
    B = [[prog.let(half * prog.let(X[r][k] + X[k][r] - Y[r][k] - Y[k][r] - Lx[r][k])) for k in range(3)]
         for r in range(3)]
    return B, P


def _add_coriolis(prog: Program, X, Y) -> tuple:
    """The sum of two operators of :func:`_body_coriolis`, ``(B_ww, P)`` each (a composite's)."""
    (Bx, Px), (By, Py) = X, Y
    return ([[prog.let(Bx[r][k] + By[r][k]) for k in range(3)] for r in range(3)],
            prog.vec([Px[k] + Py[k] for k in range(3)]))


def _coriolis(prog: Program, tree: _Tree, world: _World, bodyI, Ic, Fs, qd) -> list:
    """Christoffel-consistent Coriolis matrix, O(n^2) (Echeandia & Wensing 2021, Algorithm 1), body level."""
    n = tree.n
    vw, vv = [None] * n, [None] * n
    Sd = [None] * tree.nd
    Bc = [None] * n
    for i, b in enumerate(tree.bodies):
        lam = b.parent
        w0, v0 = (vw[lam], vv[lam]) if lam >= 0 else ([ZERO] * 3, [ZERO] * 3)
        wj, vj = _world_joint_velocity(world, b, qd)
        vw[i] = prog.vec([w0[k] + wj[k] for k in range(3)])
        vv[i] = prog.vec([v0[k] + vj[k] for k in range(3)])
        for d in b.dofs:
            # Sdot = v x S: the columns are fixed in the body.
            a, l = world.S[d]
            wa, wl, va = cross(vw[i], a), cross(vw[i], l), cross(vv[i], a)
            Sd[d] = (prog.vec(wa), prog.vec([wl[k] + va[k] for k in range(3)]))
        Bc[i] = _body_coriolis(prog, bodyI[i], vw[i], vv[i])
    for i in reversed(range(n)):
        lam = tree.parent[i]
        if lam >= 0:
            Bc[lam] = _add_coriolis(prog, Bc[lam], Bc[i])
    C = [[ZERO] * tree.nd for _ in range(tree.nd)]
    for j, b in enumerate(tree.bodies):
        m, h, Ib = Ic[j]
        Baa, P = Bc[j]
        for dj in b.dofs:
            a, l = world.S[dj]
            IS = _apply_inertia(m, h, Ib, *Sd[dj])
            Ba, Pa = mv(Baa, a), cross(P, a)
            f1 = (prog.vec([IS[0][k] + Ba[k] for k in range(3)]), prog.vec([IS[1][k] - Pa[k] for k in range(3)]))
            f2 = Fs[dj]
            Bta, Pl = mtv(Baa, a), cross(P, l)
            f3 = prog.vec([Bta[k] + Pl[k] for k in range(3)])
            for dk in b.dofs:
                C[dk][dj] = prog.let(_sdot(world.S[dk], f1))
            for i in tree.ancestors(j)[1:]:
                for di in tree.bodies[i].dofs:
                    C[di][dj] = prog.let(_sdot(world.S[di], f1))
                    C[dj][di] = prog.let(_sdot(Sd[di], f2) + dot(world.S[di][0], f3))
    return C


def _sym3(prog: Program, M) -> list:
    """Let the upper triangle of a symmetric 3 x 3 and mirror it."""
    out = [[None] * 3 for _ in range(3)]
    for r in range(3):
        for k in range(r, 3):
            out[r][k] = out[k][r] = prog.let(M[r][k])
    return out


def _transpose(M) -> list:
    return [[M[k][r] for k in range(3)] for r in range(3)]


def _conj(prog: Program, E, M, symmetric: bool) -> list:
    """E M E^T as assignments (M symmetric: only the upper triangle is computed)."""
    EM = prog.mat(mm(E, M))
    out = [[None] * 3 for _ in range(3)]
    for r in range(3):
        for k in range(r if symmetric else 0, 3):
            e = prog.let(EM[r][0] * E[k][0] + EM[r][1] * E[k][1] + EM[r][2] * E[k][2])
            out[r][k] = e
            if symmetric:
                out[k][r] = e
    return out


def _articulated_to_parent(prog: Program, b: _Body, A, B, Cm) -> tuple:
    """X^T I X for a symmetric spatial operator I = [[A, B], [B^T, Cm]] of a body, into its parent's frame.

    Rotation first (each block conjugated by E), then the shift to the
    parent origin p, with T = [[1, [p]], [0, 1]] the force shift::

        C' = Cm',  B' = B' + [p] Cm',  A' = A' + Z + Z^T - [p] Cm' [p],  Z = [p] B'^T
    """
    Ar, Br, Cr = _conj(prog, b.E, A, True), _conj(prog, b.E, B, False), _conj(prog, b.E, Cm, True)
    p = b.p
    pC = prog.mat(skew_mul(p, Cr))                 # [p] C'
    Bn = prog.mat([[Br[r][k] + pC[r][k] for k in range(3)] for r in range(3)])
    Z = skew_mul(p, _transpose(Br))                # [p] B'^T
    pCp = skew_mul(p, _transpose(pC))              # [p] ([p] C')^T = -[p] C' [p]... see below
    # ([p] C')^T = C'^T [p]^T = -C' [p], so [p] ([p] C')^T = -[p] C' [p].
    An = _sym3(prog, [[Ar[r][k] + Z[r][k] + Z[k][r] + pCp[r][k] for k in range(3)] for r in range(3)])
    return An, Bn, Cr


def _small_inverse(prog: Program, D) -> list:
    """The inverse of a small symmetric positive definite matrix (a joint's ``S^T IA S``), nested lists.

    One velocity: ``1/D`` unassigned, so that ``x / D`` stays one division where it is used.
    Several: ``L D L^T`` without pivoting (positive definite), then ``L^-T D^-1 L^-1`` column by column.
    """
    k = len(D)
    if k == 1:
        return [[1 / D[0][0]]]
    L = [[ZERO] * k for _ in range(k)]
    d = [None] * k
    for j in range(k):
        d[j] = prog.let(D[j][j] - sp.Add(*[L[j][a] * L[j][a] * d[a] for a in range(j)]))
        for i in range(j + 1, k):
            L[i][j] = prog.let((D[i][j] - sp.Add(*[L[i][a] * L[j][a] * d[a] for a in range(j)])) / d[j])
    dinv = [prog.let(1 / x) for x in d]
    inv = [[None] * k for _ in range(k)]
    for c in range(k):
        y = [ZERO] * k
        for i in range(k):  # L y = e_c
            y[i] = prog.let((ONE if i == c else ZERO) - sp.Add(*[L[i][a] * y[a] for a in range(i)]))
        x = [ZERO] * k
        for i in reversed(range(k)):  # D L^T x = y
            x[i] = prog.let(y[i] * dinv[i] - sp.Add(*[L[a][i] * x[a] for a in range(i + 1, k)]))
        for i in range(k):
            inv[i][c] = x[i]
    return inv


def _articulated_less(prog: Program, IA, U, Dinv) -> tuple:
    """``(U D^-1, IA - U D^-1 U^T)`` block by block, for IA = [[A, B], [B^T, Cm]] and U a list of (U_n, U_f) columns."""
    A, B, Cm = IA
    k = len(U)
    Ud = []
    for c in range(k):
        Ud.append((prog.vec([sp.Add(*[U[a][0][r] * Dinv[a][c] for a in range(k)]) for r in range(3)]),
                   prog.vec([sp.Add(*[U[a][1][r] * Dinv[a][c] for a in range(k)]) for r in range(3)])))

    def less(X, s, t):
        return [[X[r][q] - sp.Add(*[U[c][s][r] * Ud[c][t][q] for c in range(k)]) for q in range(3)] for r in range(3)]

    return Ud, (_sym3(prog, less(A, 0, 0)), prog.mat(less(B, 0, 1)), _sym3(prog, less(Cm, 1, 1)))


def _apply6(IA, n, f) -> tuple[list, list]:
    """A symmetric spatial operator [[A, B], [B^T, Cm]] applied to the motion (n, f)."""
    A, B, Cm = IA
    return ([x + y for x, y in zip(mv(A, n), mv(B, f))], [x + y for x, y in zip(mtv(B, n), mv(Cm, f))])


def _add_articulated(prog: Program, X, Y) -> tuple:
    return (_sym3(prog, [[X[0][r][k] + Y[0][r][k] for k in range(3)] for r in range(3)]),
            prog.mat([[X[1][r][k] + Y[1][r][k] for k in range(3)] for r in range(3)]),
            _sym3(prog, [[X[2][r][k] + Y[2][r][k] for k in range(3)] for r in range(3)]))


def _aba_joint(prog: Program, IA, PA, S, tau) -> tuple:
    """A joint's part of the articulated-body backward pass.

    ``U = IA S`` (one (n, f) pair per column), ``D = S^T U``, ``u = tau - S^T pA``
    and ``D^-1``, for the columns ``S`` (in the frame of IA).
    """
    U = []
    for sw, sv in S:
        Un, Uf = _apply6(IA, sw, sv)
        U.append((prog.vec(Un), prog.vec(Uf)))
    k = len(S)
    D = [[None] * k for _ in range(k)]
    for a in range(k):
        for c in range(a, k):
            D[a][c] = D[c][a] = prog.let(_sdot(S[a], U[c]))
    u = [prog.let(t - _sdot(s, PA)) for t, s in zip(tau, S)]
    return U, D, u, _small_inverse(prog, D)


def _aba_accel(prog: Program, U, Dinv, u, aw, av) -> list:
    """``qdd = D^-1 (u - U^T a)`` for a joint, given the body's acceleration before the joint's own."""
    e = [u[a] - dot(U[a][0], aw) - dot(U[a][1], av) for a in range(len(u))]
    if len(e) == 1:
        return [prog.let(e[0] * Dinv[0][0])]
    e = [prog.let(x) for x in e]
    return [prog.let(sp.Add(*[Dinv[r][c] * e[c] for c in range(len(e))])) for r in range(len(e))]


def _aba(prog: Program, tree: _Tree, qd, tau) -> list:
    """Forward dynamics by the articulated-body algorithm (Featherstone), in body frames."""
    n = tree.n
    zero3 = [ZERO] * 3
    W, V, CW, CV = [None] * n, [None] * n, [None] * n, [None] * n
    IA, PA = [None] * n, [None] * n
    for i, b in enumerate(tree.bodies):
        lam = b.parent
        w0, v0 = (W[lam], V[lam]) if lam >= 0 else (zero3, zero3)
        w = mtv(b.E, w0)
        v = mtv(b.E, prog.vec([v0[k] + x for k, x in enumerate(cross(w0, b.p))]))
        jw, jv = tree.joint_velocity(i, qd)
        w = prog.vec([w[k] + jw[k] for k in range(3)])
        v = prog.vec([v[k] + jv[k] for k in range(3)])
        # c = v x (S qd) = (w x jw, v x jw + w x jv)
        vxw, wxv = cross(v, jw), cross(w, jv)
        CW[i], CV[i] = prog.vec(cross(w, jw)), prog.vec([vxw[k] + wxv[k] for k in range(3)])
        W[i], V[i] = w, v
        L, P = _apply_inertia(b.m, b.h, b.Ib, w, v)
        L, P = prog.vec(L), prog.vec(P)
        wxL, vxP, wxP = cross(w, L), cross(v, P), cross(w, P)
        PA[i] = (prog.vec([wxL[k] + vxP[k] for k in range(3)]), prog.vec(wxP))
        H = [[ZERO, -b.h[2], b.h[1]], [b.h[2], ZERO, -b.h[0]], [-b.h[1], b.h[0], ZERO]]
        IA[i] = (b.Ib, H, [[b.m if r == k else ZERO for k in range(3)] for r in range(3)])
    U, Dinv, u = [None] * n, [None] * n, [None] * n
    for i in reversed(range(n)):
        b = tree.bodies[i]
        U[i], _, u[i], Dinv[i] = _aba_joint(prog, IA[i], PA[i], b.S, [tau[d] for d in b.dofs])
        lam = b.parent
        if lam < 0:
            continue
        Ud, Ia = _articulated_less(prog, IA[i], U[i], Dinv[i])
        # pa = pA + Ia c + U D^-1 u
        pn, pf = PA[i]
        Iac_n, Iac_f = _apply6(Ia, CW[i], CV[i])
        pa_n = prog.vec([pn[k] + Iac_n[k] + sp.Add(*[Ud[a][0][k] * u[i][a] for a in range(len(Ud))]) for k in range(3)])
        pa_f = prog.vec([pf[k] + Iac_f[k] + sp.Add(*[Ud[a][1][k] * u[i][a] for a in range(len(Ud))]) for k in range(3)])
        IA[lam] = _add_articulated(prog, IA[lam], _articulated_to_parent(prog, b, *Ia))
        Ef, En = prog.vec(mv(b.E, pa_f)), mv(b.E, pa_n)
        pxf = cross(b.p, Ef)
        qn, qf = PA[lam]
        PA[lam] = (prog.vec([qn[k] + En[k] + pxf[k] for k in range(3)]), prog.vec([qf[k] + Ef[k] for k in range(3)]))
    qdd = [None] * tree.nd
    AW, AV = [None] * n, [None] * n
    base_a = [-x for x in tree.gravity]
    for i, b in enumerate(tree.bodies):
        lam = b.parent
        aw0, av0 = (AW[lam], AV[lam]) if lam >= 0 else (zero3, base_a)
        aw = mtv(b.E, aw0)
        av = mtv(b.E, prog.vec([av0[k] + x for k, x in enumerate(cross(aw0, b.p))]))
        aw = prog.vec([aw[k] + CW[i][k] for k in range(3)])
        av = prog.vec([av[k] + CV[i][k] for k in range(3)])
        for d, x in zip(b.dofs, _aba_accel(prog, U[i], Dinv[i], u[i], aw, av)):
            qdd[d] = x
        aj, lj = tree.joint_velocity(i, qdd)
        AW[i], AV[i] = prog.vec([aw[k] + aj[k] for k in range(3)]), prog.vec([av[k] + lj[k] for k in range(3)])
    return qdd


def _aba_world(prog: Program, tree: _Tree, world: _World, bodyI, qd, tau) -> list:
    """Forward dynamics by the articulated-body algorithm with every quantity in the world frame.

    Pinocchio's ``Convention::WORLD``: articulated inertias are summed in
    world axes (no transform from child to parent), at the price of full
    6 x 6 products with the world motion subspaces ``S_i``. The velocity
    product of a joint is ``c_i = v_i x (S_i qd_i)``, and the base
    accelerates by ``-g``. ``bodyI`` are the bodies' world inertias
    (:func:`_composites`).
    """
    n = tree.n
    zero3 = [ZERO] * 3
    W, V, Cw, Cv, IA, PA = [None] * n, [None] * n, [None] * n, [None] * n, [None] * n, [None] * n
    for i, b in enumerate(tree.bodies):
        lam = b.parent
        w0, v0 = (W[lam], V[lam]) if lam >= 0 else (zero3, zero3)
        sa, sl = _world_joint_velocity(world, b, qd)
        W[i] = prog.vec([w0[k] + sa[k] for k in range(3)])
        V[i] = prog.vec([v0[k] + sl[k] for k in range(3)])
        wl, va = cross(W[i], sl), cross(V[i], sa)
        Cw[i], Cv[i] = prog.vec(cross(W[i], sa)), prog.vec([wl[k] + va[k] for k in range(3)])
        m, h, Ib = bodyI[i]
        L, P = _apply_inertia(m, h, Ib, W[i], V[i])
        L, P = prog.vec(L), prog.vec(P)
        wL, vP, wP = cross(W[i], L), cross(V[i], P), cross(W[i], P)
        PA[i] = (prog.vec([wL[k] + vP[k] for k in range(3)]), prog.vec(wP))
        H = [[ZERO, -h[2], h[1]], [h[2], ZERO, -h[0]], [-h[1], h[0], ZERO]]
        IA[i] = (Ib, H, [[m if r == k else ZERO for k in range(3)] for r in range(3)])
    U, Dinv, u = [None] * n, [None] * n, [None] * n
    for i in reversed(range(n)):
        b = tree.bodies[i]
        pn, pf = PA[i]
        U[i], _, u[i], Dinv[i] = _aba_joint(prog, IA[i], PA[i], [world.S[d] for d in b.dofs],
                                            [tau[d] for d in b.dofs])
        lam = tree.parent[i]
        if lam < 0:
            continue
        Ud, Ia = _articulated_less(prog, IA[i], U[i], Dinv[i])
        In, If = _apply6(Ia, Cw[i], Cv[i])
        IA[lam] = _add_articulated(prog, IA[lam], Ia)
        qn, qf = PA[lam]
        PA[lam] = (prog.vec([qn[k] + pn[k] + In[k] + sp.Add(*[Ud[a][0][k] * u[i][a] for a in range(len(Ud))])
                             for k in range(3)]),
                   prog.vec([qf[k] + pf[k] + If[k] + sp.Add(*[Ud[a][1][k] * u[i][a] for a in range(len(Ud))])
                             for k in range(3)]))
    qdd = [None] * tree.nd
    AW, AV = [None] * n, [None] * n
    base_a = [-x for x in tree.gravity]
    for i, b in enumerate(tree.bodies):
        lam = b.parent
        aw0, av0 = (AW[lam], AV[lam]) if lam >= 0 else (zero3, base_a)
        aw = prog.vec([aw0[k] + Cw[i][k] for k in range(3)])
        av = prog.vec([av0[k] + Cv[i][k] for k in range(3)])
        for d, x in zip(b.dofs, _aba_accel(prog, U[i], Dinv[i], u[i], aw, av)):
            qdd[d] = x
        for d in b.dofs:
            a, l = world.S[d]
            aw = [aw[k] + a[k] * qdd[d] for k in range(3)]
            av = [av[k] + l[k] * qdd[d] for k in range(3)]
        AW[i], AV[i] = prog.vec(aw), prog.vec(av)
    return qdd


def _elimination_tree(M) -> list[int]:
    """Parents for :func:`_ltdl_solve` from the zero pattern of a symmetric ``M``.

    Eliminating the last coordinate first, the filled row ``k`` of ``L`` holds
    the ``par`` chain of ``k``: ``par[k]`` is its largest-numbered neighbour
    left after the fill of the rows eliminated before. For a tree's own ``M``
    this is the tree; mimic joints couple coordinates across branches.
    """
    n = len(M)
    nz = [{c for c in range(r) if M[r][c] != 0} for r in range(n)]
    par = [-1] * n
    for k in reversed(range(n)):
        if nz[k]:
            par[k] = max(nz[k])
            # Eliminating k couples all of its neighbours (fill-in).
            for i in nz[k]:
                nz[i] |= {j for j in nz[k] if j < i}
    return par


def _ltdl_solve(prog: Program, par: list[int], M, b) -> list:
    """Solve ``M x = b`` by ``M = L^T D L`` along the tree ``par`` (Featherstone's LTDL).

    ``L`` is unit lower triangular with ``L_ij`` nonzero only for ``j`` an
    ancestor of ``i``, so a branch adds no fill-in. Needs parents numbered
    before their children, and ``M_ij = 0`` unless one of ``i``, ``j`` is an
    ancestor of the other (see :func:`_elimination_tree`).
    """
    return _ltdl_apply(prog, par, _ltdl_factor(prog, par, M), b)


def _ltdl_factor(prog: Program, par: list[int], M) -> list:
    """``M = L^T D L`` along ``par`` (see :func:`_ltdl_solve`): D on the diagonal of the result, L below it."""
    n = len(M)
    H = [row[:] for row in M]
    for k in reversed(range(n)):
        i = par[k]
        while i >= 0:
            a = prog.let(H[k][i] / H[k][k])
            j = i
            while j >= 0:
                H[i][j] = prog.let(H[i][j] - a * H[k][j])
                j = par[j]
            H[k][i] = a
            i = par[i]
    return H


def _ltdl_apply(prog: Program, par: list[int], H, b) -> list:
    """``M^-1 b`` from the factor ``H`` of :func:`_ltdl_factor`; zero entries of ``b`` cost nothing."""
    n = len(H)
    x = list(b)
    for i in reversed(range(n)):  # L^T y = b
        j = par[i]
        while j >= 0:
            x[j] = prog.let(x[j] - H[i][j] * x[i])
            j = par[j]
    for i in range(n):  # D z = y, then L x = z
        x[i] = x[i] / H[i][i]
        j = par[i]
        while j >= 0:
            x[i] = x[i] - H[i][j] * x[j]
            j = par[j]
        x[i] = prog.let(x[i])
    return x


def _ltdl_inverse(prog: Program, par: list[int], H) -> list:
    """``M^-1`` (full, symmetric) from the factor ``H`` of :func:`_ltdl_factor`.

    ``M = L^T D L`` gives ``L Z = D^-1 L^-T`` for ``Z = M^-1``, whose right side
    is upper triangular with diagonal ``1 / D``. Row ``i`` below the diagonal
    therefore reads ``Z_ik = -sum_j L_ij Z_jk`` over the ancestors ``j`` of
    ``i``, from rows already done, and the diagonal ``Z_ii = 1 / D_i - sum_j
    L_ij Z_ij``. Each entry is formed once and mirrored: on a chain of n
    coordinates this costs about ``2 n^3 / 3`` operations, half of ``n``
    solves with unit right sides, which form both triangles.
    """
    n = len(H)
    Z = [[ZERO] * n for _ in range(n)]
    for i in range(n):
        anc = []
        j = par[i]
        while j >= 0:
            anc.append(j)
            j = par[j]
        for k in range(i):
            Z[i][k] = Z[k][i] = prog.let(-sp.Add(*(H[i][j] * Z[j][k] for j in anc)))
        Z[i][i] = prog.let(1 / H[i][i] - sp.Add(*(H[i][j] * Z[j][i] for j in anc)))
    return Z


def _frame(prog: Program, tree: _Tree, world: _World, body: int, R_off, p_off) -> tuple[list, list, list, list]:
    """A frame fixed to ``body`` (-1: the base) at (R_off, p_off).

    Returns its position (3,), rotation (3, 3), and the linear and angular
    Jacobian columns (nd of 3, body level).

    The Jacobian is Pinocchio's LOCAL_WORLD_ALIGNED one: the velocity of the
    frame origin and the angular velocity, both in world axes.
    """
    lin = [[ZERO] * 3 for _ in range(tree.nd)]
    ang = [[ZERO] * 3 for _ in range(tree.nd)]
    if body < 0:
        return list(p_off), [list(r) for r in R_off], lin, ang
    pe = prog.vec([world.p[body][k] + x for k, x in enumerate(mv(world.R[body], p_off))])
    Re = prog.mat(mm(world.R[body], R_off))
    for i in tree.ancestors(body):
        for d in tree.bodies[i].dofs:
            a, l = world.S[d]
            if _nonzero(a):
                axp = cross(a, pe)
                lin[d] = prog.vec([l[k] + axp[k] for k in range(3)])  # linear velocity of the point pe
                ang[d] = a
            else:
                lin[d] = l
    return pe, Re, lin, ang


def _ee(prog: Program, tree: _Tree, world: _World) -> tuple[list, list, list, list]:
    """End-effector frame: see :func:`_frame`."""
    return _frame(prog, tree, world, tree.ee_body, tree.ee_R, tree.ee_p)


def _energies(prog: Program, tree: _Tree, world: _World, qd) -> tuple:
    """Kinetic energy from the bodies' spatial velocities; potential from their centres of mass."""
    T, V = ZERO, ZERO
    vw = [None] * tree.n
    vv = [None] * tree.n
    for i, b in enumerate(tree.bodies):
        lam = b.parent
        w0, v0 = (vw[lam], vv[lam]) if lam >= 0 else ([ZERO] * 3, [ZERO] * 3)
        w = mtv(b.E, w0)
        v = mtv(b.E, prog.vec([v0[k] + x for k, x in enumerate(cross(w0, b.p))]))
        jw, jv = tree.joint_velocity(i, qd)
        vw[i], vv[i] = prog.vec([w[k] + jw[k] for k in range(3)]), prog.vec([v[k] + jv[k] for k in range(3)])
        L, P = _apply_inertia(b.m, b.h, b.Ib, vw[i], vv[i])
        T = T + sp.Rational(1, 2) * prog.let(dot(vw[i], L) + dot(vv[i], P))
        mc = prog.vec([b.m * world.p[i][k] + x for k, x in enumerate(mv(world.R[i], b.h))])
        V = V - dot(tree.gravity, mc)
    return prog.let(T), prog.let(V)


def _friction(tree: _Tree, qd) -> list:
    fric = []
    for i in range(tree.nc):
        if tree.friction[i] is None:
            fric.append(ZERO)
            continue
        visc, coul, stat, vs = tree.friction[i]
        fric.append(visc * qd[i] + (coul + (stat - coul) * sp.exp(-(qd[i] / vs) ** 2))
                    * sp.tanh(qd[i] / FRICTION_SMOOTHING))
    return fric


def _motion(prog: Program, tree: _Tree, qd, qdd) -> tuple[list, list, list, list]:
    """Body-frame spatial velocities and accelerations (W, V, AW, AV) of every body, the base at rest, no gravity."""
    n = tree.n
    zero3 = [ZERO] * 3
    W, V, AW, AV = [None] * n, [None] * n, [None] * n, [None] * n
    for i, b in enumerate(tree.bodies):
        lam = b.parent
        w0, v0, aw0, av0 = (W[lam], V[lam], AW[lam], AV[lam]) if lam >= 0 else (zero3,) * 4
        w = mtv(b.E, w0)
        v = mtv(b.E, prog.vec([v0[k] + x for k, x in enumerate(cross(w0, b.p))]))
        aw = mtv(b.E, aw0)
        av = mtv(b.E, prog.vec([av0[k] + x for k, x in enumerate(cross(aw0, b.p))]))
        jw, jv = tree.joint_velocity(i, qd)
        w = prog.vec([w[k] + jw[k] for k in range(3)])
        v = prog.vec([v[k] + jv[k] for k in range(3)])
        wxw, vxw, wxv = cross(w, jw), cross(v, jw), cross(w, jv)
        aj, lj = tree.joint_velocity(i, qdd)
        W[i], V[i] = w, v
        AW[i] = prog.vec([aw[k] + wxw[k] + aj[k] for k in range(3)])
        AV[i] = prog.vec([av[k] + vxw[k] + wxv[k] + lj[k] for k in range(3)])
    return W, V, AW, AV


def _frame_acceleration(prog: Program, world: _World, motion, body: int, p_off) -> list:
    """Classical acceleration of a frame origin and the angular acceleration, world axes (6,: linear first).

    Pinocchio's ``getFrameClassicalAcceleration`` in LOCAL_WORLD_ALIGNED: the spatial acceleration at
    the frame origin plus ``w x v`` (the origin's own velocity turning), rotated to world axes.
    """
    if body < 0:
        return [ZERO] * 6
    W, V, AW, AV = (x[body] for x in motion)
    v = prog.vec([V[k] + x for k, x in enumerate(cross(W, p_off))])
    a = [AV[k] + x for k, x in enumerate(cross(AW, p_off))]
    wxv = cross(W, v)
    lin = prog.vec(mv(world.R[body], [a[k] + wxv[k] for k in range(3)]))
    return lin + prog.vec(mv(world.R[body], AW))


def _centroidal(prog: Program, tree: _Tree, Ic, Fw) -> tuple[list, list, list]:
    """Centre of mass (3,), its Jacobian (nd of 3-vector columns) and the centroidal momentum matrix (nd of 6).

    With the world-frame composites: the subtree of body j moving along column d has the momentum
    ``Ic_j S_d = (n, f)`` about the world origin, so ``J_com[:, d] = f / m`` and
    ``A_g[:, d] = (f, n - c x f)`` (Pinocchio's ``ccrba``: linear rows first, about the centre of mass,
    world axes).
    """
    roots = [i for i in range(tree.n) if tree.parent[i] < 0]
    m = prog.let(sp.Add(*[Ic[i][0] for i in roots]))
    inv = prog.let(1 / m)
    h = [sp.Add(*[Ic[i][1][k] for i in roots]) for k in range(3)]
    c = prog.vec([x * inv for x in h])
    J, A = [None] * tree.nd, [None] * tree.nd
    for d in range(tree.nd):
        n_, f = Fw[d]
        J[d] = prog.vec([x * inv for x in f])
        cxf = cross(c, f)
        A[d] = list(f) + prog.vec([n_[k] - cxf[k] for k in range(3)])
    return c, J, A


def model_inputs(spec: RobotSpec, mode: ParamMode, velocity_inputs: tuple[str, ...]):
    """The input symbols of a derivation, an empty program and the robot's tree on them.

    Parameters
    ----------
    spec : RobotSpec
    mode : {"inputs", "baked"}
    velocity_inputs : tuple of str
        Prefixes of the inputs of nv entries after q (``("qd", "qdd", "tau")``).

    Returns
    -------
    (q, vectors, params, prog, tree)
        q (nq symbols), one list of nv symbols per prefix, the parameter symbols (empty when
        baked), the :class:`Program` and the ``_Tree``.
    """
    lay = layout(spec)
    # sp.Symbol, not sp.symbols: the latter parses its string (commas, spaces
    # and colons would split or expand a name).
    q = [sp.Symbol(f"q_{m}", real=True) for m in spec.q_names()]
    vecs = tuple([sp.Symbol(f"{k}_{m}", real=True) for m in spec.v_names()] for k in velocity_inputs)
    if mode == "inputs":
        params = [sp.Symbol(nm, real=True) for nm in lay.names]
        table = dict(zip(lay.names, params))
    else:
        params = []
        table = {nm: _num(v) for nm, v in zip(lay.names, lay.values)}
    # Input names all contain a letter before any digit run and none starts with "_",
    # so the intermediate names "_v<k>" cannot collide with them.
    prog = Program("_v")
    return q, vecs, params, prog, _Tree(spec, prog, q, table.__getitem__)


def derive(spec: RobotSpec, mode: ParamMode = "inputs") -> SymbolicModel:
    """Derive the symbolic dynamics of a robot by the recursive algorithms.

    Parameters
    ----------
    spec : RobotSpec
    mode : {"inputs", "baked"}
        ``inputs``: inertial parameters, payload, gravity and friction are
        symbols (see :mod:`mmgen.model.params`); ``baked``: they are numbers,
        folded (with their zeros) while deriving.

    Returns
    -------
    SymbolicModel
    """
    if mode not in PARAM_MODES:
        raise ValueError(f"parameter mode must be 'inputs' or 'baked', got {mode!r}")
    t0 = time.perf_counter()
    lay = layout(spec)
    nv = spec.nv
    q, (qd, qdd, tau_in), params, prog, tree = model_inputs(spec, mode, ("qd", "qdd", "tau"))

    # Per body: a mimic joint moves at multiplier times its leader's rate.
    qd_b, qdd_b = tree.spread(prog, qd), tree.spread(prog, qdd)
    tau = tree.reduce(prog, _rnea(prog, tree, qd_b, qdd_b, gravity=True))
    g = tree.reduce(prog, _rnea(prog, tree, None, None, gravity=True))
    Cqd = tree.reduce(prog, _rnea(prog, tree, qd_b, None, gravity=False))
    world = _world(prog, tree)
    bodyI, Ic = _composites(prog, tree, world)
    Fw = _world_forces(prog, tree, world, Ic)
    M_local = tree.reduce_matrix(prog, _crba(prog, tree), symmetric=True)
    M_world = [[ZERO] * tree.nd for _ in range(tree.nd)]
    for j in range(tree.n):
        for dj in tree.bodies[j].dofs:
            for i in tree.ancestors(j):
                for di in tree.bodies[i].dofs:
                    if i != j or di <= dj:
                        M_world[di][dj] = M_world[dj][di] = prog.let(_sdot(world.S[di], Fw[dj]))
    M_world = tree.reduce_matrix(prog, M_world, symmetric=True)
    C = tree.reduce_matrix(prog, _coriolis(prog, tree, world, bodyI, Ic, Fw, qd_b), symmetric=False)
    nle = tree.reduce(prog, _rnea(prog, tree, qd_b, None, gravity=True))
    bias = [tau_in[i] - nle[i] for i in range(nv)]
    par = _elimination_tree(M_local) if tree.coupled else tree.dof_parent
    fd_local = _ltdl_solve(prog, par, M_local, bias)
    fd_world = _ltdl_solve(prog, _elimination_tree(M_world) if tree.coupled else tree.dof_parent, M_world, bias)
    fd_candidates = {"crba-ltdl": sp.Matrix(fd_local), "crba-world-ltdl": sp.Matrix(fd_world)}
    if not tree.coupled:
        # The articulated-body recursion has no coupled coordinates (Pinocchio's aba refuses mimic joints too).
        fd_candidates["aba"] = sp.Matrix(_aba(prog, tree, qd, tau_in))
    M, qdd_fd = M_local, fd_local
    fk, Re, Jcols, Wcols = _ee(prog, tree, world)
    Jcols, Wcols = tree.reduce_columns(prog, Jcols), tree.reduce_columns(prog, Wcols)
    frames, accels = [], []
    motion = _motion(prog, tree, qd_b, qdd_b) if spec.requested_frames else None
    for name in spec.requested_frames:
        body, xyz, rpy = spec.frame_placement(name)
        fp, fR, fl, fa = _frame(prog, tree, world, body, _const_mat(rpy_to_matrix(rpy)), _const_vec(xyz))
        fl, fa = tree.reduce_columns(prog, fl), tree.reduce_columns(prog, fa)
        frames.append((name, sp.Matrix(fR), sp.Matrix(fp),
                       sp.Matrix(6, nv, lambda r, c, fl=fl, fa=fa: fl[c][r] if r < 3 else fa[c][r - 3])))
        accels.append(sp.Matrix(_frame_acceleration(prog, world, motion, body, _const_vec(xyz))))
    extras = {}
    if not spec.one_dof:
        # A floating base: the centroidal quantities that locomotion and contact planning use.
        c, Jc, Ag = _centroidal(prog, tree, Ic, Fw)
        Jc = tree.reduce_columns(prog, Jc)
        Ag_top = tree.reduce_columns(prog, [a[:3] for a in Ag])
        Ag_bottom = tree.reduce_columns(prog, [a[3:] for a in Ag])
        extras["com"] = sp.Matrix(c)
        extras["com_jacobian"] = sp.Matrix(3, nv, lambda r, k: Jc[k][r])
        extras["centroidal"] = sp.Matrix(6, nv, lambda r, k: Ag_top[k][r] if r < 3 else Ag_bottom[k][r - 3])
    T, V = _energies(prog, tree, world, qd_b)
    J = sp.Matrix(3, nv, lambda r, c: Jcols[c][r])
    J6 = sp.Matrix(6, nv, lambda r, c: Jcols[c][r] if r < 3 else Wcols[c][r - 3])
    if not tree.coupled:
        # Last, so that the program before it is that of the candidates above alone.
        fd_candidates["aba-world"] = sp.Matrix(_aba_world(prog, tree, world, bodyI, qd, tau_in))
    col = sp.Matrix
    return SymbolicModel(
        q=col(q), qd=col(qd), qdd=col(qdd), tau_in=col(tau_in), param_symbols=params,
        assignments=prog.assignments, M=sp.Matrix(M), C=sp.Matrix(C), g=col(g), Cqd=col(Cqd), tau=col(tau),
        qdd_fd=col(qdd_fd), M_candidates={"body frames": sp.Matrix(M_local), "world frame": sp.Matrix(M_world)},
        fd_candidates=fd_candidates,
        fk=col(fk), J=J, R_ee=sp.Matrix(Re), J6=J6, frames=frames, T=T, V=V, friction=col(_friction(tree, qd)),
        mode=mode, layout=lay, derive_seconds=time.perf_counter() - t0, frame_accelerations=accels, extras=extras)
