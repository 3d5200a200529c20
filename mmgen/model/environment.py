"""What acts on the robot from outside: the scenario's environment.

:class:`Environment` is the typed form of what the closed-loop step takes as
its ``env`` input, and :func:`disturbance_force` is the paper's eq. 23 force
at the end effector, written once for numpy and CasADi arguments alike.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Environment", "disturbance_force", "PlantLimits", "STOP_FREQUENCY", "STOP_DAMPING"]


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
        """Inverse of :meth:`to_vector`.

        Parameters
        ----------
        v : (3,) array
        """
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


#: End stops: natural frequency (rad/s) and damping ratio of a joint pressed
#: into its position limit. 300 rad/s keeps omega * dt = 0.3 at 1 kHz, well
#: inside RK4's accuracy, and holds a joint pushed by its full effort limit
#: within effort / (I omega^2) of the limit.
STOP_FREQUENCY = 300.0
STOP_DAMPING = 1.0


@dataclass(frozen=True)
class PlantLimits:
    """The robot's limits as the plant applies them.

    Actuator saturation clips the commanded force of each joint to
    ``[-effort, effort]`` before it reaches the plant (the controllers keep
    seeing their own command). End stops act only beyond a position limit
    (penetration ``d = q - upper > 0`` or ``q - lower < 0``) as a stiff,
    critically damped spring: ``tau_stop = -I (omega^2 d + 2 zeta omega qd)``,
    clipped so that it only ever pushes the joint out of the stop, with
    ``omega`` = :data:`STOP_FREQUENCY`, ``zeta`` = :data:`STOP_DAMPING` and
    ``I`` the joint's inertia at rest. Pressed by a force F the joint
    settles F / (I omega^2) beyond the limit; entering at speed v it
    overshoots by at most about v / (e omega) more (tested). The stop's
    force is non-smooth at contact, so in the period a joint enters or
    leaves a stop the fixed-step RK4 is only first-order accurate; while it
    is pressed RK4 agrees with solve_ivp (tested).

    Parameters
    ----------
    effort : tuple of float
        N or N m per joint; ``inf`` where the robot gives none.
    lower, upper : tuple of float
        m or rad per joint; ``-inf``/``inf`` where none.
    stop_inertia : tuple of float
        kg or kg m^2 per joint: the diagonal of M at rest.
    saturation : bool
        Apply the effort limits.
    end_stops : bool
        Apply the position limits.
    """

    effort: tuple
    lower: tuple
    upper: tuple
    stop_inertia: tuple
    saturation: bool = True
    end_stops: bool = True

    @staticmethod
    def size(n: int) -> int:
        """Length of :meth:`to_vector` for n joints.

        Parameters
        ----------
        n : int
        """
        return 4 * n + 2

    @classmethod
    def none(cls, n: int) -> "PlantLimits":
        """No saturation and no end stops.

        Parameters
        ----------
        n : int
            Joints.
        """
        inf = (np.inf,) * n
        return cls(inf, (-np.inf,) * n, inf, (1.0,) * n, saturation=False, end_stops=False)

    def to_vector(self) -> np.ndarray:
        """``[effort (n), lower (n), upper (n), stop_inertia (n), saturation (0/1), end_stops (0/1)]``."""
        return np.concatenate([self.effort, self.lower, self.upper, self.stop_inertia,
                               [1.0 if self.saturation else 0.0, 1.0 if self.end_stops else 0.0]]).astype(float)
