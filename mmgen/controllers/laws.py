"""Tracking controllers: NTSMC, computed torque, PID, conventional sliding mode (SMC).

Each law is written once, in :func:`ntsmc_law`, :func:`ctc_law`,
:func:`pid_law` and :func:`smc_law`, for numpy and CasADi arguments alike, registered as a
:class:`~mmgen.controllers.registry.ControllerSpec` (at the end of this
module; others register theirs the same way) and built as a
``casadi.Function`` (:func:`build_controllers`) so that it goes through the
same code generation into C as the dynamics. Gains are inputs (one vector
per controller, layout in :mod:`mmgen.controllers.gains`), so changing them
needs no new code. Controllers see only the nominal model (parameter
vector ``p``) and measured states.

NTSMC (Gambhire et al. 2020, eqs. 7, 12, 13), with e = q_d - q (``q_d (-) q``,
Pinocchio's ``difference``, for joints of several coordinates)::

    s   = e + beta^-1 sig(edot)^(p/q)
    tau = M(q) (qdd_d + beta (q/p) sig(edot)^(2 - p/q) + zeta sat(s / phi))
          + C(q, qd) qd + g(q)

``sig(x)^a = sign(x) |x|^a`` (real for negative x; a plain ``x**(5/3)`` is
NaN there). ``sat`` is the standard boundary layer, ``s/phi`` inside
``|s| <= phi`` and ``sign(s)`` outside: the paper's eq. 13 prints ``s``
inside the layer, without the division by ``phi``, so its function jumps
from ``phi`` to 1 at the layer's edge. ``beta``, ``zeta`` and ``phi`` are
per joint.

Computed torque: ``tau = M (qdd_d + K1 edot + K2 e) + C qd + g``.

SMC, the paper's "conventional sliding mode" (a linear surface, asymptotic
where NTSMC's terminal surface is finite-time), with NTSMC's boundary layer::

    s   = e + edot / lam
    tau = M(q) (qdd_d + lam edot + zeta sat(s / phi)) + C(q, qd) qd + g(q)

PID: ``tau = S(q) (Kp e + Ki z + Kd edot) + w g(q)`` with ``z = int e dt``
(controller state). ``form = "literal"`` (S = I, w = 0) is the paper's law
as printed; ``form = "scaled"`` (S = diag M(q), w = 1) reads the unitless
gains as acceleration gains per joint, scaled by each joint's nominal
inertia, with gravity compensation: the reading under which one set of
gains can serve a 40 kg base and a 1.5 kg forearm alike.
"""

from __future__ import annotations

import dataclasses

import casadi as ca
import numpy as np

from ..functions import Entry, Port, Registry, state_ports
from .gains import CTCGains, NTSMCGains, PIDGains, SMCGains
from .registry import CONTROLLERS, ControllerSpec, Design, LawTerms, StartRuleError, controller_specs, register

__all__ = ["sig", "sat", "ntsmc_law", "ctc_law", "pid_law", "smc_law", "build_controllers", "CONTROLLERS"]

_CASADI = (ca.SX, ca.MX, ca.DM)


def sig(x, a):
    """``sign(x) |x|^a``, elementwise, for CasADi or numpy arguments.

    Finite and NaN-free everywhere, including x = 0, in value and in
    CasADi derivatives: at exactly 0 the value is 0 and the derivative is
    taken as 0 (for a < 1 the true derivative is unbounded there; for a > 1
    it is 0).

    Parameters
    ----------
    x : array or casadi.SX/MX/DM
        Argument, any shape.
    a : float or casadi scalar
        Exponent.

    Returns
    -------
    array or casadi expression, the shape of ``x``
    """
    if isinstance(x, _CASADI):
        nonzero = x != 0
        # |x| is replaced by 1 where x = 0 so that neither the power nor its
        # derivative ever sees 0^(a-1); if_else then discards that branch.
        safe = ca.if_else(nonzero, ca.fabs(x), 1)
        return ca.if_else(nonzero, ca.sign(x) * safe ** a, 0)
    x = np.asarray(x, dtype=float)
    return np.sign(x) * np.abs(x) ** a


def sat(y):
    """Boundary-layer saturation: ``y`` for ``|y| <= 1``, ``sign(y)`` outside.

    Parameters
    ----------
    y : array or casadi.SX/MX/DM
        Argument, any shape (e.g. ``s / phi``, dimensionless).

    Returns
    -------
    array or casadi expression, the shape of ``y``, clipped to [-1, 1]
    """
    if isinstance(y, _CASADI):
        return ca.fmin(ca.fmax(y, -1), 1)
    return np.clip(y, -1.0, 1.0)


def _mtimes(M, v):
    return ca.mtimes(M, v) if isinstance(M, _CASADI) or isinstance(v, _CASADI) else M @ v


def _diag(M):
    """The diagonal of M, in CasADi or numpy as M is (a numpy law stays numpy)."""
    return ca.diag(M) if isinstance(M, _CASADI) else np.diag(M)


def ntsmc_law(M, nle, e, ed, qdd_d, gains, n: int):
    """NTSMC torque and sliding variables.

    Parameters
    ----------
    M : (n, n)
        Nominal mass matrix at the measured q.
    nle : (n,)
        Nominal ``C(q, qd) qd + g(q)``, N or N m.
    e, ed : (n,)
        ``q_d - q`` and ``qd_d - qd``.
    qdd_d : (n,)
        Reference acceleration.
    gains : (3n + 2,) vector
        Layout of :meth:`NTSMCGains.to_vector`.
    n : int

    Returns
    -------
    tau, s : (n,) each, N or N m and m or rad
    """
    g = NTSMCGains.unpack(gains, n)
    s = e + sig(ed, g.ratio) / g.beta
    v = qdd_d + g.beta * g.inv_ratio * sig(ed, 2 - g.ratio) + g.zeta * sat(s / g.phi)
    return _mtimes(M, v) + nle, s


def smc_law(M, nle, e, ed, qdd_d, gains, n: int):
    """Conventional sliding-mode torque and sliding variables (linear surface).

    ``s = e + edot / lam`` and ``tau = M (qdd_d + lam edot + zeta sat(s / phi)) + nle``: on the exact model
    ``sdot = -(zeta sat(s / phi) + delta) / lam`` for a lumped disturbance ``delta`` (acceleration), so
    ``zeta`` above the eq. 21 bound of ``|delta|`` brings s into the layer, as for NTSMC; on ``s = 0`` the error
    decays as ``exp(-lam t)`` (asymptotically) where NTSMC's surface reaches ``e = 0`` in finite time.

    Parameters
    ----------
    M : (n, n)
        Nominal mass matrix at the measured q.
    nle : (n,)
        Nominal ``C(q, qd) qd + g(q)``, N or N m.
    e, ed : (n,)
        ``q_d - q`` and ``qd_d - qd``, m or rad and m/s or rad/s.
    qdd_d : (n,)
        Reference acceleration, m/s^2 or rad/s^2.
    gains : (3n,) vector
        Layout of :meth:`SMCGains.to_vector`.
    n : int

    Returns
    -------
    tau, s : (n,) each, N or N m and m or rad
    """
    g = SMCGains.unpack(gains, n)
    s = e + ed / g.lam
    v = qdd_d + g.lam * ed + g.zeta * sat(s / g.phi)
    return _mtimes(M, v) + nle, s


def ctc_law(M, nle, e, ed, qdd_d, gains, n: int):
    """Computed-torque command ``M (qdd_d + K1 ed + K2 e) + nle``, (n,).

    Parameters
    ----------
    M : (n, n)
        Nominal mass matrix at the measured q.
    nle : (n,)
        Nominal ``C(q, qd) qd + g(q)``, N or N m.
    e, ed : (n,)
        ``q_d - q`` and ``qd_d - qd``, m or rad and m/s or rad/s.
    qdd_d : (n,)
        Reference acceleration, m/s^2 or rad/s^2.
    gains : (2n,) vector
        Layout of :meth:`CTCGains.to_vector`.
    n : int
        Number of joints.

    Returns
    -------
    tau : (n,)
        N or N m.
    """
    g = CTCGains.unpack(gains, n)
    return _mtimes(M, qdd_d + g.k1 * ed + g.k2 * e) + nle


def pid_law(M_diag, grav, e, ed, z, gains, n: int):
    """PID command ``S (Kp e + Ki z + Kd ed) + w g``, (n,).

    ``M_diag`` is the diagonal of the nominal mass matrix and ``grav`` the
    nominal gravity vector; the flag ``scaled`` of the gain vector picks
    S = diag M, w = 1 (1) or S = I, w = 0 (0).

    Parameters
    ----------
    M_diag : (n,)
        Diagonal of the nominal mass matrix at the measured q, kg or kg m^2.
    grav : (n,)
        Nominal gravity vector ``g(q)``, N or N m.
    e, ed : (n,)
        ``q_d - q`` and ``qd_d - qd``, m or rad and m/s or rad/s.
    z : (n,)
        Integral of ``e`` (controller state), m s or rad s.
    gains : (3n + 1,) vector
        Layout of :meth:`PIDGains.to_vector`.
    n : int
        Number of joints.

    Returns
    -------
    tau : (n,)
        N or N m.
    """
    g = PIDGains.unpack(gains, n)
    w = g.scaled
    return (w * M_diag + (1 - w)) * (g.kp * e + g.ki * z + g.kd * ed) + w * grav


def build_controllers(dynamics: Registry, n: int, difference=None) -> Registry:
    """Every registered controller (:mod:`mmgen.controllers.registry`) as a CasADi function on M, Cqd, g.

    Parameters
    ----------
    dynamics : Registry
        Holds at least ``M``, ``Cqd`` and ``g`` (the nominal model, taking ``p``).
    n : int
        Velocity coordinates (nv; the number of joints when each has one coordinate). The gains
        are per velocity coordinate.
    difference : callable (q, q_d) -> e, or None
        The position error ``q_d (-) q`` (nv,) on CasADi expressions, for joints of several
        coordinates (:func:`mmgen.sim.manifold.difference_sx`: Pinocchio's ``difference``, in the
        measured joint's local frame). None: ``q_d - q`` (every joint of one coordinate).

    Returns
    -------
    Registry
        The controllers only, in registration order (merge it with ``dynamics`` to emit both). Each takes
        the inputs its spec names, then ``gains``, and returns ``tau`` (and ``s`` for a sliding law).
    """
    M_f, h_f, g_f = dynamics["M"].function, dynamics["Cqd"].function, dynamics["g"].function
    npar = M_f.size1_in(1)
    nq = M_f.size1_in(0)
    if difference is None and nq != n:
        raise ValueError(f"q has {nq} entries and v {n}: the controllers need the joints' difference")
    q, q_d = ca.SX.sym("q", nq), ca.SX.sym("q_d", nq)
    qd, qd_d, qdd_d, z = (ca.SX.sym(k, n) for k in ("qd", "qd_d", "qdd_d", "z"))
    p = ca.SX.sym("p", npar)
    M, g = M_f(q, p), g_f(q, p)
    nle = h_f(q, qd, p) + g
    # Velocities of several-coordinate joints are local: edot compares the reference's frame with the
    # measured one, exact on the reference (e = 0) and first order near it.
    e, ed = (q_d - q) if difference is None else difference(q, q_d), qd_d - qd
    terms = LawTerms(M=M, nle=nle, grav=g, e=e, ed=ed, qdd_d=qdd_d, z=z)
    symbols = {"q": q, "qd": qd, "q_d": q_d, "qd_d": qd_d, "qdd_d": qdd_d, "z": z, "p": p}

    P = state_ports(n, npar, measured=True, nq=nq)
    P.update({
        "q_d": Port("q_d", (nq, 1), P["q"].unit, "reference positions"),
        "qd_d": Port("qd_d", (n, 1), "m/s or rad/s", "reference velocities"),
        "qdd_d": Port("qdd_d", (n, 1), "m/s^2 or rad/s^2", "reference accelerations"),
        "z": Port("z", (n, 1), "m s or rad s", "PID integral of e" + ("" if nq == n else " (e = q_d (-) q)")),
        "p": Port("p", (npar, 1), "see the parameter table", "nominal parameter vector"),
    })
    tau_port = Port("tau", (n, 1), "N or N m", "commanded joint forces")
    s_port = Port("s", (n, 1), "m or rad", "sliding variables")
    reg = Registry()
    for spec in controller_specs():
        size = spec.gains.size(n)
        gains = ca.SX.sym("gains", size)
        out = spec.law(terms, gains, n)
        outs, ports = ([out[0], out[1]], (tau_port, s_port)) if spec.sliding else ([out], (tau_port,))
        f = ca.Function(spec.name, [*(symbols[k] for k in spec.inputs), gains], outs, [*spec.inputs, "gains"],
                        [o.name for o in ports])
        gains_port = Port("gains", (size, 1), spec.gains_unit, spec.gains_doc, tuple(spec.gains().to_vector(n)))
        reg.add(Entry(f, spec.doc, (*(P[k] for k in spec.inputs), gains_port), ports,
                      (spec.alias,) if spec.alias else ()))
    return reg


_REFERENCE = ("q", "qd", "q_d", "qd_d", "qdd_d", "p")


def _ntsmc_start(D: Design) -> NTSMCGains:
    """The eq. 21 design: the scenario's NTSMC with zeta by eq. 21."""
    return dataclasses.replace(D.paper, zeta=tuple(float(v) for v in D.zeta))


def _ctc_start(D: Design) -> CTCGains:
    """Critically damped at the designed NTSMC's stiffness inside its layer: K2 = zeta / phi, K1 = 2 sqrt(K2)."""
    k2 = np.asarray(D.stiffness, dtype=float)
    return CTCGains(k1=tuple(2 * np.sqrt(k2)), k2=tuple(k2))


def _smc_start(D: Design) -> SMCGains:
    """Zeta by eq. 21 and NTSMC's layer, lam = sqrt(zeta / phi): critically damped inside the layer."""
    return SMCGains(lam=tuple(np.sqrt(np.asarray(D.stiffness, dtype=float))), zeta=tuple(float(v) for v in D.zeta),
                    phi=tuple(float(v) for v in D.phi))


def _pid_start(D: Design) -> PIDGains:
    """A triple pole at w = sqrt(zeta / phi): Kp = 3 w^2, Ki = w^3, Kd = 3 w (acceleration gains: scaled form)."""
    if D.paper.form != "scaled":
        raise StartRuleError("form", "PID's start rule (equal bandwidth) sets acceleration gains: it needs "
                                     "form = 'scaled'")
    w = np.sqrt(np.asarray(D.stiffness, dtype=float))
    return PIDGains(kp=tuple(3 * w ** 2), ki=tuple(w ** 3), kd=tuple(3 * w), form=D.paper.form)


register(ControllerSpec(
    name="ntsmc", label="NTSMC", gains=NTSMCGains, inputs=_REFERENCE,
    law=lambda T, g, n: ntsmc_law(T.M, T.nle, T.e, T.ed, T.qdd_d, g, n), sliding=True,
    doc="NTSMC law (paper eqs. 7, 12, 13, standard boundary layer).",
    gains_doc="beta (n), zeta (n), phi (n), p/q, q/p",
    part_docs={"beta": ("(m or rad)^(1 - p/q) s^(p/q)", "sliding-surface gain beta, > 0"),
               "zeta": ("m/s^2 or rad/s^2", "switching gain zeta, >= 0"),
               "phi": ("m or rad", "boundary-layer thickness phi of s, > 0"),
               "ratio": ("1", "exponent p/q, 1 < p/q < 2 (p, q odd positive integers)"),
               "inv_ratio": ("1", "q/p = 1 / (p/q)")},
    reciprocals={"inv_ratio": "ratio"}, free=("beta", "zeta", "phi"),
    # sig(edot)^(2 - p/q) = sig(edot)^(1/3) at p/q = 5/3: an unbounded derivative at edot = 0.
    smooth=False, alias="ntsmc_control", role="proposed", start=_ntsmc_start, layer=("zeta", "phi"),
    display=(("zeta", "zeta"), ("beta", "beta"), ("phi", "phi"))))
register(ControllerSpec(
    name="ctc", label="CTC", gains=CTCGains, inputs=_REFERENCE,
    law=lambda T, g, n: ctc_law(T.M, T.nle, T.e, T.ed, T.qdd_d, g, n),
    doc="Computed-torque law.", gains_unit="1/s, 1/s^2", gains_doc="K1 (n), K2 (n)",
    part_docs={"k1": ("1/s", "velocity-error gain K1, > 0"), "k2": ("1/s^2", "position-error gain K2, > 0")},
    free=("k1", "k2"), alias="ctc_control", start=_ctc_start, orders={"k1": 1, "k2": 2},
    display=(("k1", "K1"), ("k2", "K2"))))
register(ControllerSpec(
    name="pid", label="PID", gains=PIDGains, inputs=("q", "qd", "q_d", "qd_d", "z", "p"),
    law=lambda T, g, n: pid_law(_diag(T.M), T.grav, T.e, T.ed, T.z, g, n),
    doc="PID law, literal (scaled = 0) or inertia-scaled with gravity compensation (scaled = 1).",
    gains_doc="Kp (n), Ki (n), Kd (n), scaled (0 or 1)",
    part_docs={"kp": ("1/s^2 (scaled) or N/m, N m/rad (literal)", "proportional gain Kp, > 0"),
               "ki": ("1/s^3 (scaled) or N/(m s), N m/(rad s) (literal)", "integral gain Ki, >= 0"),
               "kd": ("1/s (scaled) or N s/m, N m s/rad (literal)", "derivative gain Kd, >= 0"),
               "scaled": ("1", "1: inertia-scaled with gravity compensation, 0: literal")},
    free=("kp", "ki", "kd"), alias="pid_control", start=_pid_start, orders={"kp": 2, "ki": 3, "kd": 1},
    display=(("kp", "Kp"), ("ki", "Ki"), ("kd", "Kd")), run_label=lambda g: f"PID ({g.form})"))
# Registered last: the paper's three keep their places in every table, and SMC's rows follow them.
register(ControllerSpec(
    name="smc", label="SMC", gains=SMCGains, inputs=_REFERENCE,
    law=lambda T, g, n: smc_law(T.M, T.nle, T.e, T.ed, T.qdd_d, g, n), sliding=True,
    doc="Conventional sliding-mode law (linear surface s = e + edot / lam, NTSMC's boundary layer).",
    gains_doc="lam (n), zeta (n), phi (n)",
    part_docs={"lam": ("1/s", "slope lam of the sliding surface s = e + edot / lam, > 0"),
               "zeta": ("m/s^2 or rad/s^2", "switching gain zeta, >= 0"),
               "phi": ("m or rad", "boundary-layer thickness phi of s, > 0")},
    # sat(s / phi) has kinks at |s| = phi but a bounded derivative (as the plant's saturation): gradients
    # exist almost everywhere, as for CTC under saturation.
    free=("lam", "zeta", "phi"), start=_smc_start, orders={"lam": 1, "zeta": 2}, layer=("zeta", "phi"),
    display=(("zeta", "zeta"), ("lam", "lambda"), ("phi", "phi"))))
