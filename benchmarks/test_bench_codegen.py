"""Derivation, cold and warm builds, and the edit-then-evaluate round trips."""

from __future__ import annotations

import pytest
from conftest import run_case

from mmgen.bench.cases import build_cases, edit_cases

GROUP = "code generation"


@pytest.fixture(scope="module")
def cases(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("build")
    return build_cases("mobile_manipulator", tmp) + edit_cases("mobile_manipulator", tmp)


@pytest.mark.parametrize("name", ["derivation + CasADi graph", "cold: derive + generate + compile", "warm cache hit",
                                  "edit a mass, evaluate (inputs mode)", "edit friction, evaluate (baked mode)"])
def test_build(benchmark, cases, name):
    run_case(benchmark, cases, GROUP, name)
