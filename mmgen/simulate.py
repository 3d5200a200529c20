"""Closed-loop simulation: compiled rollouts of controller + plant.

One closed-loop step is a CasADi function: the controller sees the nominal
model and measured (noisy) states and is held for one period (zero-order
hold); the plant, with the true parameters, a time-varying payload, smooth
friction and the end-effector force of eq. 23 (``tau_dis = J^T delta``),
advances by fixed-step RK4 with ``substeps`` steps per period. The rollout
is that step under ``casadi.Function.mapaccum``, generated into C and
compiled (cached like every other artifact), so a whole run is one call
into compiled code: there is no Python loop over steps.

State ``x = [q, qd, z]`` (z: PID integral, carried for every controller so
that all rollouts share one layout).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import casadi as ca
import numpy as np

__all__ = ["CONTROLLERS", "Rollout", "SimulationDiverged", "build_step", "Simulator", "rk4_step"]

CONTROLLERS = ("ntsmc", "ctc", "pid")

#: A run is declared diverged beyond these magnitudes (m or rad, m/s or rad/s).
STATE_BOUND = 1e3
VELOCITY_BOUND = 1e4


class SimulationDiverged(RuntimeError):
    """A rollout produced NaN, Inf or states beyond the bounds."""


@dataclass
class Rollout:
    """Logs of one run, one row per controller tick (N rows).

    Attributes
    ----------
    controller : str
    t : (N,) s
    q, qd : (N, n)  true state at the tick
    tau : (N, n)  commanded forces (held over the period)
    s : (N, n)  NTSMC sliding variables (zeros for other controllers)
    e : (N, n)  joint error q_d - q (true q)
    ee, ee_ref : (N, 3)  end-effector position and its reference, m
    payload : (N,)  payload mass held, kg
    wall_seconds : float  wall time of the compiled rollout call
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


def rk4_step(f, t, x, h):
    """One classical RK4 step of ``xdot = f(t, x)`` (CasADi or numpy)."""
    k1 = f(t, x)
    k2 = f(t + h / 2, x + h / 2 * k1)
    k3 = f(t + h / 2, x + h / 2 * k2)
    k4 = f(t + h, x + h * k3)
    return x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)


def build_step(reg, n: int, payload_index: int, controller: str, dt: float, substeps: int) -> ca.Function:
    """The closed-loop step ``[x_next, c], tau, s, e, ee = step([x, c], ref, noise, m, t)``.

    ``x = [q, qd, z]`` (3n); ``c = [p_true, p_nom, gains, env]`` constants
    passed through; ``ref = [q_d, qd_d, qdd_d]`` (3n); ``noise = [n_q, n_qd]``
    (2n); ``m`` the payload mass (kg); ``t`` the tick time (s);
    ``env = [friction on (0/1), disturbance amplitude (N), w_d (rad/s)]``.
    """
    if controller not in CONTROLLERS:
        raise ValueError(f"unknown controller {controller!r}; expected one of {CONTROLLERS}")
    fd, fr, J_f, fk = reg["fd"].function, reg["friction"].function, reg["jacobian"].function, reg["fk"].function
    ctrl = reg[controller].function
    npar = fd.size1_in(3)
    x = ca.SX.sym("x", 3 * n)
    ref = ca.SX.sym("ref", 3 * n)
    noise = ca.SX.sym("noise", 2 * n)
    m = ca.SX.sym("m")
    t = ca.SX.sym("t")
    p_true = ca.SX.sym("p_true", npar)
    p_nom = ca.SX.sym("p_nom", npar)
    gains = ca.SX.sym("gains", ctrl.size1_in(6))
    env = ca.SX.sym("env", 3)
    q, qd, z = x[:n], x[n:2 * n], x[2 * n:]
    q_d, qd_d, qdd_d = ref[:n], ref[n:2 * n], ref[2 * n:]
    q_m, qd_m = q + noise[:n], qd + noise[n:]
    if controller == "pid":
        tau = ctrl(q_m, qd_m, q_d, qd_d, z, p_nom, gains)
        s = ca.SX.zeros(n)
    elif controller == "ntsmc":
        tau, s = ctrl(q_m, qd_m, q_d, qd_d, qdd_d, p_nom, gains)
    else:
        tau = ctrl(q_m, qd_m, q_d, qd_d, qdd_d, p_nom, gains)
        s = ca.SX.zeros(n)
    p_plant = ca.vertcat(p_true[:payload_index], m, p_true[payload_index + 1:])

    def plant(tt, xs):
        qq, vv = xs[:n], xs[n:]
        delta = env[1] * ca.vertcat(ca.cos(env[2] * tt), ca.sin(env[2] * tt), ca.cos(env[2] * tt))
        force = tau - env[0] * fr(vv, p_plant) + ca.mtimes(J_f(qq, p_plant).T, delta)
        return ca.vertcat(vv, fd(qq, vv, force, p_plant))

    h = dt / substeps
    xs = x[:2 * n]
    for j in range(substeps):
        xs = rk4_step(plant, t + j * h, xs, h)
    z_next = z + dt * (q_d - q_m)
    x_next = ca.vertcat(xs, z_next)
    # mapaccum maps every input it does not accumulate, so constants ride
    # along in the accumulated vector: copying them costs far less than
    # handing the compiled loop N copies of each.
    consts = ca.vertcat(p_true, p_nom, gains, env)
    return ca.Function(f"step_{controller}", [ca.vertcat(x, consts), ref, noise, m, t],
                       [ca.vertcat(x_next, consts), tau, s, q_d - q, fk(q, p_plant)],
                       ["x_consts", "ref", "noise", "m", "t"],
                       ["x_consts_next", "tau", "s", "e", "ee"])


def _compile(f: ca.Function, prefix: str) -> ca.Function:
    """Generate ``f`` as C and load it compiled (cached by its source text)."""
    from .codegen import function_source
    from .compile import compiled_source
    code, g = function_source(prefix, f.name()[len(prefix) + 1:], f, "double")
    return compiled_source(g.name(), code)


class Simulator:
    """Builds (once) and runs compiled rollouts of one robot.

    Parameters
    ----------
    robot : mmgen.Robot
    dt : float
        Controller period, s.
    substeps : int
        RK4 plant steps per period.
    steps : int
        Ticks per rollout.
    backend : {"c", "casadi"}
        ``c``: generated and compiled (default); ``casadi``: the same
        mapaccum in CasADi's virtual machine (slower, no compiler needed).
    """

    def __init__(self, robot, dt: float, substeps: int, steps: int, backend: str = "c"):
        self.robot, self.dt, self.substeps, self.steps = robot, dt, substeps, steps
        self.reg = robot.registry("inputs")
        self.n = robot.n
        self.payload_index = robot.layout.index("payload.mass")
        self.backend = backend
        self._roll: dict[str, ca.Function] = {}
        self._outs: dict[str, list[np.ndarray]] = {}
        self.step_functions = {c: build_step(self.reg, self.n, self.payload_index, c, dt, substeps)
                               for c in CONTROLLERS}

    def rollout_function(self, controller: str) -> ca.Function:
        if controller not in self._roll:
            name = f"{self.robot.name}_rollout_{controller}"
            f = self.step_functions[controller].mapaccum(name, self.steps)
            if f.name() != name:
                # When N is a power of mapaccum's base the tower comes back under
                # its inner name; an MX call node renames it without inlining.
                mx_in = f.mx_in()
                f = ca.Function(name, mx_in, f.call(mx_in), f.name_in(), f.name_out())
            self._roll[controller] = _compile(f, self.robot.name) if self.backend == "c" else f
        return self._roll[controller]

    def run(self, controller: str, x0, ref: np.ndarray, noise: np.ndarray, payload: np.ndarray,
            p_true, p_nom, gains, env, label: str | None = None) -> Rollout:
        """Run one rollout.

        Parameters
        ----------
        x0 : (n,) or (2n,) or (3n,) initial [q, qd, z]
        ref : (N, 3n) references [q_d, qd_d, qdd_d] at the ticks
        noise : (N, 2n) measurement noise at the ticks
        payload : (N,) payload mass at the ticks, kg
        p_true, p_nom : (np,) plant and controller parameter vectors
        gains : controller gain vector
        env : (3,) [friction on, disturbance amplitude N, w_d rad/s]
        label : name used in errors (default: controller)

        Raises
        ------
        SimulationDiverged
        """
        n, N = self.n, self.steps
        x0 = np.concatenate([np.asarray(x0, float), np.zeros(3 * n - len(x0))])
        t = np.arange(N) * self.dt
        F = self.rollout_function(controller)
        # A row-major (N, k) numpy array is CasADi's column-major (k, N):
        # binding the arrays to a FunctionBuffer skips every conversion, which
        # otherwise costs more than the compiled rollout itself.
        c = np.ascontiguousarray
        xc0 = np.concatenate([x0, p_true, p_nom, gains, env]).astype(float)
        args = [xc0, c(ref, dtype=float), c(noise, dtype=float), c(payload, dtype=float), t]
        for i, a in enumerate(args):
            if a.size != F.nnz_in(i):
                raise ValueError(f"rollout input {F.name_in(i)} has {a.size} values, expected {F.nnz_in(i)}")
        # Output buffers persist per controller: the pass-through constants make
        # the first one large, and fresh pages would be faulted in on every run.
        outs = self._outs.get(controller)
        if outs is None:
            outs = self._outs[controller] = [np.empty((N, F.size1_out(i))) for i in range(F.n_out())]
        buf, ev = F.buffer()
        for i, a in enumerate(args):
            buf.set_arg(i, memoryview(a))
        for i, o in enumerate(outs):
            buf.set_res(i, memoryview(o))
        t0 = time.perf_counter()
        ev()
        wall = time.perf_counter() - t0
        xs = outs[0][:, :3 * n].copy()
        tau, s, e, ee = (o.copy() for o in outs[1:])
        states = np.vstack([x0[None, :], xs[:-1]])
        roll = Rollout(controller=label or controller, t=t, q=states[:, :n], qd=states[:, n:2 * n],
                       tau=tau, s=s, e=e, ee=ee, ee_ref=np.zeros((N, 3)), payload=payload.copy(),
                       wall_seconds=wall)
        check_divergence(roll, xs, self.dt)
        return roll


def check_divergence(roll: Rollout, xs: np.ndarray, dt: float) -> None:
    """Raise SimulationDiverged naming the controller, step and time of the first bad state."""
    n = roll.q.shape[1]
    bad = ~np.isfinite(xs).all(axis=1) | (np.abs(xs[:, :n]) > STATE_BOUND).any(axis=1) \
        | (np.abs(xs[:, n:2 * n]) > VELOCITY_BOUND).any(axis=1)
    if bad.any():
        k = int(np.argmax(bad))
        what = "NaN or Inf" if not np.isfinite(xs[k]).all() else "a state beyond the bounds"
        raise SimulationDiverged(
            f"{roll.controller} diverged at step {k + 1} (t = {(k + 1) * dt:.4f} s): {what} "
            f"(|q| <= {STATE_BOUND:g}, |qd| <= {VELOCITY_BOUND:g})")
