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
  q columns are along ``q (+) delta``, the q rows measure ``q_next' (-) q_next``
  (plain derivatives for joints of one coordinate). They follow the step's
  stages by the chain rule with the analytic ``fd_derivatives`` (dqdd/dq,
  dqdd/dqd, M^-1) at each stage, CasADi's AD only for the joint models'
  kinematics between them (:func:`_chained`): RK4's A and B take 21 271
  operations on the built-in robot and 326 297 on solo12 with a free-flyer,
  against 71 494 and 1 055 451 for CasADi's AD of the whole step.
"""

from __future__ import annotations

import casadi as ca

from ..functions import Entry, Port, Registry
from ..functions.dynamics import STEP_FUNCTIONS, state_ports
from .manifold import difference_sx, integrate_sx, rk4_manifold_step

__all__ = ["build_steps"]


def _stepper(spec, kind: str, dt):
    """``(q0, v0, f) -> (q_next, v_next)`` of one step of ``kind``, f the joint accelerations at a stage."""
    def step(q0, v0, f):
        if kind == "rk4":
            return rk4_manifold_step(spec, lambda _t, qq, vv: f(qq, vv), 0.0, q0, v0, dt)
        v_next = v0 + dt * f(q0, v0)
        return integrate_sx(spec, q0, dt * v_next), v_next
    return step


def _chained(spec, kind: str, nq: int, nv: int, x, tau, dt, p, fd, fdd):
    """A step and its A, B by the chain rule through its stages, ``fd_derivatives`` at each (any joint types).

    The step is split into its kinematics (the joint models' integrate, difference and brackets,
    cheap to differentiate by AD) and its calls of the forward dynamics, whose derivatives are
    ``fd_derivatives`` (dqdd/dq along the tangent, dqdd/dqd, M^-1). With z = (dq, dqd, dtau) the
    perturbation of the step's inputs (dq along ``q (+) dq``) and y_i the accelerations of stage i,
    each stage's configuration is measured as ``q_i' (-) q_i`` and::

        dy_i/dz = [Dq_i, Dv_i] (d(e_i, v_i)/dz + sum_j<i d(e_i, v_i)/dy_j dy_j/dz) + [0, 0, M_i^-1]

    and the same sum gives d(q_next (-), v_next)/dz = (A, B). The products with Dq_i, Dv_i are the only
    dense ones: about 6 nv^3 operations per stage, against CasADi's AD of the whole step, which
    differentiates the forward dynamics once per column of (A, B).
    """
    step = _stepper(spec, kind, dt)
    q, v = x[:nq], x[nq:]
    # Nominal pass: the stage states and their accelerations.
    stages, ys = [], []

    def record(qq, vv):
        stages.append((qq, vv))
        ys.append(fd(qq, vv, tau, p))
        return ys[-1]

    q_next, v_next = step(q, v, record)
    nst = len(ys)
    # The kinematics as a function of z and of the stage accelerations (Y, moved by W), so that its
    # Jacobian with respect to (z, W) at zero holds every partial derivative the chain rule needs.
    Y = [ca.SX.sym(f"y{i}", nv) for i in range(nst)]
    W = [ca.SX.sym(f"w{i}", nv) for i in range(nst)]
    z = ca.SX.sym("z", 3 * nv)

    def kinematics(q0, v0, accel):
        seen = []

        def f(qq, vv):
            seen.append((qq, vv))
            return accel[len(seen) - 1]

        qn, vn = step(q0, v0, f)
        return seen, qn, vn

    nominal, qn0, _ = kinematics(q, v, Y)
    moved, qn1, vn1 = kinematics(integrate_sx(spec, q, z[:nv]), v + z[nv:2 * nv], [a + b for a, b in zip(Y, W)])
    rows = [ca.vertcat(difference_sx(spec, a[0], b[0]), b[1]) for a, b in zip(nominal, moved)]
    rows.append(ca.vertcat(difference_sx(spec, qn0, qn1), vn1))
    zw = ca.vertcat(z, *W)
    K = ca.Function("K", [x, dt, z, *Y, *W], [ca.jacobian(r, zw) for r in rows])
    Ks = K.call([x, dt, ca.SX.zeros(3 * nv), *ys, *[ca.SX.zeros(nv)] * nst])
    dY = []
    for i, ((qq, vv), Ki) in enumerate(zip(stages, Ks)):
        d = Ki[:, :3 * nv] + sum((ca.mtimes(Ki[:, 3 * nv + j * nv:3 * nv + (j + 1) * nv], dY[j]) for j in range(i)),
                                 ca.SX(2 * nv, 3 * nv))
        Dq, Dv, Minv = fdd(qq, vv, tau, p)
        dY.append(ca.mtimes(Dq, d[:nv, :]) + ca.mtimes(Dv, d[nv:, :]) + ca.horzcat(ca.SX(nv, 2 * nv), Minv))
    Kn = Ks[-1]
    J = Kn[:, :3 * nv] + sum((ca.mtimes(Kn[:, 3 * nv + j * nv:3 * nv + (j + 1) * nv], dY[j]) for j in range(nst)),
                             ca.SX(2 * nv, 3 * nv))
    return ca.vertcat(q_next, v_next), J[:, :2 * nv], J[:, 2 * nv:]


def build_steps(spec, registry: Registry, derivatives: Registry, joint_units) -> Registry:
    """The registry of :data:`mmgen.functions.dynamics.STEP_FUNCTIONS`.

    Parameters
    ----------
    spec : RobotSpec
    registry : Registry
        The robot's dynamics (``fd``).
    derivatives : Registry
        Its analytic derivatives (``fd_derivatives``, used at every stage).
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
    fdd = derivatives["fd_derivatives"].function
    reg = Registry()
    defs = {d.name: d for d in STEP_FUNCTIONS}
    for kind in ("rk4", "euler"):
        x_next, A, B = _chained(spec, kind, nq, nv, x, tau, dt, p, fd, fdd)
        for name, outs in ((f"step_{kind}", [x_next]), (f"step_{kind}_jacobians", [A, B])):
            d = defs[name]
            shape = {"x": nq + nv, "2n": 2 * nv, "n": nv}
            oports = tuple(Port(o[0], (shape.get(o[1], o[1]), shape.get(o[2], o[2])), o[3], o[4]) for o in d.outputs)
            f = ca.Function(name, [x, tau, dt, p], ca.cse([ca.densify(o) for o in outs]), list(d.inputs),
                            [o.name for o in oports])
            reg.add(Entry(f, d.doc, tuple(ins), oports))
    return reg
