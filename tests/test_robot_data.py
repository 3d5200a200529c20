"""Real robots: the arms of ``example-robot-data`` load as shipped and agree with Pinocchio.

Pinocchio reads the same file; joints that mmgen locks (off the chosen
sub-chain, or mimic joints under ``mimic="lock"``) are locked in Pinocchio
too, with ``pin.buildReducedModel`` at the same values. Whole robots with
grippers keep their mimic joints coupled, and Pinocchio reads them as its
mimic model. With snapping off
the two models are the same file and agree to 1e-9; with the default
snapping mmgen's model differs by at most the recorded adjustments, and it
agrees to 1e-9 with Pinocchio reading mmgen's own URDF export.
"""

from __future__ import annotations

import sysconfig
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from pinref import PinRef
from test_pinocchio import assert_close

import mmgen

pin = pytest.importorskip("pinocchio", reason="Pinocchio (pip install pin, or '.[test]') is the reference here")

ROBOTS = Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix" / "share" / "example-robot-data" / "robots"

#: file, load options, the Pinocchio frame of the end effector.
ARMS = {
    "ur3": ("ur_description/urdf/ur3_robot.urdf", {"ee": "tool0"}, "tool0"),
    "ur5": ("ur_description/urdf/ur5_robot.urdf", {"ee": "tool0"}, "tool0"),
    "ur10": ("ur_description/urdf/ur10_robot.urdf", {"ee": "tool0"}, "tool0"),
    "panda": ("panda_description/urdf/panda.urdf", {"tip": "panda_hand", "mimic": "lock"}, "panda_hand"),
    "kinova": ("kinova_description/robots/kinova.urdf", {"ee": "j2s6s200_end_effector"}, "j2s6s200_end_effector"),
    "xarm7": ("xarm_description/urdf/xarm7.urdf", {}, "link_eef"),
    "z1": ("z1_description/urdf/z1.urdf", {"tip": "link06"}, "link06"),
    "tiago_arm": ("tiago_description/robots/tiago.urdf", {"tip": "arm_tool_link", "mimic": "lock"}, "arm_tool_link"),
    "pr2_arm": ("pr2_description/urdf/pr2.urdf", {"tip": "r_gripper_palm_link", "mimic": "lock"},
                "r_gripper_palm_link"),
    "baxter_arm": ("baxter_description/urdf/baxter.urdf", {"tip": "right_hand_link", "mimic": "lock"},
                   "right_hand_link"),
    "talos_arm": ("talos_data/robots/talos_left_arm.urdf", {"tip": "arm_left_7_link", "mimic": "lock"},
                  "arm_left_7_link"),
    "so100": ("so_arm_description/urdf/so100.urdf", {}, "jaw"),
    "so101": ("so_arm_description/urdf/so101.urdf", {}, "moving_jaw_so101_v1_link"),
}

pytestmark = pytest.mark.skipif(not ROBOTS.is_dir(), reason="example-robot-data (a test dependency) is not installed")


def _mimic_offsets(path: Path) -> dict:
    root = ET.parse(path).getroot()
    return {j.get("name"): float(j.find("mimic").get("offset", 0.0)) for j in root.findall("joint")
            if j.find("mimic") is not None}


def _pinocchio(robot, path: Path, frame: str):
    """Pinocchio's model of the file, with the joints mmgen locked locked at the same values."""
    full = pin.buildModelFromUrdf(str(path))
    keep = set(robot.joint_names)
    offsets = _mimic_offsets(path)
    q0 = pin.neutral(full)
    lock = []
    for jid in range(1, full.njoints):
        nm = full.names[jid]
        if nm in keep:
            continue
        lock.append(jid)
        jm = full.joints[jid]
        if nm in offsets and jm.nq == 1:
            q0[jm.idx_q] = offsets[nm]
    model = pin.buildReducedModel(full, lock, q0) if lock else full
    return PinRef(robot, model=model, frame=frame)


def _compare(dyn, ref, n, rng, tol_scale=1.0):
    from test_pinocchio import RTOL_SCALE
    tol = RTOL_SCALE * tol_scale

    def close(a, b, what):
        a, b = np.asarray(a), np.asarray(b)
        scale = max(np.max(np.abs(b)), 1.0)
        err = np.max(np.abs(a - b))
        assert err <= tol * scale, f"{what}: max error {err:.3e} at scale {scale:.3e}"

    for _ in range(10):
        q, qd = rng.uniform(-np.pi, np.pi, n), rng.uniform(-2, 2, n)
        qdd, tau = rng.uniform(-5, 5, n), rng.uniform(-20, 20, n)
        close(dyn.M(q), ref.M(q), "M")
        close(dyn.C(q, qd), ref.C(q, qd), "C (computeCoriolisMatrix)")
        close(dyn.Cqd(q, qd), ref.Cqd(q, qd), "C qd")
        close(dyn.g(q), ref.g(q), "g")
        close(dyn.rnea(q, qd, qdd), ref.rnea(q, qd, qdd), "rnea")
        close(dyn.fd(q, qd, tau), ref.fd(q, qd, tau), "fd")
        close(dyn.fk(q), ref.fk(q), "fk")
        close(dyn.jacobian(q), ref.jacobian(q), "jacobian")
        R, pos = dyn.frame_pose(q)
        Rr, pr = ref.frame_pose(q)
        close(R, Rr, "frame rotation")
        close(pos, pr, "frame position")
        close(dyn.frame_jacobian(q), ref.frame_jacobian(q), "6 x n frame Jacobian")


@pytest.mark.parametrize("name", sorted(ARMS))
def test_arm_as_shipped_agrees_with_pinocchio(name):
    rel, options, frame = ARMS[name]
    path = ROBOTS / rel
    robot = mmgen.load_robot(path, snap=None, **options)
    assert robot.spec.adjustments == ()
    ref = _pinocchio(robot, path, frame)
    _compare(robot.dynamics(backend="casadi"), ref, robot.n, np.random.default_rng(7))


#: Whole robots with mimic joints, coupled (the default): file, end effector (the Pinocchio frame too).
COUPLED = {
    "panda_gripper": ("panda_description/urdf/panda.urdf", "panda_hand"),
    "pr2": ("pr2_description/urdf/pr2.urdf", "r_gripper_palm_link"),
    "tiago_pro": ("tiago_pro_description/robots/tiago_pro.urdf", "arm_left_tool_link"),
}


@pytest.mark.parametrize("name", sorted(COUPLED))
def test_robot_with_mimic_joints_agrees_with_pinocchios_mimic_model(name):
    """Pinocchio reads the same file with ``mimic=True`` (its C from the model without mimic joints, reduced)."""
    rel, frame = COUPLED[name]
    path = ROBOTS / rel
    robot = mmgen.load_robot(path, snap=None, ee=frame)
    root = ET.parse(path).getroot()
    moving_mimics = {j.get("name") for j in root.findall("joint")
                     if j.find("mimic") is not None and j.get("type") != "fixed"}
    assert {m.joint.name for m in robot.spec.mimics} == moving_mimics and robot.spec.locked == ()
    ref = PinRef(robot, urdf_text=path.read_text(), frame=frame)
    assert ref.model.nv == robot.n
    _compare(robot.dynamics(backend="casadi"), ref, robot.n, np.random.default_rng(8))


@pytest.mark.parametrize("name", ["kinova", "xarm7", "so100", "so101", "ur5"])
def test_snapped_arm_agrees_with_its_export_and_stays_near_the_file(name, tmp_path):
    rel, options, frame = ARMS[name]
    path = ROBOTS / rel
    robot = mmgen.load_robot(path, **options)
    largest = max((d for _, d in robot.spec.adjustments), default=0.0)
    assert largest <= 1e-5
    dyn = robot.dynamics(backend="casadi")
    # Exactly the model mmgen wrote out ...
    _compare(dyn, PinRef(robot), robot.n, np.random.default_rng(8))
    # ... and near the file as shipped: every quantity within 5 times the largest snapped angle of its scale
    # (README; measured at most 2.8 times, xarm7's fk).
    loose = max(1.0, 5 * largest / 1e-9)
    _compare(dyn, _pinocchio(robot, path, frame), robot.n, np.random.default_rng(9), tol_scale=loose)


def test_requested_frames_match_pinocchio():
    """frames_pose and frames_jacobian of several requested frames, against Pinocchio's frames."""
    rel, options, _ = ARMS["ur5"]
    path = ROBOTS / rel
    names = ["base", "ee_link", "wrist_2_link", "tool0", "shoulder_link"]
    robot = mmgen.load_robot(path, snap=None, frames=names, **options)
    ref = _pinocchio(robot, path, "tool0")
    for backend in ("casadi", "c"):
        dyn = robot.dynamics(backend=backend)
        rng = np.random.default_rng(12)
        for _ in range(5):
            q = rng.uniform(-np.pi, np.pi, robot.n)
            poses, J6s = dyn.frames_pose(q), dyn.frames_jacobian(q)
            assert poses.shape == (3, 4 * len(names)) and J6s.shape == (6 * len(names), robot.n)
            pq = ref.config(q)
            pin.computeJointJacobians(ref.model, ref.data, pq)
            pin.framesForwardKinematics(ref.model, ref.data, pq)
            for k, nm in enumerate(names):
                fid = ref.model.getFrameId(nm)
                oMf = ref.data.oMf[fid]
                assert_close(poses[:, 4 * k:4 * k + 3], oMf.rotation, f"{nm} rotation")
                assert_close(poses[:, 4 * k + 3], oMf.translation, f"{nm} position")
                J = pin.getFrameJacobian(ref.model, ref.data, fid, pin.LOCAL_WORLD_ALIGNED)[:, ref.iv]
                assert_close(J6s[6 * k:6 * k + 6], J, f"{nm} Jacobian")
    with pytest.raises(mmgen.SpecError, match=r"frames\[0\]: 'nowhere' is neither a link nor a frame"):
        mmgen.load_robot(path, frames=["nowhere"], **options)
    with pytest.raises(AttributeError, match="frames are requested"):
        mmgen.load_robot(path, **options).dynamics(backend="casadi").frames_pose(np.zeros(6))
