"""Linear analysis of the nominal closed loops with python-control.

The plant is linearised at a configuration ``q*`` at rest,
``x = [q, qd]``, ``u = tau`` around ``tau* = g(q*)``, with CasADi
Jacobians of the forward dynamics, and wrapped in ``control.StateSpace``.
Each controller is linearised the same way (a static gain on ``[q, qd]``
for CTC; for PID also the integrator state ``z' = q_d - q``) and the loop
is closed with ``control.feedback``. On the exact nominal model CTC gives
``s^2 + K1 s + K2`` on every joint; PID's poles depend on the reading of
its gains (literal or inertia-scaled), which is the point of the report.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import casadi as ca
import numpy as np

from .gains import CTCGains, PIDGains

if TYPE_CHECKING:  # python-control takes about 1 s to import (scipy.signal): only where it is used
    import control

__all__ = ["analyze", "Analysis", "plant_statespace", "closed_loop"]


def plant_statespace(reg, q_star: np.ndarray, p: np.ndarray) -> control.StateSpace:
    """Linearised plant: states [q, qd], inputs tau (around g(q*)), outputs the states.

    Parameters
    ----------
    reg : Registry
        Holds ``fd`` and ``g`` of the robot.
    q_star : (n,) array
        Configuration at rest to linearise at, m or rad.
    p : (np,) array
        Parameter vector of the model.

    Returns
    -------
    control.StateSpace
        2n states, n inputs (N or N m), 2n outputs (C = I, D = 0).
    """
    import control
    n = len(q_star)
    fd = reg["fd"].function
    q, qd, tau = ca.SX.sym("q", n), ca.SX.sym("qd", n), ca.SX.sym("tau", n)
    x = ca.vertcat(q, qd)
    f = ca.vertcat(qd, fd(q, qd, tau, p))
    lin = ca.Function("linearise", [x, tau], [ca.jacobian(f, x), ca.jacobian(f, tau)])
    tau_star = np.array(reg["g"].function(q_star, p)).ravel()
    A, B = (np.array(v) for v in lin(np.concatenate([q_star, np.zeros(n)]), tau_star))
    return control.ss(A, B, np.eye(2 * n), np.zeros((2 * n, n)))


def _controller_statespace(reg, name: str, q_star, p, gains) -> control.StateSpace:
    """Linearised controller with input y = [q, qd] (measured) and output tau - tau*.

    The law's inputs are matched by name (its spec's ``inputs``); a law that takes the integral ``z`` of
    the error gets its n integrator states.
    """
    import control
    n = len(q_star)
    f = reg[name].function
    q, qd, z = ca.SX.sym("q", n), ca.SX.sym("qd", n), ca.SX.sym("z", n)
    zero = np.zeros(n)
    given = {"q": q, "qd": qd, "q_d": q_star, "qd_d": zero, "qdd_d": zero, "z": z, "p": p}
    names = [f.name_in(i) for i in range(f.n_in() - 1)]  # the last input is the gain vector
    unknown = [k for k in names if k not in given]
    if unknown:
        raise ValueError(f"{name}: no linearisation for a law that takes {', '.join(unknown)}")
    tau = f(*(given[k] for k in names), gains)
    tau = tau[0] if isinstance(tau, (list, tuple)) else tau
    J = ca.Function("J", [q, qd, z], [ca.jacobian(tau, ca.vertcat(q, qd)), ca.jacobian(tau, z)])
    D, Kz = (np.array(v) for v in J(q_star, zero, zero))
    if "z" not in names:
        return control.ss(np.zeros((0, 0)), np.zeros((0, 2 * n)), np.zeros((n, 0)), D)
    # z' = q_d - q, so with y = [q, qd] the integrator input is -q.
    return control.ss(np.zeros((n, n)), np.hstack([-np.eye(n), np.zeros((n, n))]), Kz, D)


def closed_loop(reg, name: str, q_star, p, gains) -> control.StateSpace:
    """The nominal linear closed loop (positive feedback: tau = K y).

    Parameters
    ----------
    reg : Registry
        Dynamics (``fd``, ``g``) and controllers of the robot.
    name : {"ctc", "pid"}
        The controller's registry name; PID adds its n integrator states.
    q_star : (n,) array
        Configuration at rest to linearise at (also the reference), m or rad.
    p : (np,) array
        Nominal parameter vector (the plant and the controller share it).
    gains : array
        The controller's gain vector (:meth:`CTCGains.to_vector` or :meth:`PIDGains.to_vector`).

    Returns
    -------
    control.StateSpace
    """
    import control
    P = plant_statespace(reg, q_star, p)
    K = _controller_statespace(reg, name, q_star, p, gains)
    return control.feedback(P, K, sign=+1)


@dataclass
class Analysis:
    """Closed-loop poles per controller.

    Attributes
    ----------
    q_star : (n,) array
        The configuration linearised at.
    rows : dict
        Label -> (poles, natural frequencies rad/s, damping ratios).
    """

    q_star: np.ndarray
    rows: dict

    def text(self) -> str:
        """A printable report, one block per controller."""
        out = [f"Nominal closed loops linearised at q* = {np.round(self.q_star, 4).tolist()} (at rest)"]
        for label, (poles, wn, zeta) in self.rows.items():
            out.append(f"\n{label}: {len(poles)} poles, slowest |Re| = {np.min(np.abs(poles.real)):.3g} 1/s, "
                       f"least damping {np.min(zeta):.3f}, all stable: {bool(np.all(poles.real < 0))}")
            out.append(f"  {'pole':>26} {'wn [rad/s]':>11} {'damping':>8}")
            order = np.argsort(wn)
            for k in order:
                pr = poles[k]
                if pr.imag < -1e-12:
                    continue  # print each conjugate pair once
                out.append(f"  {pr.real:>12.4g} {pr.imag:>+12.4g}j {wn[k]:>11.4g} {zeta[k]:>8.3f}")
        return "\n".join(out)


def analyze(reg, q_star, p, ctc: CTCGains, pid: PIDGains) -> Analysis:
    """Poles and damping of CTC and of PID (scaled and literal) on the nominal model.

    Parameters
    ----------
    reg : Registry
        Dynamics and controllers of the robot.
    q_star : (n,) array
        Configuration at rest to linearise at, m or rad.
    p : (np,) array
        Nominal parameter vector.
    ctc, pid : CTCGains, PIDGains
        PID is analysed in both forms with these gains.

    Returns
    -------
    Analysis
    """
    import control
    q_star = np.asarray(q_star, dtype=float)
    n = len(q_star)
    rows = {}
    cases = [("CTC", "ctc", ctc.to_vector(n))]
    for form in ("scaled", "literal"):
        cases.append((f"PID ({form})", "pid", PIDGains(pid.kp, pid.ki, pid.kd, form).to_vector(n)))
    for label, name, gains in cases:
        sys_cl = closed_loop(reg, name, q_star, p, gains)
        wn, zeta, poles = control.damp(sys_cl, doprint=False)
        rows[label] = (np.asarray(poles), np.asarray(wn), np.asarray(zeta))
    return Analysis(q_star=q_star, rows=rows)
