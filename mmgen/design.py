"""The paper's sliding condition (eq. 21), evaluated and used to choose zeta.

With the nominal model (hats) in the law and the true plant
``M qdd + C qd + g + tau_f = tau + J^T delta``, the NTSMC closed loop is

    edd = -(beta (q/p) sig(edot)^(2 - p/q) + zeta sat(s/phi)) - d,
    d   = M^-1 [(Mhat - M) v + (Chat - C) qd + (ghat - g) - tau_f + J^T delta],

with ``v`` the commanded acceleration. Sliding holds on joint i while
``zeta_i > |d_i|`` (paper eq. 21 with the mismatch written out). This module
evaluates ``|d_i|`` along the reference with ``v = qdd_d``, over the
scenario's envelope (both ends of the uncertainty range, payload 0 and the
design mass, every direction of the eq. 23 force, friction), reports the
margin ``max |d_i| / zeta_i`` and designs ``zeta_i = margin * max |d_i|``.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

__all__ = ["lumped_function", "Bound", "bound", "observed_ratio", "scaled_params"]

#: Directions of the eq. 23 force sampled over one period of w_d t.
N_PHASES = 16
#: Reference samples at which the bound is evaluated.
N_SAMPLES = 400


def lumped_function(reg, n: int) -> ca.Function:
    """``d(q, qd, v, p_true, p_nom, delta, friction_on)``: the lumped disturbance through M^-1, (n,)."""
    M_f, h_f, g_f, fr_f, J_f = (reg[k].function for k in ("M", "Cqd", "g", "friction", "jacobian"))
    npar = M_f.size1_in(1)
    q, qd, v = ca.SX.sym("q", n), ca.SX.sym("qd", n), ca.SX.sym("v", n)
    pt, pn = ca.SX.sym("p_true", npar), ca.SX.sym("p_nom", npar)
    delta, fon = ca.SX.sym("delta", 3), ca.SX.sym("friction_on")
    M, Mh = M_f(q, pt), M_f(q, pn)
    bracket = (ca.mtimes(Mh - M, v) + h_f(q, qd, pn) - h_f(q, qd, pt) + g_f(q, pn) - g_f(q, pt)
               - fon * fr_f(qd, pt) + ca.mtimes(J_f(q, pt).T, delta))
    return ca.Function("lumped", [q, qd, v, pt, pn, delta, fon], [ca.solve(M, bracket)],
                       ["q", "qd", "v", "p_true", "p_nom", "delta", "friction_on"], ["d"])


def scaled_params(robot, factor, rng=None) -> np.ndarray:
    """Parameter vector with every link's mass and inertia tensor scaled.

    ``factor``: a number (one factor for all), or ``"random:<range>"`` with
    ``rng`` (one uniform factor in [1 - range, 1 + range] per link mass and
    per link inertia tensor; tensors are scaled whole so they stay physical).
    Centres of mass (geometry) are kept.
    """
    lay = robot.layout
    p = robot.params.copy()
    links = [j.link.name for j in robot.spec.joints if not j.link.massless]
    for name in links:
        if isinstance(factor, str):
            r = float(factor.split(":")[1])
            fm, fi = rng.uniform(1 - r, 1 + r, 2)
        else:
            fm = fi = float(factor)
        p[lay.index(f"{name}.mass")] *= fm
        for k in ("ixx", "iyy", "izz", "ixy", "ixz", "iyz"):
            p[lay.index(f"{name}.{k}")] *= fi
    return p


@dataclass
class Bound:
    """max |d_i| over the envelope, per joint, and where it came from."""

    per_joint: np.ndarray       # (n,)
    factor_of_max: np.ndarray   # (n,) uncertainty factor at the maximum
    payload_of_max: np.ndarray  # (n,) kg
    cases: dict                 # (factor, payload kg) -> (n,) max |d_i| for that case


def bound(robot, reg, ref, factors, payload_masses, amplitude: float, friction: bool,
          samples: int = N_SAMPLES) -> Bound:
    """Largest |d_i| along the reference over the envelope (see module docstring).

    The frequency w_d only sets how fast the force direction turns; the
    envelope of all directions covers every w_d and t.
    """
    n = robot.n
    f = lumped_function(reg, n)
    idx = np.round(np.linspace(0, len(ref.t) - 1, samples)).astype(int)
    phases = np.linspace(0, 2 * np.pi, N_PHASES, endpoint=False)
    deltas = amplitude * np.stack([np.cos(phases), np.sin(phases), np.cos(phases)])
    K = len(idx) * N_PHASES
    Q = np.repeat(ref.q[idx], N_PHASES, axis=0).T
    QD = np.repeat(ref.qd[idx], N_PHASES, axis=0).T
    V = np.repeat(ref.qdd[idx], N_PHASES, axis=0).T
    D = np.tile(deltas, (1, len(idx)))
    fm = f.map(K)
    p_nom = robot.params
    pi = robot.layout.index("payload.mass")
    best = np.zeros(n)
    fac = np.zeros(n)
    pay = np.zeros(n)
    cases = {}
    for factor in factors:
        for m in payload_masses:
            pt = scaled_params(robot, factor)
            pt[pi] = m
            d = np.abs(np.array(fm(Q, QD, V, pt, p_nom, D, float(friction)))).max(axis=1)
            cases[(factor, m)] = d
            upd = d > best
            best[upd], fac[upd], pay[upd] = d[upd], factor, m
    return Bound(per_joint=best, factor_of_max=fac, payload_of_max=pay, cases=cases)


def observed_ratio(robot, reg, roll, ref_qdd, p_true, amplitude: float, w_d: float, friction: bool,
                   zeta: np.ndarray) -> np.ndarray:
    """max_t |d_i(t)| / zeta_i along a simulated run (its states, payload and force)."""
    n = robot.n
    f = lumped_function(reg, n)
    N = len(roll.t)
    idx = np.arange(0, N, max(1, N // 2000))
    pi = robot.layout.index("payload.mass")
    t = roll.t[idx]
    D = amplitude * np.stack([np.cos(w_d * t), np.sin(w_d * t), np.cos(w_d * t)])
    out = np.zeros(n)
    for m in np.unique(roll.payload[idx]):
        sel = roll.payload[idx] == m
        pt = p_true.copy()
        pt[pi] = m
        k = int(sel.sum())
        d = np.array(f.map(k)(roll.q[idx][sel].T, roll.qd[idx][sel].T, ref_qdd[idx][sel].T, pt, robot.params,
                              D[:, sel], float(friction)))
        out = np.maximum(out, np.abs(d).max(axis=1))
    return out / np.maximum(zeta, 1e-300)
