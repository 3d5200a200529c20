"""The closed-loop step: controller on measured states, then the true plant.

The controller sees the nominal model and measured (noisy) states and is
held for one period (zero-order hold); the plant, with the true
parameters, a time-varying payload, smooth friction and the end-effector
force of eq. 23 (``tau_dis = J^T delta``), advances by fixed-step RK4 with
``substeps`` steps per period.

State ``x = [q, qd, z]`` (z: PID integral, carried for every controller so
that all rollouts share one layout).
"""

from __future__ import annotations

import casadi as ca

from ..controllers import CONTROLLERS
from ..model.environment import STOP_DAMPING, STOP_FREQUENCY, Environment, PlantLimits, disturbance_force
from .rk4 import rk4

__all__ = ["build_step", "CONTROLLERS"]


def build_step(registry, *, n: int, payload_index: int, controller: str, dt: float, substeps: int) -> ca.Function:
    """The closed-loop step ``[x_next, c], tau, s, e, ee, tau_applied = step([x, c], ref, noise, m, t)``.

    Parameters
    ----------
    registry : Registry
        Dynamics and controllers of the robot (``inputs`` mode).
    n : int
        Joints.
    payload_index : int
        Position of ``payload.mass`` in the parameter vector.
    controller : str
        A registered controller (:data:`mmgen.controllers.CONTROLLERS`).
    dt : float
        Controller period, s.
    substeps : int
        RK4 plant steps per period.

    Returns
    -------
    casadi.Function
        ``x = [q, qd, z]`` (3n); ``c = [p_true, p_nom, gains, env, limits]``
        constants passed through (``env`` from
        :meth:`mmgen.model.Environment.to_vector`, ``limits`` from
        :meth:`mmgen.model.PlantLimits.to_vector`); ``ref = [q_d, qd_d,
        qdd_d]`` (3n); ``noise = [n_q, n_qd]`` (2n); ``m`` the payload mass
        (kg); ``t`` the tick time (s).
    """
    if controller not in CONTROLLERS:
        raise ValueError(f"unknown controller {controller!r}; expected one of {CONTROLLERS}")
    if controller not in registry:
        raise ValueError(f"controller {controller!r} is registered but not in this robot's registry (built "
                         "before it was registered?)")
    fd, fr, J_f, fk = (registry[k].function for k in ("fd", "friction", "jacobian", "fk"))
    ctrl = registry[controller].function
    npar = fd.size1_in(3)
    x = ca.SX.sym("x", 3 * n)
    ref = ca.SX.sym("ref", 3 * n)
    noise = ca.SX.sym("noise", 2 * n)
    m = ca.SX.sym("m")
    t = ca.SX.sym("t")
    p_true = ca.SX.sym("p_true", npar)
    p_nom = ca.SX.sym("p_nom", npar)
    gains = ca.SX.sym("gains", ctrl.size1_in("gains"))
    env = ca.SX.sym("env", Environment.SIZE)
    lim = ca.SX.sym("limits", PlantLimits.size(n))
    effort, lower, upper, inertia = (lim[k * n:(k + 1) * n] for k in range(4))
    saturate, stops = lim[4 * n], lim[4 * n + 1]
    q, qd, z = x[:n], x[n:2 * n], x[2 * n:]
    q_d, qd_d, qdd_d = ref[:n], ref[n:2 * n], ref[2 * n:]
    q_m, qd_m = q + noise[:n], qd + noise[n:]
    # The law reads what its function's inputs name (its spec's, mmgen.controllers.registry): measured
    # states, the reference, the integral state z and the nominal parameters; gains last.
    available = {"q": q_m, "qd": qd_m, "q_d": q_d, "qd_d": qd_d, "qdd_d": qdd_d, "z": z, "p": p_nom,
                 "gains": gains}
    outs = ctrl.call({k: available[k] for k in ctrl.name_in()})
    tau = outs["tau"]
    s = outs["s"] if "s" in outs else ca.SX.zeros(n)
    p_plant = ca.vertcat(p_true[:payload_index], m, p_true[payload_index + 1:])
    # The actuators deliver at most their effort limit; the controllers keep
    # seeing (and integrating) their own command.
    tau_applied = ca.if_else(saturate != 0, ca.fmin(ca.fmax(tau, -effort), effort), tau)
    w2, dmp = STOP_FREQUENCY ** 2, 2 * STOP_DAMPING * STOP_FREQUENCY

    def plant(tt, xs):
        qq, vv = xs[:n], xs[n:]
        delta = disturbance_force(tt, env[1], env[2])
        above, below = ca.fmax(qq - upper, 0), ca.fmin(qq - lower, 0)  # beyond a limit, else 0
        # A wall pushes, it never pulls: the spring-damper force is clipped to point out of the stop.
        push = -inertia * (w2 * (above + below) + dmp * vv)
        stop = stops * (ca.if_else(above > 0, ca.fmin(push, 0), 0) + ca.if_else(below < 0, ca.fmax(push, 0), 0))
        force = tau_applied + stop - env[0] * fr(vv, p_plant) + ca.mtimes(J_f(qq, p_plant).T, delta)
        return ca.vertcat(vv, fd(qq, vv, force, p_plant))

    # The four RK4 stages are inlined into one straight-line step. Calling one shared plant function
    # per stage (an MX step) shrinks the code about fourfold but measured slower here (20 s rollouts
    # of the built-in robot: CTC 43.6 against 41.5 ms, NTSMC 51.8 against 47.4 ms): terms that depend
    # on the parameters only are then computed at every stage instead of once.
    xs = rk4(plant, t, x[:2 * n], dt, substeps)
    z_next = z + dt * (q_d - q_m)
    x_next = ca.vertcat(xs, z_next)
    # The constants travel with the state: mapaccum (the casadi backend, and
    # the sensitivities) maps every input it does not accumulate, so they ride
    # in the accumulated vector; the C loop of the c backend splits them off
    # and passes them once (Simulator.c_loop).
    consts = ca.vertcat(p_true, p_nom, gains, env, lim)
    return ca.Function(f"step_{controller}", [ca.vertcat(x, consts), ref, noise, m, t],
                       [ca.vertcat(x_next, consts), tau, s, q_d - q, fk(q, p_plant), tau_applied],
                       ["x_consts", "ref", "noise", "m", "t"],
                       ["x_consts_next", "tau", "s", "e", "ee", "tau_applied"])
