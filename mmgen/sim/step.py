"""Discrete-time steps for MPC: ``x_next = step(x, tau, dt)`` and its Jacobians (A, B), as registry functions.

The functions of :data:`mmgen.functions.dynamics.STEP_FUNCTIONS`, for any
joint types: ``x`` is (q, qd) with nq + nv entries, the joint forces are held
over the step, no friction (the ``fd`` of the registry).

* ``step_rk4``: one classical RK4 step on the joint models' manifold
  (:func:`mmgen.sim.manifold.rk4_manifold_step`, the plant's integrator: for
  ``dt`` equal to a plant period with one substep it is the plant's step).
* ``step_euler``: semi-implicit (symplectic) Euler,
  ``qd+ = qd + dt fd(q, qd, tau)``, ``q+ = q (+) dt qd+``.
* ``step_*_jacobians``: A = d x_next / d x (2 nv x 2 nv) and
  B = d x_next / d tau (2 nv x nv). Configurations are differentiated along
  the joints' tangent (Pinocchio's convention, as ``fd_derivatives``): the
  q columns are along ``q (+) delta``, the q rows measure ``q_next' (-) q_next``.
  Where every joint's configuration is a vector space (``integrate`` is q + v) the tangent is the coordinate itself, and
  A, B follow the stages by the chain rule on ``fd_derivatives`` (the analytic
  dqdd/dq, dqdd/dqd, M^-1): on the built-in robot RK4's A and B take 22 thousand
  operations against 71 thousand for CasADi's AD of the step. With free-flyer,
  spherical or planar joints they are CasADi's AD of the step in those tangent
  coordinates.
"""

from __future__ import annotations

import casadi as ca

from ..functions import Entry, Port, Registry
from ..functions.dynamics import STEP_FUNCTIONS, state_ports
from ..model.joints import joint_model
from .manifold import difference_sx, integrate_sx, rk4_manifold_step

__all__ = ["build_steps"]


def _rk4_chain(n: int, x, tau, dt, p, fd, fdd):
    """RK4 of x' = (qd, fd) and its A, B by the chain rule through the stages (vector-space joints)."""
    I, Z = ca.SX.eye(2 * n), ca.SX(n, n)

    def stage(xs):
        q, v = xs[:n], xs[n:]
        Dq, Dv, Minv = fdd(q, v, tau, p)
        return ca.vertcat(v, fd(q, v, tau, p)), Dq, Dv, Minv

    def through(Dq, Dv, X):
        # d k / d(.) for k = (qd, qdd) at a stage whose state moves by X: [X_v; Dq X_q + Dv X_v].
        return ca.vertcat(X[n:, :], ca.mtimes(Dq, X[:n, :]) + ca.mtimes(Dv, X[n:, :]))

    ks, As, Bs = [], [], []
    xs, dX, dU = x, I, ca.SX(2 * n, n)
    for c in (0.5, 0.5, 1.0, None):
        k, Dq, Dv, Minv = stage(xs)
        Ak, Bk = through(Dq, Dv, dX), through(Dq, Dv, dU) + ca.vertcat(Z, Minv)
        ks.append(k)
        As.append(Ak)
        Bs.append(Bk)
        if c is not None:
            xs, dX, dU = x + c * dt * k, I + c * dt * Ak, c * dt * Bk
    w = (1, 2, 2, 1)
    x_next = x + dt / 6 * sum((wi * k for wi, k in zip(w, ks)), ca.SX(2 * n, 1))
    A = I + dt / 6 * sum((wi * a for wi, a in zip(w, As)), ca.SX(2 * n, 2 * n))
    B = dt / 6 * sum((wi * b for wi, b in zip(w, Bs)), ca.SX(2 * n, n))
    return x_next, A, B


def _euler_chain(n: int, x, tau, dt, p, fd, fdd):
    """Semi-implicit Euler and its A, B from ``fd_derivatives`` (vector-space joints)."""
    q, v = x[:n], x[n:]
    Dq, Dv, Minv = fdd(q, v, tau, p)
    v_next = v + dt * fd(q, v, tau, p)
    I = ca.SX.eye(n)
    dv = ca.horzcat(dt * Dq, I + dt * Dv)               # d v_next / d (q, v)
    dq = ca.horzcat(I, ca.SX(n, n)) + dt * dv            # q_next = q + dt v_next
    return (ca.vertcat(q + dt * v_next, v_next), ca.vertcat(dq, dv),
            ca.vertcat(dt * dt * Minv, dt * Minv))


def _manifold(spec, kind: str, nq: int, nv: int, x, tau, dt, p, fd):
    """The step and its A, B by CasADi's AD in tangent coordinates (any joint types)."""
    def step(q, v, u):
        if kind == "rk4":
            return rk4_manifold_step(spec, lambda _t, qq, vv: fd(qq, vv, u, p), 0.0, q, v, dt)
        v_next = v + dt * fd(q, v, u, p)
        return integrate_sx(spec, q, dt * v_next), v_next

    q, v = x[:nq], x[nq:]
    q_next, v_next = step(q, v, tau)
    z = ca.SX.sym("z", 3 * nv)  # (delta q, delta qd, delta tau), differentiated at zero
    q1, v1 = step(integrate_sx(spec, q, z[:nv]), v + z[nv:2 * nv], tau + z[2 * nv:])
    out = ca.vertcat(difference_sx(spec, q_next, q1), v1)
    J = ca.Function("J", [x, tau, dt, p, z], [ca.jacobian(out, z)]).call([x, tau, dt, p, ca.SX.zeros(3 * nv)])[0]
    return ca.vertcat(q_next, v_next), J[:, :2 * nv], J[:, 2 * nv:]


def build_steps(spec, registry: Registry, derivatives: Registry, joint_units) -> Registry:
    """The registry of :data:`mmgen.functions.dynamics.STEP_FUNCTIONS`.

    Parameters
    ----------
    spec : RobotSpec
    registry : Registry
        The robot's dynamics (``fd``).
    derivatives : Registry
        Its analytic derivatives (``fd_derivatives``; used where every joint has one coordinate).
    joint_units : sequence of str
        ``"m"`` or ``"rad"`` per velocity, for the documentation.

    Returns
    -------
    Registry
    """
    fd = registry["fd"].function
    nq, nv, npar = fd.size1_in(0), fd.size1_in(1), fd.size1_in(3)
    x, tau, dt, p = ca.SX.sym("x", nq + nv), ca.SX.sym("tau", nv), ca.SX.sym("dt"), ca.SX.sym("p", npar)
    ports = state_ports(nv, npar, joint_units, nq=nq)
    ins = [ports[k] for k in ("x", "tau", "dt", "p")]
    # Vector-space joints (integrate is q + v): the tangent is the coordinate, the chain rule applies.
    abelian = all(joint_model(j.type).abelian for j in spec.joints)
    fdd = derivatives["fd_derivatives"].function
    reg = Registry()
    defs = {d.name: d for d in STEP_FUNCTIONS}
    for kind in ("rk4", "euler"):
        if abelian:
            x_next, A, B = (_rk4_chain if kind == "rk4" else _euler_chain)(nv, x, tau, dt, p, fd, fdd)
        else:
            x_next, A, B = _manifold(spec, kind, nq, nv, x, tau, dt, p, fd)
        for name, outs in ((f"step_{kind}", [x_next]), (f"step_{kind}_jacobians", [A, B])):
            d = defs[name]
            shape = {"x": nq + nv, "2n": 2 * nv, "n": nv}
            oports = tuple(Port(o[0], (shape.get(o[1], o[1]), shape.get(o[2], o[2])), o[3], o[4]) for o in d.outputs)
            f = ca.Function(name, [x, tau, dt, p], ca.cse([ca.densify(o) for o in outs]), list(d.inputs),
                            [o.name for o in oports])
            reg.add(Entry(f, d.doc, tuple(ins), oports))
    return reg
