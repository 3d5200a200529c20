"""Tracking indices in two conventions, effort and chattering.

Continuous (integrals by the trapezoidal rule over the logged ticks):
``RMS = sqrt(1/T int e^2 dt)``, ``IAE = int |e| dt``, ``ITAE = int t |e| dt``.

Paper (Table 1 of Gambhire et al.): plain sums over output samples, ITAE
weighted by the sample index, on ``PAPER_SAMPLES`` samples evenly spread
over the run. The paper does not say so; its own numbers imply it (IAE/RMS
reaches 905, impossible for an integral over 20 s, and ITAE/IAE is about
N/2 for N of about 1000; see docs/paper.md).
"""

from __future__ import annotations

import numpy as np

__all__ = ["PAPER_SAMPLES", "TRACKING_FROM", "TIE_RTOL", "continuous_indices", "paper_indices", "effort",
           "chattering", "task_indices", "limit_indices"]

PAPER_SAMPLES = 1000
#: s: where tracking begins and the start-up transient (the initial offset's) ends: the default window of the
#: tuner's cost and chattering constraint (:attr:`mmgen.study.tune.TuneOptions.settle`) and the tables'
#: tracking-window columns.
TRACKING_FROM = 0.5
#: Indices within this fraction of each other are a tie in the summaries: a 0.3 % lead decides nothing that a
#: change of seed, machine or tuning path would not reverse.
TIE_RTOL = 0.01


def _trapz(y, t):
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(t)))


def continuous_indices(t: np.ndarray, e: np.ndarray) -> dict:
    """RMS, IAE, ITAE of a signal ``e(t)`` as integrals over ``t``.

    Parameters
    ----------
    t : (N,) array
        s.
    e : (N,) array
        The signal (m for task-space errors).
    """
    T = t[-1] - t[0]
    return {"RMS": float(np.sqrt(_trapz(e**2, t) / T)), "IAE": _trapz(np.abs(e), t),
            "ITAE": _trapz((t - t[0]) * np.abs(e), t)}


def paper_indices(e: np.ndarray, samples: int = PAPER_SAMPLES) -> dict:
    """RMS, IAE, ITAE as sums over ``samples`` evenly spaced samples (index k = 1..N).

    Parameters
    ----------
    e : (N,) array
    samples : int
    """
    idx = np.round(np.linspace(0, len(e) - 1, samples)).astype(int)
    s = np.abs(e[idx])
    k = np.arange(1, samples + 1)
    return {"RMS": float(np.sqrt(np.mean(s**2))), "IAE": float(np.sum(s)), "ITAE": float(np.sum(k * s))}


def effort(t: np.ndarray, tau: np.ndarray) -> float:
    """Control effort ``int |tau|^2 dt``, N^2 s (all joints).

    Parameters
    ----------
    t : (N,) array
        s.
    tau : (N, n) array
        N or N m.
    """
    return _trapz(np.sum(tau**2, axis=1), t)


def chattering(tau: np.ndarray) -> float:
    """Total variation of the commanded forces, ``sum_k |tau_{k+1} - tau_k|`` over joints, N.

    Parameters
    ----------
    tau : (N, n) array
    """
    return float(np.sum(np.abs(np.diff(tau, axis=0))))


def task_indices(t: np.ndarray, err: np.ndarray) -> dict:
    """Both conventions for the x, y, z components of a task-space error.

    Parameters
    ----------
    t : (N,) array
        s.
    err : (N, 3) array
        m.

    Returns
    -------
    dict
        ``out[axis][convention]`` -> {"RMS", "IAE", "ITAE"}.
    """
    out = {}
    for i, axis in enumerate("xyz"):
        out[axis] = {"continuous": continuous_indices(t, err[:, i]), "paper": paper_indices(err[:, i])}
    return out


def _longest_run(mask: np.ndarray) -> int:
    """Longest run of consecutive True values in a 1-D boolean array."""
    edges = np.diff(np.concatenate([[0], np.asarray(mask, dtype=np.int8), [0]]))
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    return int((ends - starts).max()) if starts.size else 0


def limit_indices(roll, dt: float, tracking_from: float = TRACKING_FROM) -> dict:
    """How often and how long each joint saturates, and how often it meets an end stop.

    Parameters
    ----------
    roll : mmgen.sim.Rollout
        With ``tau`` (commanded), ``effort``, ``lower``, ``upper`` and ``q``.
    dt : float
        Controller period, s.
    tracking_from : float
        s: where the tracking window of the ``*_tracking`` entries begins.

    Returns
    -------
    dict
        Per joint (lists of n): ``peak_tau_over_limit`` (max |tau| / effort,
        None without a limit), ``saturated_percent`` (% of ticks with
        |tau| > effort), ``longest_saturation_s``, ``limit_contacts`` (times a
        joint went beyond a position limit), ``max_overshoot`` (m or rad
        beyond a limit); and over joints: ``max_peak_tau_over_limit``,
        ``max_saturated_percent``, ``total_limit_contacts``; over the tracking window ``t >= tracking_from``
        (the start-up transient left out): ``max_peak_tau_over_limit_tracking`` and ``chattering_tracking``
        (N, :func:`chattering` there).
    """
    n, N = roll.q.shape[1], roll.q.shape[0]
    effort_ = np.asarray(roll.effort, float)
    upper, lower = np.asarray(roll.upper, float), np.asarray(roll.lower, float)
    # A sweep computes this for every rollout: joint by joint over strided columns it cost a tenth of the
    # rollout. One contiguous row per joint (the transposes) makes every reduction a fast one; counts, maxima
    # and minima do not depend on the order, so the numbers are those of the column-by-column code.
    abs_tau = np.abs(roll.tau).T.copy()  # (n, N)
    qt = np.ascontiguousarray(roll.q.T)
    peak = abs_tau.max(axis=1)
    over = abs_tau > effort_[:, None]
    n_over = np.count_nonzero(over, axis=1)
    beyond = (qt > upper[:, None]) | (qt < lower[:, None])
    entries = np.count_nonzero(beyond[:, 1:] & ~beyond[:, :-1], axis=1) + beyond[:, 0]
    # q - upper rises with q and lower - q falls, rounding included: their maxima over the ticks are those at
    # the largest and the smallest q.
    overshoot = np.maximum(qt.max(axis=1) - upper, lower - qt.min(axis=1))
    longest = [_longest_run(over[i]) if n_over[i] else 0 for i in range(n)]
    limited = np.isfinite(effort_)
    out = {"peak_tau_over_limit": [float(peak[i] / effort_[i]) if limited[i] else None for i in range(n)],
           "saturated_percent": [float(100 * (n_over[i] / N)) for i in range(n)],
           "longest_saturation_s": [float(longest[i] * dt) for i in range(n)],
           "limit_contacts": [int(v) for v in entries],
           "max_overshoot": [float(max(v, 0.0)) for v in overshoot]}
    peaks = [v for v in out["peak_tau_over_limit"] if v is not None]
    out["max_peak_tau_over_limit"] = max(peaks) if peaks else None
    out["max_saturated_percent"] = max(out["saturated_percent"])
    out["total_limit_contacts"] = int(sum(out["limit_contacts"]))
    k0 = int(np.ceil(tracking_from / dt - 1e-9))
    window = k0 <= len(roll.tau) - 2  # a run too short for the window has no tracking entries
    if limited.any() and window:
        # |tau| / effort rises with |tau| for a positive effort: its largest value is the largest |tau|'s.
        ratio = abs_tau[limited, k0:].max(axis=1) / effort_[limited] if (effort_[limited] > 0).all() \
            else abs_tau[limited, k0:] / effort_[limited][:, None]
        out["max_peak_tau_over_limit_tracking"] = float(np.max(ratio))
    else:
        out["max_peak_tau_over_limit_tracking"] = None
    out["chattering_tracking"] = chattering(roll.tau[k0:]) if window else None
    return out
