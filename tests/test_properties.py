"""Physical properties the dynamics must have, whatever the parameters."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest
from pinref import random_params

N_STATES = 100
TOL = 1e-9          # relative to the scale of the compared values
ENERGY_TOL = 1e-6   # relative drift of total energy over 5 s of free motion


def _scale(x):
    return max(float(np.max(np.abs(x))), 1.0)


def test_mass_matrix_positive_definite(any_robot, rng):
    """(Symmetry: M is mirrored from its lower triangle, so it is checked
    where it can fail, against Newton-Euler columns below and Pinocchio.)"""
    dyn = any_robot.dynamics(backend="casadi")
    for _ in range(N_STATES):
        p = random_params(any_robot, rng)
        M = dyn.M(rng.uniform(-np.pi, np.pi, any_robot.n), p)
        assert np.linalg.eigvalsh(M)[0] > 0


def test_mass_matrix_columns_are_rnea_with_unit_acceleration(any_robot, rng):
    """M is built from its lower triangle; Newton–Euler with qdd = e_j gives every entry."""
    dyn = any_robot.dynamics(backend="casadi")
    n = any_robot.n
    for _ in range(20):
        q = rng.uniform(-np.pi, np.pi, n)
        z = np.zeros(n)
        M = dyn.M(q)
        base = dyn.rnea(q, z, z)
        cols = np.column_stack([dyn.rnea(q, z, np.eye(n)[j]) - base for j in range(n)])
        np.testing.assert_allclose(cols, M, rtol=0, atol=TOL * _scale(M))


def test_mdot_minus_2c_is_skew_symmetric(any_robot, rng):
    """Property 2 of the paper; Mdot from CasADi's directional derivative along qd."""
    reg = any_robot.registry()
    n, npar = any_robot.n, len(any_robot.params)
    q, qd, p = ca.SX.sym("q", n), ca.SX.sym("qd", n), ca.SX.sym("p", npar)
    Msx = reg["M"].function(q, p)
    Mdot = ca.reshape(ca.jtimes(ca.vec(Msx), q, qd), n, n)
    N = ca.Function("N", [q, qd, p], [Mdot - 2 * reg["C"].function(q, qd, p)])
    for _ in range(N_STATES):
        x = [rng.uniform(-np.pi, np.pi, n), rng.uniform(-2, 2, n), random_params(any_robot, rng)]
        Nv = np.array(N(*x))
        np.testing.assert_allclose(Nv + Nv.T, 0.0, atol=TOL * _scale(Nv))
        assert np.max(np.abs(Nv)) > 1e-6, "N vanished: the test would not see a wrong C"


def test_christoffel_c_times_qd_equals_newton_euler(any_robot, rng):
    dyn = any_robot.dynamics(backend="casadi")
    for _ in range(N_STATES):
        q, qd = rng.uniform(-np.pi, np.pi, any_robot.n), rng.uniform(-2, 2, any_robot.n)
        h = dyn.Cqd(q, qd)
        np.testing.assert_allclose(dyn.C(q, qd) @ qd, h, rtol=0, atol=TOL * _scale(h))


def test_energy_consistent_with_mass_matrix_and_gravity(any_robot, rng):
    """T = qd^T M qd / 2 and dV/dq = g: energies are summed over bodies, independently."""
    reg = any_robot.registry()
    n, npar = any_robot.n, len(any_robot.params)
    q, qd, p = ca.SX.sym("q", n), ca.SX.sym("qd", n), ca.SX.sym("p", npar)
    T, V = reg["energy"].function(q, qd, p)
    dV = ca.Function("dV", [q, p], [ca.gradient(V, q)])
    dyn = any_robot.dynamics(backend="casadi")
    for _ in range(N_STATES):
        pv = random_params(any_robot, rng)
        qv, qdv = rng.uniform(-np.pi, np.pi, n), rng.uniform(-2, 2, n)
        Tv, _ = dyn.energy(qv, qdv, pv)
        np.testing.assert_allclose(Tv, 0.5 * qdv @ dyn.M(qv, pv) @ qdv, rtol=TOL)
        g = dyn.g(qv, pv)
        np.testing.assert_allclose(np.array(dV(qv, pv)).ravel(), g, rtol=0, atol=TOL * _scale(g))


def test_jacobian_is_derivative_of_fk(any_robot, rng):
    reg = any_robot.registry()
    n, npar = any_robot.n, len(any_robot.params)
    q, p = ca.SX.sym("q", n), ca.SX.sym("p", npar)
    Jad = ca.Function("Jad", [q, p], [ca.jacobian(reg["fk"].function(q, p), q)])
    dyn = any_robot.dynamics(backend="casadi")
    for _ in range(N_STATES):
        qv = rng.uniform(-np.pi, np.pi, n)
        np.testing.assert_allclose(dyn.jacobian(qv), np.array(Jad(qv, dyn.params)), rtol=0, atol=1e-12)


def _rk4(f, x, h):
    k1 = f(x)
    k2 = f(x + 0.5 * h * k1)
    k3 = f(x + 0.5 * h * k2)
    k4 = f(x + h * k3)
    return x + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)


@pytest.mark.parametrize("payload", [0.0, 2.0])
def test_free_motion_conserves_energy(payload, mm_robot, rng):
    """tau = 0 under gravity, RK4 at 1 kHz for 5 s: total energy is conserved.

    (The tilted test arm is left out: its unlimited prismatic joints fall
    freely, reaching tens of m/s in 5 s, which tests nothing more.)
    """
    robot = mm_robot
    dyn = robot.dynamics(backend="casadi")
    n = robot.n
    p = robot.params
    p[robot.layout.index("payload.mass")] = payload
    zero = np.zeros(n)

    def f(x):
        return np.concatenate([x[n:], dyn.fd(x[:n], x[n:], zero, p)])

    x = np.concatenate([rng.uniform(-0.5, 0.5, n), rng.uniform(-0.5, 0.5, n)])
    energies, kinetic = [], []
    for _ in range(5000):
        T, V = dyn.energy(x[:n], x[n:], p)
        energies.append(T + V)
        kinetic.append(T)
        x = _rk4(f, x, 1e-3)
    T, V = dyn.energy(x[:n], x[n:], p)
    energies.append(T + V)
    drift = np.max(np.abs(np.array(energies) - energies[0]))
    scale = max(kinetic)  # the energy that moves between T and V
    assert scale > 0.1, "the motion is too gentle to test anything"
    assert drift <= ENERGY_TOL * scale, f"energy drift {drift:.3e} J vs scale {scale:.3e} J"
