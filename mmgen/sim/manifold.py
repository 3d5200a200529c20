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

import concurrent.futures
import ctypes
import logging
import time
from dataclasses import dataclass

import casadi as ca
import numpy as np

from .._system import usable_cores
from ..codegen import compiled_library, function_source, render
from ..codegen.lanes import (
    LANE_CLONES,
    LANE_FLAGS,
    LANES,
    LanesError,
    lanes_source,
    math_libs,
    resolve_vector_math,
    rollout_math,
)
from ..errors import SimulationDiverged
from ..model.joints import CASADI_OPS, joint_model

log = logging.getLogger(__name__)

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
    vector_math : bool or None
        ``c`` backend: glibc's vector math for the transcendental functions, single and batched runs alike,
        or (False) libm; None: libm unless the environment sets ``MMGEN_VECTOR_MATH=1``
        (:class:`mmgen.sim.Simulator` says more).
    """

    def __init__(self, robot, dt: float, substeps: int = 1, backend: str = "c", friction: bool = True,
                 vector_math: bool | None = None):
        if not dt > 0 or int(substeps) != substeps or substeps < 1:
            raise ValueError(f"need dt > 0 and a whole substeps >= 1, got dt {dt!r}, substeps {substeps!r}")
        if backend not in ("c", "casadi"):
            raise ValueError(f"backend must be 'c' or 'casadi', got {backend!r}")
        self.robot, self.dt, self.substeps, self.backend = robot, float(dt), int(substeps), backend
        self._vector_math = vector_math if vector_math is None else resolve_vector_math(vector_math)
        self.step = build_plant_step(robot.spec, robot.registry("inputs"), dt, int(substeps), friction)
        self._maps: dict = {}
        self._step_c = None
        self._loop = None      # (scalar function, batch function, sz_w, sz_iw, library) of the C tick loop
        self._lanes = False    # (lane function, library), None where the rewrite refused the tick; False: not built
        self._tick_source = None

    @property
    def vector_math(self) -> bool:
        """Whether the compiled rollouts compute with glibc's vector math (see the class's parameters)."""
        self._vector_math = resolve_vector_math(self._vector_math)
        return self._vector_math

    def _tick(self) -> ca.Function:
        """``x_next = tick(x, tau, p)`` with ``x = (q, v)``: one period of :attr:`step` on one state vector."""
        nq, nv, npar = self.step.size1_in(0), self.step.size1_in(1), self.step.size1_in(3)
        x = ca.SX.sym("x", nq + nv)
        tau, p = ca.SX.sym("tau", nv), ca.SX.sym("p", npar)
        qn, vn = self.step(x[:nq], x[nq:], tau, p)
        return ca.Function(f"{self.robot.name}_plant_tick", [x, tau, p], [ca.vertcat(qn, vn)], ["x", "tau", "p"],
                           ["x_next"])

    def _source(self) -> tuple[str, ca.Function]:
        if self._tick_source is None:
            f = self._tick()
            self._tick_source = function_source(f.name(), f, "double")
        return self._tick_source

    def c_loop(self) -> tuple:
        """The compiled C loop over the ticks (``codegen_templates/c/plant_rollout.in.c``), built on first use.

        One library per plant, whatever the number of periods: the loop reads the torque of tick ``k``
        from row ``k`` and the state from the row it wrote before.

        Returns
        -------
        tuple
            ``(function, batch, sz_w, sz_iw, library)``: the ctypes functions of one run and of B runs one
            after the other, their work sizes and the loaded library.

        Raises
        ------
        CompilerNotFound, CompileError, CacheError
        """
        if self._loop is None:
            code, f = self._source()
            nx, nv, npar = f.size1_in(0), f.size1_in(1), f.size1_in(2)
            loop = f"{self.robot.name}_plant_loop"
            code, libs = rollout_math(code, self.vector_math)  # CasADi's C alone, before the loop
            code += render("c/plant_rollout.in.c", {"name": loop, "tick": f.name(), "nx": nx, "nv": nv,
                                                    "np": npar, "sz_arg": max(f.sz_arg(), f.n_in()),
                                                    "sz_res": max(f.sz_res(), f.n_out()),
                                                    "sz_w": max(f.sz_w(), 1), "sz_iw": max(f.sz_iw(), 1)})
            lib = ctypes.CDLL(str(compiled_library(loop, code, libs=libs)))
            # iw is casadi_int, which mmgen's builds define as long long (CFLAGS).
            D, I = ctypes.POINTER(ctypes.c_double), ctypes.POINTER(ctypes.c_longlong)
            fn, batch = getattr(lib, loop), getattr(lib, f"{loop}_batch")
            fn.argtypes = [D, D, D, ctypes.c_int, D, D, I]
            batch.argtypes = [ctypes.c_int, D, D, D, ctypes.c_int, D, D, I]
            fn.restype = batch.restype = ctypes.c_int
            self._loop = (fn, batch, getattr(lib, f"{loop}_sz_w")(), getattr(lib, f"{loop}_sz_iw")(), lib)
        return self._loop

    def lanes_loop(self) -> tuple | None:
        """The compiled lane loop: :data:`~mmgen.codegen.lanes.LANES` runs per instruction stream, built on first use.

        The tick rewritten by :func:`mmgen.codegen.lanes.lanes_source` (each lane bitwise the scalar tick)
        and driven by ``codegen_templates/c/plant_lanes.in.c``.

        Returns
        -------
        tuple or None
            ``(function, library)``; None if the tick has a statement the rewrite does not know (warned
            once: :meth:`run_batch` then runs the scalar loop).

        Raises
        ------
        CompilerNotFound, CompileError, CacheError
        """
        if self._lanes is False:
            code, f = self._source()
            name = self.robot.name
            try:
                lane_code = lanes_source(code, f"{name}_plant_lanes_tick", LANES, LANE_CLONES,
                                         vector_math=self.vector_math)
            except LanesError as exc:
                log.warning("%s: batched plant rollouts run one after the other, not in SIMD lanes (%s)", name, exc)
                self._lanes = None
                return None
            loop = f"{name}_plant_lanes"
            src = lane_code + render("c/plant_lanes.in.c", {
                "name": loop, "lanes": f"{name}_plant_lanes_tick", "scalar": f"{name}_plant_loop", "W": LANES,
                "nx": f.size1_in(0), "nv": f.size1_in(1), "np": f.size1_in(2)})
            lib = ctypes.CDLL(str(compiled_library(loop, src, LANE_FLAGS, math_libs(self.vector_math))))
            D = ctypes.POINTER(ctypes.c_double)
            fn = getattr(lib, loop)
            fn.argtypes = [ctypes.c_int, D, D, D, ctypes.c_int, D]
            fn.restype = ctypes.c_int
            self._lanes = (fn, lib)
        return self._lanes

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
        if p.shape != (robot.params.size,):
            raise ValueError(f"p must have shape ({robot.params.size},), got {p.shape}")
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
            if U.ndim != 2 or U.shape[1] != nv or U.shape[0] < 1:
                raise ValueError(f"tau must have shape (N, {nv}) with N >= 1, got {U.shape}")
            N = U.shape[0]
            if self.backend == "c":
                X = self._run_c(np.concatenate([q0, v0])[None], U[None], p[None])[0]
            else:
                X = np.asarray(self._rollout(N)(np.concatenate([q0, v0]), U.T, p)).T
            Q = np.vstack([q0, X[:, :nq]])
            V = np.vstack([v0, X[:, nq:]])
        wall = time.perf_counter() - t0
        self._check_finite(Q, V)
        return PlantRun(t=self.dt * np.arange(len(Q)), q=Q, v=V, tau=U, wall_seconds=wall)

    def _run_c(self, X0: np.ndarray, U: np.ndarray, P: np.ndarray, lanes: bool = False,
               threads: int = 1) -> np.ndarray:
        """States (B, N, nx) after each period of B runs: X0 (B, nx), U (B, N, nv), P (B, np)."""
        fn, batch, sz_w, sz_iw, _ = self.c_loop()
        lane = self.lanes_loop() if lanes and X0.shape[0] > 1 else None
        X0, U, P = (np.ascontiguousarray(a, dtype=float) for a in (X0, U, P))
        B, N, nx = U.shape[0], U.shape[1], X0.shape[1]
        xs = np.empty((B, N, nx))
        D = ctypes.POINTER(ctypes.c_double)

        def part(lo: int, hi: int) -> int:
            args = [a[lo:hi].ctypes.data_as(D) for a in (X0, U, P)]
            out = xs[lo:hi].ctypes.data_as(D)
            if lane is not None:
                return lane[0](hi - lo, *args, N, out)
            w, iw = np.empty(sz_w), np.empty(sz_iw, dtype=np.int64)
            return batch(hi - lo, *args, N, out, w.ctypes.data_as(D),
                         iw.ctypes.data_as(ctypes.POINTER(ctypes.c_longlong)))

        # ctypes releases the GIL during the call: threads run their shares of the batch on separate cores.
        # Shares are whole groups of lanes, so that no thread pads a group another one could have filled.
        unit = LANES if lane is not None else 1
        k = max(1, min(int(threads), -(-B // unit)))
        cuts = [min(B, unit * round(i * B / (unit * k))) for i in range(k + 1)]
        cuts[-1] = B
        spans = [(lo, hi) for lo, hi in zip(cuts, cuts[1:]) if hi > lo]
        if len(spans) == 1:
            status = [part(*spans[0])]
        else:
            with concurrent.futures.ThreadPoolExecutor(len(spans)) as ex:
                status = list(ex.map(lambda s: part(*s), spans))
        for (lo, _), st in zip(spans, status):
            if st:
                raise RuntimeError(f"{self.robot.name}: the compiled plant step failed in the group of run "
                                   f"{lo + st - 1}")
        return xs

    def run_batch(self, q0, v0, tau, p=None, *, lanes: bool = True, threads: int | None = 1) -> list:
        """B rollouts of the plant from their own states under their own torque sequences, in one call.

        Parameters
        ----------
        q0 : (B, nq) array
        v0 : (B, nv) array
        tau : (B, N, nv) array
            Each run's joint forces, one row per period (N or N m).
        p : (np,) or (B, np) array or None
            One parameter vector for all runs or one per run; default the robot's.
        lanes : bool
            Advance :data:`~mmgen.codegen.lanes.LANES` runs at a time in SIMD lanes (default, where the
            tick's code allows it) or one after the other; both give the same numbers, bitwise.
        threads : int or None
            Threads sharing the batch (the compiled loop runs without Python's lock); None: one per core this
            process may use. The ``casadi`` backend runs the runs one after the other and ignores ``lanes``
            and ``threads``.

        Returns
        -------
        list
            A :class:`PlantRun` per run, or the :class:`~mmgen.errors.SimulationDiverged` of a run whose
            state stopped being finite (the other runs are not affected); the wall time of the call is
            shared out evenly.

        Raises
        ------
        ValueError
            If an array does not have the shape above.
        """
        robot = self.robot
        nq, nv, npar = robot.nq, robot.nv, robot.params.size
        Q0, V0, U = np.asarray(q0, float), np.asarray(v0, float), np.asarray(tau, float)
        if U.ndim != 3 or U.shape[2] != nv or U.shape[0] < 1 or U.shape[1] < 1:
            raise ValueError(f"tau must have shape (B, N, {nv}) with B, N >= 1, got {U.shape}")
        B, N = U.shape[:2]
        if Q0.shape != (B, nq) or V0.shape != (B, nv):
            raise ValueError(f"q0 must have shape ({B}, {nq}) and v0 ({B}, {nv}), got {Q0.shape} and {V0.shape}")
        P = np.asarray(robot.params if p is None else p, float)
        P = np.broadcast_to(P, (B, npar)) if P.shape == (npar,) else P
        if P.shape != (B, npar):
            raise ValueError(f"p must have shape ({npar},) or ({B}, {npar}), got {P.shape}")
        if threads is None:
            threads = usable_cores()
        if isinstance(threads, bool) or not isinstance(threads, (int, np.integer)) or threads < 1:
            raise ValueError(f"threads must be a whole number >= 1 or None, got {threads!r}")
        t0 = time.perf_counter()
        X0 = np.hstack([Q0, V0])
        if self.backend == "c":
            X = self._run_c(X0, U, P, lanes=lanes, threads=int(threads))
        else:
            X = np.stack([np.asarray(self._rollout(N)(X0[b], U[b].T, P[b])).T for b in range(B)])
        wall = (time.perf_counter() - t0) / B
        out = []
        for b in range(B):
            Q, V = np.vstack([Q0[b], X[b, :, :nq]]), np.vstack([V0[b], X[b, :, nq:]])
            try:
                self._check_finite(Q, V)
            except SimulationDiverged as exc:
                out.append(SimulationDiverged(f"run {b}: {exc}"))
                continue
            out.append(PlantRun(t=self.dt * np.arange(N + 1), q=Q, v=V, tau=U[b], wall_seconds=wall))
        return out
