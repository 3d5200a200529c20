"""Small numeric helpers for frames and inertias (numpy, no sympy)."""

from __future__ import annotations

import numpy as np

__all__ = ["rpy_to_matrix", "matrix_to_rpy", "combine_inertias", "point_inertia", "jacobian_in_frame",
           "REFERENCE_FRAMES"]


def rpy_to_matrix(rpy) -> np.ndarray:
    """URDF fixed-axis roll-pitch-yaw (rad) to a (3, 3) rotation, ``Rz(y) Ry(p) Rx(r)``.

    Parameters
    ----------
    rpy : (3,) array-like
        Roll, pitch and yaw about the fixed x, y, z axes, rad.

    Returns
    -------
    (3, 3) array
    """
    r, p, y = (float(v) for v in rpy)
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array([
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ])


def matrix_to_rpy(R) -> tuple[float, float, float]:
    """Inverse of :func:`rpy_to_matrix` (pitch in [-pi/2, pi/2]).

    Parameters
    ----------
    R : (3, 3) array-like
        Rotation matrix.

    Returns
    -------
    roll, pitch, yaw : float
        rad. At gimbal lock (pitch = +-pi/2) roll is 0 and the rotation is put in yaw.
    """
    R = np.asarray(R, dtype=float)
    pitch = np.arctan2(-R[2, 0], np.hypot(R[2, 1], R[2, 2]))
    if np.hypot(R[2, 1], R[2, 2]) < 1e-12:  # gimbal lock: put all of it in yaw
        return 0.0, float(pitch), float(np.arctan2(-R[0, 1], R[1, 1]))
    return float(np.arctan2(R[2, 1], R[2, 2])), float(pitch), float(np.arctan2(R[1, 0], R[0, 0]))


def point_inertia(offset) -> np.ndarray:
    """Parallel-axis term ``|d|^2 I - d d^T`` per unit mass, (3, 3) in m^2.

    Parameters
    ----------
    offset : (3,) array-like
        Displacement ``d`` of the point mass from the reference point, m.

    Returns
    -------
    (3, 3) array
        m^2; multiply by a mass (kg) for an inertia in kg m^2.
    """
    d = np.asarray(offset, dtype=float)
    return float(d @ d) * np.eye(3) - np.outer(d, d)


def combine_inertias(bodies) -> tuple[float, np.ndarray, np.ndarray]:
    """Merge rigid bodies given in one frame into one.

    Parameters
    ----------
    bodies : iterable of (mass kg, com (3,) m, inertia about com (3, 3) kg m^2)

    Returns
    -------
    mass : float, kg
    com : (3,) array, m (zeros when the total mass is 0)
    inertia : (3, 3) array, kg m^2, about the combined centre of mass
    """
    bodies = [(float(m), np.asarray(c, float), np.asarray(i, float)) for m, c, i in bodies]
    mass = sum(m for m, _, _ in bodies)
    if mass == 0.0:
        # Bodies without mass may still carry rotational inertia (Pinocchio
        # keeps it); about any point it is the same, so it simply adds.
        return 0.0, np.zeros(3), sum((i for _, _, i in bodies), np.zeros((3, 3)))
    com = sum(m * c for m, c, _ in bodies) / mass
    inertia = sum(i + m * point_inertia(c - com) for m, c, i in bodies)
    return mass, com, inertia


#: Pinocchio's reference frames of a 6 x nv frame Jacobian.
REFERENCE_FRAMES = ("LOCAL_WORLD_ALIGNED", "LOCAL", "WORLD")


def jacobian_in_frame(J6, R, p, frame: str = "LOCAL") -> np.ndarray:
    """A frame's 6 x nv Jacobian from mmgen's LOCAL_WORLD_ALIGNED into Pinocchio's ``LOCAL`` or ``WORLD``.

    The generated ``frame_jacobian`` and ``frames_jacobian`` are
    LOCAL_WORLD_ALIGNED (linear rows: the velocity of the frame's origin,
    angular rows: the angular velocity, both in world axes). ``LOCAL``
    expresses both in the frame's own axes (``R^T`` on each block);
    ``WORLD`` takes the linear velocity of the body point at the world
    origin (``v - w x p``), as ``pin.getFrameJacobian(..., pin.WORLD)``.
    The same maps convert a frame's velocity (``J6 @ qd``).

    Parameters
    ----------
    J6 : (6, nv) array
        LOCAL_WORLD_ALIGNED Jacobian, linear rows first.
    R : (3, 3) array
        The frame's rotation in the world (``frame_pose``).
    p : (3,) array
        The frame's origin in the world, m.
    frame : {"LOCAL", "WORLD", "LOCAL_WORLD_ALIGNED"}

    Returns
    -------
    (6, nv) array
    """
    J6, R, p = np.asarray(J6, float), np.asarray(R, float), np.asarray(p, float)
    if frame not in REFERENCE_FRAMES:
        raise ValueError(f"frame must be one of {', '.join(REFERENCE_FRAMES)}, got {frame!r}")
    if J6.ndim != 2 or J6.shape[0] != 6 or R.shape != (3, 3) or p.shape != (3,):
        raise ValueError(f"need J6 (6, nv), R (3, 3), p (3,); got {J6.shape}, {R.shape}, {p.shape}")
    lin, ang = J6[:3], J6[3:]
    if frame == "LOCAL":
        return np.vstack([R.T @ lin, R.T @ ang])
    if frame == "WORLD":
        return np.vstack([lin + np.cross(p, ang.T).T, ang])
    return J6.copy()
