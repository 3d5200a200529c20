"""mmgen's dynamics against Pinocchio, an implementation nobody here wrote.

Two robots: the built-in mobile manipulator (handed to Pinocchio through
``to_urdf()``) and a test arm read from a URDF file by both tools (tilted
axes, offsets along every axis, rotated inertial frames, fixed joints to
merge, prismatic, revolute and continuous joints). 100 random states each,
at the default parameters and, in ``inputs`` mode, at random parameters.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import DATA
from pinref import PinRef, random_params

N_STATES = 100
#: Agreement required, relative to the scale of the compared values.
RTOL_SCALE = 1e-9


def assert_close(a, b, what):
    a, b = np.asarray(a), np.asarray(b)
    scale = max(np.max(np.abs(b)), 1.0)
    err = np.max(np.abs(a - b))
    assert err <= RTOL_SCALE * scale, f"{what}: max error {err:.3e} at scale {scale:.3e}"


def _reference(robot):
    if robot.name == "rpr_arm":
        return PinRef(robot, (DATA / "rpr_arm.urdf").read_text(), frame="tool")
    return PinRef(robot)


def _states(rng, n):
    for _ in range(N_STATES):
        yield rng.uniform(-np.pi, np.pi, n), rng.uniform(-2, 2, n), rng.uniform(-5, 5, n), rng.uniform(-20, 20, n)


def _compare(dyn, ref, rng, n, p):
    for q, qd, qdd, tau in _states(rng, n):
        assert_close(dyn.M(q, p), ref.M(q), "M")
        assert_close(dyn.Cqd(q, qd, p), ref.Cqd(q, qd), "C qd")
        assert_close(dyn.C(q, qd, p) @ qd, ref.Cqd(q, qd), "C(q, qd) @ qd")
        assert_close(dyn.g(q, p), ref.g(q), "g")
        assert_close(dyn.rnea(q, qd, qdd, p), ref.rnea(q, qd, qdd), "rnea")
        assert_close(dyn.fd(q, qd, tau, p), ref.fd(q, qd, tau), "forward dynamics")
        assert_close(dyn.fk(q, p), ref.fk(q), "end-effector position")
        assert_close(dyn.jacobian(q, p), ref.jacobian(q), "Jacobian")
        R, pos = dyn.frame_pose(q, p)
        Rr, pr = ref.frame_pose(q)
        assert_close(R, Rr, "frame rotation")
        assert_close(pos, pr, "frame position")
        assert_close(dyn.frame_jacobian(q, p), ref.frame_jacobian(q), "6 x n frame Jacobian")


def test_default_parameters_match_pinocchio(any_robot, rng):
    """Pinocchio's own reading of the URDF (masses, inertias, frames)."""
    ref = _reference(any_robot)
    _compare(any_robot.dynamics(backend="casadi"), ref, rng, any_robot.n, None)


def test_random_parameters_match_pinocchio(any_robot, rng):
    """inputs mode: the same compiled graph, evaluated at new parameter vectors."""
    ref = _reference(any_robot)
    dyn = any_robot.dynamics(backend="casadi")
    for _ in range(5):
        p = random_params(any_robot, rng)
        ref.set_params(p)
        _compare(dyn, ref, rng, any_robot.n, p)


def test_baked_mode_matches_pinocchio(mm_robot, rng):
    ref = _reference(mm_robot)
    _compare(mm_robot.dynamics("baked", backend="casadi"), ref, rng, mm_robot.n, None)


def test_payload_matches_pinocchio(mm_robot, rng):
    """A 2 kg payload at the gripper: the default vector with payload.mass set."""
    ref = _reference(mm_robot)
    p = mm_robot.params
    p[mm_robot.layout.index("payload.mass")] = 2.0
    ref.set_params(p)
    _compare(mm_robot.dynamics(backend="casadi"), ref, rng, mm_robot.n, p)
    # ... and the same through a URDF that carries the payload itself.
    ref2 = PinRef(mm_robot.with_params(p))
    _compare(mm_robot.dynamics(backend="casadi"), ref2, rng, mm_robot.n, p)


@pytest.mark.parametrize("seed", [1, 2])
def test_urdf_round_trip_keeps_dynamics(arm_robot, tmp_path, seed):
    """to_urdf() of an imported URDF imports back to the same dynamics."""
    import mmgen
    path = tmp_path / "arm.urdf"
    path.write_text(arm_robot.to_urdf())
    back = mmgen.load_robot(path)
    rng = np.random.default_rng(seed)
    d1, d2 = arm_robot.dynamics(backend="casadi"), back.dynamics(backend="casadi")
    for q, qd, qdd, _ in list(_states(rng, arm_robot.n))[:10]:
        assert_close(d2.rnea(q, qd, qdd), d1.rnea(q, qd, qdd), "rnea after round trip")
        assert_close(d2.fk(q), d1.fk(q), "fk after round trip")
