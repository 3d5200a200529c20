"""Pinocchio as the independent reference: models, configurations, parameters."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from mmgen.geometry import rpy_to_matrix


class PinRef:
    """A Pinocchio model of an mmgen robot, parsed from the robot's URDF
    (or from the original URDF file), with mmgen parameter vectors applied."""

    def __init__(self, robot, urdf_text: str | None = None, frame: str | None = None):
        self.robot = robot
        self.model = pin.buildModelFromXML(urdf_text if urdf_text is not None else robot.to_urdf())
        self.data = self.model.createData()
        assert self.model.nv == robot.n
        self.frame = self.model.getFrameId(frame or f"{robot.name}_end_effector")
        assert self.frame < self.model.nframes, f"no frame {frame!r} in the Pinocchio model"

    def q(self, q):
        """mmgen joint positions -> Pinocchio configuration (continuous joints are cos/sin pairs)."""
        out = []
        for i in range(1, self.model.njoints):
            qi = q[self.model.joints[i].idx_v]
            out += [np.cos(qi), np.sin(qi)] if self.model.joints[i].nq == 2 else [qi]
        return np.array(out)

    def set_params(self, p):
        """Give every Pinocchio body the inertial data of mmgen parameter vector p."""
        lay = self.robot.layout
        v = dict(zip(lay.names, p))
        spec = self.robot.spec
        for i, j in enumerate(spec.joints):
            lk = j.link
            if lk.massless:
                inertia = pin.Inertia.Zero()
            else:
                n = lk.name
                I = np.array([[v[f"{n}.ixx"], v[f"{n}.ixy"], v[f"{n}.ixz"]],
                              [v[f"{n}.ixy"], v[f"{n}.iyy"], v[f"{n}.iyz"]],
                              [v[f"{n}.ixz"], v[f"{n}.iyz"], v[f"{n}.izz"]]])
                inertia = pin.Inertia(v[f"{n}.mass"], np.array([v[f"{n}.com_{a}"] for a in "xyz"]), I)
            if i == spec.n - 1:
                R_ee = rpy_to_matrix(spec.end_effector.rpy)
                c = np.array(spec.end_effector.xyz) + R_ee @ np.array([v[f"payload.offset_{a}"] for a in "xyz"])
                inertia = inertia + pin.Inertia(v["payload.mass"], c, np.zeros((3, 3)))
            self.model.inertias[i + 1] = inertia
        self.model.gravity.linear = np.array([v[f"gravity_{a}"] for a in "xyz"])

    def M(self, q):
        M = pin.crba(self.model, self.data, self.q(q))
        return np.triu(M) + np.triu(M, 1).T

    def g(self, q):
        return pin.computeGeneralizedGravity(self.model, self.data, self.q(q)).copy()

    def Cqd(self, q, qd):
        pq = self.q(q)
        return (pin.nonLinearEffects(self.model, self.data, pq, qd)
                - pin.computeGeneralizedGravity(self.model, self.data, pq))

    def rnea(self, q, qd, qdd):
        return pin.rnea(self.model, self.data, self.q(q), qd, qdd).copy()

    def fd(self, q, qd, tau):
        return pin.aba(self.model, self.data, self.q(q), qd, tau).copy()

    def fk(self, q):
        pin.framesForwardKinematics(self.model, self.data, self.q(q))
        return self.data.oMf[self.frame].translation.copy()

    def jacobian(self, q):
        pq = self.q(q)
        pin.computeJointJacobians(self.model, self.data, pq)
        pin.framesForwardKinematics(self.model, self.data, pq)
        return pin.getFrameJacobian(self.model, self.data, self.frame, pin.LOCAL_WORLD_ALIGNED)[:3].copy()


def random_params(robot, rng) -> np.ndarray:
    """A random but physical parameter vector: positive masses, inertias that
    real bodies have (random principal moments obeying the triangle
    inequality, random orientation), random centres of mass, payload and
    gravity direction."""
    lay = robot.layout
    p = robot.params.copy()
    v = dict(zip(lay.names, p))
    for j in robot.spec.joints:
        lk = j.link
        if lk.massless:
            continue
        n = lk.name
        v[f"{n}.mass"] = lk.mass * rng.uniform(0.5, 1.5)
        for a in "xyz":
            v[f"{n}.com_{a}"] = rng.uniform(-0.2, 0.2)
        a, b = rng.uniform(0.2, 1.0, 2)
        moments = np.array([a, b, rng.uniform(abs(a - b), a + b)]) * lk.inertia.matrix().trace() / 3
        Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        I = Q @ np.diag(moments) @ Q.T
        for k, (r, c) in {"ixx": (0, 0), "iyy": (1, 1), "izz": (2, 2), "ixy": (0, 1), "ixz": (0, 2), "iyz": (1, 2)}.items():
            v[f"{n}.{k}"] = I[r, c]
    v["payload.mass"] = rng.uniform(0.0, 2.5)
    for a in "xyz":
        v[f"payload.offset_{a}"] = rng.uniform(-0.1, 0.1)
    gdir = rng.normal(size=3)
    for a, gv in zip("xyz", 9.81 * gdir / np.linalg.norm(gdir)):
        v[f"gravity_{a}"] = gv
    return np.array([v[nm] for nm in lay.names])
