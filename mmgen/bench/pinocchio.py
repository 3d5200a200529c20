"""Pinocchio as the independent reference, for the tests and the benchmarks alike.

:class:`PinRef` builds a Pinocchio model of an mmgen robot from its URDF
(or from an original URDF file), applies mmgen parameter vectors to it,
and evaluates Pinocchio's own algorithms. The ``*_config`` methods take a
Pinocchio configuration (continuous joints as (cos, sin) pairs), converted
once by :meth:`PinRef.config`, which is how a Pinocchio user times a call;
the plain methods take mmgen's joint positions, for agreement checks.
A robot with mimic joints is read as Pinocchio's mimic model; its Coriolis
matrix comes from the model without mimic joints, reduced (Pinocchio 4.1's
``computeCoriolisMatrix`` ignores the coupling), and its forward dynamics
from crba and nle (``aba`` refuses mimic joints).

Pinocchio (PyPI ``pin``) is a test and benchmark dependency only: importing
this module without it raises ImportError.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ..model.geometry import rpy_to_matrix
from ..model.urdf import ee_link_name

__all__ = ["PinRef", "pin"]


class PinRef:
    """A Pinocchio model and data of an mmgen robot.

    Parameters
    ----------
    robot : mmgen.Robot
    urdf_text : str or None
        The URDF to parse; default ``robot.to_urdf()``.
    frame : str or None
        End-effector frame; default ``<robot>_end_effector`` (the frame
        :func:`mmgen.model.to_urdf` writes).
    p : (np,) array or None
        Parameter vector to apply (:meth:`set_params`); default the robot's.
    """

    def __init__(self, robot, urdf_text: str | None = None, frame: str | None = None, p=None, model=None):
        self.robot = robot
        # Mimic joints: Pinocchio's own mimic model (nv = the robot's coordinates). Its
        # computeCoriolisMatrix ignores the coupling (pin 4.1: C qd differs from nle - g), so C
        # comes from the model without mimic joints, reduced: C = A^T C_full A.
        self.coupled = bool(robot.spec.mimics)
        text = urdf_text if urdf_text is not None else robot.to_urdf()
        self.model = model if model is not None else pin.buildModelFromXML(text, mimic=self.coupled)
        self.data = self.model.createData()
        self.full = pin.buildModelFromXML(text) if self.coupled and model is None else None
        if self.full is not None:
            self.full_data = self.full.createData()
            self.A = np.zeros((self.full.nv, robot.n))
            for b in robot.spec.tree:
                self.A[self.full.joints[self.full.getJointId(b.joint.name)].idx_v, b.coord] = b.multiplier
        if self.model.nv != robot.n:
            raise ValueError(f"Pinocchio model has {self.model.nv} velocities, the robot {robot.n} joints")
        # Joints are matched by name: Pinocchio numbers a tree depth-first in its own order.
        self.jid = [self.model.getJointId(nm) for nm in robot.joint_names]
        if any(j >= self.model.njoints for j in self.jid):
            raise ValueError("the Pinocchio model lacks some of the robot's joints")
        self.iv = np.array([self.model.joints[j].idx_v for j in self.jid])
        self.frame = self.model.getFrameId(frame or ee_link_name(robot.spec))
        if self.frame >= self.model.nframes:
            raise ValueError(f"no frame {frame!r} in the Pinocchio model")
        if p is not None:
            self.set_params(p)

    def config(self, q) -> np.ndarray:
        """Mmgen joint positions -> Pinocchio configuration (continuous joints are cos/sin pairs)."""
        out = np.zeros(self.model.nq)
        for i, j in enumerate(self.jid):
            jm = self.model.joints[j]
            if jm.nq == 2:
                out[jm.idx_q:jm.idx_q + 2] = np.cos(q[i]), np.sin(q[i])
            else:
                out[jm.idx_q] = q[i]
        return out

    def _full_config(self, q) -> np.ndarray:
        """Configuration of the model without mimic joints: each mimic joint at ``a q_leader + b``."""
        out = np.zeros(self.full.nq)
        for b in self.robot.spec.tree:
            jm = self.full.joints[self.full.getJointId(b.joint.name)]
            x = b.multiplier * q[b.coord] + b.offset
            if jm.nq == 2:
                out[jm.idx_q:jm.idx_q + 2] = np.cos(x), np.sin(x)
            else:
                out[jm.idx_q] = x
        return out

    def _vec(self, v) -> np.ndarray:
        """Pinocchio's velocity-space vector in mmgen's joint order."""
        return np.asarray(v)[self.iv]

    def _pin_vec(self, v) -> np.ndarray:
        """Mmgen's joint-order vector in Pinocchio's velocity order."""
        out = np.empty(self.model.nv)
        out[self.iv] = v
        return out

    def set_params(self, p) -> None:
        """Give every Pinocchio body the inertial data and gravity of mmgen parameter vector ``p``."""
        d = self.robot.layout.decode(p)
        spec = self.robot.spec
        models = [self.model] + ([self.full] if self.full is not None else [])
        ee = spec.ee_index
        for i, tb in enumerate(spec.tree):
            j = tb.joint
            b = d.links.get(j.link.name)
            inertia = pin.Inertia.Zero() if b is None else pin.Inertia(b.mass, b.com, b.inertia)
            if i == ee:
                R_ee = rpy_to_matrix(spec.end_effector.rpy)
                c = np.array(spec.end_effector.xyz) + R_ee @ d.payload_offset
                inertia = inertia + pin.Inertia(d.payload_mass, c, np.zeros((3, 3)))
            for m in models:
                m.inertias[m.getJointId(j.name)] = inertia
        for m in models:
            m.gravity.linear = d.gravity

    # Pinocchio configuration in, as a Pinocchio user calls it.
    def M_config(self, pq) -> np.ndarray:
        """``pin.crba`` mirrored to the full symmetric matrix (crba fills the upper triangle)."""
        if self.coupled:
            # Pinocchio 4.1's crba with mimic joints is right on a fresh Data only: on a reused one,
            # state of earlier calls stays (measured here: M off by up to 1.0 on a random 8-joint tree).
            return self._fresh_crba(pq)
        M = pin.crba(self.model, self.data, pq)
        return np.triu(M) + np.triu(M, 1).T

    def _fresh_crba(self, pq) -> np.ndarray:
        M = pin.crba(self.model, self.model.createData(), pq)
        return np.triu(M) + np.triu(M, 1).T

    def nle_config(self, pq, qd) -> np.ndarray:
        """``pin.nonLinearEffects``: C(q, qd) qd + g(q)."""
        return pin.nonLinearEffects(self.model, self.data, pq, qd)

    def g_config(self, pq) -> np.ndarray:
        """``pin.computeGeneralizedGravity``."""
        return pin.computeGeneralizedGravity(self.model, self.data, pq)

    def fd_config(self, pq, qd, tau) -> np.ndarray:
        """``pin.aba``; with mimic joints (which aba refuses) ``M^-1 (tau - nle)`` from crba and nle."""
        if self.coupled:
            return np.linalg.solve(self.M_config(pq), tau - self.nle_config(pq, qd))
        return pin.aba(self.model, self.data, pq, qd, tau)

    def jacobian_config(self, pq) -> np.ndarray:
        """Position rows of the end-effector frame Jacobian, LOCAL_WORLD_ALIGNED."""
        pin.computeJointJacobians(self.model, self.data, pq)
        pin.framesForwardKinematics(self.model, self.data, pq)
        return pin.getFrameJacobian(self.model, self.data, self.frame, pin.LOCAL_WORLD_ALIGNED)[:3]

    # mmgen joint positions in, copies out (for agreement checks).
    def M(self, q):
        """Mass matrix, (n, n)."""
        return self.M_config(self.config(q))[np.ix_(self.iv, self.iv)]

    def g(self, q):
        """Gravity forces, (n,)."""
        return self._vec(self.g_config(self.config(q)))

    def Cqd(self, q, qd):
        """Velocity terms C(q, qd) qd, (n,)."""
        pq, v = self.config(q), self._pin_vec(qd)
        return self._vec(self.nle_config(pq, v) - self.g_config(pq))

    def C(self, q, qd):
        """Coriolis matrix by ``pin.computeCoriolisMatrix``, (n, n); with mimic joints ``A^T C_full A``."""
        if self.coupled:
            if self.full is None:
                raise ValueError("the Coriolis matrix of a robot with mimic joints needs the URDF (no model=)")
            Cf = pin.computeCoriolisMatrix(self.full, self.full_data, self._full_config(q), self.A @ qd)
            return self.A.T @ Cf @ self.A
        C = pin.computeCoriolisMatrix(self.model, self.data, self.config(q), self._pin_vec(qd))
        return C[np.ix_(self.iv, self.iv)]

    def rnea(self, q, qd, qdd):
        """Inverse dynamics, (n,)."""
        return self._vec(pin.rnea(self.model, self.data, self.config(q), self._pin_vec(qd), self._pin_vec(qdd)))

    def rnea_derivatives(self, q, qd, qdd):
        """``pin.computeRNEADerivatives``: dtau/dq, dtau/dqd and M, (n, n) each (no mimic joints)."""
        if self.coupled:
            raise ValueError("Pinocchio's RNEA derivatives do not take mimic joints")
        # Copies: the returned arrays are views into self.data, which the next call overwrites.
        dq, dv, da = (np.array(m) for m in pin.computeRNEADerivatives(self.model, self.data, self.config(q),
                                                                     self._pin_vec(qd), self._pin_vec(qdd)))
        da = np.triu(da) + np.triu(da, 1).T  # Pinocchio fills the upper triangle
        ix = np.ix_(self.iv, self.iv)
        return dq[ix], dv[ix], da[ix]

    def fd_derivatives(self, q, qd, tau):
        """``pin.computeABADerivatives``: dqdd/dq, dqdd/dqd and M^-1, (n, n) each (no mimic joints)."""
        if self.coupled:
            raise ValueError("Pinocchio's ABA derivatives do not take mimic joints")
        pin.computeABADerivatives(self.model, self.data, self.config(q), self._pin_vec(qd), self._pin_vec(tau))
        Minv = np.triu(self.data.Minv) + np.triu(self.data.Minv, 1).T
        ix = np.ix_(self.iv, self.iv)
        return self.data.ddq_dq[ix], self.data.ddq_dv[ix], Minv[ix]  # fancy indexing copies

    def fd(self, q, qd, tau):
        """Forward dynamics (ABA), (n,)."""
        return self._vec(self.fd_config(self.config(q), self._pin_vec(qd), self._pin_vec(tau)))

    def fk(self, q):
        """End-effector position, (3,), m."""
        pin.framesForwardKinematics(self.model, self.data, self.config(q))
        return self.data.oMf[self.frame].translation.copy()

    def jacobian(self, q):
        """End-effector position Jacobian, (3, n)."""
        return self.jacobian_config(self.config(q))[:, self.iv]

    def frame_pose(self, q):
        """End-effector frame rotation (3, 3) and position (3,)."""
        pin.framesForwardKinematics(self.model, self.data, self.config(q))
        M = self.data.oMf[self.frame]
        return M.rotation.copy(), M.translation.copy()

    def frame_jacobian(self, q):
        """End-effector frame Jacobian, (6, n), LOCAL_WORLD_ALIGNED, linear rows first."""
        pq = self.config(q)
        pin.computeJointJacobians(self.model, self.data, pq)
        pin.framesForwardKinematics(self.model, self.data, pq)
        return pin.getFrameJacobian(self.model, self.data, self.frame, pin.LOCAL_WORLD_ALIGNED)[:, self.iv]
