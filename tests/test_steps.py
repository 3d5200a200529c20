"""The discrete-time steps for MPC (``step_rk4``, ``step_euler``) and their Jacobians A, B.

* Semi-implicit Euler is Pinocchio's: ``qd+ = qd + dt aba(q, qd, tau)``,
  ``q+ = pin.integrate(q, dt qd+)``, on a random tree with a free-flyer, a
  spherical and a planar joint.
* RK4 is fourth order: on the built-in robot its one-step error against
  scipy's ``solve_ivp`` (DOP853 at 1e-13) falls at least 20-fold when dt halves;
  on the floating tree its local error (one step against two half steps,
  measured by ``pin.difference``) does the same.
* A and B equal central differences of the step along ``pin.integrate``,
  measured with ``pin.difference`` (floating tree) or plainly (built-in robot);
  on the built-in robot they equal CasADi's AD of ``step_rk4`` to round-off,
  compiled (``backend="c"``) as in CasADi's virtual machine.
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest
from scipy.integrate import solve_ivp
from test_floating import _random_tree

from mmgen.model.toml_reader import spec_from_dict
from mmgen.robot import Robot

pin = pytest.importorskip("pinocchio", reason="Pinocchio (pip install pin, or '.[test]') is the reference here")

TYPES = ["free-flyer", "revolute", "spherical", "prismatic", "planar"]


@pytest.fixture(scope="module")
def tree():
    rng = np.random.default_rng(21)
    d, model = _random_tree(rng, TYPES)
    robot = Robot(spec_from_dict(d, "tree.toml"))
    return robot, model, robot.dynamics(backend="casadi", steps=True)


def _close(a, b, what, tol):
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    err = float(np.max(np.abs(a - b)))
    scale = max(1.0, float(np.max(np.abs(b))))
    assert err <= tol * scale, f"{what}: max |difference| {err:.3g} > {tol:g} x {scale:.3g}"


def test_semi_implicit_euler_is_pinocchios(tree):
    robot, model, dyn = tree
    data = model.createData()
    rng = np.random.default_rng(22)
    for dt in (1e-3, 0.02):
        q = robot.random_configuration(rng)
        v, tau = rng.standard_normal(robot.nv), rng.standard_normal(robot.nv)
        x_next = dyn.step_euler(np.r_[q, v], tau, dt)
        v_next = v + dt * pin.aba(model, data, q, v, tau)
        _close(x_next[robot.nq:], v_next, "qd+", 1e-11)
        _close(x_next[:robot.nq], pin.integrate(model, q, dt * v_next), "q+", 1e-11)


def test_rk4_is_fourth_order_against_solve_ivp(mm_robot):
    dyn = mm_robot.dynamics(backend="casadi", steps=True)
    n = mm_robot.n
    rng = np.random.default_rng(23)
    x0, tau = np.r_[rng.uniform(-1, 1, n), rng.uniform(-1, 1, n)], rng.uniform(-10, 10, n)

    def err(dt):
        ref = solve_ivp(lambda t, y: np.r_[y[n:], dyn.fd(y[:n], y[n:], tau)], (0.0, dt), x0, method="DOP853",
                        rtol=1e-13, atol=1e-13)
        return np.max(np.abs(dyn.step_rk4(x0, tau, dt) - ref.y[:, -1]))

    errors = [err(dt) for dt in (0.04, 0.02, 0.01)]
    ratios = [a / b for a, b in zip(errors, errors[1:])]
    # A one-step error of order dt^5 (fourth-order method) falls 32-fold; this one measures about 64
    # (the leading term's coefficient is small on this system), a first-order step's would fall 4-fold.
    assert all(r > 20 for r in ratios) and errors[-1] < 1e-4, (errors, ratios)


def test_rk4_on_the_floating_tree_is_fourth_order(tree):
    robot, model, dyn = tree
    rng = np.random.default_rng(24)
    q, v, tau = robot.random_configuration(rng), rng.standard_normal(robot.nv), rng.standard_normal(robot.nv)
    nq = robot.nq

    def local_error(dt):
        one = dyn.step_rk4(np.r_[q, v], tau, dt)
        two = dyn.step_rk4(dyn.step_rk4(np.r_[q, v], tau, dt / 2), tau, dt / 2)
        return np.max(np.abs(np.r_[pin.difference(model, one[:nq], two[:nq]), two[nq:] - one[nq:]]))

    errors = [local_error(dt) for dt in (0.04, 0.02, 0.01)]
    ratios = [a / b for a, b in zip(errors, errors[1:])]
    assert all(r > 20 for r in ratios), (errors, ratios)
    x = dyn.step_rk4(np.r_[q, v], tau, 0.02)
    for k in (0, 2):  # the free-flyer's and the spherical joint's quaternions stay unit
        quat = x[[3, 4, 5, 6]] if k == 0 else x[7 + 1:7 + 5]
        assert abs(np.linalg.norm(quat) - 1.0) < 1e-12


@pytest.mark.parametrize("kind", ["rk4", "euler"])
def test_step_jacobians_are_central_differences_on_the_floating_tree(tree, kind):
    robot, model, dyn = tree
    step, jac = getattr(dyn, f"step_{kind}"), getattr(dyn, f"step_{kind}_jacobians")
    rng = np.random.default_rng(25)
    nq, nv, dt, eps = robot.nq, robot.nv, 0.02, 1e-6
    q, v, tau = robot.random_configuration(rng), rng.standard_normal(nv), rng.standard_normal(nv)
    A, B = jac(np.r_[q, v], tau, dt)
    x0 = step(np.r_[q, v], tau, dt)

    def moved(dx, du):
        x = step(np.r_[pin.integrate(model, q, dx[:nv]), v + dx[nv:]], tau + du, dt)
        return np.r_[pin.difference(model, x0[:nq], x[:nq]), x[nq:] - x0[nq:]]

    for j in range(2 * nv):
        e = np.zeros(2 * nv)
        e[j] = eps
        _close(A[:, j], (moved(e, 0) - moved(-e, 0)) / (2 * eps), f"A[:, {j}]", 1e-7)
    for j in range(nv):
        e = np.zeros(nv)
        e[j] = eps
        _close(B[:, j], (moved(np.zeros(2 * nv), e) - moved(np.zeros(2 * nv), -e)) / (2 * eps), f"B[:, {j}]", 1e-7)


@pytest.mark.parametrize("backend", ["c", "casadi"])
def test_builtin_robot_step_jacobians_equal_ad_and_central_differences(mm_robot, backend):
    dyn = mm_robot.dynamics(backend=backend, steps=True)
    assert dyn.backend == backend
    n, dt = mm_robot.n, 0.01
    rng = np.random.default_rng(26)
    x0, tau = np.r_[rng.uniform(-1, 1, n), rng.uniform(-1, 1, n)], rng.uniform(-10, 10, n)
    ref = mm_robot.registry("inputs", steps=True)
    for kind in ("rk4", "euler"):
        f = ref[f"step_{kind}"].function
        X, U = ca.SX.sym("x", 2 * n), ca.SX.sym("u", n)
        ad = ca.Function("ad", [X, U], [ca.jacobian(f(X, U, dt, mm_robot.params), X),
                                        ca.jacobian(f(X, U, dt, mm_robot.params), U)])
        A, B = getattr(dyn, f"step_{kind}_jacobians")(x0, tau, dt)
        Aad, Bad = (np.array(m) for m in ad(x0, tau))
        _close(A, Aad, f"{kind}: A against AD", 1e-12)
        _close(B, Bad, f"{kind}: B against AD", 1e-12)
        step = getattr(dyn, f"step_{kind}")
        for j in range(0, 2 * n, 3):
            e = np.zeros(2 * n)
            e[j] = 1e-6
            _close(A[:, j], (step(x0 + e, tau, dt) - step(x0 - e, tau, dt)) / 2e-6, f"{kind}: A[:, {j}]", 1e-7)
