"""Tracking controllers as CasADi functions: NTSMC, computed torque, PID.

Every law is a ``casadi.Function`` registered next to the dynamics, so that
it goes through the same code generation into C. Gains are inputs (one
vector per controller), so changing them needs no new code. Controllers see
only the nominal model (parameter vector ``p``) and measured states.

NTSMC (Gambhire et al. 2020, eqs. 7, 12, 13), with e = q_d - q::

    s   = e + beta^-1 sig(edot)^(p/q)
    tau = M(q) (qdd_d + beta (q/p) sig(edot)^(2 - p/q) + zeta sat(s / phi))
          + C(q, qd) qd + g(q)

``sig(x)^a = sign(x) |x|^a`` (real for negative x; a plain ``x**(5/3)`` is
NaN there). ``sat`` is the standard boundary layer, ``s/phi`` inside
``|s| <= phi`` and ``sign(s)`` outside: the paper's eq. 13 prints the two
branches swapped. ``beta``, ``zeta`` and ``phi`` are per joint.

Computed torque: ``tau = M (qdd_d + K1 edot + K2 e) + C qd + g``.

PID: ``tau = S(q) (Kp e + Ki z + Kd edot) + w g(q)`` with ``z = int e dt``
(controller state). ``form = "literal"`` (S = I, w = 0) is the paper's law
as printed; ``form = "scaled"`` (S = diag M(q), w = 1) reads the unitless
gains as acceleration gains per joint, scaled by each joint's nominal
inertia, with gravity compensation: the reading under which one set of
gains can serve a 40 kg base and a 1.5 kg forearm alike.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from .functions import Entry, Port, Registry

__all__ = ["sig", "sat", "NTSMCGains", "CTCGains", "PIDGains", "add_controllers",
           "ntsmc_gain_vector", "ctc_gain_vector", "pid_gain_vector"]


def sig(x, a):
    """``sign(x) |x|^a``, elementwise, for CasADi or numpy arguments.

    Finite and NaN-free everywhere, including x = 0, in value and in
    CasADi derivatives: at exactly 0 the value is 0 and the derivative is
    taken as 0 (for a < 1 the true derivative is unbounded there; for a > 1
    it is 0).
    """
    if isinstance(x, (ca.SX, ca.MX, ca.DM)):
        nonzero = x != 0
        # |x| is replaced by 1 where x = 0 so that neither the power nor its
        # derivative ever sees 0^(a-1); if_else then discards that branch.
        safe = ca.if_else(nonzero, ca.fabs(x), 1)
        return ca.if_else(nonzero, ca.sign(x) * safe ** a, 0)
    x = np.asarray(x, dtype=float)
    return np.sign(x) * np.abs(x) ** a


def sat(y):
    """Boundary-layer saturation: ``y`` for ``|y| <= 1``, ``sign(y)`` outside."""
    if isinstance(y, (ca.SX, ca.MX, ca.DM)):
        return ca.fmin(ca.fmax(y, -1), 1)
    return np.clip(y, -1.0, 1.0)


@dataclass(frozen=True)
class NTSMCGains:
    """NTSMC gains; per-joint arrays (n,) or scalars. Paper defaults.

    p, q : odd positive integers with 1 < p/q < 2.
    beta : 1/s^(...) per joint, > 0.
    zeta : switching gain, in joint-acceleration units (m/s^2 or rad/s^2).
    phi : boundary-layer thickness of s, m or rad.
    """

    p: int = 5
    q: int = 3
    beta: object = 8.0
    zeta: object = 15.0
    phi: object = 0.009


@dataclass(frozen=True)
class CTCGains:
    """Computed-torque gains (paper defaults), 1/s and 1/s^2 per joint."""

    k1: object = 4.56
    k2: object = 6.32


@dataclass(frozen=True)
class PIDGains:
    """PID gains (paper defaults) and the reading of their units."""

    kp: object = 6.5
    ki: object = 3.5
    kd: object = 1.25
    form: str = "scaled"


def _per_joint(v, n: int, name: str) -> np.ndarray:
    a = np.broadcast_to(np.asarray(v, dtype=float), (n,)).copy() if np.ndim(v) == 0 else np.asarray(v, float)
    if a.shape != (n,):
        raise ValueError(f"{name} must be a scalar or have {n} entries, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be finite")
    return a


def ntsmc_gain_vector(g: NTSMCGains, n: int) -> np.ndarray:
    """[beta (n), zeta (n), phi (n), p/q, q/p] as the ``gains`` input of ``ntsmc``."""
    if not (g.p > g.q > 0 and g.p % 2 == 1 and g.q % 2 == 1 and g.p < 2 * g.q):
        raise ValueError(f"NTSMC needs odd positive integers p > q with p/q < 2, got p={g.p}, q={g.q}")
    beta, zeta, phi = (_per_joint(v, n, k) for v, k in ((g.beta, "beta"), (g.zeta, "zeta"), (g.phi, "phi")))
    if np.any(beta <= 0) or np.any(zeta < 0) or np.any(phi <= 0):
        raise ValueError("NTSMC needs beta > 0, zeta >= 0 and phi > 0")
    return np.concatenate([beta, zeta, phi, [g.p / g.q, g.q / g.p]])


def ctc_gain_vector(g: CTCGains, n: int) -> np.ndarray:
    """[K1 (n), K2 (n)] as the ``gains`` input of ``ctc``."""
    return np.concatenate([_per_joint(g.k1, n, "k1"), _per_joint(g.k2, n, "k2")])


def pid_gain_vector(g: PIDGains, n: int) -> np.ndarray:
    """[Kp (n), Ki (n), Kd (n), scaled (1)] as the ``gains`` input of ``pid``."""
    if g.form not in ("scaled", "literal"):
        raise ValueError(f"PID form must be 'scaled' or 'literal', got {g.form!r}")
    return np.concatenate([_per_joint(g.kp, n, "kp"), _per_joint(g.ki, n, "ki"), _per_joint(g.kd, n, "kd"),
                           [1.0 if g.form == "scaled" else 0.0]])


def add_controllers(reg: Registry, n: int) -> Registry:
    """Register ``ntsmc``, ``ctc`` and ``pid`` built on the registry's M, Cqd, g."""
    M_f, h_f, g_f = reg["M"].function, reg["Cqd"].function, reg["g"].function
    npar = M_f.size1_in(1)
    q, qd, q_d, qd_d, qdd_d = (ca.SX.sym(k, n) for k in ("q", "qd", "q_d", "qd_d", "qdd_d"))
    z = ca.SX.sym("z", n)
    p = ca.SX.sym("p", npar)
    M, h, g = M_f(q, p), h_f(q, qd, p), g_f(q, p)
    e, ed = q_d - q, qd_d - qd

    P = {
        "q": Port("q", (n, 1), "m or rad", "measured joint positions"),
        "qd": Port("qd", (n, 1), "m/s or rad/s", "measured joint velocities"),
        "q_d": Port("q_d", (n, 1), "m or rad", "reference positions"),
        "qd_d": Port("qd_d", (n, 1), "m/s or rad/s", "reference velocities"),
        "qdd_d": Port("qdd_d", (n, 1), "m/s^2 or rad/s^2", "reference accelerations"),
        "z": Port("z", (n, 1), "m s or rad s", "PID integral of e"),
        "p": Port("p", (npar, 1), "see the parameter table", "nominal parameter vector"),
    }
    tau_port = Port("tau", (n, 1), "N or N m", "commanded joint forces")

    # NTSMC
    gn = ca.SX.sym("gains", 3 * n + 2)
    beta, zeta, phi = gn[:n], gn[n:2 * n], gn[2 * n:3 * n]
    a, inv_a = gn[3 * n], gn[3 * n + 1]
    s = e + sig(ed, a) / beta
    v = qdd_d + beta * inv_a * sig(ed, 2 - a) + zeta * sat(s / phi)
    tau = ca.mtimes(M, v) + h + g
    f = ca.Function("ntsmc", [q, qd, q_d, qd_d, qdd_d, p, gn], [tau, s],
                    ["q", "qd", "q_d", "qd_d", "qdd_d", "p", "gains"], ["tau", "s"])
    gains_doc = Port("gains", (3 * n + 2, 1), "see doc", "beta (n), zeta (n), phi (n), p/q, q/p",
                     tuple(ntsmc_gain_vector(NTSMCGains(), n)))
    reg.add(Entry(f, "NTSMC law (paper eqs. 7, 12, 13, standard boundary layer).",
                  (P["q"], P["qd"], P["q_d"], P["qd_d"], P["qdd_d"], P["p"], gains_doc),
                  (tau_port, Port("s", (n, 1), "m or rad", "sliding variables")), "ntsmc_control"))

    # CTC
    gc = ca.SX.sym("gains", 2 * n)
    tau = ca.mtimes(M, qdd_d + gc[:n] * ed + gc[n:] * e) + h + g
    f = ca.Function("ctc", [q, qd, q_d, qd_d, qdd_d, p, gc], [tau],
                    ["q", "qd", "q_d", "qd_d", "qdd_d", "p", "gains"], ["tau"])
    reg.add(Entry(f, "Computed-torque law.",
                  (P["q"], P["qd"], P["q_d"], P["qd_d"], P["qdd_d"], P["p"],
                   Port("gains", (2 * n, 1), "1/s, 1/s^2", "K1 (n), K2 (n)",
                        tuple(ctc_gain_vector(CTCGains(), n)))), (tau_port,), "ctc_control"))

    # PID
    gp = ca.SX.sym("gains", 3 * n + 1)
    w = gp[3 * n]
    scale = w * ca.diag(M) + (1 - w)
    tau = scale * (gp[:n] * e + gp[n:2 * n] * z + gp[2 * n:3 * n] * ed) + w * g
    f = ca.Function("pid", [q, qd, q_d, qd_d, z, p, gp], [tau],
                    ["q", "qd", "q_d", "qd_d", "z", "p", "gains"], ["tau"])
    reg.add(Entry(f, "PID law, literal (scaled = 0) or inertia-scaled with gravity compensation (scaled = 1).",
                  (P["q"], P["qd"], P["q_d"], P["qd_d"], P["z"], P["p"],
                   Port("gains", (3 * n + 1, 1), "see doc", "Kp (n), Ki (n), Kd (n), scaled (0 or 1)",
                        tuple(pid_gain_vector(PIDGains(), n)))),
                  (tau_port,), "pid_control"))
    return reg
