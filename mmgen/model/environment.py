"""What acts on the robot from outside: the scenario's environment.

:class:`Environment` is the typed form of what the closed-loop step takes as
its ``env`` input, and :func:`disturbance_force` is the paper's eq. 23 force
at the end effector, written once for numpy and CasADi arguments alike.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Environment", "disturbance_force"]


@dataclass(frozen=True)
class Environment:
    """Friction switch and the eq. 23 end-effector force of a run.

    Parameters
    ----------
    friction : bool
        Whether the plant applies joint friction.
    disturbance_amplitude : float
        Amplitude of the eq. 23 force, N.
    disturbance_frequency : float
        Its angular frequency w_d, rad/s.
    """

    friction: bool = True
    disturbance_amplitude: float = 0.0
    disturbance_frequency: float = 0.0

    #: Length of :meth:`to_vector`.
    SIZE = 3

    def to_vector(self) -> np.ndarray:
        """``[friction on (0/1), amplitude (N), w_d (rad/s)]``, the step's ``env`` input."""
        return np.array([1.0 if self.friction else 0.0, self.disturbance_amplitude, self.disturbance_frequency])

    @classmethod
    def from_vector(cls, v) -> "Environment":
        """Inverse of :meth:`to_vector`."""
        v = np.asarray(v, dtype=float)
        return cls(bool(v[0] != 0.0), float(v[1]), float(v[2]))


def disturbance_force(t, amplitude, w_d):
    """The eq. 23 force ``amplitude [cos w_d t, sin w_d t, cos w_d t]``, N, world frame.

    Parameters
    ----------
    t : float, array (k,), or casadi.SX/MX
        Time, s.
    amplitude : float or casadi symbol
        N.
    w_d : float or casadi symbol
        rad/s.

    Returns
    -------
    (3,) array, (3, k) array, or a (3, 1) CasADi column
    """
    try:
        import casadi as ca
        symbolic = isinstance(t, (ca.SX, ca.MX)) or isinstance(amplitude, (ca.SX, ca.MX))
    except ImportError:  # pragma: no cover - casadi is a dependency
        symbolic = False
    if symbolic:
        c, s = ca.cos(w_d * t), ca.sin(w_d * t)
        return amplitude * ca.vertcat(c, s, c)
    t = np.asarray(t, dtype=float)
    c, s = np.cos(w_d * t), np.sin(w_d * t)
    return amplitude * np.stack([c, s, c])
