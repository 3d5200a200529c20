"""The one fixed-step integrator of mmgen: classical Runge-Kutta 4."""

from __future__ import annotations

__all__ = ["rk4_step", "rk4"]


def rk4_step(f, t, x, h):
    """One classical RK4 step of ``xdot = f(t, x)``.

    Parameters
    ----------
    f : callable (t, x) -> xdot
        numpy or CasADi; ``x`` and ``xdot`` have the same shape.
    t : float or symbol
        Time at the start of the step, s.
    x : array or symbol
        State at ``t``.
    h : float
        Step, s.

    Returns
    -------
    The state at ``t + h``.
    """
    k1 = f(t, x)
    k2 = f(t + h / 2, x + h / 2 * k1)
    k3 = f(t + h / 2, x + h / 2 * k2)
    k4 = f(t + h, x + h * k3)
    return x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)


def rk4(f, t, x, dt, substeps: int = 1):
    """``substeps`` RK4 steps of ``dt / substeps`` from ``(t, x)``; returns the state at ``t + dt``.

    Parameters
    ----------
    f : callable (t, x) -> xdot
        numpy or CasADi; ``x`` and ``xdot`` have the same shape.
    t : float or symbol
        Time at the start of the interval, s.
    x : array or symbol
        State at ``t``.
    dt : float
        Length of the interval, s.
    substeps : int
        Number of equal RK4 steps it is split into.

    Returns
    -------
    The state at ``t + dt``.
    """
    h = dt / substeps
    for j in range(substeps):
        x = rk4_step(f, t + j * h, x, h)
    return x
