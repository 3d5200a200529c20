"""Discrete adjoint gradients of a compiled rollout.

A closed-loop rollout advances ``x_{k+1} = f(x_k, c, u_k)`` and logs
``y_k = h(x_k, c, u_k)`` at every tick, with ``c`` its constants (plant and
controller parameter vectors, gains, environment, limits) and ``u_k`` the
tick's reference, noise, payload and time. Any index of the logs (ITAE, RMS,
peak torque, chattering, a limit margin, a weighted sum), linearised at the
run, is ``dJ = sum_k wy_k . dy_k + wx_k . dx_k``: its weights ``wy`` (N x
ny) and ``wx`` (N x nx) come from the logs in numpy (the tuner's cost and
margins: ``mmgen.study.tune._condition_terms(..., weights=True)``). Then,
backwards from ``lam_N = 0``::

    lam_k = f_x^T lam_{k+1} + h_x^T wy_k + wx_k,
    dJ/dc = sum_k f_c^T lam_{k+1} + h_c^T wy_k,    dJ/dx_0 = lam_0,

one vector-Jacobian product of the step per tick (:func:`adjoint_step`,
generated C from CasADi's reverse mode), driven by the compiled loop of the
template ``codegen_templates/c/adjoint_loop.in.c`` over the states the
forward rollout stored. Its cost does not grow with the number of gains (or
of constants): one gradient costs the forward rollout plus about what one
reverse sweep of the step costs per tick, for each of the m indices
differentiated together (BENCHMARKS.md).

Where the step is not differentiable (``sat`` at the boundary layer's edge,
the actuator saturation and the end stops at their switching points,
NTSMC's ``sig(edot)^(1/3)`` at ``edot = 0``, a ``max`` or ``|.|`` inside an
index) the gradient is that of the branch the run took, the same as the
forward sensitivities of :mod:`mmgen.sim.sensitivity` give: at ``edot = 0``
exactly :func:`mmgen.controllers.sig` takes the derivative as 0, elsewhere
near it the derivative is finite but grows without bound, so a gradient of
a run that passes close to ``edot = 0`` is exact for that run and says
little about a finite step.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

__all__ = ["Adjoint", "ADJOINT_WRT", "LOG_NAMES", "adjoint_step", "log_sizes", "stack_weights"]

#: What an adjoint differentiates: the gains (and x0) only, or every constant of the run.
ADJOINT_WRT = ("gains", "all")

#: The logged outputs of the closed-loop step a weight can be put on, in the step's order.
LOG_NAMES = ("tau", "s", "e", "ee", "tau_applied")


def log_sizes(n: int) -> dict[str, int]:
    """Entries per tick of each log of :data:`LOG_NAMES`.

    Parameters
    ----------
    n : int
        Joints.

    Returns
    -------
    dict of str -> int
    """
    return {"tau": n, "s": n, "e": n, "ee": 3, "tau_applied": n}


@dataclass
class Adjoint:
    """Gradients of m scalar indices of one rollout with respect to its constants and initial state.

    Attributes
    ----------
    p_true, p_nom : (np, m) arrays or None
        d J / d (plant parameter vector) and d J / d (controller's nominal parameter vector); None unless
        asked for (``wrt="all"``).
    gains : (ngain, m) array
        d J / d gain, per unit of each gain (multiply by the gains for d J / d log g).
    env, limits : (k, m) arrays or None
        d J / d (environment vector) and d J / d (limits vector); None unless asked for.
    x0 : (3n, m) array
        d J / d x0 (state [q, qd, z] before the first tick).
    forward_seconds, backward_seconds : float
        Wall time of the forward rollout (0 when its states were given) and of the backward loop, s.
    """

    p_true: np.ndarray
    p_nom: np.ndarray
    gains: np.ndarray
    env: np.ndarray
    limits: np.ndarray
    x0: np.ndarray
    forward_seconds: float
    backward_seconds: float


def adjoint_step(step: ca.Function, n: int, m: int, rows: tuple[int, int] | None = None) -> ca.Function:
    """The vector-Jacobian product of one closed-loop tick, for m weight columns at once.

    Parameters
    ----------
    step : casadi.Function
        The step of the compiled rollout loop, ``x, c, ref, noise, m, t -> x_next, tau, s, e, ee,
        tau_applied`` (``Simulator.c_loop``'s form: the state x, 3n, apart from the constants c).
    n : int
        Joints.
    m : int
        Indices differentiated together (weight columns).
    rows : (int, int) or None
        The slice ``c[start:stop]`` of the constants to differentiate (the gains, say); None: all of c.
        Fewer rows make a smaller product: each constant's adjoint sums over all of its uses.

    Returns
    -------
    casadi.Function
        ``x, c, ref, noise, m, t, lam_next (3n x m), wy (ny x m) -> lam (3n x m), cbar (k x m)`` with
        ``lam = f_x^T lam_next + h_x^T wy`` and ``cbar = f_c^T lam_next + h_c^T wy`` over the k rows,
        ``ny = 4 n + 3`` (the logs of :data:`LOG_NAMES`, stacked).
    """
    nx, nc = step.size1_in(0), step.size1_in(1)
    start, stop = (0, nc) if rows is None else rows
    if not 0 <= start < stop <= nc:
        raise ValueError(f"rows must be a non-empty slice of the {nc} constants, got {rows}")
    ins = [ca.SX.sym(step.name_in(i), step.sparsity_in(i)) for i in range(step.n_in())]
    out = step(*ins)
    y = ca.vertcat(*out)
    ny = y.shape[0] - nx
    if ny != sum(log_sizes(n).values()):
        raise ValueError(f"the step logs {ny} values per tick, expected {sum(log_sizes(n).values())} for n = {n}")
    lam_next, wy = ca.SX.sym("lam_next", nx, m), ca.SX.sym("wy", ny, m)
    # Reverse mode: one adjoint sweep of the step's graph per weight column.
    g = ca.jtimes(y, ca.vertcat(ins[0], ins[1][start:stop]), ca.vertcat(lam_next, wy), True)
    lam, cbar = ca.cse([g[:nx, :], g[nx:, :]])
    return ca.Function(f"{step.name()}_vjp{m}", [*ins, lam_next, wy], [lam, cbar],
                       [*step.name_in(), "lam_next", "wy"], ["lam", "cbar"])


def stack_weights(weights: dict, N: int, n: int, m: int) -> tuple[np.ndarray, np.ndarray]:
    """The loop's ``wy`` (N, m, ny) and ``wx`` (N, m, 3n) arrays from named weights.

    Parameters
    ----------
    weights : dict
        Optional keys of :data:`LOG_NAMES` (arrays (N, size) or (N, size, m)) and ``"x"`` ((N, 3n) or
        (N, 3n, m): weights on the state at each tick, before it). Missing ones are zero.
    N, n, m : int

    Returns
    -------
    (wy, wx) : C-contiguous arrays laid out as the template reads them (tick, index, entry).

    Raises
    ------
    ValueError
        On an unknown key or a shape that does not fit, naming it.
    """
    sizes = log_sizes(n)
    unknown = set(weights) - set(sizes) - {"x"}
    if unknown:
        raise ValueError(f"unknown log weights {sorted(unknown)}; known: {list(sizes)} and 'x'")

    def block(key, size):
        a = weights.get(key)
        if a is None:
            return np.zeros((N, m, size))
        a = np.asarray(a, dtype=float)
        if a.ndim == 2 and m > 1:
            raise ValueError(f"weights {key!r} have shape {a.shape}, but others give {m} indices: give "
                             f"({N}, {size}, {m})")
        if a.ndim == 2:
            a = a[:, :, None]
        if a.shape != (N, size, m):
            raise ValueError(f"weights {key!r} must have shape ({N}, {size}) or ({N}, {size}, {m}), got {a.shape}")
        if not np.all(np.isfinite(a)):
            raise ValueError(f"weights {key!r} must be finite")
        return a.transpose(0, 2, 1)

    wy = np.ascontiguousarray(np.concatenate([block(k, sizes[k]) for k in LOG_NAMES], axis=2))
    wx = np.ascontiguousarray(block("x", 3 * n))
    return wy, wx
