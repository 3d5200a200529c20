"""Forward sensitivities of a compiled rollout with respect to log-gains.

For gain tuning (:mod:`mmgen.study.tune`) a rollout is differentiated
through CasADi's forward mode over the closed-loop step: the step is
augmented with the sensitivity matrix ``S = dx/dtheta`` (3n x k) of its
state, ``theta = log(g[free])`` the k gains tuned, and

    S_next = d x_next/dx S + d x_next/dg diag(g[free])

is built by ``casadi.jtimes`` with k directions, then rolled out by the same
``mapaccum`` and compiled like every rollout. Each tick also reports
``dtau/dtheta`` and ``dee/dtheta``, so the derivative of any index built
from the logs (ITAE, peak torque, chattering, limit margins) follows by the
chain rule in numpy. One sensitivity rollout costs about ``k`` plain ones
(measured in BENCHMARKS.md); reverse mode over the ``mapaccum`` tower was
measured slower here, even for four outputs.

Where the law is not differentiable (NTSMC's ``sig(edot)^(1/3)`` has an
unbounded derivative at ``edot = 0``; ``sat`` and the saturation have
kinks) the sensitivities are those of the branch taken, and may be huge:
the tuner says so and prefers its derivative-free method there.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..model.environment import Environment, PlantLimits

__all__ = ["Sensitivities", "sensitivity_step", "run_sensitivities"]


@dataclass
class Sensitivities:
    """Per-tick derivatives of a rollout's logs with respect to ``theta = log(g[free])``.

    Attributes
    ----------
    free : tuple of int
        Positions in the gain vector of the k gains differentiated.
    dq : (N, n, k) array
        d q / d theta at each tick (state before the tick, like ``Rollout.q``).
    dtau : (N, n, k) array
        d tau (commanded) / d theta.
    dee : (N, 3, k) array
        d ee / d theta, m.
    wall_seconds : float
        Wall time of the compiled call, s.
    """

    free: tuple
    dq: np.ndarray
    dtau: np.ndarray
    dee: np.ndarray
    wall_seconds: float


def sensitivity_step(step: ca.Function, n: int, gain_offset: int, free: tuple) -> ca.Function:
    """The closed-loop step augmented with forward sensitivities.

    Parameters
    ----------
    step : casadi.Function
        :func:`mmgen.sim.build_step`'s step ``[x, c], ref, noise, m, t -> [x_next, c], tau, s, e, ee, tau_applied``.
    n : int
        Joints.
    gain_offset : int
        Position of the gain vector inside ``[x, c]``.
    free : tuple of int
        Positions in the gain vector of the gains differentiated (k).

    Returns
    -------
    casadi.Function
        ``[x, c, vec(S)], ref, noise, m, t -> [x_next, c, vec(S_next)], tau, ee, vec(dtau), vec(dee)``
        with ``S`` (3n x k) column-major.
    """
    k = len(free)
    xc = ca.SX.sym("x_consts", step.size1_in(0))
    ins = [xc] + [ca.SX.sym(step.name_in(i), step.sparsity_in(i)) for i in range(1, step.n_in())]
    xc_next, tau, _s, _e, ee, _ta = step(*ins)
    S = ca.SX.sym("S", 3 * n, k)
    seed = ca.SX.zeros(xc.shape[0], k)
    seed[:3 * n, :] = S
    for j, idx in enumerate(free):
        seed[gain_offset + idx, j] = xc[gain_offset + idx]  # d g / d log g = g
    d = ca.jtimes(ca.vertcat(xc_next[:3 * n], tau, ee), xc, seed)
    return ca.Function(f"{step.name()}_sens", [ca.vertcat(xc, ca.vec(S))] + ins[1:],
                       [ca.vertcat(xc_next, ca.vec(d[:3 * n, :])), tau, ee, ca.vec(d[3 * n:4 * n, :]),
                        ca.vec(d[4 * n:, :])],
                       ["x_consts_S", *step.name_in()[1:]], ["x_consts_S_next", "tau", "ee", "dtau", "dee"])


def run_sensitivities(F: ca.Function, *, n: int, k: int, free: tuple, x0, ref, noise, payload, p_true, p_nom, gains,
                      env: Environment, limits: PlantLimits, dt: float) -> Sensitivities:
    """Call a compiled sensitivity rollout and reshape its logs.

    Parameters
    ----------
    F : casadi.Function
        ``mapaccum`` of :func:`sensitivity_step` over N ticks.
    n, k : int
        Joints and gains differentiated.
    free : tuple of int
    x0 : (3n,) array
    ref, noise, payload, p_true, p_nom, gains, env, limits
        As :meth:`mmgen.sim.Simulator.run`.
    dt : float
        s.

    Returns
    -------
    Sensitivities
    """
    N = np.asarray(payload).shape[0]
    xc0 = np.concatenate([x0, p_true, p_nom, gains, env.to_vector(), limits.to_vector(), np.zeros(3 * n * k)])
    # Row-major (N, m) numpy arrays are CasADi's column-major (m, N): a
    # FunctionBuffer bound to them skips every conversion (see Simulator.raw).
    c = np.ascontiguousarray
    args = [c(xc0, dtype=float), c(ref, dtype=float), c(noise, dtype=float), c(payload, dtype=float),
            np.arange(N) * dt]
    outs = [np.empty((N, F.size1_out(i))) for i in range(F.n_out())]
    buf, ev = F.buffer()
    for i, a in enumerate(args):
        if a.size != F.nnz_in(i):
            raise ValueError(f"sensitivity input {F.name_in(i)} has {a.size} values, expected {F.nnz_in(i)}")
        buf.set_arg(i, memoryview(a))
    for i, o in enumerate(outs):
        buf.set_res(i, memoryview(o))
    t0 = time.perf_counter()
    ev()
    wall = time.perf_counter() - t0
    S = outs[0][:, -3 * n * k:].reshape(N, k, 3 * n).transpose(0, 2, 1)  # after each tick
    dq = np.concatenate([np.zeros((1, n, k)), S[:-1, :n, :]], axis=0)  # before each tick
    dtau = outs[3].reshape(N, k, n).transpose(0, 2, 1)
    dee = outs[4].reshape(N, k, 3).transpose(0, 2, 1)
    return Sensitivities(tuple(free), dq, dtau, dee, wall)
