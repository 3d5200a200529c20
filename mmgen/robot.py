"""The user-facing :class:`Robot` and :func:`load_robot`: the façade that composes the stages.

A :class:`Robot` holds a validated description and hands each stage the
few values it needs: the symbolic model to the function builder, a
:class:`~mmgen.model.ModelInfo` and a registry to code generation and the
compiled cache, a registry to the simulator.
"""

from __future__ import annotations

import logging
import time
import warnings
from pathlib import Path

import numpy as np

from .codegen import DifferentiableFunctions, compiled_functions
from .controllers import build_controllers
from .controllers.registry import controller_specs
from .errors import CacheError, CompileError, CompilerNotFound
from .functions import DYNAMICS, Dynamics, Registry, build_dynamics
from .functions.dynamics import (
    DERIVATIVE_FUNCTIONS,
    FLOATING_FUNCTIONS,
    FRAME_FUNCTIONS,
    STEP_FUNCTIONS,
    build_derivatives,
)
from .functions.routing import RoutedFunctions
from .model import ModelInfo, ParamLayout, RobotSpec, builtin_robots, load_spec, to_urdf
from .model.joints import joint_model
from .model.mjcf import to_mjcf
from .sim import PlantRollout, Simulator
from .sim.manifold import difference_sx
from .sim.step import build_steps
from .symbolic import PARAM_MODES, ParamMode, SymbolicModel, derive
from .symbolic.derivatives import derive_fd_derivatives, derive_rnea_derivatives

__all__ = ["Robot", "load_robot", "builtin_robots", "BACKENDS"]

log = logging.getLogger(__name__)

BACKENDS = ("casadi", "c")

_fallback_warned = False

#: Stages of a cold build that take longer than this (s) say so at INFO level (the CLI shows them).
_PROGRESS_SECONDS = 2.0


def _warn_fallback(exc: Exception) -> None:
    """Say once per process that the default backend fell back to CasADi's VM, and why."""
    global _fallback_warned
    if not _fallback_warned:
        warnings.warn(f"{exc} Falling back to backend='casadi' (CasADi's virtual machine, slower).",
                      RuntimeWarning, stacklevel=3)
        _fallback_warned = True


def _mode(mode, params, where: str) -> str:
    """Resolve the parameter mode from ``mode`` and the deprecated ``params`` keyword."""
    if params is not None:
        warnings.warn(f"{where}(params=...) is deprecated; use mode=...", DeprecationWarning, stacklevel=3)
        mode = params
    if mode not in PARAM_MODES:
        raise ValueError(f"mode must be 'inputs' or 'baked', got {mode!r}")
    return mode


class Robot:
    """A robot description with its derived models, derived once and cached.

    Parameters
    ----------
    spec : RobotSpec

    Attributes
    ----------
    spec : RobotSpec
    info : ModelInfo
        What code generation needs of this robot.
    layout : ParamLayout
        Layout of the runtime parameter vector (see :mod:`mmgen.model.params`).
    """

    def __init__(self, spec: RobotSpec):
        self.spec = spec
        self.info = ModelInfo.from_spec(spec)
        self.layout: ParamLayout = self.info.layout
        self._symbolic: dict[str, SymbolicModel] = {}
        self._dynamics: dict[str, Registry] = {}
        self._controllers: dict[str, Registry] = {}
        self._derivatives: dict[str, Registry] = {}
        self._steps: dict[str, Registry] = {}
        self._merged: dict[tuple, Registry] = {}

    @property
    def name(self) -> str:
        """The robot's name, a C identifier prefixing generated symbols."""
        return self.spec.name

    @property
    def n(self) -> int:
        """Number of joints (mimic joints not counted)."""
        return self.spec.n

    @property
    def nq(self) -> int:
        """Size of q (Pinocchio's ``model.nq``): n, plus 3 per quaternion and 1 per planar joint."""
        return self.spec.nq

    @property
    def nv(self) -> int:
        """Size of qd, qdd and tau (Pinocchio's ``model.nv``); M is nv x nv."""
        return self.spec.nv

    def neutral(self) -> np.ndarray:
        """The neutral configuration (Pinocchio's ``pin.neutral``), shape (nq,)."""
        return np.array([x for j in self.spec.joints for x in joint_model(j.type).neutral()])

    def random_configuration(self, rng: np.random.Generator) -> np.ndarray:
        """A random valid configuration, shape (nq,): within the position limits, unit quaternions.

        Parameters
        ----------
        rng : numpy.random.Generator
        """
        return np.array([x for j in self.spec.joints
                         for x in joint_model(j.type).random(rng, j.limits.lower, j.limits.upper)])

    def integrate(self, q, v) -> np.ndarray:
        """``q (+) v`` joint by joint (Pinocchio's ``pin.integrate``), shape (nq,).

        Parameters
        ----------
        q : (nq,) array
        v : (nv,) array, velocity times time (m, rad)
        """
        q, v = np.asarray(q, float), np.asarray(v, float)
        qo, vo = self.spec.q_offsets, self.spec.v_offsets
        return np.array([x for k, j in enumerate(self.spec.joints)
                         for x in joint_model(j.type).integrate(q[qo[k]:qo[k + 1]], v[vo[k]:vo[k + 1]])])

    def difference(self, q0, q1) -> np.ndarray:
        """``q1 (-) q0`` joint by joint (Pinocchio's ``pin.difference``), shape (nv,).

        Parameters
        ----------
        q0, q1 : (nq,) arrays
        """
        q0, q1 = np.asarray(q0, float), np.asarray(q1, float)
        qo = self.spec.q_offsets
        return np.array([x for k, j in enumerate(self.spec.joints)
                         for x in joint_model(j.type).difference(q0[qo[k]:qo[k + 1]], q1[qo[k]:qo[k + 1]])])

    @property
    def joint_names(self) -> list[str]:
        """Joint names in the order of q."""
        return list(self.info.joint_names)

    @property
    def joint_units(self) -> list[str]:
        """``"m"`` or ``"rad"`` per entry of qd: prismatic ``"m"``, revolute ``"rad"``, per component otherwise."""
        return list(self.info.joint_units)

    @property
    def param_names(self) -> list[str]:
        """Names of the parameter vector's entries, in order."""
        return list(self.layout.names)

    @property
    def params(self) -> np.ndarray:
        """The default parameter vector (a copy), from the description."""
        return self.layout.values.copy()

    def __repr__(self) -> str:
        return f"Robot({self.name!r}, n={self.n}, source={self.spec.source!r})"

    def symbolic(self, mode: ParamMode = "inputs", *, params=None) -> SymbolicModel:
        """The sympy model (M, C, Cqd, g, tau, fk, J, energies), derived on first use.

        Parameters
        ----------
        mode : {"inputs", "baked"}
        params : deprecated alias of ``mode``
        """
        mode = _mode(mode, params, "Robot.symbolic")
        if mode not in self._symbolic:
            sym = self._symbolic[mode] = derive(self.spec, mode)
            # Progress of a cold build (compilation logs each function next); quick ones stay quiet.
            (log.info if sym.derive_seconds > _PROGRESS_SECONDS else log.debug)(
                "derived %s (%s mode): %d intermediates in %.1f s", self.name, mode, len(sym.assignments),
                sym.derive_seconds)
        return self._symbolic[mode]

    def registry(self, mode: ParamMode = "inputs", *, controllers: bool = False, derivatives: bool = False,
                 steps: bool = False, params=None) -> Registry:
        """The CasADi functions of this robot with their documentation.

        Parameters
        ----------
        mode : {"inputs", "baked"}
        controllers : bool
            False (default): the dynamics of :data:`mmgen.functions.DYNAMICS`
            only. True: followed by every registered controller (NTSMC, CTC, PID, SMC; their position error
            ``q_d (-) q``, Pinocchio's ``difference``, for joints of several coordinates).
        derivatives : bool
            True: the analytic derivatives of :data:`mmgen.functions.dynamics.DERIVATIVE_FUNCTIONS`
            (``rnea_derivatives``, ``fd_derivatives``) follow the dynamics; derived on first use.
        steps : bool
            True: the discrete-time steps of :data:`mmgen.functions.dynamics.STEP_FUNCTIONS`
            (``step_rk4``, ``step_euler`` and their Jacobians A, B, :mod:`mmgen.sim.step`) follow.
        params : deprecated alias of ``mode``

        Returns
        -------
        Registry
        """
        mode = _mode(mode, params, "Robot.registry")
        if mode not in self._dynamics:
            sym = self.symbolic(mode)
            t0 = time.perf_counter()
            self._dynamics[mode] = build_dynamics(sym, self.joint_units)
            dt = time.perf_counter() - t0
            (log.info if dt > _PROGRESS_SECONDS else log.debug)(
                "built the CasADi functions of %s (%s mode) in %.1f s", self.name, mode, dt)
        dyn = self._dynamics[mode]
        if not (controllers or derivatives or steps):
            return dyn
        # The controllers are those registered when asked (mmgen.controllers.registry): one registered (or
        # replaced) later makes a new registry, not a stale one.
        ctrl_key = (mode, tuple((s.name, id(s)) for s in controller_specs())) if controllers else None
        key = (mode, controllers, derivatives, steps, ctrl_key)
        if key not in self._merged:
            out = dyn
            if (derivatives or steps) and mode not in self._derivatives:
                t0 = time.perf_counter()
                rd, fdd = derive_rnea_derivatives(self.spec, mode), derive_fd_derivatives(self.spec, mode)
                self._derivatives[mode] = build_derivatives(rd, fdd, self.joint_units)
                dt = time.perf_counter() - t0
                (log.info if dt > _PROGRESS_SECONDS else log.debug)(
                    "derived the analytic derivatives of %s (%s mode): %d + %d intermediates, %.1f s",
                    self.name, mode, len(rd.assignments), len(fdd.assignments), dt)
            if derivatives:
                out = out.merged(self._derivatives[mode])
            if steps:
                if mode not in self._steps:
                    self._steps[mode] = build_steps(self.spec, dyn, self._derivatives[mode], self.joint_units)
                out = out.merged(self._steps[mode])
            if controllers:
                if ctrl_key not in self._controllers:
                    spec = self.spec
                    diff = None if spec.one_dof else (lambda q, q_d: difference_sx(spec, q, q_d))
                    self._controllers[ctrl_key] = build_controllers(dyn, self.nv, diff)
                out = out.merged(self._controllers[ctrl_key])
            self._merged[key] = out
        return self._merged[key]

    def dynamics(self, mode: ParamMode = "inputs", backend: str | None = None, *, derivatives: bool = False,
                 steps: bool = False, params=None) -> Dynamics:
        """Numerical dynamics with a numpy API.

        Parameters
        ----------
        mode : {"inputs", "baked"}
            ``inputs``: the functions take the parameter vector ``p``;
            ``baked``: the default values are constants in the code and ``p``
            is empty.
        backend : {"casadi", "c"} or None
            ``casadi``: CasADi's virtual machine. ``c``: generated C compiled
            with the system compiler and cached (errors are raised). None:
            ``c`` when it can be built, else ``casadi`` with one warning per
            process naming the cause (no compiler, a compile error, an
            unusable cache folder).
        derivatives : bool
            Also ``rnea_derivatives`` and ``fd_derivatives`` (analytic dtau/dq, dtau/dqd, M and dqdd/dq,
            dqdd/dqd, M^-1); with ``c`` the library holding them and the dynamics is a cache entry of its own.
        steps : bool
            Also the discrete-time steps ``step_rk4``, ``step_euler`` (``x_next = step(x, tau, dt)``) and
            their Jacobians ``step_rk4_jacobians``, ``step_euler_jacobians`` (A, B); a cache entry of its own.
        params : deprecated alias of ``mode``

        Returns
        -------
        Dynamics
        """
        mode = _mode(mode, params, "Robot.dynamics")
        if backend is not None and backend not in BACKENDS:
            raise ValueError(f"backend must be one of {BACKENDS} or None, got {backend!r}")
        defaults = self.params if mode == "inputs" else np.zeros(0)
        if backend in ("c", None):
            # A warm cache hit needs no derivation: the registry is built
            # only if the library has to be compiled.
            names = tuple(d.name for d in DYNAMICS)
            if self.spec.requested_frames:
                names += tuple(d.name for d in FRAME_FUNCTIONS)
            if not self.spec.one_dof:
                names += tuple(d.name for d in FLOATING_FUNCTIONS)
            if derivatives:
                names += tuple(d.name for d in DERIVATIVE_FUNCTIONS)
            if steps:
                names += tuple(d.name for d in STEP_FUNCTIONS)
            try:
                factory = lambda: self.registry(mode, derivatives=derivatives, steps=steps)  # noqa: E731
                funcs = compiled_functions(self.info, mode, names, factory)
                return Dynamics(funcs, self.n, defaults, mode, "c",
                                DifferentiableFunctions(self.info, mode, names, factory))
            except (CompilerNotFound, CompileError, CacheError) as exc:
                if backend == "c":
                    raise
                _warn_fallback(exc)
        funcs = self.registry(mode, derivatives=derivatives, steps=steps).functions()
        return Dynamics(funcs, self.n, defaults, mode, "casadi", RoutedFunctions(funcs))

    def simulator(self, *, dt: float, substeps: int, steps: int, backend: str = "c",
                  vector_math: bool | None = None) -> Simulator:
        """A :class:`~mmgen.sim.Simulator` of this robot's closed loops.

        Parameters
        ----------
        dt : float
            Controller period, s.
        substeps : int
            RK4 plant steps per period.
        steps : int
            Ticks per rollout.
        backend : {"c", "casadi"}
        vector_math : bool or None
            Glibc's vector math (True) or libm (False) in the compiled rollouts; None: libm unless the
            environment sets ``MMGEN_VECTOR_MATH=1`` (:class:`~mmgen.sim.Simulator`).

        Raises
        ------
        ValueError
            For a robot with a joint of several coordinates: the study's closed loop (measurement
            noise, joint stops, the payload schedule) is written for joints of one coordinate; use
            :meth:`plant` and :meth:`~mmgen.sim.PlantRollout.track` for such robots.
        """
        if not self.spec.one_dof:
            several = [j.name for j in self.spec.joints if joint_model(j.type).nq > 1]
            raise ValueError(f"{self.name}: the study's closed loop (noise, joint stops, payload schedule) "
                             f"acts on joints of one coordinate, and {', '.join(several)} has several; use "
                             f"robot.plant(dt=...).track(controller, q0, v0, reference) for a closed loop")
        return Simulator(self.registry("inputs", controllers=True), name=self.name,
                         payload_index=self.layout.payload_index, dt=dt, substeps=substeps, steps=steps,
                         backend=backend, vector_math=vector_math)

    def plant(self, *, dt: float, substeps: int = 1, backend: str = "c", friction: bool = True,
              vector_math: bool | None = None) -> PlantRollout:
        """The plant alone, torques in and states out (:class:`~mmgen.sim.PlantRollout`), any joint types.

        RK4 on the joint models' manifold (quaternions stay unit), the torque held over each period.

        Parameters
        ----------
        dt : float
            Period of the torque samples, s.
        substeps : int
            RK4 steps per period.
        backend : {"c", "casadi"}
            ``c``: the step compiled (cached); ``casadi``: CasADi's virtual machine.
        friction : bool
            Whether the joints' friction (from the parameter vector) acts.
        vector_math : bool or None
            Glibc's vector math for ``sin``, ``tanh``, ... (True) or libm (False); None: libm unless
            the environment sets ``MMGEN_VECTOR_MATH=1`` (:class:`~mmgen.sim.PlantRollout`).

        Examples
        --------
        >>> plant = robot.plant(dt=1e-3)                         # doctest: +SKIP
        >>> run = plant.run(robot.neutral(), np.zeros(robot.nv), np.zeros((1000, robot.nv)))  # doctest: +SKIP
        """
        return PlantRollout(self, dt, substeps, backend, friction, vector_math)

    def with_params(self, p) -> "Robot":
        """A new robot whose description carries parameter vector ``p``.

        Use this to write a perturbed robot to a file or URDF; for
        evaluation with other parameters pass ``p`` to the functions instead.

        Parameters
        ----------
        p : (np,) array
            Parameter vector in the layout of :attr:`layout`.

        Returns
        -------
        Robot

        Raises
        ------
        ValueError
            If ``p`` does not have shape (np,).
        SpecError
            If the resulting description is invalid (e.g. a negative mass).
        """
        return Robot(self.layout.apply(self.spec, p))

    def to_urdf(self) -> str:
        """An equivalent URDF document (see :func:`mmgen.model.urdf.to_urdf`)."""
        return to_urdf(self.spec)

    def to_mjcf(self, dt: float = 1e-3) -> str:
        """The same rigid-body dynamics as a MuJoCo model (see :func:`mmgen.model.mjcf.to_mjcf`).

        Parameters
        ----------
        dt : float
            MuJoCo's time step, s (its integrator is RK4).

        Examples
        --------
        >>> model = mujoco.MjModel.from_xml_string(robot.to_mjcf())   # doctest: +SKIP
        """
        return to_mjcf(self.spec, dt)


def load_robot(robot: str | Path, **urdf_options) -> Robot:
    """Load a built-in robot by name, or a ``.toml`` or ``.urdf`` file.

    Parameters
    ----------
    robot : str or Path
        ``"mobile_manipulator"`` (see :func:`builtin_robots`) or a path.
    **urdf_options
        For a URDF file: ``ee`` (end-effector link or frame), ``root`` and
        ``tip`` (a sub-chain), ``mimic`` (``"couple"``, ``"lock"`` or ``"error"``), ``snap`` (tolerance,
        rad; None turns it off), ``frames`` and ``root_joint`` (``"fixed"``, the default and Pinocchio's;
        ``"free-flyer"`` or ``"planar"`` for a floating base, as ``pin.buildModelFromUrdf(path,
        pin.JointModelFreeFlyer())``); see :func:`mmgen.model.urdf.parse_urdf`.

    Returns
    -------
    Robot

    Raises
    ------
    SpecError
        If the description is invalid or the file cannot be read.
    """
    return Robot(load_spec(robot, **urdf_options))


