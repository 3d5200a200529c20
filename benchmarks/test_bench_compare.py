"""Closed loops: mmgen's compiled rollouts beside a Python loop over Pinocchio and python-control, and the
price of a tuning gradient."""

from __future__ import annotations

import pytest
from conftest import run_case

from mmgen.bench.cases import LOOP_IMPLS, closed_loop_cases, rollout_cases, tuning_cases
from mmgen.controllers import CONTROLLERS


@pytest.fixture(scope="module")
def loop_cases(robot):
    return closed_loop_cases(robot, quick=True)


@pytest.fixture(scope="module")
def paper_cases(robot):
    return rollout_cases(robot, quick=True)


@pytest.mark.parametrize("impl", LOOP_IMPLS)
@pytest.mark.parametrize("ctrl", CONTROLLERS)
def test_closed_loop_step(benchmark, loop_cases, ctrl, impl):
    run_case(benchmark, loop_cases, f"closed-loop step: {ctrl}", impl)


@pytest.mark.parametrize("impl", ["mmgen compiled rollout", "Python loop + Pinocchio"])
@pytest.mark.parametrize("ctrl", CONTROLLERS)
def test_paper_rollout(benchmark, paper_cases, ctrl, impl):
    run_case(benchmark, paper_cases, f"20 s rollout (paper scenario): {ctrl}", impl)


@pytest.fixture(scope="module")
def gradient_cases(robot):
    return tuning_cases(robot)


@pytest.mark.parametrize("impl", ["one rollout (no gradient)", "forward sensitivities (CasADi)", "finite differences"])
def test_tuning_gradient(benchmark, gradient_cases, impl):
    run_case(benchmark, gradient_cases, "gain tuning: one gradient of a 20 s CTC rollout", impl)
