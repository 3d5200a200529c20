"""Baselines that users would write instead of mmgen, for the benchmarks.

* :class:`NumpyNE`: a plain numpy recursive Newton–Euler over the robot
  description (M by unit-acceleration columns, forward dynamics by a
  linear solve): what a careful user writes in an afternoon.
* :func:`pinocchio_step`: one closed-loop step as a Python loop over
  Pinocchio calls (crba + nonLinearEffects for the controller, aba for each
  RK4 stage of the plant), with mmgen's control laws in numpy.

None of this is used by mmgen itself.
"""

from __future__ import annotations

from functools import cached_property

import numpy as np

from ..controllers.registry import controller_spec
from ..model.environment import Environment, disturbance_force
from ..model.geometry import rpy_to_matrix
from ..model.spec import FRICTION_SMOOTHING
from ..sim import rk4_step

__all__ = ["NumpyNE", "pinocchio_step", "numpy_law"]


def _rot(axis, angle):
    a = np.asarray(axis, float)
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * (K @ K)


class NumpyNE:
    """Recursive Newton–Euler in numpy for a robot at parameter vector ``p``.

    Parameters
    ----------
    robot : mmgen.Robot
    p : (np,) array or None
        Default: the robot's parameters.
    """

    def __init__(self, robot, p=None):
        spec = robot.spec
        if not spec.is_chain or spec.ee_index != spec.n - 1:
            raise ValueError(f"{robot.name}: the numpy Newton-Euler baseline models serial chains with the end "
                             "effector on the last link only")
        d = robot.layout.decode(p)
        self.n = spec.n
        self.types = [j.type for j in spec.joints]
        self.axes = [np.array(j.axis) for j in spec.joints]
        self.Ro = [rpy_to_matrix(j.rpy) for j in spec.joints]
        self.po = [np.array(j.xyz) for j in spec.joints]
        self.m, self.c, self.I = [], [], []
        for j in spec.joints:
            b = d.links.get(j.link.name)
            self.m.append(0.0 if b is None else b.mass)
            self.c.append(np.zeros(3) if b is None else b.com)
            self.I.append(np.zeros((3, 3)) if b is None else b.inertia)
        # Payload: a point mass merged into the last link.
        mp = d.payload_mass
        rp = np.array(spec.end_effector.xyz) + rpy_to_matrix(spec.end_effector.rpy) @ d.payload_offset
        m0, c0 = self.m[-1], self.c[-1]
        mt = m0 + mp
        ct = (m0 * c0 + mp * rp) / mt
        d0, dp = c0 - ct, rp - ct
        self.I[-1] = (self.I[-1] + m0 * (d0 @ d0 * np.eye(3) - np.outer(d0, d0))
                      + mp * (dp @ dp * np.eye(3) - np.outer(dp, dp)))
        self.m[-1], self.c[-1] = mt, ct
        self.g_world = d.gravity
        self.fric = [d.friction[j.name] for j in spec.joints]

    def rnea(self, q, qd, qdd, gravity=True):
        """Inverse dynamics, (n,).

        Parameters
        ----------
        q : (n,) array
            Joint positions, m or rad.
        qd : (n,) array
            Joint velocities, m/s or rad/s.
        qdd : (n,) array
            Joint accelerations, m/s^2 or rad/s^2.
        gravity : bool
            Include the robot's gravity vector (as a base acceleration); False leaves it out.

        Returns
        -------
        tau : (n,) array
            Joint forces and torques, N or N m.
        """
        n = self.n
        R, P = [], []
        for i in range(n):
            if self.types[i] == "revolute":
                R.append(self.Ro[i] @ _rot(self.axes[i], q[i]))
                P.append(self.po[i])
            else:
                R.append(self.Ro[i])
                P.append(self.po[i] + self.Ro[i] @ self.axes[i] * q[i])
        w, wd = np.zeros(3), np.zeros(3)
        a = -self.g_world if gravity else np.zeros(3)
        F, N = [], []
        for i in range(n):
            Rt, z = R[i].T, self.axes[i]
            a = Rt @ (a + np.cross(wd, P[i]) + np.cross(w, np.cross(w, P[i])))
            win = Rt @ w
            if self.types[i] == "revolute":
                w = win + z * qd[i]
                wd = Rt @ wd + np.cross(win, z * qd[i]) + z * qdd[i]
            else:
                w, wd = win, Rt @ wd
                a = a + 2 * np.cross(w, z * qd[i]) + z * qdd[i]
            ac = a + np.cross(wd, self.c[i]) + np.cross(w, np.cross(w, self.c[i]))
            F.append(self.m[i] * ac)
            N.append(self.I[i] @ wd + np.cross(w, self.I[i] @ w))
        tau = np.zeros(n)
        f, nn = np.zeros(3), np.zeros(3)
        for i in reversed(range(n)):
            fi, ni = F[i].copy(), N[i] + np.cross(self.c[i], F[i])
            if i + 1 < n:
                Rf = R[i + 1] @ f
                fi = fi + Rf
                ni = ni + R[i + 1] @ nn + np.cross(P[i + 1], Rf)
            tau[i] = self.axes[i] @ (ni if self.types[i] == "revolute" else fi)
            f, nn = fi, ni
        return tau

    def M(self, q):
        """Mass matrix by unit-acceleration columns, (n, n).

        Parameters
        ----------
        q : (n,) array
            Joint positions, m or rad.

        Returns
        -------
        (n, n) array
            kg, kg m or kg m^2 by joint pair.
        """
        z = np.zeros(self.n)
        return np.column_stack([self.rnea(q, z, e, gravity=False) for e in np.eye(self.n)])

    def Cqd(self, q, qd):
        """Velocity terms, (n,).

        Parameters
        ----------
        q : (n,) array
            Joint positions, m or rad.
        qd : (n,) array
            Joint velocities, m/s or rad/s.

        Returns
        -------
        (n,) array
            ``C(q, qd) qd``, N or N m.
        """
        return self.rnea(q, qd, np.zeros(self.n), gravity=False)

    def g(self, q):
        """Gravity forces, (n,).

        Parameters
        ----------
        q : (n,) array
            Joint positions, m or rad.

        Returns
        -------
        (n,) array
            N or N m.
        """
        z = np.zeros(self.n)
        return self.rnea(q, z, z)

    def fd(self, q, qd, tau):
        """Forward dynamics by a linear solve, (n,).

        Parameters
        ----------
        q : (n,) array
            Joint positions, m or rad.
        qd : (n,) array
            Joint velocities, m/s or rad/s.
        tau : (n,) array
            Joint forces and torques, N or N m (friction is not subtracted).

        Returns
        -------
        qdd : (n,) array
            Joint accelerations, m/s^2 or rad/s^2.
        """
        z = np.zeros(self.n)
        return np.linalg.solve(self.M(q), tau - self.rnea(q, qd, z))

    def friction(self, qd):
        """Joint friction, the model of :class:`mmgen.model.spec.Friction`, (n,).

        Parameters
        ----------
        qd : (n,) array
            Joint velocities, m/s or rad/s.

        Returns
        -------
        (n,) array
            Friction forces and torques, N or N m (they oppose motion).
        """
        out = np.zeros(self.n)
        for i, fr in enumerate(self.fric):
            out[i] = fr.viscous * qd[i] + (fr.coulomb + (fr.static - fr.coulomb)
                                           * np.exp(-(qd[i] / fr.stribeck_velocity) ** 2)) \
                * np.tanh(qd[i] / FRICTION_SMOOTHING)
        return out


class _LazyTerms:
    """:class:`mmgen.controllers.registry.LawTerms` whose model terms are computed when a law first reads them."""

    def __init__(self, M, nle, grav, e, ed, qdd_d, z):
        self._M, self._nle, self._grav = M, nle, grav
        self.e, self.ed, self.qdd_d, self.z = e, ed, qdd_d, z

    @cached_property
    def M(self):
        return np.asarray(self._M())

    @cached_property
    def nle(self):
        return np.asarray(self._nle())

    @cached_property
    def grav(self):
        return np.asarray(self._grav())


def numpy_law(controller: str, M, nle, grav, q, qd, ref, z, gains):
    """A registered controller's law (its spec's ``law``, :mod:`mmgen.controllers.laws`) on numpy models.

    ``M``, ``nle`` (= C qd + g) and ``grav`` are callables of no argument,
    from whichever model the baseline uses (Pinocchio, or mmgen's compiled
    functions for python-control), so a law calls only what it reads (CTC,
    NTSMC and SMC no gravity vector on its own; PID reads M and the gravity
    vector in either form, its flag choosing between them arithmetically).

    Parameters
    ----------
    controller : str
        A registered controller's name.
    M : callable () -> (n, n) array
        Nominal mass matrix at the measured q.
    nle : callable () -> (n,) array
        Nominal ``C qd + g``, N or N m.
    grav : callable () -> (n,) array
        Nominal gravity vector, N or N m (read by PID).
    q : (n,) array
        Measured joint positions, m or rad.
    qd : (n,) array
        Measured joint velocities, m/s or rad/s.
    ref : (3n,) array
        [q_d, qd_d, qdd_d].
    z : (n,) array
        PID integral of ``e``, m s or rad s (unused by the other laws).
    gains : array
        The controller's gain vector (see :mod:`mmgen.controllers.gains`).

    Returns
    -------
    tau : (n,) array
        Commanded joint forces, N or N m.

    Raises
    ------
    ValueError
        On an unknown controller.
    """
    n = len(q)
    spec = controller_spec(controller)
    q_d, qd_d, qdd_d = ref[:n], ref[n:2 * n], ref[2 * n:]
    out = spec.law(_LazyTerms(M, nle, grav, q_d - q, qd_d - qd, qdd_d, z), np.asarray(gains, float), n)
    return np.asarray(out[0] if spec.sliding else out, float).ravel()


def pinocchio_step(ctrl_model, plant_model, friction, x, ref, gains, dt: float, env: Environment, t: float,
                   noise=None, controller: str = "ctc"):
    """One closed-loop step in Python on Pinocchio.

    crba + nonLinearEffects (and the gravity vector for PID) for the
    controller, on measured states ``x + noise``; aba in each RK4 stage of
    the plant, whose friction is ``friction(qd)``.

    Parameters
    ----------
    ctrl_model, plant_model : mmgen.bench.pinocchio.PinRef
        Nominal and true models.
    friction : callable (qd) -> (n,) array
        The plant's joint friction, N or N m (e.g. :meth:`NumpyNE.friction`).
    x : (3n,) array
        [q, qd, z].
    ref : (3n,) array
        [q_d, qd_d, qdd_d].
    gains : array
        The controller's gain vector (see :mod:`mmgen.controllers.gains`).
    dt : float
        Controller period and RK4 step, s.
    env : Environment
    t : float
        Time at the start of the step, s (sets the eq. 23 force).
    noise : (2n,) array or None
        Measurement noise added to [q, qd] for the controller; None: none.
    controller : str
        A registered controller's name (:func:`numpy_law`).

    Returns
    -------
    x_next : (3n,) array
    tau : (n,) array
    """
    n = len(ref) // 3
    q, qd, z = x[:n], x[n:2 * n], x[2 * n:3 * n]
    if noise is not None:
        q, qd = q + noise[:n], qd + noise[n:]
    pq = ctrl_model.config(q)
    tau = numpy_law(controller, lambda: ctrl_model.M_config(pq), lambda: ctrl_model.nle_config(pq, qd),
                    lambda: ctrl_model.g_config(pq), q, qd, ref, z, gains)
    fon = 1.0 if env.friction else 0.0

    def f(tt, xs):
        qq, vv = xs[:n], xs[n:]
        pqq = plant_model.config(qq)
        d = disturbance_force(tt, env.disturbance_amplitude, env.disturbance_frequency)
        force = tau - fon * friction(vv) + plant_model.jacobian_config(pqq).T @ d
        return np.concatenate([vv, plant_model.fd_config(pqq, vv, force)])

    xs = rk4_step(f, t, x[:2 * n], dt)
    return np.concatenate([xs, z + dt * (ref[:n] - q)]), tau
