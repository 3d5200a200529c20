"""Reference trajectories: a closed task-space path resolved into joint space.

The end effector follows a closed 3-D figure-eight with two vertical bumps
that starts and ends at its initial position, long enough that the base has
to travel::

    p(s) = p0 + [a sin(2 pi s), b sin(4 pi s), c (1 - cos(4 pi s)) / 2]

timed by the quintic ``s(t) = 10 u^3 - 15 u^4 + 6 u^5`` (u = t/T), so
velocity and acceleration are zero at both ends.

Redundancy (7 joints, 3 task coordinates) is resolved at acceleration level
with a damped pseudo-inverse and a null-space posture term::

    qdd = J+ (pdd - Jdot qd + Kd (pd - J qd) + Kp (p - fk(q)))
          + (I - J+ J) (Kn (q_rest - q) - Dn qd)

integrated offline by RK4 in CasADi. ``q_d``, ``qd_d`` and ``qdd_d`` are
then mutually consistent by construction (``qdd_d`` is the right-hand side
at each sample), and the task-space feedback keeps ``fk(q_d)`` on the path
to well below 1e-6 m.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from .rk4 import rk4

__all__ = ["PathSpec", "Reference", "path_position", "resolve", "BREAKDOWN_SPEED"]

#: A reference joint speed beyond this (m/s or rad/s) means the resolution ran away at a singularity.
BREAKDOWN_SPEED = 1e3


@dataclass(frozen=True)
class PathSpec:
    """The task-space path.

    Parameters
    ----------
    duration : float
        s, 15-30 s for the paper's study.
    amplitude : (3,) tuple of float
        a, b, c in m (x, y, z extent of the figure-eight).
    q_rest : tuple of float
        Start and null-space posture (m or rad per joint).
    """

    duration: float = 20.0
    amplitude: tuple = (0.8, 0.4, 0.1)
    q_rest: tuple = (0.0, 0.0, 0.0, 0.2, 0.0, 0.6, 0.9)


@dataclass
class Reference:
    """A sampled joint-space reference.

    Attributes
    ----------
    t : (N + 1,) array, s
    q, qd, qdd : (N + 1, n) arrays
    p, pd, pdd : (N + 1, 3) arrays
        The task-space path and its derivatives, m, m/s, m/s^2.
    fk_error : float
        max |fk(q_d(t)) - p(t)| over the samples, m (NaN when the resolution broke down).
    breakdown : dict or None
        Where the resolution broke down (a state went NaN or Inf, or a joint's speed beyond
        :data:`BREAKDOWN_SPEED`), else None: ``t`` (s, the first bad sample), ``joint`` (index of the
        joint that ran away: the fastest one just before), ``sigma_min`` (the smallest singular value
        of the 3 x n Jacobian over the good samples, m per unit of q) and ``t_sigma_min`` (s, where).
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    p: np.ndarray
    pd: np.ndarray
    pdd: np.ndarray
    fk_error: float
    breakdown: dict | None = None

    def time_at_fraction(self, fraction: float, duration: float) -> float:
        """Time, s, at which the path parameter s(t) reaches ``fraction`` (0..1) of the path.

        Parameters
        ----------
        fraction : float
            Value of the path parameter s, 0 (start) to 1 (end).
        duration : float
            Duration T of the path, s.

        Returns
        -------
        float
            The time t in [0, T], s, from the quintic timing law inverted numerically.
        """
        u = np.linspace(0.0, 1.0, 100001)
        return float(np.interp(fraction, 10 * u**3 - 15 * u**4 + 6 * u**5, u) * duration)


def _timing(t, T):
    u = t / T
    s = 10 * u**3 - 15 * u**4 + 6 * u**5
    sd = (30 * u**2 - 60 * u**3 + 30 * u**4) / T
    sdd = (60 * u - 180 * u**2 + 120 * u**3) / T**2
    return s, sd, sdd


def path_position(t, spec: PathSpec, p0):
    """p(t), pd(t), pdd(t) of the path (CasADi or numpy ``t``), each (3,).

    Parameters
    ----------
    t : float, (k,) array, or casadi.SX/MX
        Time, s.
    spec : PathSpec
        Duration and amplitudes of the path.
    p0 : (3,) array
        Start (and end) position of the end effector, m, world frame.

    Returns
    -------
    p, pd, pdd : (3,) arrays, (3, k) for an array ``t``, or (3, 1) CasADi columns
        Position, velocity and acceleration, m, m/s, m/s^2.
    """
    lib = ca if isinstance(t, (ca.SX, ca.MX)) else np
    T = spec.duration
    a, b, c = spec.amplitude
    s, sd, sdd = _timing(t, T)
    w = 2 * np.pi
    # Shape functions of s and their first two derivatives.
    f = [a * lib.sin(w * s), b * lib.sin(2 * w * s), c * (1 - lib.cos(2 * w * s)) / 2]
    f1 = [a * w * lib.cos(w * s), 2 * b * w * lib.cos(2 * w * s), c * w * lib.sin(2 * w * s)]
    f2 = [-a * w**2 * lib.sin(w * s), -4 * b * w**2 * lib.sin(2 * w * s), 2 * c * w**2 * lib.cos(2 * w * s)]
    p = [p0[i] + f[i] for i in range(3)]
    pd = [f1[i] * sd for i in range(3)]
    pdd = [f2[i] * sd**2 + f1[i] * sdd for i in range(3)]
    if lib is ca:
        return ca.vertcat(*p), ca.vertcat(*pd), ca.vertcat(*pdd)
    return np.array(p), np.array(pd), np.array(pdd)


def resolve(registry, params: np.ndarray, spec: PathSpec, dt: float, substeps: int = 4,
            kp: float = 2500.0, kd: float = 100.0, kn: float = 4.0, dn: float = 4.0,
            damping: float = 1e-4) -> Reference:
    """Joint-space reference along the path, sampled every ``dt`` seconds.

    Parameters
    ----------
    registry : mmgen.functions.Registry
        Needs ``fk`` and ``jacobian``.
    params : (np,) array
        Parameter vector (the kinematics do not depend on it, but the
        functions take it).
    spec : PathSpec
    dt : float
        Sample time, s (the controller period).
    substeps : int
        RK4 steps per sample.
    kp, kd : float
        Task-space feedback, 1/s^2 and 1/s (keeps fk on the path).
    kn, dn : float
        Null-space posture stiffness and damping, 1/s^2 and 1/s.
    damping : float
        Damping of the pseudo-inverse.

    Returns
    -------
    Reference
        ``round(duration / dt) + 1`` samples, starting at rest at ``q_rest``.

    Raises
    ------
    ValueError
        If ``spec.q_rest`` does not have one entry per joint.
    """
    fk_f, J_f = registry["fk"].function, registry["jacobian"].function
    n = J_f.size2_out(0)
    q_rest = np.asarray(spec.q_rest, dtype=float)
    if q_rest.shape != (n,):
        raise ValueError(f"path q_rest must have {n} entries, got {q_rest.shape}")
    p0 = np.array(fk_f(q_rest, params)).ravel()
    N = int(round(spec.duration / dt))
    t = ca.SX.sym("t")
    q, qd = ca.SX.sym("q", n), ca.SX.sym("qd", n)
    P = ca.DM(params)
    p_ref, pd_ref, pdd_ref = path_position(t, spec, p0)
    J = J_f(q, P)
    x = fk_f(q, P)
    Jdqd = ca.jtimes(ca.mtimes(J, qd), q, qd)
    Jp = ca.mtimes(J.T, ca.solve(ca.mtimes(J, J.T) + damping**2 * ca.SX.eye(3), ca.SX.eye(3)))
    task = pdd_ref - Jdqd + kd * (pd_ref - ca.mtimes(J, qd)) + kp * (p_ref - x)
    null = ca.SX.eye(n) - ca.mtimes(Jp, J)
    qdd = ca.mtimes(Jp, task) + ca.mtimes(null, kn * (q_rest - q) - dn * qd)
    rhs = ca.Function("rhs", [t, ca.vertcat(q, qd)], [ca.vertcat(qd, qdd)])

    X = ca.SX.sym("X", 2 * n)
    tk = ca.SX.sym("tk")
    step = ca.Function("ref_step", [X, tk], [rk4(rhs, tk, X, dt, substeps), rhs(tk, X)[n:]])
    times = np.arange(N + 1) * dt
    roll = step.mapaccum("ref_roll", N + 1)
    x0 = np.concatenate([q_rest, np.zeros(n)])
    xs, qdds = roll(x0, times[None, :])
    xs, qdds = np.array(xs), np.array(qdds)
    # xs[:, k] is the state after step k; the state at sample k is before it.
    states = np.hstack([x0[:, None], xs[:, :-1]])
    qs, qds = states[:n].T, states[n:].T
    pp, ppd, ppdd = (np.array(v).T for v in path_position(times, spec, p0))
    fk_vals = np.array(fk_f.map(N + 1)(qs.T, params)).T
    err = float(np.max(np.linalg.norm(fk_vals - pp, axis=1)))
    bad = ~np.isfinite(states).all(axis=0) | (np.abs(np.nan_to_num(qds, nan=np.inf)) > BREAKDOWN_SPEED).any(axis=1)
    breakdown = None
    if bad.any():
        # The damped pseudo-inverse keeps qdd finite through a singularity only for a while: name where the
        # Jacobian lost rank and which joint ran away, instead of a NaN distance.
        k = int(np.argmax(bad))
        good = max(k, 1)
        speeds = np.abs(qds[good - 1])
        joint = int(np.nanargmax(np.where(np.isfinite(speeds), speeds, -1.0)))
        stride = max(1, good // 2000)  # a few thousand samples are enough to locate the rank loss
        sample = np.arange(0, good, stride)
        Js = np.array(J_f.map(len(sample))(qs[sample].T, params)).reshape(3, len(sample), n)
        sig = np.array([np.linalg.svd(Js[:, j, :], compute_uv=False)[-1] for j in range(len(sample))])
        m = int(np.argmin(sig))
        breakdown = {"t": float(times[k]), "joint": joint, "sigma_min": float(sig[m]),
                     "t_sigma_min": float(times[sample[m]])}
        err = float("nan")
    return Reference(t=times, q=qs, qd=qds, qdd=qdds.T, p=pp, pd=ppd, pdd=ppdd, fk_error=err, breakdown=breakdown)
