"""Analytic derivatives of inverse dynamics: ``dtau/dq``, ``dtau/dv`` and ``M``, by recursion over the tree.

The recursion of Carpentier and Mansard (2018, "Analytical derivatives of
rigid body dynamics algorithms"), written once over the joint models'
motion-subspace columns (:mod:`mmgen.symbolic.recursive`), in Plücker
coordinates of one frame fixed at the instant: the base body's own where the
tree has a single base (its placement and inertia then cost nothing; every
result is a joint-space scalar, the same in any coordinates), else the
world's. "World" below means that frame. Derivatives with respect to q are
taken along the joint models' tangent: column k is ``d tau / d delta`` at
``q (+) delta e_k`` (Pinocchio's convention, so that a free-flyer's
columns are its local linear and angular velocities).

Why it is cheap. Moving coordinate k (a column S_k of body j) turns the
subtree of j rigidly by the world twist S_k: every quantity fixed in that
subtree turns with it, and what does not is the motion entering it from
the parent λ, its velocity ``v_λ`` and acceleration ``a_λ`` (gravity
included, ``a_0 = -g``). The subtree's total force F_j therefore changes by
``S_k x* F_j`` plus its response to the entering motion seen turned the
other way, ``v_λ x S_k`` and ``a_λ x S_k``. With the composite inertia Ic
and the composite of ``dI = v x* I - I v x + (I v) xbar*`` (twice the
Coriolis operator B of :func:`mmgen.symbolic.recursive._body_coriolis`)
that response is ``dIc dVdq_k + Ic dAdq_k`` with::

    dVdq_k = v_λ x S_k,   dAdq_k = a_λ x S_k + v_λ x dVdq_k,
    dAdv_k = v_j x S_k + v_λ x S_k,

and for the velocities ``dIc S_k + Ic dAdv_k``. A row d on body r and a
column k on body c then read, with the composites of the lower of the two
(the row's body when c is at or above r, the column's otherwise, where the
turned force ``S_k x* F_c`` adds to the q part)::

    dtau_d/dq_k = S_d . (dIc dVdq_k + Ic dAdq_k [+ S_k x* F_c]),
    dtau_d/dv_k = S_d . (dIc S_k + Ic dAdv_k).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import sympy as sp

from ..model import RobotSpec
from .program import ZERO, Program, cross, dot, mtv, mv
from .recursive import (
    PARAM_MODES,
    ParamMode,
    _add_coriolis,
    _apply_inertia,
    _base_gravity,
    _body_coriolis,
    _composites,
    _elimination_tree,
    _ltdl_apply,
    _ltdl_factor,
    _ltdl_inverse,
    _sdot,
    _single_root,
    _Tree,
    _world,
    _world_joint_velocity,
    model_inputs,
)

__all__ = ["RneaDerivatives", "FdDerivatives", "derive_rnea_derivatives", "derive_fd_derivatives"]


@dataclass
class RneaDerivatives:
    """``dtau/dq``, ``dtau/dv`` and ``M`` at (q, v, a) as a straight-line program.

    Attributes
    ----------
    q, v, a : sympy.Matrix
        Input symbols, (nq, 1), (nv, 1), (nv, 1).
    param_symbols : list of sympy.Symbol
        The parameter vector (empty in ``baked`` mode).
    assignments : list of (sympy.Symbol, sympy.Expr)
    dtau_dq, dtau_dv, M : sympy.Matrix
        (nv, nv) each: N m per unit of the tangent (rad or m), N m s per rad or m, kg m^2 or kg.
    derive_seconds : float
    """

    q: sp.Matrix
    v: sp.Matrix
    a: sp.Matrix
    param_symbols: list
    assignments: list
    dtau_dq: sp.Matrix
    dtau_dv: sp.Matrix
    M: sp.Matrix
    derive_seconds: float


@dataclass
class FdDerivatives:
    """``dqdd/dq``, ``dqdd/dv`` and ``M^-1`` at (q, v, tau) as a straight-line program.

    Attributes
    ----------
    q, v, tau : sympy.Matrix
        Input symbols, (nq, 1), (nv, 1), (nv, 1).
    param_symbols : list of sympy.Symbol
    assignments : list of (sympy.Symbol, sympy.Expr)
    dqdd_dq, dqdd_dv, Minv : sympy.Matrix
        (nv, nv) each: 1/s^2 along the joints' tangent, 1/s, 1/kg (kg m^2 for angles).
    derive_seconds : float
    """

    q: sp.Matrix
    v: sp.Matrix
    tau: sp.Matrix
    param_symbols: list
    assignments: list
    dqdd_dq: sp.Matrix
    dqdd_dv: sp.Matrix
    Minv: sp.Matrix
    derive_seconds: float


def _mcross(x, y) -> tuple[list, list]:
    """Motion x motion: ``(w1 x w2, w1 x v2 + v1 x w2)``."""
    w1, v1 = x
    w2, v2 = y
    a, b, c = cross(w1, w2), cross(w1, v2), cross(v1, w2)
    return a, [b[k] + c[k] for k in range(3)]


def _fcross(x, f) -> tuple[list, list]:
    """Motion x* force: ``(w x n + v x f, w x f)``."""
    w, v = x
    n, ff = f
    a, b = cross(w, n), cross(v, ff)
    return [a[k] + b[k] for k in range(3)], cross(w, ff)


def _vec6(prog: Program, x) -> tuple[list, list]:
    return prog.vec(x[0]), prog.vec(x[1])


def _add6(x, y) -> tuple[list, list]:
    return [x[0][k] + y[0][k] for k in range(3)], [x[1][k] + y[1][k] for k in range(3)]


def _dI(Bc, x) -> tuple[list, list]:
    """The composite ``dI = 2 B`` applied to a motion: ``B = [[B_ww, 0], [-[P], 0]]``."""
    Bww, P = Bc
    w = x[0]
    Bw, Pw = mv(Bww, w), cross(w, P)
    return [2 * Bw[k] for k in range(3)], [2 * Pw[k] for k in range(3)]


def _dI_transpose(prog: Program, Bc, s) -> list:
    """The angular part of ``dI^T s`` (its linear part is zero): ``2 (B_ww^T s_w + P x s_v)``."""
    Bww, P = Bc
    w, v = s
    Bt, Pv = mtv(Bww, w), cross(P, v)
    return prog.vec([2 * (Bt[k] + Pv[k]) for k in range(3)])


def _rnea_derivatives(prog: Program, tree: _Tree, qd, qdd=None, solve=None):
    """Body-level ``(dtau/dq, dtau/dv, M)``, nd x nd nested lists, at body-level ``qd`` and ``qdd``.

    With ``solve`` instead of ``qdd`` (forward dynamics): a callable ``(M, bias) -> qdd`` given the
    body-level M and bias forces ``C qd + g`` of this same pass; the accelerations it returns (body
    level) enter the rest of the recursion, and the function returns ``(dtau/dq, dtau/dv, M, qdd)``.
    """
    n, nd = tree.n, tree.nd
    # The base's own frame as coordinates where there is one base: the results are joint-space
    # scalars, the same in any coordinates, and the base's placement and inertia then cost nothing.
    base_frame = _single_root(tree)
    world = _world(prog, tree, base_frame)
    bodyI, Ic = _composites(prog, tree, world)
    zero3 = [ZERO] * 3
    g0 = (zero3, prog.vec([-x for x in _base_gravity(tree, base_frame)]))
    V, A, F, Bc = [None] * n, [None] * n, [None] * n, [None] * n
    dJ, dVdq = [None] * nd, [None] * nd
    for i, b in enumerate(tree.bodies):
        lam = b.parent
        v0, a0 = (V[lam], A[lam]) if lam >= 0 else ((zero3, zero3), g0)
        V[i] = _vec6(prog, _add6(v0, _world_joint_velocity(world, b, qd)))
        acc = a0 if qdd is None else _add6(a0, _world_joint_velocity(world, b, qdd))
        for d in b.dofs:
            dJ[d] = _vec6(prog, _mcross(V[i], world.S[d]))
            dVdq[d] = _vec6(prog, _mcross(v0, world.S[d])) if lam >= 0 else (zero3, zero3)
            acc = _add6(acc, ([dJ[d][0][k] * qd[d] for k in range(3)], [dJ[d][1][k] * qd[d] for k in range(3)]))
        A[i] = _vec6(prog, acc)
        m, h, Ib = bodyI[i]
        hn, hf = _vec6(prog, _apply_inertia(m, h, Ib, *V[i]))
        F[i] = _vec6(prog, _add6(_apply_inertia(m, h, Ib, *A[i]), _fcross(V[i], (hn, hf))))
        Bc[i] = _body_coriolis(prog, bodyI[i], *V[i])
    for i in reversed(range(n)):
        lam = tree.parent[i]
        if lam >= 0:
            Bc[lam] = _add_coriolis(prog, Bc[lam], Bc[i])
            F[lam] = _vec6(prog, _add6(F[lam], F[i]))
    # M, and the covectors Ic_j S_d its rows are made of (the derivative rows below reuse them).
    M = [[ZERO] * nd for _ in range(nd)]
    IS = [None] * nd
    for j, b in enumerate(tree.bodies):
        m, h, Ib = Ic[j]
        for dr in b.dofs:
            IS[dr] = _vec6(prog, _apply_inertia(m, h, Ib, *world.S[dr]))
            for i in tree.ancestors(j):
                for k in tree.bodies[i].dofs:
                    if i != j or k <= dr:
                        M[dr][k] = M[k][dr] = prog.let(_sdot(world.S[k], IS[dr]))
    if solve is not None:
        # The pass above ran at qdd = 0: its forces are the bias. The accelerations the solve returns
        # add alpha_i (the sum of S qdd down to body i) to each body's acceleration, and the sums of
        # I_i alpha_i over each subtree to the composite forces.
        bias = [prog.let(_sdot(world.S[d], F[j])) for j, b in enumerate(tree.bodies) for d in b.dofs]
        qdd = solve(M, bias)
        alpha = [None] * n
        for i, b in enumerate(tree.bodies):
            lam = b.parent
            up = alpha[lam] if lam >= 0 else (zero3, zero3)
            alpha[i] = _vec6(prog, _add6(up, _world_joint_velocity(world, b, qdd)))
            A[i] = _vec6(prog, _add6(A[i], alpha[i]))
        # Composite j's force gains the sum over its subtree of I_i alpha_i, gathered bottom-up.
        G = [_apply_inertia(*bodyI[i], *alpha[i]) for i in range(n)]
        for i in reversed(range(n)):
            G[i] = _vec6(prog, G[i])
            F[i] = _vec6(prog, _add6(F[i], G[i]))
            if tree.parent[i] >= 0:
                G[tree.parent[i]] = _add6(G[tree.parent[i]], G[i])
    dAdq, dAdv = [None] * nd, [None] * nd
    for b in tree.bodies:
        lam = b.parent
        v0, a0 = (V[lam], A[lam]) if lam >= 0 else ((zero3, zero3), g0)
        for d in b.dofs:
            S = world.S[d]
            if lam >= 0:
                dAdq[d] = _vec6(prog, _add6(_mcross(a0, S), _mcross(v0, dVdq[d])))
                dAdv[d] = _vec6(prog, _add6(dJ[d], dVdq[d]))
            else:
                dAdq[d] = _vec6(prog, _mcross(a0, S))
                dAdv[d] = dJ[d]
    Dq = [[ZERO] * nd for _ in range(nd)]
    Dv = [[ZERO] * nd for _ in range(nd)]
    for j, b in enumerate(tree.bodies):
        m, h, Ib = Ic[j]
        up = [d for i in tree.ancestors(j) for d in tree.bodies[i].dofs]   # j's columns, then its ancestors'
        # Rows on body j, columns at or above it: covectors of j's composites.
        for dr in b.dofs:
            r1, r2 = _dI_transpose(prog, Bc[j], world.S[dr]), IS[dr]
            for k in up:
                Dq[dr][k] = prog.let(dot(r1, dVdq[k][0]) + _sdot(dAdq[k], r2))
                Dv[dr][k] = prog.let(dot(r1, world.S[k][0]) + _sdot(dAdv[k], r2))
        # Rows above body j, its columns: forces of j's composites, the turned force added for q.
        for dc in b.dofs:
            S = world.S[dc]
            fq = _add6(_add6(_dI(Bc[j], dVdq[dc]), _apply_inertia(m, h, Ib, *dAdq[dc])), _fcross(S, F[j]))
            fv = _add6(_dI(Bc[j], S), _apply_inertia(m, h, Ib, *dAdv[dc]))
            fq, fv = _vec6(prog, fq), _vec6(prog, fv)
            for i in tree.ancestors(j)[1:]:
                for dr in tree.bodies[i].dofs:
                    Dq[dr][dc] = prog.let(_sdot(world.S[dr], fq))
                    Dv[dr][dc] = prog.let(_sdot(world.S[dr], fv))
    return (Dq, Dv, M) if solve is None else (Dq, Dv, M, qdd)


def _inputs(spec: RobotSpec, mode: ParamMode, last: str):
    if mode not in PARAM_MODES:
        raise ValueError(f"parameter mode must be 'inputs' or 'baked', got {mode!r}")
    q, (v, x), params, prog, tree = model_inputs(spec, mode, ("qd", last))
    return q, v, x, params, prog, tree


def derive_fd_derivatives(spec: RobotSpec, mode: ParamMode = "inputs") -> FdDerivatives:
    """The analytic derivatives of forward dynamics (without friction) of a robot.

    ``qdd = fd(q, v, tau)`` solves ``rnea(q, v, qdd) = tau``, so ``dqdd/dq = -M^-1 dtau/dq``,
    ``dqdd/dv = -M^-1 dtau/dv`` (both at that qdd) and ``dqdd/dtau = M^-1`` (Pinocchio's
    ``computeABADerivatives``). One pass of :func:`derive_rnea_derivatives`' recursion serves all:
    run at qdd = 0 it gives M and the bias ``C qd + g``, qdd follows from the tree's L^T D L of M
    (a branch adds no fill-in), the pass goes on at that qdd, and the same factors serve the
    ``2 nv`` solves for the two derivative matrices and M^-1 itself (formed once per entry pair,
    :func:`mmgen.symbolic.recursive._ltdl_inverse`).

    Parameters
    ----------
    spec : RobotSpec
    mode : {"inputs", "baked"}

    Returns
    -------
    FdDerivatives
    """
    t0 = time.perf_counter()
    q, v, tau, params, prog, tree = _inputs(spec, mode, "tau")
    nv = spec.nv
    vb = tree.spread(prog, v)
    factors = {}

    def solve(Mb, bias_b):
        # M qdd = tau - (C qd + g) at coordinate level, by the tree's L^T D L (kept for the solves below).
        M = tree.reduce_matrix(prog, Mb, symmetric=True)
        bias = tree.reduce(prog, bias_b)
        par = _elimination_tree(M) if tree.coupled else tree.dof_parent
        H = factors["H"] = _ltdl_factor(prog, par, M)
        factors["par"] = par
        return tree.spread(prog, _ltdl_apply(prog, par, H, [tau[k] - bias[k] for k in range(nv)]))

    Dq, Dv, _, _ = _rnea_derivatives(prog, tree, vb, solve=solve)
    Dq, Dv = tree.reduce_matrix(prog, Dq, symmetric=False), tree.reduce_matrix(prog, Dv, symmetric=False)
    par, H = factors["par"], factors["H"]
    Minv = _ltdl_inverse(prog, par, H)
    dq = [_ltdl_apply(prog, par, H, [-Dq[r][k] for r in range(nv)]) for k in range(nv)]
    dv = [_ltdl_apply(prog, par, H, [-Dv[r][k] for r in range(nv)]) for k in range(nv)]
    col = sp.Matrix
    by_columns = lambda cols: sp.Matrix(nv, nv, lambda r, k: cols[k][r])  # noqa: E731
    return FdDerivatives(q=col(q), v=col(v), tau=col(tau), param_symbols=params, assignments=prog.assignments,
                         dqdd_dq=by_columns(dq), dqdd_dv=by_columns(dv), Minv=sp.Matrix(Minv),
                         derive_seconds=time.perf_counter() - t0)


def derive_rnea_derivatives(spec: RobotSpec, mode: ParamMode = "inputs") -> RneaDerivatives:
    """The analytic derivatives of inverse dynamics of a robot.

    Parameters
    ----------
    spec : RobotSpec
    mode : {"inputs", "baked"}
        As in :func:`mmgen.symbolic.derive`.

    Returns
    -------
    RneaDerivatives
        ``dtau/dq`` along the joint models' tangent (Pinocchio's ``computeRNEADerivatives``:
        columns per entry of v), ``dtau/dv`` and ``M``, each (nv, nv).
    """
    t0 = time.perf_counter()
    q, v, a, params, prog, tree = _inputs(spec, mode, "qdd")
    Dq, Dv, M = _rnea_derivatives(prog, tree, tree.spread(prog, v), tree.spread(prog, a))
    Dq, Dv = tree.reduce_matrix(prog, Dq, symmetric=False), tree.reduce_matrix(prog, Dv, symmetric=False)
    M = tree.reduce_matrix(prog, M, symmetric=True)
    col = sp.Matrix
    return RneaDerivatives(q=col(q), v=col(v), a=col(a), param_symbols=params, assignments=prog.assignments,
                           dtau_dq=sp.Matrix(Dq), dtau_dv=sp.Matrix(Dv), M=sp.Matrix(M),
                           derive_seconds=time.perf_counter() - t0)
