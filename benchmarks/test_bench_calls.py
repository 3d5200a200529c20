"""Per-call costs: mmgen beside CasADi's VM, sympy, numpy and Pinocchio, and M's call paths."""

from __future__ import annotations

import pytest
from conftest import run_case

from mmgen.bench.cases import DYNAMICS_CALLS, PER_CALL_IMPLS, call_path_cases, per_call_cases

CALL_PATHS = ("Dynamics.M, compiled C", "Dynamics.M, CasADi VM", "FunctionBuffer (floor)",
              "casadi.Function call with numpy")


@pytest.fixture(scope="module")
def cases(robot):
    return per_call_cases(robot) + call_path_cases(robot)


@pytest.mark.parametrize("impl", PER_CALL_IMPLS)
@pytest.mark.parametrize("fn", DYNAMICS_CALLS)
def test_per_call(benchmark, cases, fn, impl):
    run_case(benchmark, cases, f"per call: {fn}", impl)


@pytest.mark.parametrize("path", CALL_PATHS)
def test_mass_matrix_call_path(benchmark, cases, path):
    run_case(benchmark, cases, "M call path", path)
