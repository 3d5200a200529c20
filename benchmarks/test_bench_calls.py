"""Cost of one mass-matrix evaluation from Python, by call path."""

from __future__ import annotations

import numpy as np
import pytest

import mmgen

Q = np.linspace(-1.0, 1.0, 7)


@pytest.fixture(scope="module")
def robot():
    return mmgen.load_robot("mobile_manipulator")


@pytest.fixture(scope="module")
def reference(robot):
    return np.array(robot.registry()["M"].function(Q, robot.params))


@pytest.mark.benchmark(group="M call path")
def test_numpy_api_compiled_c(benchmark, robot, reference):
    dyn = robot.dynamics(backend="c")
    np.testing.assert_allclose(dyn.M(Q), reference, rtol=1e-12)
    benchmark(dyn.M, Q)


@pytest.mark.benchmark(group="M call path")
def test_numpy_api_casadi_vm(benchmark, robot, reference):
    dyn = robot.dynamics(backend="casadi")
    np.testing.assert_allclose(dyn.M(Q), reference, rtol=1e-12)
    benchmark(dyn.M, Q)


@pytest.mark.benchmark(group="M call path")
def test_function_buffer_compiled_c(benchmark, robot, reference):
    """The floor: FunctionBuffer evaluation with pre-bound arrays."""
    f = robot.dynamics(backend="c").functions["M"]
    buf, ev = f.buffer()
    q, p, out = Q.copy(), robot.params.copy(), np.zeros(49)
    buf.set_arg(0, memoryview(q))
    buf.set_arg(1, memoryview(p))
    buf.set_res(0, memoryview(out))
    ev()
    np.testing.assert_allclose(out.reshape(7, 7).T, reference, rtol=1e-12)
    benchmark(ev)


@pytest.mark.benchmark(group="M call path")
def test_plain_casadi_function_call(benchmark, robot, reference):
    """What a user gets calling the casadi.Function with numpy arguments."""
    f = robot.dynamics(backend="c").functions["M"]
    p = robot.params
    np.testing.assert_allclose(np.array(f(Q, p)), reference, rtol=1e-12)
    benchmark(f, Q, p)
