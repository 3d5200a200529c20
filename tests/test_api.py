"""The Python API promised to users and to later stages."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

import mmgen


def test_attributes(mm_robot):
    assert mm_robot.n == 7
    assert len(mm_robot.param_names) == mm_robot.params.shape[0]
    assert mm_robot.param_names[mm_robot.layout.index("payload.mass")] == "payload.mass"


def test_shapes_and_defaults(mm_robot, rng):
    dyn = mm_robot.dynamics(backend="casadi")
    n = mm_robot.n
    q, qd = rng.uniform(-1, 1, n), rng.uniform(-1, 1, n)
    assert dyn.M(q).shape == (n, n)
    assert dyn.C(q, qd).shape == (n, n)
    assert dyn.g(q).shape == (n,)
    assert dyn.rnea(q, qd, qd).shape == (n,)
    assert dyn.fd(q, qd, qd).shape == (n,)
    assert dyn.fk(q).shape == (3,)
    assert dyn.jacobian(q).shape == (3, n)
    np.testing.assert_array_equal(dyn.M(q), dyn.M(q, mm_robot.params))
    assert set(dyn.functions) >= {"M", "C", "g", "rnea", "fd", "fk", "jacobian", "energy"}
    assert dyn.functions["fd"].name_in() == ["q", "qd", "tau", "p"]


@pytest.mark.parametrize("backend", ["casadi", "c"])
def test_fast_call_path_equals_the_checked_path(mm_robot, rng, backend):
    """float64 arrays take the fast path; lists, other threads and explicit p the checked one."""
    import threading
    dyn = mm_robot.dynamics(backend=backend)
    n = mm_robot.n
    q, qd, x = (rng.uniform(-1, 1, n) for _ in range(3))
    p2 = mm_robot.params
    p2[mm_robot.layout.index("payload.mass")] = 3.0
    calls = {"M": (q,), "C": (q, qd), "Cqd": (q, qd), "g": (q,), "rnea": (q, qd, x), "fd": (q, qd, x),
             "fk": (q,), "jacobian": (q,), "frame_pose": (q,), "frame_jacobian": (q,), "energy": (q, qd),
             "friction": (qd,)}
    for name, args in calls.items():
        fast = getattr(dyn, name)
        slow = getattr(type(dyn), name).__get__(dyn)  # the checked method the fast one shadows
        lists = [list(a) for a in args]
        for p in (None, p2, None):  # defaults, another vector, and the defaults restored
            a, b = fast(*args, p=p), slow(*lists, p=p)
            for u, v in zip(a if isinstance(a, tuple) else (a,), b if isinstance(b, tuple) else (b,)):
                np.testing.assert_array_equal(u, v, err_msg=f"{name} p={'default' if p is None else 'p2'}")
        out = {}
        t = threading.Thread(target=lambda f=fast, a=args, o=out: o.setdefault("r", f(*a)))
        t.start()
        t.join()
        r, here = out["r"], fast(*args)
        for u, v in zip(r if isinstance(r, tuple) else (r,), here if isinstance(here, tuple) else (here,)):
            np.testing.assert_array_equal(u, v, err_msg=f"{name} from another thread")
    # The returned arrays are copies: the next call does not change them.
    M1 = dyn.M(q)
    M1c = M1.copy()
    dyn.M(qd)
    np.testing.assert_array_equal(M1, M1c)
    with pytest.raises(ValueError, match="read-only"):
        dyn.params[0] = 1.0


def test_batch_equals_one_call_per_state(mm_robot, rng):
    dyn = mm_robot.dynamics(backend="c")
    n, N = mm_robot.n, 50
    Q, V, A = (rng.uniform(-1, 1, (N, n)) for _ in range(3))
    P = np.tile(mm_robot.params, (N, 1))
    P[:, mm_robot.layout.index("payload.mass")] = rng.uniform(0, 3, N)
    M = dyn.batch("M", Q)
    J = dyn.batch("jacobian", Q)
    tau = dyn.batch("rnea", Q, V, A, p=P)
    T, Vp = dyn.batch("energy", Q, V)
    assert M.shape == (N, n, n) and J.shape == (N, 3, n) and tau.shape == (N, n) and T.shape == (N,)
    for k in range(N):
        np.testing.assert_array_equal(M[k], dyn.M(Q[k]))
        np.testing.assert_array_equal(J[k], dyn.jacobian(Q[k]))
        np.testing.assert_array_equal(tau[k], dyn.rnea(Q[k], V[k], A[k], P[k]))
        assert (T[k], Vp[k]) == dyn.energy(Q[k], V[k])
    with pytest.raises(ValueError, match=r"must have shape \(N, 7\)"):
        dyn.batch("rnea", Q, V, A[:3])


def test_parameters_change_the_result_without_rederiving(mm_robot, rng):
    dyn = mm_robot.dynamics(backend="casadi")
    q = rng.uniform(-1, 1, mm_robot.n)
    p = mm_robot.params
    p[mm_robot.layout.index("link.forearm.mass")] *= 1.4
    assert not np.allclose(dyn.M(q, p), dyn.M(q))
    # ...and equals the robot re-described with that mass.
    M = dyn.M(q, p)
    np.testing.assert_allclose(mm_robot.with_params(p).dynamics("baked", backend="casadi").M(q),
                               M, rtol=0, atol=1e-12 * np.abs(M).max())


def test_baked_equals_inputs_at_defaults(mm_robot, rng):
    a = mm_robot.dynamics("inputs", backend="casadi")
    b = mm_robot.dynamics("baked", backend="casadi")
    assert b.params.shape == (0,)
    q, qd, qdd = (rng.uniform(-1, 1, mm_robot.n) for _ in range(3))
    np.testing.assert_allclose(b.rnea(q, qd, qdd), a.rnea(q, qd, qdd), rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("call", [
    lambda d: d.M(np.zeros(6)),
    lambda d: d.C(np.zeros(7), np.zeros((7, 1))),
    lambda d: d.fd(np.zeros(7), np.zeros(7), np.zeros(8)),
    lambda d: d.M(np.zeros(7), np.zeros(3)),
])
def test_wrong_shape_raises_value_error(mm_robot, call):
    with pytest.raises(ValueError, match=r"must have shape \("):
        call(mm_robot.dynamics(backend="casadi"))


def test_invalid_parameter_vector_rejected_when_applied(mm_robot):
    p = mm_robot.params
    p[mm_robot.layout.index("link.chassis.mass")] = -1.0
    with pytest.raises(mmgen.SpecError, match="chassis.mass|joints\\[2\\].link.mass"):
        mm_robot.with_params(p)


def test_cli_info_runs():
    out = subprocess.run([sys.executable, "-m", "mmgen", "info"], capture_output=True, text=True, check=True)
    assert "derivation" in out.stdout and "M(q) at q" in out.stdout


def test_cli_reports_spec_errors_cleanly(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "x"\njoints = []\n')
    out = subprocess.run([sys.executable, "-m", "mmgen", "info", str(bad)], capture_output=True, text=True)
    assert out.returncode == 3  # bad input file (README, "Exit codes")
    assert "Traceback" not in out.stderr and "empty" in out.stderr


def test_a_method_works_after_its_dynamics_object_is_gone(mm_robot):
    M = mm_robot.dynamics(backend="casadi").M  # the object itself is not kept
    q = np.linspace(-1, 1, mm_robot.n)
    np.testing.assert_array_equal(M(list(q)), M(q))
    with pytest.raises(ValueError, match=r"q must have shape \(7,\)"):
        M(np.zeros(6))


def test_a_dropped_dynamics_object_is_freed_at_once(mm_robot):
    """No reference cycle: the compiled library it holds is released without waiting for the cyclic GC."""
    import gc
    import weakref
    gc.disable()
    try:
        d = mm_robot.dynamics(backend="casadi")
        d.M(np.zeros(mm_robot.n))
        r = weakref.ref(d)
        del d
        assert r() is None
    finally:
        gc.enable()
