"""Baselines that users would write instead of mmgen, for the benchmarks.

* :class:`NumpyNE`: a plain numpy recursive Newton–Euler over the robot
  description (M by unit-acceleration columns, forward dynamics by a
  linear solve): what a careful user writes in an afternoon.
* :class:`PinocchioModel`: Pinocchio from Python on the exported URDF.
* :func:`pinocchio_step`: one closed-loop step as a Python loop over
  Pinocchio calls (crba + nonLinearEffects for the controller, aba for each
  RK4 stage of the plant), with the laws of :func:`numpy_law`.

None of this is used by mmgen itself; Pinocchio is imported lazily because
it is only a test/benchmark dependency.
"""

from __future__ import annotations

import numpy as np

from .geometry import rpy_to_matrix
from .symbolic import FRICTION_SMOOTHING

__all__ = ["NumpyNE", "PinocchioModel", "pinocchio_step", "numpy_law"]


def _rot(axis, angle):
    a = np.asarray(axis, float)
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * (K @ K)


class NumpyNE:
    """Recursive Newton–Euler in numpy for a robot at parameter vector ``p``."""

    def __init__(self, robot, p=None):
        spec = robot.spec
        v = dict(zip(robot.layout.names, robot.params if p is None else p))
        self.n = spec.n
        self.types = [j.type for j in spec.joints]
        self.axes = [np.array(j.axis) for j in spec.joints]
        self.Ro = [rpy_to_matrix(j.rpy) for j in spec.joints]
        self.po = [np.array(j.xyz) for j in spec.joints]
        self.m, self.c, self.I = [], [], []
        for j in spec.joints:
            lk = j.link
            if lk.massless:
                self.m.append(0.0); self.c.append(np.zeros(3)); self.I.append(np.zeros((3, 3)))
                continue
            nm = lk.name
            self.m.append(v[f"{nm}.mass"])
            self.c.append(np.array([v[f"{nm}.com_{a}"] for a in "xyz"]))
            self.I.append(np.array([[v[f"{nm}.ixx"], v[f"{nm}.ixy"], v[f"{nm}.ixz"]],
                                    [v[f"{nm}.ixy"], v[f"{nm}.iyy"], v[f"{nm}.iyz"]],
                                    [v[f"{nm}.ixz"], v[f"{nm}.iyz"], v[f"{nm}.izz"]]]))
        # Payload: a point mass merged into the last link.
        mp = v["payload.mass"]
        rp = np.array(spec.end_effector.xyz) + rpy_to_matrix(spec.end_effector.rpy) @ np.array(
            [v[f"payload.offset_{a}"] for a in "xyz"])
        m0, c0 = self.m[-1], self.c[-1]
        mt = m0 + mp
        ct = (m0 * c0 + mp * rp) / mt
        d0, dp = c0 - ct, rp - ct
        self.I[-1] = self.I[-1] + m0 * (d0 @ d0 * np.eye(3) - np.outer(d0, d0)) + mp * (dp @ dp * np.eye(3) - np.outer(dp, dp))
        self.m[-1], self.c[-1] = mt, ct
        self.g = np.array([v[f"gravity_{a}"] for a in "xyz"])
        self.fric = [[v[f"{j.name}.{k}"] for k in ("viscous", "coulomb", "static", "stribeck_velocity")]
                     for j in spec.joints]

    def rnea(self, q, qd, qdd, gravity=True):
        n = self.n
        R, P = [], []
        for i in range(n):
            if self.types[i] == "revolute":
                R.append(self.Ro[i] @ _rot(self.axes[i], q[i])); P.append(self.po[i])
            else:
                R.append(self.Ro[i]); P.append(self.po[i] + self.Ro[i] @ self.axes[i] * q[i])
        w, wd = np.zeros(3), np.zeros(3)
        a = -self.g if gravity else np.zeros(3)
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
        z = np.zeros(self.n)
        return np.column_stack([self.rnea(q, z, e, gravity=False) for e in np.eye(self.n)])

    def Cqd(self, q, qd):
        return self.rnea(q, qd, np.zeros(self.n), gravity=False)

    def gvec(self, q):
        z = np.zeros(self.n)
        return self.rnea(q, z, z)

    def forward(self, q, qd, tau):
        z = np.zeros(self.n)
        return np.linalg.solve(self.M(q), tau - self.rnea(q, qd, z))

    def friction(self, qd):
        out = np.zeros(self.n)
        for i, (visc, coul, stat, vs) in enumerate(self.fric):
            out[i] = visc * qd[i] + (coul + (stat - coul) * np.exp(-(qd[i] / vs) ** 2)) * np.tanh(qd[i] / FRICTION_SMOOTHING)
        return out


class PinocchioModel:
    """Pinocchio on the robot's URDF, with continuous joints mapped to (cos, sin)."""

    def __init__(self, robot, p=None):
        import pinocchio as pin
        self.pin = pin
        self.model = pin.buildModelFromXML(robot.with_params(robot.params if p is None else p).to_urdf())
        self.data = self.model.createData()
        self.frame = self.model.getFrameId(f"{robot.name}_end_effector")
        self._cont = [self.model.joints[i].nq == 2 for i in range(1, self.model.njoints)]

    def q(self, q):
        out = []
        for qi, c in zip(q, self._cont):
            out += [np.cos(qi), np.sin(qi)] if c else [qi]
        return np.array(out)

    def M(self, q):
        M = self.pin.crba(self.model, self.data, self.q(q))
        return np.triu(M) + np.triu(M, 1).T

    def Cqd(self, q, qd):
        pq = self.q(q)
        return self.pin.nonLinearEffects(self.model, self.data, pq, qd) - self.pin.computeGeneralizedGravity(self.model, self.data, pq)

    def gvec(self, q):
        return self.pin.computeGeneralizedGravity(self.model, self.data, self.q(q))

    def rnea(self, q, qd, qdd):
        return self.pin.rnea(self.model, self.data, self.q(q), qd, qdd)

    def forward(self, q, qd, tau):
        return self.pin.aba(self.model, self.data, self.q(q), qd, tau)

    def jacobian(self, q):
        pq = self.q(q)
        self.pin.computeJointJacobians(self.model, self.data, pq)
        self.pin.framesForwardKinematics(self.model, self.data, pq)
        return self.pin.getFrameJacobian(self.model, self.data, self.frame, self.pin.LOCAL_WORLD_ALIGNED)[:3]


def numpy_law(controller: str, M, nle, gvec, q, qd, ref, z, gains):
    """The control laws of :mod:`mmgen.controllers` in plain numpy.

    ``M``, ``nle`` (= C qd + g) and ``gvec`` come from whichever model the
    baseline uses (Pinocchio, or mmgen's compiled functions for
    python-control); ``gains`` has mmgen's layout.
    """
    from .controllers import sat, sig
    n = len(q)
    q_d, qd_d, qdd_d = ref[:n], ref[n:2 * n], ref[2 * n:]
    e, ed = q_d - q, qd_d - qd
    if controller == "ctc":
        return M() @ (qdd_d + gains[:n] * ed + gains[n:] * e) + nle()
    if controller == "ntsmc":
        beta, zeta, phi, a, inv_a = gains[:n], gains[n:2 * n], gains[2 * n:3 * n], gains[3 * n], gains[3 * n + 1]
        s = e + sig(ed, a) / beta
        return M() @ (qdd_d + beta * inv_a * sig(ed, 2 - a) + zeta * sat(s / phi)) + nle()
    if controller == "pid":
        w = gains[3 * n]
        scale = w * np.diag(M()) + (1 - w) if w else 1.0
        return scale * (gains[:n] * e + gains[n:2 * n] * z + gains[2 * n:3 * n] * ed) + (w * gvec() if w else 0.0)
    raise ValueError(f"unknown controller {controller!r}")


def pinocchio_step(ctrl_model: PinocchioModel, plant_model: PinocchioModel, friction, x, ref, gains,
                   dt: float, env, t: float, noise=None, controller: str = "ctc"):
    """One closed-loop step in Python on Pinocchio: crba + nonLinearEffects
    (and the gravity vector for PID) for the controller, on measured states
    ``x + noise``; aba in each RK4 stage of the plant. Returns x_next, tau."""
    n = len(ref) // 3
    q, qd, z = x[:n], x[n:2 * n], x[2 * n:3 * n]
    if noise is not None:
        q, qd = q + noise[:n], qd + noise[n:]
    pin, mdl, dat = ctrl_model.pin, ctrl_model.model, ctrl_model.data
    pq = ctrl_model.q(q)

    def M():
        m = pin.crba(mdl, dat, pq)
        return np.triu(m) + np.triu(m, 1).T

    tau = numpy_law(controller, M, lambda: pin.nonLinearEffects(mdl, dat, pq, qd),
                    lambda: pin.computeGeneralizedGravity(mdl, dat, pq), q, qd, ref, z, gains)
    q_d = ref[:n]

    def f(tt, xs):
        qq, vv = xs[:n], xs[n:]
        d = env[1] * np.array([np.cos(env[2] * tt), np.sin(env[2] * tt), np.cos(env[2] * tt)])
        force = tau - env[0] * friction(vv) + plant_model.jacobian(qq).T @ d
        return np.concatenate([vv, plant_model.forward(qq, vv, force)])

    xs = x[:2 * n]
    k1 = f(t, xs)
    k2 = f(t + dt / 2, xs + dt / 2 * k1)
    k3 = f(t + dt / 2, xs + dt / 2 * k2)
    k4 = f(t + dt, xs + dt * k3)
    return np.concatenate([xs + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4), z + dt * (q_d - q)]), tau
