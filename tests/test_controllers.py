"""Controllers against the paper's equations, written in plain numpy on
Pinocchio's model; sig and sat at the awkward points."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest
from pinref import PinRef

from mmgen.controllers import CTCGains, NTSMCGains, PIDGains, SMCGains, sat, sig

TOL = 1e-9


def test_sig_values_at_zero_and_negative():
    x = ca.SX.sym("x")
    for a in (5 / 3, 1 / 3):
        f = ca.Function("f", [x], [sig(x, a), ca.jacobian(sig(x, a), x)])
        v0, d0 = (float(v) for v in f(0.0))
        assert v0 == 0.0 and np.isfinite(d0) and d0 == 0.0
        vn, dn = (float(v) for v in f(-0.008))
        assert vn == pytest.approx(-(0.008 ** a), rel=1e-14)          # real, odd
        assert dn == pytest.approx(a * 0.008 ** (a - 1), rel=1e-12)    # even derivative, positive
        vp, dp = (float(v) for v in f(0.008))
        assert vp == pytest.approx(-vn) and dp == pytest.approx(dn)
    # Second derivative of the 5/3 power is finite at 0 as well.
    h = ca.Function("h", [x], [ca.hessian(sig(x, 5 / 3), x)[0]])
    assert np.isfinite(float(h(0.0)))
    np.testing.assert_allclose(sig(np.array([-8.0, 0.0, 8.0]), 1 / 3), [-2.0, 0.0, 2.0])


def test_sat_is_the_standard_boundary_layer():
    y = np.array([-3.0, -1.0, -0.25, 0.0, 0.4, 1.0, 7.0])
    want = np.array([-1.0, -1.0, -0.25, 0.0, 0.4, 1.0, 1.0])
    np.testing.assert_array_equal(sat(y), want)
    s = ca.SX.sym("s")
    f = ca.Function("f", [s], [sat(s)])
    assert [float(f(v)) for v in y] == want.tolist()


@pytest.fixture(scope="module")
def ref(mm_robot):
    return PinRef(mm_robot)


def _state(rng, n):
    return (rng.uniform(-1, 1, n), rng.uniform(-1, 1, n), rng.uniform(-1, 1, n), rng.uniform(-1, 1, n),
            rng.uniform(-2, 2, n))


def test_ntsmc_matches_the_paper_equation(mm_robot, ref, rng):
    n = mm_robot.n
    g = NTSMCGains(beta=rng.uniform(4, 10, n), zeta=rng.uniform(5, 50, n), phi=rng.uniform(0.005, 0.02, n))
    gains = g.to_vector(n)
    f = mm_robot.registry(controllers=True)["ntsmc"].function
    for _ in range(50):
        q, qd, q_d, qd_d, qdd_d = _state(rng, n)
        e, ed = q_d - q, qd_d - qd
        a = g.p / g.q
        s = e + np.sign(ed) * np.abs(ed) ** a / g.beta
        sat_ = np.clip(s / g.phi, -1, 1)
        v = qdd_d + g.beta * (g.q / g.p) * np.sign(ed) * np.abs(ed) ** (2 - a) + g.zeta * sat_
        tau = ref.M(q) @ v + ref.Cqd(q, qd) + ref.g(q)                 # eq. 12 on Pinocchio's model
        got_tau, got_s = (np.array(x).ravel() for x in f(q, qd, q_d, qd_d, qdd_d, mm_robot.params, gains))
        np.testing.assert_allclose(got_s, s, rtol=0, atol=TOL)
        np.testing.assert_allclose(got_tau, tau, rtol=0, atol=TOL * np.abs(tau).max())


def test_ctc_matches_its_equation(mm_robot, ref, rng):
    n = mm_robot.n
    g = CTCGains(k1=rng.uniform(1, 5, n), k2=rng.uniform(1, 9, n))
    f = mm_robot.registry(controllers=True)["ctc"].function
    for _ in range(50):
        q, qd, q_d, qd_d, qdd_d = _state(rng, n)
        tau = ref.M(q) @ (qdd_d + g.k1 * (qd_d - qd) + g.k2 * (q_d - q)) + ref.Cqd(q, qd) + ref.g(q)
        got = np.array(f(q, qd, q_d, qd_d, qdd_d, mm_robot.params, g.to_vector(n))).ravel()
        np.testing.assert_allclose(got, tau, rtol=0, atol=TOL * np.abs(tau).max())


def test_smc_matches_its_equation(mm_robot, ref, rng):
    """Conventional sliding mode: s = e + edot / lam, tau = M (qdd_d + lam edot + zeta sat(s / phi)) + C qd + g."""
    n = mm_robot.n
    g = SMCGains(lam=rng.uniform(5, 40, n), zeta=rng.uniform(5, 50, n), phi=rng.uniform(0.005, 0.02, n))
    f = mm_robot.registry(controllers=True)["smc"].function
    for _ in range(50):
        q, qd, q_d, qd_d, qdd_d = _state(rng, n)
        e, ed = q_d - q, qd_d - qd
        s = e + ed / g.lam
        v = qdd_d + g.lam * ed + g.zeta * np.clip(s / g.phi, -1, 1)
        tau = ref.M(q) @ v + ref.Cqd(q, qd) + ref.g(q)
        got_tau, got_s = (np.array(x).ravel() for x in f(q, qd, q_d, qd_d, qdd_d, mm_robot.params, g.to_vector(n)))
        np.testing.assert_allclose(got_s, s, rtol=0, atol=TOL)
        np.testing.assert_allclose(got_tau, tau, rtol=0, atol=TOL * np.abs(tau).max())


def test_smc_closed_loop_follows_its_error_equation(mm_robot):
    """On the exact model the SMC loop's error obeys edd = -(lam ed + zeta sat((e + ed / lam) / phi)) per joint:
    the compiled closed loop (RK4 plant, controller held over each 0.1 ms tick) against scipy's solve_ivp of that
    equation, from an offset that starts outside the layer; on s = 0 the error then decays as exp(-lam t)."""
    from scipy.integrate import solve_ivp

    from mmgen.model.environment import Environment
    n, dt, N = mm_robot.n, 1e-4, 8000
    rng = np.random.default_rng(5)
    lam, zeta, phi = rng.uniform(6, 12, n), rng.uniform(20, 40, n), np.full(n, 0.004)
    q_d = np.asarray([0.1, -0.1, 0.2, 0.3, -0.2, 0.6, 0.9])
    e0 = rng.choice([-1.0, 1.0], n) * rng.uniform(0.02, 0.05, n)
    sim = mm_robot.simulator(dt=dt, substeps=1, steps=N, backend="c")
    p = mm_robot.params
    R = np.tile(np.concatenate([q_d, np.zeros(2 * n)]), (N, 1))
    roll = sim.run("smc", x0=np.concatenate([q_d - e0, np.zeros(n)]), ref=R, noise=np.zeros((N, 2 * n)),
                   payload=np.full(N, p[mm_robot.layout.index("payload.mass")]),
                   p_true=p, p_nom=p, env=Environment(False, 0.0, 0.0), limits=None,
                   gains=SMCGains(lam=tuple(lam), zeta=tuple(zeta), phi=tuple(phi)).to_vector(n))
    assert np.abs(roll.s[0]).min() > phi[0]                         # every joint starts outside its layer

    def rhs(t, y):
        e, ed = y[:n], y[n:]
        return np.concatenate([ed, -(lam * ed + zeta * np.clip((e + ed / lam) / phi, -1, 1))])

    sol = solve_ivp(rhs, (0, roll.t[-1]), np.concatenate([e0, np.zeros(n)]), t_eval=roll.t, rtol=1e-10, atol=1e-12,
                    max_step=dt)
    np.testing.assert_allclose(roll.e, sol.y[:n].T, rtol=0, atol=5e-4 * np.abs(e0).max())
    # After 0.8 s the error is within 2 % of its start on every joint, but not 0: asymptotic, not finite-time.
    assert np.all(np.abs(roll.e[-1]) < 0.02 * np.abs(e0)) and np.all(np.abs(roll.e[-1]) > 0)


@pytest.mark.parametrize("form", ["literal", "scaled"])
def test_pid_matches_its_equation(mm_robot, ref, rng, form):
    n = mm_robot.n
    g = PIDGains(kp=rng.uniform(1, 9, n), ki=rng.uniform(0, 4, n), kd=rng.uniform(0.5, 2, n), form=form)
    f = mm_robot.registry(controllers=True)["pid"].function
    for _ in range(50):
        q, qd, q_d, qd_d, z = _state(rng, n)
        u = g.kp * (q_d - q) + g.ki * z + g.kd * (qd_d - qd)
        tau = u if form == "literal" else np.diag(ref.M(q)) * u + ref.g(q)
        got = np.array(f(q, qd, q_d, qd_d, z, mm_robot.params, g.to_vector(n))).ravel()
        np.testing.assert_allclose(got, tau, rtol=0, atol=TOL * max(1.0, np.abs(tau).max()))


def test_bad_gains_are_refused(mm_robot):
    with pytest.raises(ValueError, match="odd positive integers"):
        NTSMCGains(p=4, q=3).to_vector(7)
    with pytest.raises(ValueError, match="7 entries"):
        NTSMCGains(zeta=[1.0, 2.0]).to_vector(7)
    with pytest.raises(ValueError, match="scaled"):
        PIDGains(form="other").to_vector(7)
