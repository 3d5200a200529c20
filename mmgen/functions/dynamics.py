"""The dynamics functions of a robot, from one table.

:data:`DYNAMICS` lists every function once: its name (the registry key,
the :class:`~mmgen.functions.numeric.Dynamics` method and the C function
``<robot>_<name>``), inputs, outputs, units and description. For a robot
with np parameters, ``q`` of nq entries and ``qd``, ``qdd``, ``tau`` of nv
(Pinocchio's ``v``, ``a``, ``tau``; nq = nv = n for robots whose joints have
one coordinate each, see :mod:`mmgen.model.joints`):

================  =============================  ==================================
name              inputs                         outputs
================  =============================  ==================================
M                 q, p                           M (nv, nv)
C                 q, qd, p                       C (nv, nv), Christoffel form
Cqd               q, qd, p                       Cqd (nv,) = C qd (Newton–Euler)
g                 q, p                           g (nv,)
rnea              q, qd, qdd, p                  tau (nv,)
fd                q, qd, tau, p                  qdd (nv,)
fk                q, p                           pos (3,)
jacobian          q, p                           J (3, nv)
frame_pose        q, p                           R (3, 3), pos (3,)
frame_jacobian    q, p                           J6 (6, nv), LOCAL_WORLD_ALIGNED
energy            q, qd, p                       T, V (scalars)
friction          qd, p                          tau_f (nv,)
================  =============================  ==================================

``jacobian`` maps qd to the end-effector velocity (``d pos / d q`` where nq = nv).

The Jacobian is ``jacobian``, not ``jac``: CasADi reserves ``jac`` as a
function name.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import sympy as sp

from ..symbolic import SymbolicModel
from .bridge import matrix_to_casadi
from .registry import Entry, Port, Registry, op_count

__all__ = ["DYNAMICS", "FRAME_FUNCTIONS", "FLOATING_FUNCTIONS", "DERIVATIVE_FUNCTIONS", "STEP_FUNCTIONS",
           "FunctionDef", "build_dynamics",
           "build_derivatives", "ldl_solve",
           "state_ports"]


@dataclass(frozen=True)
class FunctionDef:
    """One row of :data:`DYNAMICS`.

    Attributes
    ----------
    name : str
    inputs : tuple of str
        Port names, from :func:`state_ports`.
    outputs : tuple of (name, rows, cols, unit, doc)
        ``rows``/``cols`` are ``"n"`` (nv, the velocity size), ``"np"``, ``"4k"``, ``"6k"`` or an int.
    doc : str
    deprecated_alias : str or None
        The C function's name before 0.2 (without the robot prefix).
    """

    name: str
    inputs: tuple[str, ...]
    outputs: tuple[tuple, ...]
    doc: str
    deprecated_alias: str | None = None


DYNAMICS: tuple[FunctionDef, ...] = (
    FunctionDef("M", ("q", "p"), (("M", "n", "n", "kg, kg m, kg m^2", "mass matrix, symmetric positive definite"),),
                "Joint-space mass matrix M(q).", "mass_matrix"),
    FunctionDef("C", ("q", "qd", "p"),
                (("C", "n", "n", "kg/s, kg m/s, kg m^2/s", "Coriolis matrix from Christoffel symbols"),),
                "Coriolis/centrifugal matrix C(q, qd) with Mdot - 2C skew-symmetric.", "coriolis_matrix"),
    FunctionDef("Cqd", ("q", "qd", "p"), (("Cqd", "n", 1, "N or N m", "velocity terms C(q, qd) qd"),),
                "Coriolis and centrifugal forces C(q, qd) qd (Newton-Euler).", "coriolis_forces"),
    FunctionDef("g", ("q", "p"), (("g", "n", 1, "N or N m", "gravity forces"),),
                "Gravity forces g(q).", "gravity_forces"),
    FunctionDef("rnea", ("q", "qd", "qdd", "p"), (("tau", "n", 1, "N or N m", "joint forces"),),
                "Inverse dynamics tau = M qdd + C qd + g (recursive Newton-Euler).", "inverse_dynamics"),
    FunctionDef("fd", ("q", "qd", "tau", "p"), (("qdd", "n", 1, "m/s^2 or rad/s^2", "joint accelerations"),),
                "Forward dynamics qdd = M^-1 (tau - C qd - g) (no friction).",
                "forward_dynamics"),
    FunctionDef("fk", ("q", "p"), (("pos", 3, 1, "m", "end-effector position, world frame"),),
                "End-effector position.", "ee_position"),
    FunctionDef("jacobian", ("q", "p"), (("J", 3, "n", "m/rad or 1", "position Jacobian d pos / d q (column-major)"),),
                "End-effector position Jacobian.", "ee_jacobian"),
    FunctionDef("frame_pose", ("q", "p"), (("R", 3, 3, "1", "end-effector frame orientation, world axes"),
                                           ("pos", 3, 1, "m", "end-effector frame origin, world frame")),
                "End-effector frame pose: rotation and position in the world frame."),
    FunctionDef("frame_jacobian", ("q", "p"),
                (("J6", 6, "n", "m/rad or 1 (rows 0-2), 1 or 0 (rows 3-5)",
                  "geometric Jacobian, LOCAL_WORLD_ALIGNED: linear rows 0-2, angular rows 3-5"),),
                "End-effector frame Jacobian (6 x n, linear then angular, world axes at the frame origin)."),
    FunctionDef("energy", ("q", "qd", "p"), (("T", 1, 1, "J", "kinetic energy"),
                                             ("V", 1, 1, "J", "potential energy, zero at the world origin")),
                "Kinetic and potential energy.", "energies"),
    FunctionDef("friction", ("qd", "p"), (("tau_f", "n", 1, "N or N m", "joint friction, opposing motion"),),
                "Smooth joint friction (viscous, Coulomb, Stribeck).", "joint_friction"),
)


#: Functions of the requested frames (``RobotSpec.requested_frames``, k of them), registered only when k > 0.
FRAME_FUNCTIONS: tuple[FunctionDef, ...] = (
    FunctionDef("frames_pose", ("q", "p"),
                (("poses", 3, "4k", "1 (R), m (p)",
                  "[R_1 p_1 R_2 p_2 ...]: rotation and origin of each requested frame, world frame"),),
                "Poses of the requested frames, 3 x 4 blocks [R | p] side by side in the requested order."),
    FunctionDef("frames_jacobian", ("q", "p"),
                (("J6s", "6k", "n", "m/rad or 1 (linear rows), 1 or 0 (angular rows)",
                  "6 x n Jacobians of the requested frames stacked, LOCAL_WORLD_ALIGNED, linear rows first"),),
                "Geometric Jacobians of the requested frames, 6 x n blocks stacked in the requested order."),
    FunctionDef("frames_velocity", ("q", "qd", "p"),
                (("v6s", "6k", 1, "m/s (linear rows), rad/s (angular rows)",
                  "velocity of each requested frame's origin and its angular velocity, world axes, linear first"),),
                "Velocities of the requested frames (J6s qd), 6 rows each, LOCAL_WORLD_ALIGNED."),
    FunctionDef("frames_acceleration", ("q", "qd", "qdd", "p"),
                (("a6s", "6k", 1, "m/s^2 (linear rows), rad/s^2 (angular rows)",
                  "classical acceleration of each requested frame's origin and its angular acceleration, "
                  "world axes, linear first"),),
                "Classical accelerations of the requested frames (J6s qdd + dJ6s/dt qd), 6 rows each, "
                "LOCAL_WORLD_ALIGNED (Pinocchio's getFrameClassicalAcceleration)."),
)

#: Functions of a floating base (a robot with a joint of several coordinates), registered only for such robots.
FLOATING_FUNCTIONS: tuple[FunctionDef, ...] = (
    FunctionDef("com", ("q", "p"), (("c", 3, 1, "m", "centre of mass, world frame (payload included)"),),
                "Centre of mass of the whole robot."),
    FunctionDef("com_jacobian", ("q", "p"), (("Jc", 3, "n", "m/rad or 1", "centre-of-mass velocity per qd"),),
                "Jacobian of the centre of mass (3 x nv, world axes)."),
    FunctionDef("centroidal", ("q", "p"),
                (("Ag", 6, "n", "kg, kg m, kg m^2", "centroidal momentum matrix: linear rows 0-2, angular rows 3-5"),),
                "Centroidal momentum matrix A_g(q) (Pinocchio's ccrba): h_G = A_g qd, about the centre of mass, "
                "world axes."),
)


#: Analytic derivatives, registered on request (``Robot.registry(derivatives=True)``, ``--derivatives``).
DERIVATIVE_FUNCTIONS: tuple[FunctionDef, ...] = (
    FunctionDef("rnea_derivatives", ("q", "qd", "qdd", "p"),
                (("dtau_dq", "n", "n", "N or N m per m or rad",
                  "d tau / d q, column k along the joints' tangent q (+) delta e_k (Pinocchio's convention)"),
                 ("dtau_dv", "n", "n", "N s or N m s per m or rad", "d tau / d qd"),
                 ("M", "n", "n", "kg, kg m, kg m^2", "d tau / d qdd: the mass matrix")),
                "Analytic derivatives of inverse dynamics (Carpentier and Mansard 2018): dtau/dq, dtau/dqd "
                "and M at (q, qd, qdd)."),
    FunctionDef("fd_derivatives", ("q", "qd", "tau", "p"),
                (("dqdd_dq", "n", "n", "1/s^2", "d qdd / d q along the joints' tangent (Pinocchio's convention)"),
                 ("dqdd_dv", "n", "n", "1/s", "d qdd / d qd"),
                 ("Minv", "n", "n", "1/kg, 1/(kg m), 1/(kg m^2)", "d qdd / d tau: the inverse mass matrix")),
                "Analytic derivatives of forward dynamics without friction (Pinocchio's computeABADerivatives): "
                "dqdd/dq, dqdd/dqd and M^-1 at (q, qd, tau)."),
)


#: Discrete-time steps for MPC, registered on request (``Robot.registry(steps=True)``, ``--steps``); built by
#: :func:`mmgen.sim.step.build_steps` (they need the joint models' manifold). ``x`` is (q, qd): nq + nv entries.
STEP_FUNCTIONS: tuple[FunctionDef, ...] = tuple(
    fdef for kind, how in (("rk4", "one classical RK4 step on the joint models' manifold (Runge-Kutta-Munthe-Kaas)"),
                           ("euler", "one semi-implicit Euler step: qd+ = qd + dt qdd, q+ = q (+) dt qd+"))
    for fdef in (
        FunctionDef(f"step_{kind}", ("x", "tau", "dt", "p"),
                    (("x_next", "x", 1, "as x", "state (q, qd) after dt, tau held"),),
                    f"Discrete-time plant without friction: {how}."),
        FunctionDef(f"step_{kind}_jacobians", ("x", "tau", "dt", "p"),
                    (("A", "2n", "2n", "1, s or 1/s", "d x_next / d x, q along the joints' tangent at q and at "
                      "q_next (Pinocchio's convention; plain d/dq for one-coordinate joints)"),
                     ("B", "2n", "n", "s^2/kg or s/kg (per unit of tau)", "d x_next / d tau")),
                    f"Jacobians of step_{kind}: A = d x_next / d x, B = d x_next / d tau, each 2 nv rows."),
    ))

def build_derivatives(rnea_d, fd_d, joint_units) -> Registry:
    """Translate the analytic derivatives into the registry of :data:`DERIVATIVE_FUNCTIONS`.

    Parameters
    ----------
    rnea_d : RneaDerivatives
        From :func:`mmgen.symbolic.derivatives.derive_rnea_derivatives`.
    fd_d : FdDerivatives
        From :func:`mmgen.symbolic.derivatives.derive_fd_derivatives`.
    joint_units : sequence of str
        ``"m"`` or ``"rad"`` per velocity, for the documentation.

    Returns
    -------
    Registry
    """
    nq, n, npar = rnea_d.q.shape[0], rnea_d.v.shape[0], len(rnea_d.param_symbols)
    ins = {"q": ca.SX.sym("q", nq), "qd": ca.SX.sym("qd", n), "qdd": ca.SX.sym("qdd", n), "tau": ca.SX.sym("tau", n),
           "p": ca.SX.sym("p", npar)}
    outs = {}
    for d, last, mats in ((rnea_d, "qdd", (rnea_d.dtau_dq, rnea_d.dtau_dv, rnea_d.M)),
                          (fd_d, "tau", (fd_d.dqdd_dq, fd_d.dqdd_dv, fd_d.Minv))):
        symbols = {s: ins["q"][i] for i, s in enumerate(d.q)}
        symbols.update({s: ins["qd"][i] for i, s in enumerate(d.v)})
        symbols.update({s: ins[last][i] for i, s in enumerate(d.a if last == "qdd" else d.tau)})
        symbols.update({s: ins["p"][i] for i, s in enumerate(d.param_symbols)})
        outs[last] = [ca.densify(x) for x in matrix_to_casadi(mats, symbols, assignments=d.assignments)]
    ports = state_ports(n, npar, joint_units, nq=nq)
    reg = Registry()
    for d in DERIVATIVE_FUNCTIONS:
        oports = tuple(Port(o[0], (_dim(o[1], n, npar, 0), _dim(o[2], n, npar, 0)), o[3], o[4]) for o in d.outputs)
        f = ca.Function(d.name, [ins[k] for k in d.inputs], outs[d.inputs[2]], list(d.inputs),
                        [o.name for o in oports])
        reg.add(Entry(f, d.doc, tuple(ports[k] for k in d.inputs), oports))
    return reg


def state_ports(n: int, npar: int, joint_units=None, measured: bool = False, nq: int | None = None) -> dict[str, Port]:
    """The documented joint-space ports shared by dynamics and controllers.

    Parameters
    ----------
    n, npar : int
        Velocities (nv) and parameters.
    joint_units : sequence of str or None
        ``"m"``/``"rad"`` per velocity, for the ``q`` documentation where nq = nv.
    measured : bool
        Document q and qd as measured (controllers) rather than as states.
    nq : int or None
        Configuration size where it differs from ``n`` (joints with a quaternion or a complex number).
    """
    nq = n if nq is None else nq
    if nq == n:
        units = "[" + ", ".join(joint_units) + "]" if joint_units else "m or rad"
    else:
        units = "m, 1 (quaternion, complex number) or rad per entry"
    what = "measured " if measured else ""
    qdoc = f"{what}joint positions" + ("" if nq == n else f" ({nq} entries, Pinocchio's q; velocities have {n})")
    per = "joint" if nq == n else "entry"
    return {
        "q": Port("q", (nq, 1), units, qdoc),
        "qd": Port("qd", (n, 1), f"m/s or rad/s per {per}", f"{what}joint velocities"),
        "qdd": Port("qdd", (n, 1), f"m/s^2 or rad/s^2 per {per}", "joint accelerations"),
        "tau": Port("tau", (n, 1), f"N or N m per {per}", "joint forces and torques"),
        "p": Port("p", (npar, 1), "see the parameter table", "runtime parameter vector"
                  + ("" if npar else " (empty: parameters are baked in)")),
        "x": Port("x", (nq + n, 1), "q's units, then m/s or rad/s", f"{what}state: q ({nq}) then qd ({n})"),
        "dt": Port("dt", (1, 1), "s", "time step", example=(0.01,)),
    }


def ldl_solve(A: ca.SX, b: ca.SX) -> ca.SX:
    """Solve ``A x = b`` for symmetric positive definite ``A`` by LDL^T.

    No pivoting is needed for a positive definite matrix, so the
    factorisation is a fixed expression graph: square-root free, about
    n^3/6 multiply-adds, and structural zeros of ``A`` propagate (CasADi
    drops operations on exact zeros). Never forms ``A^-1``.

    Parameters
    ----------
    A : (n, n) casadi.SX
        Symmetric positive definite matrix (e.g. the mass matrix); only its lower triangle is read.
    b : (n, 1) casadi.SX
        Right-hand side.

    Returns
    -------
    (n, 1) casadi.SX
        The solution ``x``.
    """
    n = A.size1()
    L = [[None] * n for _ in range(n)]
    D = [None] * n
    for j in range(n):
        d = A[j, j]
        for k in range(j):
            d = d - L[j][k] * L[j][k] * D[k]
        D[j] = d
        for i in range(j + 1, n):
            s = A[i, j]
            for k in range(j):
                s = s - L[i][k] * L[j][k] * D[k]
            L[i][j] = s / d
    y = [None] * n
    for i in range(n):  # L y = b
        s = b[i]
        for k in range(i):
            s = s - L[i][k] * y[k]
        y[i] = s
    x = [None] * n
    for i in reversed(range(n)):  # D L^T x = y
        s = y[i] / D[i]
        for k in range(i + 1, n):
            s = s - L[k][i] * x[k]
        x[i] = s
    return ca.vertcat(*x)


#: What the forward-dynamics candidates of :class:`~mmgen.symbolic.SymbolicModel` are called in documentation.
FD_METHODS = {"aba": "the articulated-body algorithm (body frames)",
              "aba-world": "the articulated-body algorithm (world frame)",
              "crba-ltdl": "CRBA (body frames) and a tree LDL^T solve",
              "crba-world-ltdl": "CRBA (world frame) and a tree LDL^T solve"}


def _cheapest(cands: dict, inputs) -> tuple[ca.SX, tuple[str, int], str]:
    """The candidate graph with the fewest operations: (graph, (its name, its count), the others as text)."""
    counts = {k: op_count(ca.Function("candidate", inputs, [v])) for k, v in cands.items()}
    best = min(counts, key=lambda k: (counts[k], k))
    others = ", ".join(f"{k} {c}" for k, c in counts.items() if k != best)
    return cands[best], (best, counts[best]), others


def _dim(v, n: int, npar: int, k: int = 0) -> int:
    return {"n": n, "np": npar, "4k": 4 * k, "6k": 6 * k}.get(v, v)


def _frame_blocks(model: SymbolicModel) -> list:
    """The requested frames' poses (3, 4k), Jacobians (6k, nv) and accelerations (6k, 1), or nothing."""
    if not model.frames:
        return []
    poses = sp.Matrix.hstack(*[sp.Matrix.hstack(R, p) for _, R, p, _ in model.frames])
    jacs = sp.Matrix.vstack(*[J for _, _, _, J in model.frames])
    return [poses, jacs, sp.Matrix.vstack(*model.frame_accelerations)]


#: The keys of ``SymbolicModel.extras`` behind :data:`FLOATING_FUNCTIONS`, in its order.
_FLOATING_KEYS = ("com", "com_jacobian", "centroidal")


def build_dynamics(model: SymbolicModel, joint_units) -> Registry:
    """Translate a symbolic model into the registry of :data:`DYNAMICS`.

    Parameters
    ----------
    model : SymbolicModel
    joint_units : sequence of str
        ``"m"`` or ``"rad"`` per velocity, for the documentation.

    Returns
    -------
    Registry
    """
    nq, n = model.q.shape[0], model.qd.shape[0]
    npar = len(model.param_symbols)
    ins = {nm: ca.SX.sym(nm, n) for nm in ("qd", "qdd", "tau")}
    ins["q"] = ca.SX.sym("q", nq)
    ins["p"] = ca.SX.sym("p", npar)
    symbols: dict[sp.Symbol, ca.SX] = {}
    for i in range(nq):
        symbols[model.q[i]] = ins["q"][i]
    for i in range(n):
        symbols[model.qd[i]] = ins["qd"][i]
        symbols[model.qdd[i]] = ins["qdd"][i]
        symbols[model.tau_in[i]] = ins["tau"][i]
    for i, s in enumerate(model.param_symbols):
        symbols[s] = ins["p"][i]
    floating = [model.extras[k] for k in _FLOATING_KEYS] if "com" in model.extras else []
    cands = model.fd_candidates or {model.fd_method: model.qdd_fd}
    mcands = model.M_candidates or {"body frames": model.M}
    C, g, Cqd, rnea, fk, J, Ree, J6, T, V, fr, *rest = (ca.densify(x) for x in matrix_to_casadi(
        [model.C, model.g, model.Cqd, model.tau, model.fk, model.J, model.R_ee, model.J6,
         sp.Matrix([model.T]), sp.Matrix([model.V]), model.friction, *cands.values(), *mcands.values(),
         *_frame_blocks(model), *floating], symbols,
        assignments=model.assignments))
    fds, Ms = rest[:len(cands)], rest[len(cands):len(cands) + len(mcands)]
    fd, fd_count, fd_others = _cheapest(dict(zip(cands, fds)), [ins[k] for k in ("q", "qd", "tau", "p")])
    fd_doc = (f"Forward dynamics qdd = M^-1 (tau - C qd - g) by {FD_METHODS.get(fd_count[0], fd_count[0])} "
              f"(no friction; {fd_count[1]} operations, against {fd_others}).")
    M, M_count, M_others = _cheapest(dict(zip(mcands, Ms)), [ins[k] for k in ("q", "p")])
    M_doc = (f"Joint-space mass matrix M(q) by CRBA in {M_count[0]} ({M_count[1]} operations"
             + (f", against {M_others}" if M_others else "") + ").")
    out = {"M": M, "C": C, "Cqd": Cqd, "g": g, "tau": rnea, "qdd": fd,
           "pos": fk, "J": J, "R": Ree, "J6": J6, "T": T, "V": V, "tau_f": fr}
    k = len(model.frames)
    tail = rest[len(cands) + len(mcands):]
    if k:
        out["poses"], out["J6s"], out["a6s"] = (ca.densify(x) for x in tail[:3])
        out["v6s"] = ca.mtimes(out["J6s"], ins["qd"])
        tail = tail[3:]
    if floating:
        out["c"], out["Jc"], out["Ag"] = (ca.densify(x) for x in tail)
    ports = state_ports(n, npar, joint_units, nq=nq)
    reg = Registry()
    for d in DYNAMICS + (FRAME_FUNCTIONS if k else ()) + (FLOATING_FUNCTIONS if floating else ()):
        outs = tuple(Port(o[0], (_dim(o[1], n, npar, k), _dim(o[2], n, npar, k)), o[3], o[4]) for o in d.outputs)
        f = ca.Function(d.name, [ins[k] for k in d.inputs], [out[o.name] for o in outs],
                        list(d.inputs), [o.name for o in outs])
        doc = {"fd": fd_doc, "M": M_doc}.get(d.name, d.doc)
        reg.add(Entry(f, doc, tuple(ports[k] for k in d.inputs), outs,
                      (d.deprecated_alias,) if d.deprecated_alias else ()))
    return reg
