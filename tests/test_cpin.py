"""The cpin anchor evaluates Pinocchio's own algorithms: it agrees with Pinocchio from Python.

The benchmark's strongest baseline is only worth its numbers if it computes
the same dynamics; this builds the anchor (once, cached; skipped with the
reason where the C++ toolchain or headers are missing) and compares its
functions with ``pin`` and with mmgen on a random tree and the built-in robot,
and, on Pinocchio's own free-flyer models of real floating-base robots and
on a random model with every multi-DOF joint the anchor rebuilds, with
``pin`` alone.
"""

from __future__ import annotations

import sysconfig
from pathlib import Path

import numpy as np
import pytest
from pinref import PinRef

import mmgen
from mmgen.bench.chains import random_chain


@pytest.fixture(scope="module")
def cpin():
    pytest.importorskip("pinocchio")
    from mmgen.bench import cpin as mod
    try:
        mod.anchor_binary()
    except mod.AnchorUnavailable as exc:
        pytest.skip(f"cpin anchor unavailable: {exc}")
    return mod


@pytest.mark.parametrize("which", ["mobile_manipulator", "tree9"])
def test_anchor_agrees_with_pinocchio_and_mmgen(cpin, which):
    robot = mmgen.load_robot(which) if which == "mobile_manipulator" else mmgen.Robot(random_chain(9, 5, tree=True))
    p = robot.params
    p[robot.layout.payload_index] = 1.7  # the payload is an input of both
    robot = robot.with_params(p)
    cm = cpin.cpin_functions(robot)
    ref = PinRef(robot)
    ref.set_params(robot.params)
    dyn = robot.dynamics(backend="casadi")
    rng = np.random.default_rng(2)
    n, iv = robot.n, cm.order
    f = cm.functions
    for _ in range(5):
        q, qd, tau = rng.uniform(-2, 2, n), rng.uniform(-2, 2, n), rng.uniform(-9, 9, n)
        qp, vp, tp = (np.empty(n) for _ in range(3))
        qp[iv], vp[iv], tp[iv] = q, qd, tau
        P = cm.params
        got = {"M": np.array(f["M"](qp, P))[np.ix_(iv, iv)], "C": np.array(f["C"](qp, vp, P))[np.ix_(iv, iv)],
               "g": np.array(f["g"](qp, P)).ravel()[iv], "Cqd": np.array(f["Cqd"](qp, vp, P)).ravel()[iv],
               "fd": np.array(f["fd"](qp, vp, tp, P)).ravel()[iv],
               "rnea": np.array(f["rnea"](qp, vp, tp, P)).ravel()[iv]}
        want = {"M": ref.M(q), "C": ref.C(q, qd), "g": ref.g(q), "Cqd": ref.Cqd(q, qd), "fd": ref.fd(q, qd, tau),
                "rnea": ref.rnea(q, qd, tau)}
        mine = {"M": dyn.M(q), "C": dyn.C(q, qd), "g": dyn.g(q), "Cqd": dyn.Cqd(q, qd), "fd": dyn.fd(q, qd, tau),
                "rnea": dyn.rnea(q, qd, tau)}
        for k in got:
            scale = max(np.abs(want[k]).max(), 1.0)
            assert np.abs(got[k] - want[k]).max() <= 1e-9 * scale, f"cpin {k} vs pin"
            assert np.abs(mine[k] - got[k]).max() <= 1e-9 * scale, f"mmgen {k} vs cpin"
    assert set(cm.conventions.values()) <= {"LOCAL", "WORLD"}


# Floating-base robots: the anchor on Pinocchio's own free-flyer model of a URDF, against Python pinocchio.

ROBOTS = Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix" / "share" / "example-robot-data" / "robots"
FLOATING = {"solo12": "solo_description/robots/solo12.urdf", "talos_reduced": "talos_data/robots/talos_reduced.urdf"}


def _pinocchio_reference(pin, m, q, v, a, tau) -> dict:
    d = m.createData()
    M = pin.crba(m, d, q)
    out = {"M": np.triu(M) + np.triu(M, 1).T, "rnea": pin.rnea(m, d, q, v, a).copy(),
           "fd": pin.aba(m, d, q, v, tau).copy(), "nle": pin.nonLinearEffects(m, d, q, v).copy(),
           "g": pin.computeGeneralizedGravity(m, d, q).copy(), "C": pin.computeCoriolisMatrix(m, d, q, v).copy()}
    out["Cqd"] = out["nle"] - out["g"]
    return out


def _anchor_values(cm, P, q, v, a, tau) -> dict:
    f = cm.functions
    return {"M": f["M"](q, P), "rnea": f["rnea"](q, v, a, P), "fd": f["fd"](q, v, tau, P), "nle": f["nle"](q, v, P),
            "g": f["g"](q, P), "C": f["C"](q, v, P), "Cqd": f["Cqd"](q, v, P)}


def _assert_agree(got: dict, want: dict, what: str):
    for k, w in want.items():
        g = np.array(got[k]).reshape(np.shape(w))
        scale = max(np.abs(w).max(), 1.0)
        assert np.abs(g - w).max() <= 1e-9 * scale, f"{what}: cpin {k} vs pin"


@pytest.mark.skipif(not ROBOTS.is_dir(), reason="example-robot-data (a test dependency) is not installed")
@pytest.mark.parametrize("which,mode", [("solo12", "inputs"), ("solo12", "baked"), ("talos_reduced", "inputs")])
def test_free_flyer_anchor_agrees_with_pinocchio(cpin, which, mode):
    import pinocchio as pin

    m = pin.buildModelFromUrdf(str(ROBOTS / FLOATING[which]), pin.JointModelFreeFlyer())
    cm = cpin.cpin_functions_for_model(m, mode)
    f = cm.functions
    # q is Pinocchio's configuration (nq: position and quaternion of the base), the rest nv.
    assert (f["M"].numel_in(0), f["rnea"].numel_in(1), f["fd"].numel_in(2)) == (m.nq, m.nv, m.nv)
    assert cm.params.size == (10 * (m.njoints - 1) + 3 if mode == "inputs" else 0)
    lo, hi = m.lowerPositionLimit.copy(), m.upperPositionLimit.copy()
    lo[:3], hi[:3] = -1.0, 1.0  # the free-flyer's translation is unbounded in the URDF
    np.random.seed(5)  # pin.randomConfiguration draws from NumPy's global generator
    rng = np.random.default_rng(5)
    for _ in range(4):
        q = pin.randomConfiguration(m, lo, hi)
        v, a, tau = rng.uniform(-2, 2, m.nv), rng.uniform(-5, 5, m.nv), rng.uniform(-20, 20, m.nv)
        _assert_agree(_anchor_values(cm, cm.params, q, v, a, tau), _pinocchio_reference(pin, m, q, v, a, tau),
                      which)


def _random_multi_dof_model(pin, rng):
    """A free-flyer root carrying spherical, planar and 1-DOF joints (two branches), random placements."""
    m = pin.Model()
    m.gravity.linear = rng.uniform(-10, 10, 3)

    def placement():
        w = rng.normal(size=4)
        return pin.SE3(pin.Quaternion(*(w / np.linalg.norm(w))).toRotationMatrix(), rng.uniform(-0.5, 0.5, 3))

    def inertia():
        A = rng.normal(size=(3, 3))
        return pin.Inertia(rng.uniform(0.5, 3.0), rng.uniform(-0.2, 0.2, 3), A @ A.T + 0.1 * np.eye(3))

    parent = 0
    joints = [pin.JointModelFreeFlyer(), pin.JointModelSpherical(),
              pin.JointModelRevoluteUnaligned(np.array([0.3, -0.5, 0.8])), pin.JointModelRUBY(), pin.JointModelPlanar()]
    for k, j in enumerate(joints):
        parent = m.addJoint(parent, j, placement(), f"j{k}")
        m.appendBodyToJoint(parent, inertia(), pin.SE3.Identity())
    for k, j in enumerate([pin.JointModelPrismaticUnaligned(np.array([0.6, 0.0, 0.8])), pin.JointModelRX()]):
        jid = m.addJoint(2 if k == 0 else m.njoints - 1, j, placement(), f"b{k}")  # a branch off the spherical joint
        m.appendBodyToJoint(jid, inertia(), pin.SE3.Identity())
    return m


def test_multi_dof_joints_and_inertia_inputs_agree_with_pinocchio(cpin):
    """Free-flyer, spherical, planar, unaligned and unbounded joints; ``p`` carries the inertias and gravity."""
    import pinocchio as pin

    rng = np.random.default_rng(11)
    m = _random_multi_dof_model(pin, rng)
    assert (m.nq, m.nv) == (7 + 4 + 1 + 2 + 4 + 1 + 1, 6 + 3 + 1 + 1 + 3 + 1 + 1)
    cm = cpin.cpin_functions_for_model(m)
    assert (cm.functions["g"].numel_in(0), cm.functions["nle"].numel_in(1)) == (m.nq, m.nv)
    # Other inertias and gravity than the ones the functions were built from: they are inputs.
    other = m.copy()
    for jid in range(1, m.njoints):
        A = rng.normal(size=(3, 3))
        other.inertias[jid] = pin.Inertia(rng.uniform(0.5, 3.0), rng.uniform(-0.2, 0.2, 3), A @ A.T + 0.1 * np.eye(3))
    other.gravity.linear = rng.uniform(-10, 10, 3)
    # The documented layout of p: per body mass, com (3), inertia about the com (xx xy yy xz yz zz); gravity.
    P = []
    for I in other.inertias[1:]:
        J = I.inertia
        P += [I.mass, *I.lever, J[0, 0], J[0, 1], J[1, 1], J[0, 2], J[1, 2], J[2, 2]]
    P += list(other.gravity.linear)
    np.random.seed(3)
    for _ in range(4):
        q = pin.randomConfiguration(m, -np.ones(m.nq), np.ones(m.nq))  # normalises the quaternions and (cos, sin)
        v, a, tau = rng.uniform(-2, 2, m.nv), rng.uniform(-5, 5, m.nv), rng.uniform(-20, 20, m.nv)
        _assert_agree(_anchor_values(cm, cm.params, q, v, a, tau), _pinocchio_reference(pin, m, q, v, a, tau),
                      "model's inertias")
        _assert_agree(_anchor_values(cm, np.array(P), q, v, a, tau), _pinocchio_reference(pin, other, q, v, a, tau),
                      "other inertias")


def test_unbounded_joints_take_angles_beside_multi_dof_joints(cpin):
    """Without "configuration pinocchio" (mmgen's robots) a 1-DOF unbounded joint takes its angle in q."""
    import pinocchio as pin

    rng = np.random.default_rng(12)
    m = _random_multi_dof_model(pin, rng)
    text = cpin.model_text_from_pinocchio(m).replace("configuration pinocchio\n", "")
    fs = cpin._run_anchor(text, "inputs", "angles")
    assert fs["g"].numel_in(0) == m.nq - 1
    P = cpin.cpin_functions_for_model(m).params
    iq = m.joints[4].idx_q  # the RUBY joint: (cos, sin) in Pinocchio's q, one angle in the anchor's
    np.random.seed(4)
    for _ in range(3):
        q = pin.randomConfiguration(m, -np.ones(m.nq), np.ones(m.nq))
        v = rng.uniform(-2, 2, m.nv)
        q_angles = np.r_[q[:iq], np.arctan2(q[iq + 1], q[iq]), q[iq + 2:]]
        want = _pinocchio_reference(pin, m, q, v, v, v)
        _assert_agree({"nle": fs["nle"](q_angles, v, P), "M": fs["crba_local"](q_angles, P)},
                      {"nle": want["nle"], "M": want["M"]}, "angles")
