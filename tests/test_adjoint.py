"""Discrete adjoint gradients of compiled rollouts (mmgen.sim.adjoint).

References: central finite differences of the compiled rollout itself (an index of its logs, perturbed gains,
parameters and initial state), and the forward sensitivities of mmgen.sim.sensitivity (CasADi's forward mode
through the mapaccum tower, itself checked against finite differences in test_tune.py), which must give the
same derivative as the reverse sweep to round-off, branch for branch, with saturation and end stops on.
"""

import numpy as np
import pytest

from mmgen.controllers import CTCGains, NTSMCGains, PIDGains
from mmgen.model.environment import Environment, PlantLimits
from mmgen.study.scenario import PAPER

N = 300


@pytest.fixture(scope="module")
def sim(mm_robot):
    return mm_robot.simulator(dt=1e-3, substeps=1, steps=N, backend="c")


def _setup(robot, controller, seed=3):
    """A short run with saturation and end stops that both act, a moving reference and measurement noise."""
    n = robot.n
    rng = np.random.default_rng(seed)
    q0 = np.asarray(PAPER.path.q_rest, float)
    t = np.arange(N) * 1e-3
    amp = rng.uniform(0.05, 0.15, n)
    qd = q0[None, :] + amp * np.sin(2 * np.pi * 1.5 * t)[:, None]
    vd = amp * 2 * np.pi * 1.5 * np.cos(2 * np.pi * 1.5 * t)[:, None]
    ad = -amp * (2 * np.pi * 1.5) ** 2 * np.sin(2 * np.pi * 1.5 * t)[:, None]
    gains = {"ctc": CTCGains(k1=tuple(rng.uniform(10, 30, n)), k2=tuple(rng.uniform(100, 400, n))),
             "ntsmc": NTSMCGains(beta=tuple(rng.uniform(4, 10, n)), zeta=tuple(rng.uniform(5, 20, n)),
                                 phi=tuple(rng.uniform(0.005, 0.02, n))),
             "pid": PIDGains(kp=tuple(rng.uniform(20, 60, n)), ki=tuple(rng.uniform(1, 5, n)),
                             kd=tuple(rng.uniform(5, 12, n)))}[controller].to_vector(n)
    x0 = np.concatenate([q0 + rng.uniform(-0.05, 0.05, n), np.zeros(n)])
    # The limits (_limits) then bind: the free run's peak command is 1/0.6 of the effort limit on every joint,
    # and two end stops sit inside the reference's swing.
    free_run = dict(x0=x0, ref=np.hstack([qd, vd, ad]), noise=rng.normal(0, 1e-4, (N, 2 * n)),
                    payload=np.full(N, 1.0), p_true=robot.params * 1.05, p_nom=robot.params,
                    env=Environment(True, 5.0, 1.0))
    return free_run, gains, rng


def _limits(robot, sim, controller, kw, gains):
    n = robot.n
    peak = np.abs(sim.run(controller, gains=gains, **kw).tau).max(axis=0)
    q0 = kw["x0"][:n]
    lower, upper = q0 - 10.0, q0 + 10.0
    lower[3], upper[4] = q0[3] - 0.06, q0[4] + 0.06
    return PlantLimits(effort=tuple(0.6 * peak), lower=tuple(lower), upper=tuple(upper), stop_inertia=(1.0,) * n,
                       saturation=True, end_stops=True)


def _index(roll, w):
    """J = sum over ticks of the weights times the logs (tau, ee, q): linear in the logs, so dJ/dlogs = w."""
    return float(np.sum(w["tau"] * roll.tau) + np.sum(w["ee"] * roll.ee) + np.sum(w["x"][:, :roll.q.shape[1]]
                                                                                   * roll.q))


@pytest.mark.parametrize("controller", ["ctc", "ntsmc", "pid"])
def test_adjoint_gradients_are_central_differences_and_the_forward_sensitivities(mm_robot, sim, controller):
    n = mm_robot.n
    kw, g, rng = _setup(mm_robot, controller)
    kw["limits"] = lim = _limits(mm_robot, sim, controller, kw, g)
    roll = sim.run(controller, gains=g, **kw)
    # The limits act: the applied torque was clipped at some tick and a stop was passed.
    assert np.any(np.abs(roll.tau) > np.asarray(lim.effort) * (1 + 1e-9))
    assert np.any(roll.q[:, 3] < lim.lower[3]) or np.any(roll.q[:, 4] > lim.upper[4])
    w = {"tau": rng.normal(size=(N, n)) / N, "ee": rng.normal(size=(N, 3)), "x": np.zeros((N, 3 * n))}
    w["x"][:, :n] = rng.normal(size=(N, n))
    adj = sim.adjoint(controller, w, gains=g, **kw)
    grad = adj.gains[:, 0] * g  # d J / d log g
    free = tuple(range(len(g)))
    if controller == "ntsmc":
        free = free[:-2]  # p/q and q/p are fixed by the odd integers p, q
    sens = sim.sensitivities(controller, free, gains=g, **kw)
    fwd = (np.einsum("ka,kaj->j", w["tau"], sens.dtau) + np.einsum("ka,kaj->j", w["ee"], sens.dee)
           + np.einsum("ka,kaj->j", w["x"][:, :n], sens.dq))
    np.testing.assert_allclose(grad[list(free)], fwd, rtol=1e-9, atol=1e-12 * np.abs(fwd).max())
    h = 1e-6
    for j in (0, n + 2, len(free) - 1):
        up, dn = g.copy(), g.copy()
        up[j] *= np.exp(h)
        dn[j] *= np.exp(-h)
        fd = (_index(sim.run(controller, gains=up, **kw), w) - _index(sim.run(controller, gains=dn, **kw), w)) / (2 * h)
        assert grad[j] == pytest.approx(fd, rel=1e-4, abs=1e-7 * np.abs(grad).max()), (controller, j)


def test_adjoint_with_respect_to_every_constant_and_the_initial_state(mm_robot, sim):
    """``wrt="all"``: the plant's parameters and x0 by central differences; the gains as with ``wrt="gains"``."""
    n = mm_robot.n
    kw, g, rng = _setup(mm_robot, "ctc", seed=5)
    kw["limits"] = _limits(mm_robot, sim, "ctc", kw, g)
    w = {"tau": rng.normal(size=(N, n)) / N, "ee": rng.normal(size=(N, 3)), "x": np.zeros((N, 3 * n))}
    full = sim.adjoint("ctc", w, gains=g, wrt="all", **kw)
    assert np.array_equal(full.gains, sim.adjoint("ctc", w, gains=g, **kw).gains)
    assert full.p_true.shape == (len(mm_robot.params), 1) and full.env.shape == (Environment.SIZE, 1)

    def J(**change):
        args = dict(kw, **change)
        return _index(sim.run("ctc", gains=g, **args), w)

    names = mm_robot.param_names
    for name in ("link.upper_arm.mass", "link.turret.izz"):
        i = names.index(name)
        h = 1e-6 * max(1.0, abs(kw["p_true"][i]))
        up, dn = kw["p_true"].copy(), kw["p_true"].copy()
        up[i] += h
        dn[i] -= h
        fd = (J(p_true=up) - J(p_true=dn)) / (2 * h)
        assert abs(fd) > 0, name
        assert full.p_true[i, 0] == pytest.approx(fd, rel=1e-4, abs=1e-8 * np.abs(full.p_true).max()), name
    for j in (0, n + 1):
        h = 1e-6
        up, dn = kw["x0"].copy(), kw["x0"].copy()
        up[j] += h
        dn[j] -= h
        fd = (J(x0=up) - J(x0=dn)) / (2 * h)
        assert full.x0[j, 0] == pytest.approx(fd, rel=1e-4, abs=1e-8 * np.abs(full.x0).max()), j


def test_several_indices_in_one_backward_pass_equal_one_pass_each(mm_robot, sim):
    n = mm_robot.n
    kw, g, rng = _setup(mm_robot, "pid", seed=7)
    w3 = {"tau": rng.normal(size=(N, n, 3)), "ee": rng.normal(size=(N, 3, 3))}
    together = sim.adjoint("pid", w3, gains=g, **kw)
    for j in range(3):
        one = sim.adjoint("pid", {k: v[:, :, j] for k, v in w3.items()}, gains=g, **kw)
        np.testing.assert_allclose(together.gains[:, j], one.gains[:, 0], rtol=1e-12,
                                   atol=1e-14 * np.abs(one.gains).max())


def test_adjoint_refuses_bad_weights_and_the_casadi_backend(mm_robot, sim):
    n = mm_robot.n
    kw, g, _ = _setup(mm_robot, "ctc")
    with pytest.raises(ValueError, match="unknown log weights"):
        sim.adjoint("ctc", {"torque": np.zeros((N, n))}, gains=g, **kw)
    with pytest.raises(ValueError, match=r"weights 'ee' must have shape \(300, 3\)"):
        sim.adjoint("ctc", {"ee": np.zeros((N, 4))}, gains=g, **kw)
    with pytest.raises(ValueError, match="but others give 2 indices"):
        sim.adjoint("ctc", {"tau": np.zeros((N, n, 2)), "ee": np.zeros((N, 3))}, gains=g, **kw)
    with pytest.raises(ValueError, match="wrt must be one of"):
        sim.adjoint("ctc", {"ee": np.zeros((N, 3))}, gains=g, wrt="p", **kw)
    vm = mm_robot.simulator(dt=1e-3, substeps=1, steps=N, backend="casadi")
    with pytest.raises(ValueError, match="'c' backend"):
        vm.adjoint("ctc", {"ee": np.zeros((N, 3))}, gains=g, **kw)
