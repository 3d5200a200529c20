"""adam-robotics as a baseline computes the floating-base dynamics Pinocchio computes.

adam's mass matrix, bias force and a foot Jacobian are compared with
Pinocchio's free-flyer model of the same URDF (``pin.crba``,
``pin.nonLinearEffects``/``pin.rnea``, ``pin.getFrameJacobian``) at seeded
random states, in each of adam's base-velocity representations, the
conversions written out here from their definitions: "body" is Pinocchio's
LOCAL free-flyer velocity (no conversion), "mixed" has the base velocity in
world axes (``v_b = diag(R, R) v``), "inertial" is the base twist in the
world frame (``v_b = Ad(oMb) v``). Skipped without adam (an optional
baseline) or example-robot-data.
"""

from __future__ import annotations

import sys
import sysconfig
from pathlib import Path

import numpy as np
import pytest

pin = pytest.importorskip("pinocchio", reason="Pinocchio (pip install pin, or '.[test]') is the reference here")

ROBOTS = Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix" / "share" / "example-robot-data" / "robots"
#: URDF and the foot link whose Jacobian is compared. ANYmal's URDF omits inertial origins (adam needs them).
FLOATING = {"solo12": ("solo_description/robots/solo12.urdf", "FL_FOOT"),
            "anymal": ("anymal_b_simple_description/robots/anymal.urdf", "LF_FOOT")}


@pytest.fixture(scope="module")
def adam():
    pytest.importorskip("adam", reason="adam-robotics (pip install 'adam-robotics[casadi]') is an optional baseline")
    if not ROBOTS.is_dir():
        pytest.skip("example-robot-data (a test dependency) is not installed")
    from mmgen.bench import adam as mod
    try:
        mod._adam()
    except mod.AdamUnavailable as exc:
        pytest.skip(str(exc))
    return mod


def test_missing_adam_is_a_clear_error(monkeypatch):
    from mmgen.bench import adam as mod
    monkeypatch.setitem(sys.modules, "adam.casadi", None)  # "import adam.casadi" now raises ImportError
    with pytest.raises(mod.AdamUnavailable, match=r"adam-robotics\[casadi\]"):
        mod.adam_functions("robot.urdf", [])


def _expected(m, d, q, v, fid, representation):
    """Pinocchio's M, h and foot Jacobian in adam's representation: v_b = T v, so M' = T^-T M T^-1."""
    oMb = pin.XYZQUATToSE3(q[:7])
    R = oMb.rotation
    T = np.eye(m.nv)
    a0 = np.zeros(m.nv)  # h' = T^-T (h + M dT^-1/dt v_b): rnea at the acceleration that term adds
    pin.computeJointJacobians(m, d, q)
    pin.updateFramePlacements(m, d)
    if representation == "body":
        J = pin.getFrameJacobian(m, d, fid, pin.LOCAL)
    elif representation == "mixed":
        T[:3, :3] = T[3:6, 3:6] = R
        a0[:3] = -np.cross(v[3:6], v[:3])  # d/dt (R^T) applied to R v_lin: -w x v_lin; the angular part cancels
        J = pin.getFrameJacobian(m, d, fid, pin.LOCAL_WORLD_ALIGNED)
    else:
        T[:6, :6] = oMb.toActionMatrix()  # d/dt Ad(oMb) v = Ad(oMb) (v x v) = 0: no extra term
        J = pin.getFrameJacobian(m, d, fid, pin.WORLD)
    Ti = np.linalg.inv(T)
    M = pin.crba(m, d, q)
    M = np.triu(M) + np.triu(M, 1).T
    h = pin.rnea(m, d, q, v, a0)
    H = oMb.homogeneous
    return {"M": Ti.T @ M @ Ti, "h": Ti.T @ h, "J": J @ Ti}, (H, q[7:], (T @ v)[:6], v[6:])


@pytest.mark.parametrize("representation", ["body", "mixed", "inertial"])
@pytest.mark.parametrize("which", sorted(FLOATING))
def test_adam_agrees_with_pinocchio_free_flyer(adam, which, representation):
    path, foot = FLOATING[which]
    m = pin.buildModelFromUrdf(str(ROBOTS / path), pin.JointModelFreeFlyer())
    d = m.createData()
    fid = m.getFrameId(foot)
    # Pinocchio's joint order (depth-first in file order) for adam's s.
    am = adam.adam_functions(ROBOTS / path, list(m.names[2:]), foot, representation, m.gravity.linear)
    f = am.functions
    assert (f["M"].size_out(0), f["J"].size_out(0)) == ((m.nv, m.nv), (6, m.nv))
    lo, hi = m.lowerPositionLimit.copy(), m.upperPositionLimit.copy()
    lo[:3], hi[:3] = -1.0, 1.0  # the free-flyer's translation is unbounded in the URDF
    np.random.seed(7)  # pin.randomConfiguration draws from NumPy's global generator
    rng = np.random.default_rng(7)
    for _ in range(4):
        q = pin.randomConfiguration(m, lo, hi)
        v = rng.uniform(-2, 2, m.nv)
        want, (H, s, vb, sd) = _expected(m, d, q, v, fid, representation)
        # adam_inputs does the same conversion of the state.
        for mine, theirs in zip(adam.adam_inputs(q, v, representation), (H, s, vb, sd)):
            np.testing.assert_allclose(mine, theirs, rtol=0, atol=1e-12)
        got = {"M": f["M"](H, s), "h": f["h"](H, s, vb, sd), "J": f["J"](H, s)}
        for k, w in want.items():
            g = np.array(got[k]).reshape(w.shape)
            scale = max(np.abs(w).max(), 1.0)
            assert np.abs(g - w).max() <= 1e-9 * scale, f"{which} {representation}: adam {k} vs pin"
    assert set(am.ops()) == {"M", "h", "J"} and min(am.ops().values()) > 0
