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

from ..model.environment import disturbance_force

__all__ = ["lumped_function", "Bound", "bound", "observed_ratio", "scaled_params", "Uniform",
           "RandomPerLink", "UncertaintyFactor"]

#: Directions of the eq. 23 force sampled over one period of w_d t.
N_PHASES = 16
#: Reference samples at which the bound is evaluated.
N_SAMPLES = 400


@dataclass(frozen=True)
class Uniform:
    """One factor for every link mass and inertia tensor of the true plant.

    Parameters
    ----------
    value : float
        Multiplies every link mass and inertia tensor (1 is the nominal model).
    """

    value: float

    def __str__(self) -> str:
        return f"{self.value:g}"


@dataclass(frozen=True)
class RandomPerLink:
    """A uniform random factor in [1 - range, 1 + range] per link mass and per inertia tensor.

    Parameters
    ----------
    range : float
        Half-width of the interval, as a fraction (0.2 is +-20 %).
    """

    range: float

    def __str__(self) -> str:
        return f"random +-{100 * self.range:g} % per link"


#: The typed uncertainty factor of a run.
UncertaintyFactor = Uniform | RandomPerLink


def lumped_function(reg, n: int) -> ca.Function:
    """``d(q, qd, v, p_true, p_nom, delta, friction_on)``: the lumped disturbance through M^-1, (n,).

    Parameters
    ----------
    reg : Registry
        The dynamics functions; ``M``, ``Cqd``, ``g``, ``friction`` and ``jacobian`` are used.
    n : int
        Number of joints.

    Returns
    -------
    casadi.Function
        Named ``"lumped"``, with inputs ``q``, ``qd``, ``v`` (n,), ``p_true``, ``p_nom`` (np,),
        ``delta`` (3,) N and ``friction_on`` (0 or 1), and output ``d`` (n,), m/s^2 or rad/s^2.
    """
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


def scaled_params(layout, factor: UncertaintyFactor, rng=None) -> np.ndarray:
    """The default parameter vector with every link's mass and inertia tensor scaled.

    Parameters
    ----------
    layout : mmgen.model.ParamLayout
    factor : Uniform or RandomPerLink
    rng : numpy.random.Generator
        Needed for :class:`RandomPerLink`.

    Returns
    -------
    (np,) array
        Centres of mass (geometry) are kept; tensors are scaled whole so
        they stay physical.
    """
    k = len(layout.links)
    if isinstance(factor, RandomPerLink):
        if rng is None:
            raise ValueError("RandomPerLink factors need a seeded rng")
        draws = rng.uniform(1 - factor.range, 1 + factor.range, (k, 2))
        fm, fi = draws[:, 0], draws[:, 1]
    elif isinstance(factor, Uniform):
        fm = fi = np.full(k, float(factor.value))
    else:
        raise TypeError(f"factor must be Uniform or RandomPerLink, got {factor!r}")
    return layout.scale_inertial(layout.values, fm, fi)


@dataclass
class Bound:
    """max |d_i| over the envelope, per joint, and where it came from.

    Attributes
    ----------
    per_joint : (n,) array
    factor_of_max : (n,) array
        Uniform uncertainty factor at the maximum.
    payload_of_max : (n,) array, kg
    cases : dict
        (factor, payload kg) -> (n,) max |d_i| for that case.
    """

    per_joint: np.ndarray
    factor_of_max: np.ndarray
    payload_of_max: np.ndarray
    cases: dict


def bound(reg, layout, ref, factors, payload_masses, amplitude: float, friction: bool,
          samples: int = N_SAMPLES) -> Bound:
    """Largest |d_i| along the reference over the envelope (see module docstring).

    Parameters
    ----------
    reg : Registry
        The dynamics functions.
    layout : mmgen.model.ParamLayout
    ref : object with arrays ``t`` (N,), ``q``, ``qd``, ``qdd`` (N, n)
        The joint-space reference.
    factors : sequence of float
        Uniform uncertainty factors of the envelope.
    payload_masses : sequence of float, kg
    amplitude : float, N
    friction : bool
    samples : int
        Number of reference instants, spread evenly over ``ref.t``, at which ``d`` is evaluated
        (each at 16 directions of the eq. 23 force).

    Returns
    -------
    Bound

    Notes
    -----
    The frequency w_d only sets how fast the force direction turns; the
    envelope of all directions covers every w_d and t.
    """
    n = ref.q.shape[1]
    f = lumped_function(reg, n)
    idx = np.round(np.linspace(0, len(ref.t) - 1, samples)).astype(int)
    phases = np.linspace(0, 2 * np.pi, N_PHASES, endpoint=False)
    deltas = disturbance_force(phases, amplitude, 1.0)
    K = len(idx) * N_PHASES
    Q = np.repeat(ref.q[idx], N_PHASES, axis=0).T
    QD = np.repeat(ref.qd[idx], N_PHASES, axis=0).T
    V = np.repeat(ref.qdd[idx], N_PHASES, axis=0).T
    D = np.tile(deltas, (1, len(idx)))
    fm = f.map(K)
    p_nom = layout.values
    best, fac, pay = np.zeros(n), np.zeros(n), np.zeros(n)
    cases = {}
    for factor in factors:
        for m in payload_masses:
            pt = layout.with_payload(scaled_params(layout, Uniform(factor)), m)
            d = np.abs(np.array(fm(Q, QD, V, pt, p_nom, D, float(friction)))).max(axis=1)
            cases[(factor, m)] = d
            upd = d > best
            best[upd], fac[upd], pay[upd] = d[upd], factor, m
    return Bound(per_joint=best, factor_of_max=fac, payload_of_max=pay, cases=cases)


def observed_ratio(reg, layout, roll, ref_qdd, p_true, env, zeta: np.ndarray) -> np.ndarray:
    """max_t |d_i(t)| / zeta_i along a simulated run (its states, payload and force).

    Parameters
    ----------
    reg : Registry
    layout : mmgen.model.ParamLayout
    roll : object with ``t`` (N,), ``q``, ``qd`` (N, n) and ``payload`` (N,)
    ref_qdd : (N, n) reference accelerations
    p_true : (np,) plant parameters
    env : mmgen.model.Environment
    zeta : (n,) switching gains

    Returns
    -------
    (n,) array
    """
    n = roll.q.shape[1]
    f = lumped_function(reg, n)
    N = len(roll.t)
    idx = np.arange(0, N, max(1, N // 2000))
    t = roll.t[idx]
    D = disturbance_force(t, env.disturbance_amplitude, env.disturbance_frequency)
    out = np.zeros(n)
    for m in np.unique(roll.payload[idx]):
        sel = roll.payload[idx] == m
        pt = layout.with_payload(p_true, m)
        k = int(sel.sum())
        d = np.array(f.map(k)(roll.q[idx][sel].T, roll.qd[idx][sel].T, ref_qdd[idx][sel].T, pt, layout.values,
                              D[:, sel], float(env.friction)))
        out = np.maximum(out, np.abs(d).max(axis=1))
    return out / np.maximum(zeta, 1e-300)
