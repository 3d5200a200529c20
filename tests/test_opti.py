"""The compiled functions inside CasADi graphs: differentiable to second order, in Opti, map and integrator.

* The Jacobian CasADi takes of the compiled ``fd`` (``robot.dynamics()``, C)
  equals Pinocchio's ``computeABADerivatives``, and of the compiled ``rnea``
  ``computeRNEADerivatives``, at random physical parameters.
* Jacobians, forward and reverse directional derivatives and Hessians of the
  compiled functions equal those of the SX functions to round-off, and so does
  a Hessian-vector product of the Lagrangian of the README's trajectory
  optimisation.
* ``Function.map`` and ``casadi.integrator`` take them; the integrator's
  sensitivity equals central differences of the integrator itself, and its
  end state scipy's ``solve_ivp`` of the same ODE.
* The derivative library is built once and then loaded from the cache.
"""

from __future__ import annotations

import logging

import casadi as ca
import numpy as np
import pytest
from pinref import PinRef, random_params
from scipy.integrate import solve_ivp

from mmgen.bench.mpc import reach_problem


@pytest.fixture(scope="module")
def dyns(mm_robot):
    return mm_robot.dynamics(backend="c", steps=True), mm_robot.dynamics(backend="casadi", steps=True)


def _close(a, b, what, tol=1e-11):
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    scale = max(1.0, float(np.max(np.abs(b))))
    err = float(np.max(np.abs(a - b))) if a.size else 0.0
    assert err <= tol * scale, f"{what}: max |difference| {err:.3g} > {tol:g} x {scale:.3g}"


def test_compiled_fd_and_rnea_jacobians_are_pinocchios_derivatives(mm_robot, dyns):
    dyn = dyns[0]
    assert dyn.backend == "c" and dyn.functions["fd"].is_a("External")
    n = mm_robot.n
    q, qd, u = (ca.MX.sym(k, n) for k in ("q", "qd", "u"))
    p = ca.MX.sym("p", mm_robot.params.size)
    fd, rnea = dyn.functions["fd"], dyn.functions["rnea"]
    jac = ca.Function("jacobians", [q, qd, u, p], [ca.jacobian(fd(q, qd, u, p), ca.vertcat(q, qd, u)),
                                             ca.jacobian(rnea(q, qd, u, p), ca.vertcat(q, qd, u))])
    rng = np.random.default_rng(41)
    for _ in range(3):
        pv = random_params(mm_robot, rng)
        ref = PinRef(mm_robot, p=pv)
        x, v, tau = rng.uniform(-1.5, 1.5, n), rng.uniform(-1.5, 1.5, n), rng.uniform(-20, 20, n)
        Jf, Jr = (np.array(m) for m in jac(x, v, tau, pv))
        for got, want, what in zip(np.split(Jf, 3, axis=1), ref.fd_derivatives(x, v, tau),
                                   ("dqdd/dq", "dqdd/dqd", "dqdd/dtau = M^-1")):
            _close(got, want, what, 1e-9)
        for got, want, what in zip(np.split(Jr, 3, axis=1), ref.rnea_derivatives(x, v, tau),
                                   ("dtau/dq", "dtau/dqd", "dtau/dqdd = M")):
            _close(got, want, what, 1e-9)


@pytest.mark.parametrize("name", ["fd", "rnea", "M", "fk", "energy"])
def test_compiled_derivatives_equal_the_sx_derivatives(mm_robot, dyns, name):
    """First and second derivatives with respect to every input, parameters included."""
    fc, fs = dyns[0].functions[name], dyns[1].functions[name]
    assert fc.is_a("External") and fs.is_a("SXFunction")
    rng = np.random.default_rng(42)
    ins = [ca.MX.sym(fc.name_in(i), fc.sparsity_in(i)) for i in range(fc.n_in())]
    x = ca.vertcat(*[ca.vec(a) for a in ins])
    nout = sum(fc.numel_out(i) for i in range(fc.n_out()))
    w, v = rng.normal(size=nout), rng.normal(size=x.numel())

    def derivatives(f):
        y = ca.vertcat(*[ca.vec(o) for o in f.call(ins)])
        scalar = ca.dot(ca.DM(w), y)
        return ca.Function("d", ins, [ca.jacobian(y, x), ca.jtimes(y, x, ca.DM(v)),
                                      ca.jtimes(y, x, ca.DM(w), True), ca.hessian(scalar, x)[0]])

    point = [rng.uniform(-1.2, 1.2, fc.numel_in(i)) for i in range(fc.n_in() - 1)] + [random_params(mm_robot, rng)]
    for got, want, what in zip(derivatives(fc)(*point), derivatives(fs)(*point),
                               ("Jacobian", "forward", "reverse", "Hessian")):
        _close(got, want, f"{name}: {what}")


def test_mpc_lagrangian_hessian_vector_product_equals_the_sx_one(mm_robot, dyns):
    rng = np.random.default_rng(43)
    hv = []
    for dyn in dyns:
        pb = reach_problem(mm_robot, dyn)
        o = pb.opti
        lam, vec = ca.MX.sym("lam", o.ng), ca.MX.sym("v", o.nx)
        L = o.f + ca.dot(lam, o.g)
        hv.append(ca.Function("hv", [o.x, lam, vec], [ca.jtimes(ca.gradient(L, o.x), o.x, vec)]))
    nx, ng = hv[0].numel_in(0), hv[0].numel_in(1)
    assert hv[1].numel_in(0) == nx and hv[1].numel_in(1) == ng
    for _ in range(2):
        x, lam, vec = rng.uniform(-0.5, 0.5, nx), rng.normal(size=ng), rng.normal(size=nx)
        _close(hv[0](x, lam, vec), hv[1](x, lam, vec), "H v of the Lagrangian")


def test_compiled_fd_in_map_and_integrator(mm_robot, dyns):
    dyn = dyns[0]
    fd, p, n = dyn.functions["fd"], dyn.params, mm_robot.n
    rng = np.random.default_rng(44)
    Q, V, T = (rng.uniform(-1, 1, (n, 6)) for _ in range(3))
    mapped = np.array(fd.map(6)(Q, V, T, p))
    for k in range(6):
        _close(mapped[:, k], dyn.fd(Q[:, k], V[:, k], T[:, k]), "fd.map against one call each", 1e-13)

    x, tau = ca.MX.sym("x", 2 * n), ca.MX.sym("tau", n)
    ode = ca.vertcat(x[n:], fd(x[:n], x[n:], tau, p))
    t_end = 0.2
    integ = ca.integrator("I", "cvodes", {"x": x, "u": tau, "ode": ode}, 0.0, t_end,
                          {"abstol": 1e-12, "reltol": 1e-12})
    x0, u0 = rng.uniform(-0.5, 0.5, 2 * n), rng.uniform(-5, 5, n)
    xf = np.array(integ(x0=x0, u=u0)["xf"]).ravel()
    ref = solve_ivp(lambda t, y: np.r_[y[n:], dyn.fd(y[:n], y[n:], u0)], (0.0, t_end), x0, method="DOP853",
                    rtol=1e-12, atol=1e-12)
    _close(xf, ref.y[:, -1], "cvodes on the compiled fd against solve_ivp", 1e-8)
    X0 = ca.MX.sym("x0", 2 * n)
    sens = ca.Function("S", [X0], [ca.jacobian(integ(x0=X0, u=u0)["xf"], X0)])
    S = np.array(sens(x0))
    eps = 1e-5
    for j in range(0, 2 * n, 3):
        e = np.zeros(2 * n)
        e[j] = eps
        col = (np.array(integ(x0=x0 + e, u=u0)["xf"]) - np.array(integ(x0=x0 - e, u=u0)["xf"])).ravel() / (2 * eps)
        _close(S[:, j], col, f"d xf / d x0[{j}] against central differences", 1e-6)


def test_the_derivative_library_is_built_once_then_loaded(mm_robot, caplog):
    dyn = mm_robot.dynamics(backend="c")
    assert set(dyn.functions) == set(mm_robot.registry("inputs"))
    assert "fd" in dyn.functions and "nope" not in dyn.functions
    with pytest.raises(KeyError):
        dyn.functions["nope"]
    dyn.functions["g"]  # built here or earlier in this session
    with caplog.at_level(logging.INFO, logger="mmgen"):
        caplog.clear()  # the first access's build message may have been captured (an earlier test's logging)
        again = mm_robot.dynamics(backend="c").functions["g"]
    assert not [r for r in caplog.records if "with its derivatives" in r.getMessage()]
    q = ca.MX.sym("q", mm_robot.n)
    dg = ca.Function("dg", [q], [ca.jacobian(again(q, mm_robot.params), q)])
    assert np.array(dg(np.zeros(mm_robot.n))).shape == (mm_robot.n, mm_robot.n)


def _called(f: ca.Function) -> dict:
    """How many times each function is called by the MX function ``f``."""
    out: dict = {}
    for i in range(f.n_instructions()):
        if f.instruction_id(i) == ca.OP_CALL:
            name = f.instruction_MX(i).which_function().name()
            out[name] = out.get(name, 0) + 1
    return out


@pytest.mark.parametrize("name", ["step_rk4", "fd", "M"])
def test_forward_directions_go_through_the_compiled_jacobian_exactly_when_it_is_cheaper(dyns, name):
    """CasADi's own choice under mmgen's options: k forward directions of F call fwd1_F k times while
    k is at most the operation ratio of jac_F to fwd1_F, and jac_F once beyond; a gradient stays one
    adjoint sweep (adj1_F), so that second derivatives differentiate compiled code."""
    f = dyns[0].functions[name]
    sx = dyns[1].functions[name]
    ratio = sx.jacobian().n_instructions() / sx.forward(1).n_instructions()
    ins = [ca.MX.sym(f.name_in(i), f.sparsity_in(i)) for i in range(f.n_in())]
    y = ca.vec(f.call(ins)[0])
    x = ca.vertcat(*[ca.vec(a) for a in ins[:-1]])  # every input but the parameters
    cname = f.name()
    for k, via_jacobian in ((int(np.floor(ratio)), False), (int(np.floor(ratio)) + 1, True)):
        seeds = ca.MX.sym("S", x.numel(), k)
        calls = _called(ca.Function("fwd", ins + [seeds], [ca.jtimes(y, x, seeds)]))
        if via_jacobian:
            assert calls.get("jac_" + cname) == 1 and "fwd1_" + cname not in calls, (k, ratio, calls)
        else:
            assert calls.get("fwd1_" + cname) == k and "jac_" + cname not in calls, (k, ratio, calls)
    w = ca.MX.sym("w", y.numel())
    calls = _called(ca.Function("grad", ins + [w], [ca.gradient(ca.dot(w, y), x)]))
    assert calls.get("adj1_" + cname) == 1 and "jac_" + cname not in calls, calls
