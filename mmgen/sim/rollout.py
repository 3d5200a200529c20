"""Compiled rollouts of controller + plant.

With the ``c`` backend a rollout is the closed-loop step of
:mod:`mmgen.sim.plant`, generated as C by CasADi, driven by a loop from
the template ``codegen_templates/c/rollout_loop.in.c`` that takes the
constants once and calls the step N times, compiled (cached like every
other artifact) and called through ctypes: a whole run is one call into
compiled code, with no Python loop over steps and no per-tick copy of the
constants. The ``casadi`` backend runs the same step under
``casadi.Function.mapaccum`` in CasADi's virtual machine; both give the
same numbers (bitwise, in the tests).

Batches (:meth:`Simulator.run_batch`) run :data:`LANES` rollouts at a time
in SIMD lanes: the step rewritten by :mod:`mmgen.codegen.lanes`, driven by
``codegen_templates/c/rollout_lanes.in.c``, each lane bitwise its scalar
run, divergence checked in C lane by lane.
"""

from __future__ import annotations

import ctypes
import logging
import threading
import time
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..codegen import compiled_library, compiled_source, function_source, render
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
from ..model.environment import Environment, PlantLimits
from .adjoint import ADJOINT_WRT, Adjoint, adjoint_step, log_sizes, stack_weights
from .plant import CONTROLLERS, build_step
from .sensitivity import Sensitivities, run_sensitivities, sensitivity_step

log = logging.getLogger(__name__)

__all__ = ["CONTROLLERS", "Rollout", "SimulationDiverged", "Simulator", "check_divergence"]

#: A run is declared diverged beyond these magnitudes (m or rad, m/s or rad/s).
STATE_BOUND = 1e3
VELOCITY_BOUND = 1e4


@dataclass
class Rollout:
    """Logs of one run, one row per controller tick (N rows).

    Attributes
    ----------
    controller : str
    t : (N,) s
    q, qd : (N, n)  true state at the tick
    tau : (N, n)  commanded forces (held over the period)
    s : (N, n)  sliding variables of a sliding-mode law (NTSMC, SMC; zeros for the others)
    e : (N, n)  joint error q_d - q (true q)
    ee, ee_ref : (N, 3)  end-effector position and its reference, m
    payload : (N,)  payload mass held, kg
    wall_seconds : float  wall time of the compiled rollout call
    tau_applied : (N, n)  forces the actuators delivered (after saturation)
    lower, upper : (n,)  position limits the plant enforced (-inf/inf: none)
    effort : (n,)  effort limits the plant enforced (inf: none)
    states : (N, 3n) or None  the state [q, qd, z] after each tick (``Simulator.run(keep_states=True)``: what
        :meth:`Simulator.adjoint` takes as ``xs``), else None
    """

    controller: str
    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    tau: np.ndarray
    s: np.ndarray
    e: np.ndarray
    ee: np.ndarray
    ee_ref: np.ndarray
    payload: np.ndarray
    wall_seconds: float
    tau_applied: np.ndarray | None = None
    lower: np.ndarray | None = None
    upper: np.ndarray | None = None
    effort: np.ndarray | None = None
    states: np.ndarray | None = None


def _compiled(f: ca.Function) -> ca.Function:
    """Generate ``f`` as C and load it compiled (cached by its source text)."""
    code, g = function_source(f.name(), f, "double")
    return compiled_source(g.name(), code)


class Simulator:
    """Builds (once) and runs compiled rollouts of one robot.

    Parameters
    ----------
    registry : Registry
        Dynamics and controllers, ``inputs`` mode.
    name : str
        The robot's name (prefix of the compiled rollout symbols).
    payload_index : int
        Position of ``payload.mass`` in the parameter vector.
    dt : float
        Controller period, s.
    substeps : int
        RK4 plant steps per period.
    steps : int
        Ticks per rollout.
    backend : {"c", "casadi"}
        ``c``: the step generated as C and driven by the compiled C loop
        (default); ``casadi``: the step under mapaccum in CasADi's virtual
        machine (slower, no compiler needed).
    vector_math : bool or None
        ``c`` backend: compute ``sin``, ``cos``, ``tanh``, ``exp``, ``pow``, ... by glibc's vector math in
        the single and the batched rollouts alike (True; :mod:`mmgen.codegen.lanes`, the batches four lanes
        per call: faster batches, slower single runs), or by libm (False), the batches then calling it lane
        by lane. None: libm unless the environment sets ``MMGEN_VECTOR_MATH=1``
        (:func:`mmgen.codegen.lanes.resolve_vector_math`, which says which paths it covers). Either way each
        batched run is bitwise its single run; the two choices differ at round-off.
    """

    def __init__(self, registry, *, name: str, payload_index: int, dt: float, substeps: int, steps: int,
                 backend: str = "c", vector_math: bool | None = None):
        self.reg = registry
        self.name, self.dt, self.substeps, self.steps = name, dt, substeps, steps
        self.n = registry["fd"].function.size1_in(0)
        self.payload_index = payload_index
        self.backend = backend
        self._vector_math = vector_math if vector_math is None else resolve_vector_math(vector_math)
        self._roll: dict[str, ca.Function] = {}
        self._sens: dict[tuple, ca.Function] = {}
        self._adjoint: dict[tuple, tuple] = {}
        self._buffers: dict[tuple, tuple] = {}
        self._loops: dict[str, tuple] = {}
        self._lanes: dict[str, tuple | None] = {}
        self._sources: dict[str, tuple] = {}
        self._outs: dict[tuple, list[np.ndarray]] = {}
        self.step_functions = {c: build_step(registry, n=self.n, payload_index=payload_index, controller=c,
                                             dt=dt, substeps=substeps) for c in CONTROLLERS}

    @property
    def vector_math(self) -> bool:
        """Whether the compiled rollouts compute with glibc's vector math (see the class's parameters)."""
        self._vector_math = resolve_vector_math(self._vector_math)
        return self._vector_math

    def rollout_function(self, controller: str) -> ca.Function:
        """The mapaccum of one controller's step over :attr:`steps` ticks (what the ``casadi`` backend runs).

        The ``c`` backend runs :meth:`c_loop` instead; this stays available
        (compiled) for comparisons.

        Parameters
        ----------
        controller : str
            A registered controller (:data:`mmgen.controllers.CONTROLLERS`).
            Built on first use, then reused.

        Returns
        -------
        casadi.Function
            Named ``<name>_rollout_<controller>``; compiled C for ``backend="c"``, CasADi's
            virtual machine otherwise.
        """
        if controller not in self._roll:
            name = f"{self.name}_rollout_{controller}"
            f = self.step_functions[controller].mapaccum(name, self.steps)
            if f.name() != name:
                # When N is a power of mapaccum's base the tower comes back under
                # its inner name; an MX call node renames it without inlining.
                mx_in = f.mx_in()
                f = ca.Function(name, mx_in, f.call(mx_in), f.name_in(), f.name_out())
            self._roll[controller] = _compiled(f) if self.backend == "c" else f
        return self._roll[controller]

    def loop_step(self, controller: str) -> ca.Function:
        """One controller's step with the state apart from the constants, what the compiled loops call.

        ``x, c, ref, noise, m, t -> x_next, tau, s, e, ee, tau_applied`` with x = [q, qd, z] (3n) and c
        the run's constants.

        Parameters
        ----------
        controller : str
            A registered controller (:data:`mmgen.controllers.CONTROLLERS`).

        Returns
        -------
        casadi.Function
            An SX function named ``<name>_step_<controller>``.
        """
        step = self.step_functions[controller]
        nx = 3 * self.n
        x, c = ca.SX.sym("x", nx), ca.SX.sym("c", step.size1_in(0) - nx)
        ins = [ca.SX.sym(step.name_in(i), step.sparsity_in(i)) for i in range(1, step.n_in())]
        out = step(ca.vertcat(x, c), *ins)
        # CasADi's default port names (i0, o0, ...): they are part of the generated C, which keys the cache.
        return ca.Function(f"{self.name}_step_{controller}", [x, c, *ins], [out[0][:nx], *out[1:]])

    def _step_source(self, controller: str) -> tuple[str, ca.Function]:
        """CasADi's C of :meth:`loop_step` and the function it was generated from, made once per controller.

        The scalar loop and the lane loop both start from it.
        """
        if controller not in self._sources:
            self._sources[controller] = function_source(f"{self.name}_step_{controller}", self.loop_step(controller),
                                                        "double")
        return self._sources[controller]

    def c_loop(self, controller: str) -> tuple:
        """The compiled C rollout loop of one controller (built on first use, then reused).

        Parameters
        ----------
        controller : str
            A registered controller (:data:`mmgen.controllers.CONTROLLERS`).

        Returns
        -------
        tuple
            ``(function, sz_w, sz_iw, library, batch)``: the ctypes function, its work sizes, the loaded
            library and the batched function.
        """
        if controller not in self._loops:
            nx = 3 * self.n
            name = f"{self.name}_step_{controller}"
            code, f = self._step_source(controller)
            loop = f"{self.name}_rollout_loop_{controller}"
            code, libs = rollout_math(code, self.vector_math)  # CasADi's C alone, before the loop
            code += render("c/rollout_loop.in.c", {"name": loop, "step": name, "nx": nx, "n": self.n,
                                                   "sz_arg": max(f.sz_arg(), f.n_in()),
                                                   "sz_res": max(f.sz_res(), f.n_out()),
                                                   "sz_w": max(f.sz_w(), 1), "sz_iw": max(f.sz_iw(), 1)})
            lib = ctypes.CDLL(str(compiled_library(loop, code, libs=libs)))
            fn = getattr(lib, loop)
            # iw is casadi_int, which mmgen's builds define as long long (CFLAGS).
            D, I = ctypes.POINTER(ctypes.c_double), ctypes.POINTER(ctypes.c_longlong)
            fn.argtypes = [D] * 6 + [ctypes.c_int] + [D] * 7 + [I]
            fn.restype = ctypes.c_int
            batch = getattr(lib, f"{loop}_batch")
            batch.argtypes = [ctypes.c_int, ctypes.c_int] + [D] * 6 + [ctypes.c_int] + [D] * 7 + [I]
            batch.restype = ctypes.c_int
            self._loops[controller] = (fn, getattr(lib, f"{loop}_sz_w")(), getattr(lib, f"{loop}_sz_iw")(), lib,
                                       batch)
        return self._loops[controller]

    def lanes_loop(self, controller: str) -> tuple | None:
        """The compiled lane rollout of one controller: :data:`LANES` runs per instruction stream.

        The closed-loop step of :meth:`loop_step`, rewritten for :data:`LANES` lanes by
        :func:`mmgen.codegen.lanes.lanes_source` (each lane bitwise the scalar step), driven by the loop of
        ``codegen_templates/c/rollout_lanes.in.c``, which also checks divergence lane by lane.

        Parameters
        ----------
        controller : str
            A registered controller (:data:`mmgen.controllers.CONTROLLERS`).

        Returns
        -------
        tuple or None
            ``(function, library)``: the ctypes function and the loaded library; None if the step has a
            statement the lane rewrite does not know (warned once: :meth:`run_batch` then runs the scalar
            loop).

        Raises
        ------
        CompilerNotFound, CompileError, CacheError
        """
        if controller not in self._lanes:
            n, nx = self.n, 3 * self.n
            name = f"{self.name}_step_{controller}"
            code, step = self._step_source(controller)
            lanes = f"{self.name}_lanes_step_{controller}"
            loop = f"{self.name}_lanes_loop_{controller}"
            try:
                lane_code = lanes_source(code, lanes, LANES, LANE_CLONES, vector_math=self.vector_math)
            except LanesError as exc:
                log.warning("%s: batched rollouts of %s run one after the other, not in SIMD lanes (%s)",
                            self.name, controller, exc)
                self._lanes[controller] = None
                return None
            src = lane_code + render("c/rollout_lanes.in.c", {
                "name": loop, "lanes": lanes, "step": name, "scalar": f"{self.name}_rollout_loop_{controller}",
                "W": LANES, "n": n, "nx": nx, "nc": step.size1_in(1), "state_bound": repr(float(STATE_BOUND)),
                "velocity_bound": repr(float(VELOCITY_BOUND))})
            lib = ctypes.CDLL(str(compiled_library(loop, src, LANE_FLAGS, math_libs(self.vector_math))))
            fn = getattr(lib, loop)
            D = ctypes.POINTER(ctypes.c_double)
            fn.argtypes = [ctypes.c_int] + [D] * 6 + [ctypes.c_int] + [D] * 6 + [ctypes.POINTER(ctypes.c_int)]
            fn.restype = ctypes.c_int
            self._lanes[controller] = (fn, lib)
        return self._lanes[controller]

    def load(self, controller: str, lanes: bool = False) -> None:
        """Build or load, now, the compiled rollout of ``controller`` (otherwise its first run does).

        Parameters
        ----------
        controller : str
            A registered controller (:data:`mmgen.controllers.CONTROLLERS`).
        lanes : bool
            Also the lane rollout of :meth:`run_batch` (``c`` backend).
        """
        if self.backend == "c":
            self.c_loop(controller)
            if lanes:
                self.lanes_loop(controller)
        else:
            self.rollout_function(controller)

    def sensitivity_function(self, controller: str, free: tuple) -> ca.Function:
        """The (compiled, cached) forward-sensitivity rollout of :mod:`mmgen.sim.sensitivity`.

        Parameters
        ----------
        controller : str
            A registered controller (:data:`mmgen.controllers.CONTROLLERS`).
        free : tuple of int
            Positions in the controller's gain vector of the gains differentiated.

        Returns
        -------
        casadi.Function
        """
        key = (controller, tuple(free))
        if key not in self._sens:
            npar = self.reg["fd"].function.size1_in(3)
            step = sensitivity_step(self.step_functions[controller], self.n, 3 * self.n + 2 * npar, tuple(free))
            name = f"{self.name}_sensitivity_{controller}_{len(free)}"
            f = step.mapaccum(name, self.steps)
            mx_in = f.mx_in()
            f = ca.Function(name, mx_in, f.call(mx_in), f.name_in(), f.name_out())
            self._sens[key] = _compiled(f) if self.backend == "c" else f
        return self._sens[key]

    def sensitivities(self, controller: str, free: tuple, *, x0, ref, noise, payload, p_true, p_nom, gains,
                      env: Environment, limits: PlantLimits | None = None) -> Sensitivities:
        """Derivatives of a run's logs with respect to the log of the gains ``free``.

        Parameters
        ----------
        controller : str
            A registered controller (:data:`mmgen.controllers.CONTROLLERS`).
        free : tuple of int
            Positions in the gain vector (k of them).
        x0, ref, noise, payload, p_true, p_nom, gains, env, limits
            As :meth:`run`.

        Returns
        -------
        Sensitivities
        """
        x0 = np.concatenate([np.asarray(x0, float), np.zeros(3 * self.n - len(x0))])
        return run_sensitivities(self.sensitivity_function(controller, free), n=self.n, k=len(free), free=free,
                                 x0=x0, ref=ref, noise=noise, payload=payload, p_true=p_true, p_nom=p_nom,
                                 gains=np.asarray(gains, float), env=env, limits=limits or PlantLimits.none(self.n),
                                 dt=self.dt)

    def _constant_rows(self, controller: str, wrt: str) -> tuple[int, int]:
        """The rows of the run's constants ``[p_true, p_nom, gains, env, limits]`` an adjoint differentiates."""
        if wrt not in ADJOINT_WRT:
            raise ValueError(f"wrt must be one of {ADJOINT_WRT}, got {wrt!r}")
        nc = self.step_functions[controller].size1_in(0) - 3 * self.n
        npar = self.reg["fd"].function.size1_in(3)
        ngain = self.reg[controller].function.size1_in("gains")
        return (0, nc) if wrt == "all" else (2 * npar, 2 * npar + ngain)

    def adjoint_loop(self, controller: str, m: int = 1, wrt: str = "gains") -> tuple:
        """The compiled backward loop of :mod:`mmgen.sim.adjoint` for m indices (built on first use, then reused).

        Parameters
        ----------
        controller : str
            A registered controller (:data:`mmgen.controllers.CONTROLLERS`).
        m : int
            Indices differentiated together.
        wrt : {"gains", "all"}
            Differentiate with respect to the gains (and x0) only, or to every constant of the run.

        Returns
        -------
        tuple
            ``(function, sz_w, sz_iw, library)``: the ctypes function, its work sizes and the loaded library.

        Raises
        ------
        CompilerNotFound, CompileError, CacheError
        """
        key = (controller, int(m), wrt)
        if key not in self._adjoint:
            if m < 1:
                raise ValueError(f"m must be at least 1, got {m}")
            rows = self._constant_rows(controller, wrt)
            step = self.loop_step(controller)
            name = f"{self.name}_vjp_{controller}_{wrt}_{m}"
            code, vjp = function_source(name, adjoint_step(step, self.n, m, rows), "double")
            loop = f"{self.name}_adjoint_loop_{controller}_{wrt}_{m}"
            code, libs = rollout_math(code, self.vector_math)  # CasADi's C alone, before the loop
            code += render("c/adjoint_loop.in.c", {
                "name": loop, "step": step.name(), "vjp": name, "n": self.n, "m": m, "nx": 3 * self.n,
                "nc": rows[1] - rows[0], "ny": sum(log_sizes(self.n).values()),
                "sz_arg": max(vjp.sz_arg(), vjp.n_in()), "sz_res": max(vjp.sz_res(), vjp.n_out()),
                "sz_w": max(vjp.sz_w(), 1), "sz_iw": max(vjp.sz_iw(), 1)})
            lib = ctypes.CDLL(str(compiled_library(loop, code, libs=libs)))
            fn = getattr(lib, loop)
            # iw is casadi_int, which mmgen's builds define as long long (CFLAGS).
            D, I = ctypes.POINTER(ctypes.c_double), ctypes.POINTER(ctypes.c_longlong)
            fn.argtypes = [D] * 6 + [ctypes.c_int] + [D] * 6 + [I]
            fn.restype = ctypes.c_int
            self._adjoint[key] = (fn, getattr(lib, f"{loop}_sz_w")(), getattr(lib, f"{loop}_sz_iw")(), lib)
        return self._adjoint[key]

    def adjoint(self, controller: str, weights: dict, *, x0, ref, noise, payload, p_true, p_nom, gains,
                env: Environment, limits: PlantLimits | None = None, xs: np.ndarray | None = None,
                wrt: str = "gains") -> Adjoint:
        """Gradients of indices of one run with respect to its constants, by the discrete adjoint.

        The run is the one :meth:`run` makes with the same arguments; ``weights`` are the indices
        linearised at that run (:mod:`mmgen.sim.adjoint`): dJ/d(log) per tick. Needs the ``c`` backend.

        Parameters
        ----------
        controller : str
            A registered controller (:data:`mmgen.controllers.CONTROLLERS`).
        weights : dict
            Keys among ``tau``, ``s``, ``e``, ``ee``, ``tau_applied`` (arrays (N, size), or (N, size, m) for
            m indices at once) and ``x`` (weights on the state [q, qd, z] at each tick, before it; (N, 3n)
            or (N, 3n, m)). Missing keys are zero.
        x0, ref, noise, payload, p_true, p_nom, gains, env, limits
            As :meth:`run`.
        xs : (N, 3n) array or None
            The states after each tick of this run (:meth:`raw`'s first output), if already computed;
            None: the run is made first.
        wrt : {"gains", "all"}
            ``gains`` (default): the gradients with respect to the gains and x0 only (the other fields of
            the result are None; a smaller backward step); ``all``: every constant of the run too.

        Returns
        -------
        Adjoint

        Raises
        ------
        ValueError
            On the ``casadi`` backend, or on weights that do not fit.
        RuntimeError
            If the compiled loop fails.
        """
        if self.backend != "c":
            raise ValueError("adjoint gradients run compiled C: use the simulator's 'c' backend")
        n, N = self.n, self.steps
        shapes = {np.asarray(a).shape for a in weights.values()}
        m = 1 if all(len(sh) == 2 for sh in shapes) else max(sh[2] for sh in shapes if len(sh) == 3)
        wy, wx = stack_weights(weights, N, n, m)
        x0 = np.concatenate([np.asarray(x0, float), np.zeros(3 * n - len(x0))])
        limits = limits or PlantLimits.none(n)
        forward = 0.0
        if xs is None:
            xs = self.raw(controller, x0=x0, ref=ref, noise=noise, payload=payload, p_true=p_true, p_nom=p_nom,
                          gains=gains, env=env, limits=limits)[0].copy()
            forward = self.last_wall_seconds
        xs = np.ascontiguousarray(xs, dtype=float)
        if xs.shape != (N, 3 * n):
            raise ValueError(f"xs must have shape ({N}, {3 * n}), got {xs.shape}")
        parts = [np.asarray(p_true, float), np.asarray(p_nom, float), np.asarray(gains, float), env.to_vector(),
                 limits.to_vector()]
        consts = np.concatenate(parts)
        nc = self.step_functions[controller].size1_in(0) - 3 * n
        if consts.size != nc:
            raise ValueError(f"rollout constants have {consts.size} values, expected {nc}")
        c = np.ascontiguousarray
        args = [x0, consts, c(ref, dtype=float), c(noise, dtype=float), c(payload, dtype=float),
                np.arange(N) * self.dt]
        for a, k, nm in zip(args[2:], (3 * n, 2 * n, 1), ("ref", "noise", "payload")):
            if a.size != N * k:
                raise ValueError(f"rollout input {nm} has {a.size} values, expected {N * k}")
        start, stop = self._constant_rows(controller, wrt)
        fn, sz_w, sz_iw, _ = self.adjoint_loop(controller, m, wrt)
        cbar, lam0 = np.empty((m, stop - start)), np.empty((m, 3 * n))
        w, iw = np.empty(sz_w), np.empty(sz_iw, dtype=np.int64)
        D = ctypes.POINTER(ctypes.c_double)
        ptr = [a.ctypes.data_as(D) for a in (*args, xs, wy, wx, cbar, lam0, w)]
        t0 = time.perf_counter()
        status = fn(*ptr[:6], N, *ptr[6:], iw.ctypes.data_as(ctypes.POINTER(ctypes.c_longlong)))
        backward = time.perf_counter() - t0
        if status:
            raise RuntimeError(f"the compiled adjoint loop of {controller} failed (status {status})")
        if wrt == "gains":
            split = [None, None, cbar.T, None, None]
        else:
            split = np.split(cbar.T, np.cumsum([p.size for p in parts])[:-1], axis=0)
        return Adjoint(*split, x0=lam0.T, forward_seconds=forward, backward_seconds=backward)

    def run(self, controller: str, *, x0, ref: np.ndarray, noise: np.ndarray, payload: np.ndarray,
            p_true, p_nom, gains, env: Environment, limits: PlantLimits | None = None,
            label: str | None = None, keep_states: bool = False) -> Rollout:
        """Run one rollout.

        Parameters
        ----------
        controller : str
            A registered controller (:data:`mmgen.controllers.CONTROLLERS`).
        x0 : (n,) or (2n,) or (3n,) array
            Initial [q, qd, z]; missing parts are zero.
        ref : (N, 3n) array
            References [q_d, qd_d, qdd_d] at the ticks.
        noise : (N, 2n) array
            Measurement noise at the ticks.
        payload : (N,) array
            Payload mass at the ticks, kg.
        p_true, p_nom : (np,) arrays
            Plant and controller parameter vectors.
        gains : array
            The controller's gain vector (see :mod:`mmgen.controllers.gains`).
        env : Environment
        limits : PlantLimits or None
            Saturation and end stops; None: none.
        label : str or None
            Name used in errors (default: controller).
        keep_states : bool
            Keep the states after each tick in ``Rollout.states`` (for :meth:`adjoint`).

        Returns
        -------
        Rollout

        Raises
        ------
        SimulationDiverged
        """
        n = self.n
        x0 = np.concatenate([np.asarray(x0, float), np.zeros(3 * n - len(x0))])
        limits = limits or PlantLimits.none(n)
        outs = self.raw(controller, x0=x0, ref=ref, noise=noise, payload=payload, p_true=p_true, p_nom=p_nom,
                        gains=gains, env=env, limits=limits)
        return self._rollout(controller, label, x0, [o.copy() for o in outs], payload, limits,
                             self.last_wall_seconds, keep_states)

    def _rollout(self, controller, label, x0, outs, payload, limits, wall, keep_states: bool = False,
                 diverged: int | None = None) -> Rollout:
        """A Rollout of one run's logs (owned arrays), divergence checked (or given: the bad tick, -1 none)."""
        n, N = self.n, self.steps
        t = np.arange(N) * self.dt
        xs, tau, s, e, ee, tau_applied = outs
        label = label or controller
        if diverged is not None and diverged >= 0:
            raise _diverged(label, diverged, xs[diverged], n, self.dt)
        states = np.vstack([x0[None, :], xs[:-1]])
        roll = Rollout(controller=label, t=t, q=states[:, :n], qd=states[:, n:2 * n],
                       tau=tau, s=s, e=e, ee=ee, ee_ref=np.zeros((N, 3)), payload=np.array(payload, float),
                       wall_seconds=wall, tau_applied=tau_applied,
                       # What the plant enforced: a switched-off limit is no limit.
                       lower=np.array(limits.lower) if limits.end_stops else np.full(n, -np.inf),
                       upper=np.array(limits.upper) if limits.end_stops else np.full(n, np.inf),
                       effort=np.array(limits.effort) if limits.saturation else np.full(n, np.inf),
                       states=xs if keep_states else None)
        if diverged is None:
            check_divergence(roll, xs, self.dt)
        return roll

    def run_batch(self, controller: str, runs: list[dict], *, lanes: bool = True) -> list:
        """Several rollouts of one controller in one compiled call (``c`` backend; one call each otherwise).

        Parameters
        ----------
        controller : str
            A registered controller (:data:`mmgen.controllers.CONTROLLERS`).
        runs : list of dict
            Keyword arguments of :meth:`run` (``x0``, ``ref``, ``noise``, ``payload``, ``p_true``, ``p_nom``,
            ``gains``, ``env``, ``limits``, ``label``, ``keep_states``), one dict per rollout.
        lanes : bool
            Advance :data:`LANES` runs at a time in SIMD lanes (:meth:`lanes_loop`; default, where the
            step's code allows it), or one after the other through the scalar loop (:meth:`c_loop`). Both
            give the same numbers, bitwise.

        Returns
        -------
        list
            A :class:`Rollout` per run (its arrays are views of the batch's buffers), or the
            :class:`SimulationDiverged` of a run that diverged (the other runs go on); the wall time of
            the call is shared out evenly.

        Raises
        ------
        ValueError
            If an input does not have the number of values the rollout function expects.
        RuntimeError
            If the compiled loop fails.
        """
        if self.backend != "c" or len(runs) <= 1:
            out = []
            for r in runs:
                try:
                    out.append(self.run(controller, **r))
                except SimulationDiverged as exc:
                    out.append(exc)
            return out
        n, N, B = self.n, self.steps, len(runs)
        step = self.step_functions[controller]
        nc = step.size1_in(0) - 3 * n
        x0s, cs, lims = np.zeros((B, 3 * n)), np.empty((B, nc)), []
        for b, r in enumerate(runs):
            x0 = np.asarray(r["x0"], float).ravel()
            if x0.size not in (n, 2 * n, 3 * n):
                raise ValueError(f"rollout input x0 of run {b} has {x0.size} values, expected {n}, {2 * n} or {3 * n}")
            x0s[b, :x0.size] = x0
            lims.append(r.get("limits") or PlantLimits.none(n))
            c = np.concatenate([r["p_true"], r["p_nom"], r["gains"], r["env"].to_vector(), lims[-1].to_vector()])
            if c.size != nc:
                raise ValueError(f"rollout constants of run {b} have {c.size} values, expected {nc}")
            cs[b] = c
        stack = []
        for k, width in (("ref", 3 * n), ("noise", 2 * n), ("payload", 1)):
            a = np.empty((B, N, width))
            for b, r in enumerate(runs):
                v = np.asarray(r[k], float)
                if v.size != N * width:
                    raise ValueError(f"rollout input {k} of run {b} has {v.size} values, expected {N * width}")
                a[b] = v.reshape(N, width)
            stack.append(a)
        sizes = [3 * n] + [step.size1_out(i) for i in range(1, step.n_out())]
        outs = [np.empty((B, N, k)) for k in sizes]
        D = ctypes.POINTER(ctypes.c_double)
        keep = (x0s, cs, *stack, np.arange(N) * self.dt, *outs)  # alive during the call
        ptr = [a.ctypes.data_as(D) for a in keep]
        diverged = None
        if lanes and (loop := self.lanes_loop(controller)) is not None:
            fn, _ = loop
            diverged = np.empty(B, dtype=np.intc)
            t0 = time.perf_counter()
            status = fn(B, *ptr[:6], N, *ptr[6:], diverged.ctypes.data_as(ctypes.POINTER(ctypes.c_int)))
        else:
            _, sz_w, sz_iw, _, batch = self.c_loop(controller)
            w, iw = np.empty(sz_w), np.empty(sz_iw, dtype=np.int64)
            t0 = time.perf_counter()
            status = batch(B, nc, *ptr[:6], N, *ptr[6:], w.ctypes.data_as(D),
                           iw.ctypes.data_as(ctypes.POINTER(ctypes.c_longlong)))
        wall = (time.perf_counter() - t0) / B
        if status:
            raise RuntimeError(f"the compiled rollout of {controller} failed in run {status - 1} (batched)")
        result = []
        for b, r in enumerate(runs):
            try:
                result.append(self._rollout(controller, r.get("label"), x0s[b], [o[b] for o in outs],
                                            r["payload"], lims[b], wall, bool(r.get("keep_states")),
                                            diverged=None if diverged is None else int(diverged[b])))
            except SimulationDiverged as exc:
                result.append(exc)
        return result

    def raw(self, controller: str, *, x0, ref, noise, payload, p_true, p_nom, gains, env: Environment,
            limits: PlantLimits | None = None) -> list:
        """The rollout's output buffers, unchecked: ``[x (N, 3n), tau, s, e, ee, tau_applied]``.

        Row k of the first holds the state after tick k. The buffers are
        reused by the next call; copy what you keep.

        Parameters
        ----------
        controller : str
            A registered controller (:data:`mmgen.controllers.CONTROLLERS`).
        x0 : (n,) or (2n,) or (3n,) array
            Initial [q, qd, z]; missing parts are zero.
        ref : (N, 3n) array
            References [q_d, qd_d, qdd_d] at the ticks.
        noise : (N, 2n) array
            Measurement noise at the ticks.
        payload : (N,) array
            Payload mass at the ticks, kg.
        p_true, p_nom : (np,) arrays
            Plant and controller parameter vectors.
        gains : array
            The controller's gain vector (see :mod:`mmgen.controllers.gains`).
        env : Environment
        limits : PlantLimits or None
            Saturation and end stops; None: none.

        Returns
        -------
        list of arrays
            Each of N rows; also sets ``last_wall_seconds`` to the time of the call, s.

        Raises
        ------
        ValueError
            If an input does not have the number of values the rollout function expects.
        """
        N, n = self.steps, self.n
        c = np.ascontiguousarray
        x0 = np.concatenate([np.asarray(x0, float), np.zeros(3 * n - len(x0))])
        lim = (limits or PlantLimits.none(n)).to_vector()
        consts = np.concatenate([p_true, p_nom, gains, env.to_vector(), lim]).astype(float)
        args = [x0, consts, c(ref, dtype=float), c(noise, dtype=float), c(payload, dtype=float),
                np.arange(N) * self.dt]
        step = self.step_functions[controller]
        want = [3 * n, step.size1_in(0) - 3 * n] + [step.nnz_in(i) * N for i in range(1, step.n_in())]
        names = ["x0", "constants", *step.name_in()[1:]]
        for a, k, nm in zip(args, want, names):
            if a.size != k:
                raise ValueError(f"rollout input {nm} has {a.size} values, expected {k}")
        # Output buffers persist per controller and thread: fresh pages would be
        # faulted in on every run.
        key = (controller, threading.get_ident())
        outs = self._outs.get(key)
        if outs is None:
            sizes = [3 * n] + [step.size1_out(i) for i in range(1, step.n_out())]
            outs = self._outs[key] = [np.empty((N, k)) for k in sizes]
        if self.backend == "c":
            fn, sz_w, sz_iw, _, _ = self.c_loop(controller)
            if key not in self._buffers:
                self._buffers[key] = (np.empty(sz_w), np.empty(sz_iw, dtype=np.int64))
            w, iw = self._buffers[key]
            D = ctypes.POINTER(ctypes.c_double)
            ptr = [a.ctypes.data_as(D) for a in (*args, *outs, w)]
            t0 = time.perf_counter()
            status = fn(*ptr[:6], N, *ptr[6:], iw.ctypes.data_as(ctypes.POINTER(ctypes.c_longlong)))
            self.last_wall_seconds = time.perf_counter() - t0
            if status:
                raise RuntimeError(f"the compiled rollout of {controller} failed (status {status})")
            return outs
        F = self.rollout_function(controller)
        # A row-major (N, k) numpy array is CasADi's column-major (k, N):
        # binding the arrays to a FunctionBuffer skips every conversion, which
        # otherwise costs more than the rollout itself.
        if key not in self._buffers:
            self._buffers[key] = (F.buffer(), [np.empty((N, F.size1_out(0)))])
        (buf, ev), (xc,) = self._buffers[key]
        vm_args = [np.concatenate([x0, consts]), *args[2:]]
        for i, a in enumerate(vm_args):
            buf.set_arg(i, memoryview(a))
        buf.set_res(0, memoryview(xc))
        for i, o in enumerate(outs[1:], start=1):
            buf.set_res(i, memoryview(o))
        t0 = time.perf_counter()
        ev()
        self.last_wall_seconds = time.perf_counter() - t0
        outs[0][:] = xc[:, :3 * n]
        return outs


def check_divergence(roll: Rollout, xs: np.ndarray, dt: float) -> None:
    """Raise SimulationDiverged naming the controller, step and time of the first bad state.

    A state is bad when any entry is NaN or Inf, ``|q|`` exceeds :data:`STATE_BOUND` or ``|qd|``
    exceeds :data:`VELOCITY_BOUND`.

    Parameters
    ----------
    roll : Rollout
        The run; its ``controller`` label is named in the error and ``q`` gives n.
    xs : (N, k) array
        State after each tick, ``[q, qd, ...]`` in its first 2n columns (k >= 2n).
    dt : float
        Controller period, s (the time in the message is ``(k + 1) dt``).

    Raises
    ------
    SimulationDiverged
    """
    n = roll.q.shape[1]
    bad = ~np.isfinite(xs).all(axis=1) | (np.abs(xs[:, :n]) > STATE_BOUND).any(axis=1) \
        | (np.abs(xs[:, n:2 * n]) > VELOCITY_BOUND).any(axis=1)
    if bad.any():
        k = int(np.argmax(bad))
        raise _diverged(roll.controller, k, xs[k], n, dt)


def _diverged(label: str, k: int, row: np.ndarray, n: int, dt: float) -> SimulationDiverged:
    """The error of a run whose state after tick k (``row``) is the first bad one."""
    what = "NaN or Inf" if not np.isfinite(row).all() else "a state beyond the bounds"
    return SimulationDiverged(f"{label} diverged at step {k + 1} (t = {(k + 1) * dt:.4f} s): {what} "
                              f"(|q| <= {STATE_BOUND:g}, |qd| <= {VELOCITY_BOUND:g})")
