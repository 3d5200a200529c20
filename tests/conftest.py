"""Shared fixtures: robots are derived once per test session."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import mmgen

DATA = Path(__file__).parent / "data"
SEED = 20261213


@pytest.fixture(scope="session")
def mm_robot():
    return mmgen.load_robot("mobile_manipulator")


@pytest.fixture(scope="session")
def arm_robot():
    return mmgen.load_robot(DATA / "rpr_arm.urdf")


@pytest.fixture(scope="session", params=["mobile_manipulator", "rpr_arm"])
def any_robot(request, mm_robot, arm_robot):
    return mm_robot if request.param == "mobile_manipulator" else arm_robot


@pytest.fixture
def rng():
    return np.random.default_rng(SEED)
