"""RK4 on the configuration manifold, and the plant-only rollout (torques in, states out).

A robot with a free-flyer, spherical or planar joint has a configuration
``q`` on a Lie group (unit quaternions, SE(2), SE(3)) and a velocity ``v``
in its Lie algebra (Pinocchio's conventions, :mod:`mmgen.model.joints`):
``q`` cannot be advanced by ``q + h qdot``. The integrator here is the
Runge-Kutta-Munthe-Kaas form of classical RK4 (Munthe-Kaas 1998, "Runge-
Kutta methods on Lie groups"): every stage moves from the step's start
with the joint models' ``integrate``, ``q_i = q0 (+) Theta_i``, and the
stage's velocity enters through the inverse derivative of the
exponential, truncated after the terms fourth order needs::

    Theta_dot = v + [Theta, v] / 2 + [Theta, [Theta, v]] / 12

(velocities in the local frame: ``q(t) = q0 exp(Theta(t))``). The
quaternions stay unit to round-off, since ``integrate`` renormalises, and
the step is fourth order on the group (shown by halving the step in the
tests). For joints of one coordinate the brackets vanish and ``integrate``
is ``q + v``: the step is then exactly :func:`mmgen.sim.rk4_step`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..errors import SimulationDiverged
from ..model.joints import CASADI_OPS, joint_model

__all__ = ["integrate_sx", "difference_sx", "bracket_sx", "rk4_manifold_step", "build_plant_step", "PlantRun",
           "PlantRollout"]


def _split(spec):
    """(joint model, q slice, v slice) per joint."""
    qo, vo = spec.q_offsets, spec.v_offsets
    return [(joint_model(j.type), slice(qo[k], qo[k + 1]), slice(vo[k], vo[k + 1])) for k, j in enumerate(spec.joints)]


def integrate_sx(spec, q, v):
    """``q (+) v`` joint by joint on CasADi expressions.

    Parameters
    ----------
    spec : RobotSpec
    q : casadi.SX (nq, 1)
    v : casadi.SX (nv, 1)
        Velocity times time (m, rad).

    Returns
    -------
    casadi.SX (nq, 1)
    """
    parts = []
    for jm, qs, vs in _split(spec):
        qj = [q[i] for i in range(qs.start, qs.stop)]
        vj = [v[i] for i in range(vs.start, vs.stop)]
        parts += jm.integrate(qj, vj, CASADI_OPS)
    return ca.vertcat(*parts)


def difference_sx(spec, q0, q1):
    """``q1 (-) q0`` joint by joint on CasADi expressions (Pinocchio's ``difference``).

    Parameters
    ----------
    spec : RobotSpec
    q0, q1 : casadi.SX (nq, 1)

    Returns
    -------
    casadi.SX (nv, 1)
        The velocity (local frame) that takes q0 to q1 in unit time; ``q1 - q0`` for one-coordinate joints.
    """
    parts = []
    for jm, qs, _ in _split(spec):
        a = [q0[i] for i in range(qs.start, qs.stop)]
        b = [q1[i] for i in range(qs.start, qs.stop)]
        parts += jm.difference(a, b, CASADI_OPS)
    return ca.vertcat(*parts)


def bracket_sx(spec, x, y):
    """The Lie bracket ``[x, y]`` of two velocities, joint by joint (zero for one-coordinate joints).

    Parameters
    ----------
    spec : RobotSpec
    x, y : casadi.SX (nv, 1)

    Returns
    -------
    casadi.SX (nv, 1)
    """
    parts = []
    for jm, _, vs in _split(spec):
        xj = [x[i] for i in range(vs.start, vs.stop)]
        yj = [y[i] for i in range(vs.start, vs.stop)]
        parts += jm.bracket(xj, yj)
    return ca.vertcat(*parts)


def rk4_manifold_step(spec, f, t, q, v, h):
    """One RK4 step of ``(q, v)`` with ``vdot = f(t, q, v)`` on the joint models' manifold.

    Parameters
    ----------
    spec : RobotSpec
    f : callable (t, q, v) -> vdot
        CasADi.
    t : float or symbol
        Time at the start of the step, s.
    q : casadi.SX (nq, 1)
    v : casadi.SX (nv, 1)
    h : float
        Step, s.

    Returns
    -------
    (q_next, v_next) : casadi.SX (nq, 1), (nv, 1)
    """
    abelian = all(jm.abelian for jm, _, _ in _split(spec))

    def tangent(theta, vv):
        # d/dt of the exponential coordinates at theta for the body velocity vv (see the module docstring).
        if abelian:
            return vv
        b = bracket_sx(spec, theta, vv)
        return vv + b / 2 + bracket_sx(spec, theta, b) / 12

    def at(theta):
        return q + theta if abelian else integrate_sx(spec, q, theta)

    k1q, k1v = v, f(t, q, v)
    th2 = h / 2 * k1q
    v2 = v + h / 2 * k1v
    k2q, k2v = tangent(th2, v2), f(t + h / 2, at(th2), v2)
    th3 = h / 2 * k2q
    v3 = v + h / 2 * k2v
    k3q, k3v = tangent(th3, v3), f(t + h / 2, at(th3), v3)
    th4 = h * k3q
    v4 = v + h * k3v
    k4q, k4v = tangent(th4, v4), f(t + h, at(th4), v4)
    theta = h / 6 * (k1q + 2 * k2q + 2 * k3q + k4q)
    return at(theta), v + h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)


def build_plant_step(spec, registry, dt: float, substeps: int = 1, friction: bool = True) -> ca.Function:
    """The plant alone: ``q_next, v_next = plant_step(q, v, tau, p)`` over one period ``dt``.

    Forward dynamics with the joints' friction (``tau - tau_f(v)``), torque
    held over the period, ``substeps`` RK4 steps on the manifold.

    Parameters
    ----------
    spec : RobotSpec
    registry : Registry
        The robot's dynamics (``fd`` and ``friction``).
    dt : float
        Period, s.
    substeps : int
    friction : bool
        Whether the joint friction of the parameter vector acts.

    Returns
    -------
    casadi.Function
        Inputs q (nq), v (nv), tau (nv, N or N m), p; outputs q_next, v_next.
    """
    fd, fr = registry["fd"].function, registry["friction"].function
    nq, nv, npar = fd.size1_in(0), fd.size1_in(1), fd.size1_in(3)
    q, v, tau, p = ca.SX.sym("q", nq), ca.SX.sym("v", nv), ca.SX.sym("tau", nv), ca.SX.sym("p", npar)

    def f(_t, qq, vv):
        return fd(qq, vv, tau - fr(vv, p) if friction else tau, p)

    h = dt / substeps
    qn, vn = q, v
    for j in range(substeps):
        qn, vn = rk4_manifold_step(spec, f, j * h, qn, vn, h)
    return ca.Function("plant_step", [q, v, tau, p], [qn, vn], ["q", "v", "tau", "p"], ["q_next", "v_next"])


@dataclass
class PlantRun:
    """States of a plant rollout.

    Attributes
    ----------
    t : (N + 1,) s
    q : (N + 1, nq)  configurations (unit quaternions for free-flyer and spherical joints)
    v : (N + 1, nv)  velocities (local frame for several-coordinate joints)
    tau : (N, nv)  applied joint forces, held over each period
    wall_seconds : float  wall time of the rollout
    e : (N, nv) or None  the controller's position error ``q_d (-) q`` at each period's start
        (:meth:`PlantRollout.track`; m or rad, local frame for several-coordinate joints)
    """

    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    tau: np.ndarray
    wall_seconds: float
    e: np.ndarray | None = None


class PlantRollout:
    """Rollouts of the plant alone: a torque sequence (or a controller callback) in, states out.

    Parameters
    ----------
    robot : mmgen.Robot
    dt : float
        Period of the torque samples, s.
    substeps : int
        RK4 steps per period.
    backend : {"c", "casadi"}
        ``c`` (default): the step generated as C and compiled (cached); ``casadi``: CasADi's virtual machine.
    friction : bool
        Whether the joints' friction acts.
    """

    def __init__(self, robot, dt: float, substeps: int = 1, backend: str = "c", friction: bool = True):
        if not dt > 0 or int(substeps) != substeps or substeps < 1:
            raise ValueError(f"need dt > 0 and a whole substeps >= 1, got dt {dt!r}, substeps {substeps!r}")
        if backend not in ("c", "casadi"):
            raise ValueError(f"backend must be 'c' or 'casadi', got {backend!r}")
        self.robot, self.dt, self.substeps, self.backend = robot, float(dt), int(substeps), backend
        self.step = build_plant_step(robot.spec, robot.registry("inputs"), dt, int(substeps), friction)
        self._maps: dict = {}
        self._step_c = None

    def _compiled(self, f: ca.Function) -> ca.Function:
        if self.backend == "casadi":
            return f
        from .rollout import _compiled
        return _compiled(f)

    def _rollout(self, N: int) -> ca.Function:
        if N not in self._maps:
            nq = self.step.size1_in(0)
            x = ca.SX.sym("x", nq + self.step.size1_in(1))
            tau, p = ca.SX.sym("tau", self.step.size1_in(2)), ca.SX.sym("p", self.step.size1_in(3))
            qn, vn = self.step(x[:nq], x[nq:], tau, p)
            one = ca.Function(f"{self.robot.name}_plant_tick", [x, tau, p], [ca.vertcat(qn, vn)])
            # mapaccum maps p, unaccumulated, over the ticks: it rides in a repeated column.
            self._maps[N] = self._compiled(one.mapaccum(f"{self.robot.name}_plant_{N}", N))
        return self._maps[N]

    def _tracker(self, controller: str, N: int) -> ca.Function:
        key = (controller, N)
        if key not in self._maps:
            robot = self.robot
            nq, nv = robot.nq, robot.nv
            ctrl = robot.registry("inputs", controllers=True)[controller].function
            npar, ngain = self.step.size1_in(3), ctrl.size1_in(ctrl.n_in() - 1)
            x = ca.SX.sym("x", nq + 2 * nv)                    # q, v, z (the PID integral)
            ref = ca.SX.sym("ref", nq + 2 * nv)                # q_d, qd_d, qdd_d
            c = ca.SX.sym("c", 2 * npar + ngain)               # p_true, p_nom, gains
            q, v, z = x[:nq], x[nq:nq + nv], x[nq + nv:]
            p_true, p_nom, gains = c[:npar], c[npar:2 * npar], c[2 * npar:]
            args = {"q": q, "qd": v, "q_d": ref[:nq], "qd_d": ref[nq:nq + nv], "qdd_d": ref[nq + nv:],
                    "z": z, "p": p_nom, "gains": gains}
            # The controller's inputs by name: any registered law with these ports plugs in.
            tau = ctrl.call([args[k] for k in ctrl.name_in()])[0]
            e = difference_sx(robot.spec, q, ref[:nq])
            qn, vn = self.step(q, v, tau, p_true)
            tick = ca.Function(f"{robot.name}_track_{controller}_tick", [x, ref, c],
                               [ca.vertcat(qn, vn, z + self.dt * e), tau, e])
            # Only x is accumulated; c, one column, is repeated over the ticks by mapaccum.
            self._maps[key] = self._compiled(tick.mapaccum(f"{robot.name}_track_{controller}_{N}", N))
        return self._maps[key]

    def track(self, controller: str, q0, v0, reference, *, gains=None, p=None, p_nom=None) -> PlantRun:
        """Closed loop: a generated controller (``ntsmc``, ``ctc``, ``pid``) tracking a reference.

        The controller sees the exact state and the nominal parameters ``p_nom`` once per period
        (zero-order hold), its position error is ``q_d (-) q`` (the joint models' ``difference``),
        and the plant (parameters ``p``) advances by RK4 on the manifold, as in :meth:`run`. A free-flyer
        root is actuated like every other joint here (six base forces): the laws are fully actuated.

        Parameters
        ----------
        controller : str
            A controller of ``robot.registry(controllers=True)``.
        q0 : (nq,) array
        v0 : (nv,) array
        reference : tuple (q_d, qd_d, qdd_d)
            Arrays (N, nq), (N, nv), (N, nv): the reference at each period's start (m or rad and their rates;
            unit quaternions for free-flyer and spherical joints).
        gains : array or None
            The controller's gain vector (layout in :mod:`mmgen.controllers.gains`, per velocity); default
            the registry's documented default.
        p, p_nom : (np,) arrays or None
            The plant's and the controller's parameter vectors; default the robot's.

        Returns
        -------
        PlantRun
            With the commanded torques as ``tau`` and the position error as ``e``.

        Raises
        ------
        SimulationDiverged
            If a state stops being finite.
        """
        robot = self.robot
        nq, nv = robot.nq, robot.nv
        reg = robot.registry("inputs", controllers=True)
        if controller not in reg or reg[controller].inputs[-1].name != "gains":
            raise ValueError(f"unknown controller {controller!r}")
        q0, v0 = np.asarray(q0, float).reshape(-1), np.asarray(v0, float).reshape(-1)
        if q0.shape != (nq,) or v0.shape != (nv,):
            raise ValueError(f"q0 must have shape ({nq},) and v0 ({nv},), got {q0.shape} and {v0.shape}")
        try:
            Qd, Vd, Ad = (np.asarray(r, float) for r in reference)
        except (TypeError, ValueError) as exc:
            raise ValueError("reference must be a tuple (q_d, qd_d, qdd_d) of arrays") from exc
        N = Qd.shape[0] if Qd.ndim == 2 else 0
        for name, arr, width in (("q_d", Qd, nq), ("qd_d", Vd, nv), ("qdd_d", Ad, nv)):
            if arr.ndim != 2 or arr.shape != (N, width) or N < 1:
                raise ValueError(f"reference {name} must have shape (N, {width}) with N >= 1 like q_d, "
                                 f"got {arr.shape}")
        port = reg[controller].inputs[-1]
        g = np.asarray(port.example if gains is None else gains, float).reshape(-1)
        if g.shape != (port.shape[0],):
            raise ValueError(f"{controller} gains must have shape ({port.shape[0]},), got {g.shape}")
        p = robot.params if p is None else np.asarray(p, float).reshape(-1)
        p_nom = robot.params if p_nom is None else np.asarray(p_nom, float).reshape(-1)
        for name, arr in (("p", p), ("p_nom", p_nom)):
            if arr.shape != (robot.params.size,):
                raise ValueError(f"{name} must have shape ({robot.params.size},), got {arr.shape}")
        f = self._tracker(controller, N)
        t0 = time.perf_counter()
        X, U, E = f(np.concatenate([q0, v0, np.zeros(nv)]),
                                               np.hstack([Qd, Vd, Ad]).T, np.concatenate([p, p_nom, g]))
        wall = time.perf_counter() - t0
        X = np.asarray(X).T
        Q, V = np.vstack([q0, X[:, :nq]]), np.vstack([v0, X[:, nq:nq + nv]])
        self._check_finite(Q, V)
        return PlantRun(t=self.dt * np.arange(N + 1), q=Q, v=V, tau=np.asarray(U).T, wall_seconds=wall,
                        e=np.asarray(E).T)

    def _check_finite(self, Q, V) -> None:
        bad = ~(np.isfinite(Q).all(axis=1) & np.isfinite(V).all(axis=1))
        if bad.any():
            k = int(np.argmax(bad))
            raise SimulationDiverged(f"{self.robot.name}: the plant rollout is not finite from step {k} "
                                     f"(t = {k * self.dt:g} s) on; a smaller dt or more substeps may help")

    def run(self, q0, v0, tau, p=None, steps: int | None = None) -> PlantRun:
        """Roll the plant out from ``(q0, v0)``.

        Parameters
        ----------
        q0 : (nq,) array
        v0 : (nv,) array
        tau : (N, nv) array, or callable (t, q, v) -> (nv,) array
            The joint forces of each period (N or N m), or a controller called once per period
            with the state at its start (a Python loop over periods around the compiled step).
        p : (np,) array or None
            Parameter vector; default the robot's.
        steps : int or None
            Periods to run when ``tau`` is a controller (required then).

        Returns
        -------
        PlantRun

        Raises
        ------
        SimulationDiverged
            If a state stops being finite (the step named).
        """
        robot = self.robot
        nq, nv = robot.nq, robot.nv
        q0, v0 = np.asarray(q0, float).reshape(-1), np.asarray(v0, float).reshape(-1)
        if q0.shape != (nq,) or v0.shape != (nv,):
            raise ValueError(f"q0 must have shape ({nq},) and v0 ({nv},), got {q0.shape} and {v0.shape}")
        p = robot.params if p is None else np.asarray(p, float).reshape(-1)
        t0 = time.perf_counter()
        if callable(tau):
            if steps is None or int(steps) != steps or steps < 1:
                raise ValueError(f"a controller callback needs steps, a whole number >= 1; got {steps!r}")
            if self._step_c is None:
                self._step_c = self._compiled(self.step)
            qs, vs, taus = [q0], [v0], []
            for k in range(int(steps)):
                u = np.asarray(tau(k * self.dt, qs[-1], vs[-1]), float).reshape(-1)
                if u.shape != (nv,):
                    raise ValueError(f"the controller returned shape {u.shape}, expected ({nv},)")
                qn, vn = self._step_c(qs[-1], vs[-1], u, p)
                qs.append(np.asarray(qn).reshape(-1))
                vs.append(np.asarray(vn).reshape(-1))
                taus.append(u)
            Q, V, U = np.array(qs), np.array(vs), np.array(taus)
        else:
            U = np.asarray(tau, float)
            if U.ndim != 2 or U.shape[1] != nv:
                raise ValueError(f"tau must have shape (N, {nv}), got {U.shape}")
            N = U.shape[0]
            X = np.asarray(self._rollout(N)(np.concatenate([q0, v0]), U.T, p)).T
            Q = np.vstack([q0, X[:, :nq]])
            V = np.vstack([v0, X[:, nq:]])
        wall = time.perf_counter() - t0
        self._check_finite(Q, V)
        return PlantRun(t=self.dt * np.arange(len(Q)), q=Q, v=V, tau=U, wall_seconds=wall)
