"""Joints of several coordinates and floating bases, against Pinocchio, scipy and physics.

* The joint models' ``integrate`` and ``difference`` are Pinocchio's
  (``pin.integrate``/``pin.difference`` on one-joint models).
* Floating-base robots of ``example-robot-data`` loaded with
  ``root_joint="free-flyer"`` agree with ``pin.buildModelFromUrdf(path,
  pin.JointModelFreeFlyer())`` on the same file (snapping off): M, C,
  C qd, g, rnea, fd, the feet's poses, Jacobians, velocities and classical
  accelerations, the centre of mass, its Jacobian and the centroidal
  momentum matrix, at seeded random configurations (unit quaternions).
* Seeded random trees with planar, spherical, translation and free-flyer
  joints agree with the same trees built in Pinocchio joint by joint.
* The built-in robot's base written as one planar joint has the same
  dynamics as its paper model (x, y, psi as three joints), in the planar
  joint's local velocities.
* Physics that can fail: a free-floating robot in zero gravity under zero
  torque keeps its momentum and energy along an RK4 run, the error falling
  16-fold when the step halves (fourth order on the manifold), with unit
  quaternions; dropped under gravity its centre of mass falls as
  ``c0 + vc0 t + g t^2 / 2``; the plant rollout matches scipy's solve_ivp on
  the quaternion ODE.
* A joint type added from outside mmgen (a helical joint, registered in this
  file) works through every algorithm and agrees with Pinocchio's
  ``JointModelHelicalUnaligned``; the recursions name no joint type.
"""

from __future__ import annotations

import re
import sysconfig
from pathlib import Path

import numpy as np
import pytest

import mmgen
from mmgen.model.geometry import jacobian_in_frame
from mmgen.model.joints import JOINT_MODELS, JointModel, Revolute, joint_model, register_joint_model
from mmgen.model.toml_reader import spec_from_dict
from mmgen.robot import Robot

pin = pytest.importorskip("pinocchio", reason="Pinocchio (pip install pin, or '.[test]') is the reference here")

ROBOTS = Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix" / "share" / "example-robot-data" / "robots"
RTOL = 1e-9


def close(a, b, what, tol=RTOL):
    a, b = np.asarray(a, float), np.asarray(b, float)
    assert a.shape == b.shape, f"{what}: shape {a.shape} against {b.shape}"
    scale = max(float(np.max(np.abs(b))), 1.0)
    err = float(np.max(np.abs(a - b)))
    assert err <= tol * scale, f"{what}: max error {err:.3e} at scale {scale:.3e}"


# --------------------------------------------------------------------------
# joint models against Pinocchio's

PIN_JOINTS = {"free-flyer": pin.JointModelFreeFlyer, "spherical": pin.JointModelSpherical,
              "planar": pin.JointModelPlanar, "translation": pin.JointModelTranslation}


@pytest.mark.parametrize("name", sorted(PIN_JOINTS))
def test_joint_model_integrate_and_difference_are_pinocchios(name):
    jm = JOINT_MODELS[name]
    model = pin.Model()
    model.addJoint(0, PIN_JOINTS[name](), pin.SE3.Identity(), "j")
    assert (model.nq, model.nv) == (jm.nq, jm.nv)
    close(jm.neutral(), pin.neutral(model), "neutral")
    rng = np.random.default_rng(3)
    for k in range(40):
        q0, q1 = np.array(jm.random(rng)), np.array(jm.random(rng))
        # Small steps too: the Taylor branches of exp and log.
        v = rng.standard_normal(jm.nv) * (1e-7 if k % 4 == 0 else 2.0)
        close(jm.integrate(q0, v), pin.integrate(model, q0, v), f"integrate {k}")
        close(jm.difference(q0, q1), pin.difference(model, q0, q1), f"difference {k}")
        # Back to q1 (a quaternion up to its sign: the same rotation).
        close(jm.difference(q1, jm.integrate(q0, jm.difference(q0, q1))), np.zeros(jm.nv), f"round trip {k}")
        qq = np.array(jm.integrate(q0, v))
        if jm.nq > jm.nv:
            unit = qq[-4:] if name != "planar" else qq[2:]
            assert abs(np.linalg.norm(unit) - 1.0) < 1e-12


# --------------------------------------------------------------------------
# floating-base robots of example-robot-data

#: file and the frames compared (feet, hands, a tool).
FLOATING = {
    "solo12": ("solo_description/robots/solo12.urdf", ["FL_FOOT", "FR_FOOT", "HL_FOOT", "HR_FOOT"]),
    "anymal": ("anymal_b_simple_description/robots/anymal.urdf", ["LF_FOOT", "RF_FOOT", "LH_FOOT", "RH_FOOT"]),
    "go2": ("go2_description/urdf/go2.urdf", ["FL_foot", "FR_foot", "RL_foot", "RR_foot"]),
    "bolt": ("bolt_description/robots/bolt.urdf", ["FL_FOOT", "FR_FOOT"]),
    "hyq": ("hyq_description/robots/hyq_no_sensors.urdf", ["lf_foot", "rh_foot"]),
    "talos_reduced": ("talos_data/robots/talos_reduced.urdf", ["left_sole_link", "right_sole_link",
                                                               "gripper_left_base_link"]),
}

pytestmark_data = pytest.mark.skipif(not ROBOTS.is_dir(), reason="example-robot-data (a test dependency) is missing")


def _pin_q(robot, model, q):
    """Pinocchio's q from mmgen's: a continuous joint's angle becomes (cos, sin), the rest is the same."""
    out = pin.neutral(model)
    qo = robot.spec.q_offsets
    index = {j.name: k for k, j in enumerate(robot.spec.joints)}
    for jid in range(1, model.njoints):
        jm = model.joints[jid]
        k = index[model.names[jid]]
        mine = q[qo[k]:qo[k + 1]]
        out[jm.idx_q:jm.idx_q + jm.nq] = [np.cos(mine[0]), np.sin(mine[0])] if jm.nq == 2 and len(mine) == 1 \
            else mine
    return out


def _compare_floating(robot, model, frames, rng, states=4):
    dyn = robot.dynamics(backend="casadi")
    data = model.createData()
    assert [model.names[j] for j in range(1, model.njoints)] == robot.joint_names, "joint order"
    assert (model.nv, model.idx_vs[1], model.joints[1].nq) == (robot.nv, 0, 7)
    fids = [model.getFrameId(f) for f in frames]
    for _ in range(states):
        q = robot.random_configuration(rng)
        v, a, tau = rng.standard_normal(robot.nv), rng.standard_normal(robot.nv), 10 * rng.standard_normal(robot.nv)
        qp = _pin_q(robot, model, q)
        M = pin.crba(model, data, qp)
        close(dyn.M(q), np.triu(M) + np.triu(M, 1).T, "M")
        close(dyn.C(q, v), pin.computeCoriolisMatrix(model, data, qp, v), "C (computeCoriolisMatrix)")
        close(dyn.Cqd(q, v), pin.nonLinearEffects(model, data, qp, v) - pin.computeGeneralizedGravity(model, data, qp),
              "C qd")
        close(dyn.g(q), pin.computeGeneralizedGravity(model, data, qp), "g")
        close(dyn.rnea(q, v, a), pin.rnea(model, data, qp, v, a), "rnea")
        close(dyn.fd(q, v, tau), pin.aba(model, data, qp, v, tau), "fd")
        pin.forwardKinematics(model, data, qp, v, a)
        pin.computeJointJacobians(model, data, qp)
        pin.updateFramePlacements(model, data)
        poses = dyn.frames_pose(q)
        J6s, v6s, a6s = dyn.frames_jacobian(q), dyn.frames_velocity(q, v), dyn.frames_acceleration(q, v, a)
        for k, (f, fid) in enumerate(zip(frames, fids)):
            close(poses[:, 4 * k:4 * k + 3], data.oMf[fid].rotation, f"{f} rotation")
            close(poses[:, 4 * k + 3], data.oMf[fid].translation, f"{f} position")
            close(J6s[6 * k:6 * k + 6], pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED), f"{f} J")
            for rf in ("LOCAL", "WORLD"):
                close(jacobian_in_frame(J6s[6 * k:6 * k + 6], poses[:, 4 * k:4 * k + 3], poses[:, 4 * k + 3], rf),
                      pin.getFrameJacobian(model, data, fid, getattr(pin, rf)), f"{f} J {rf}")
            close(v6s[6 * k:6 * k + 6], pin.getFrameVelocity(model, data, fid, pin.LOCAL_WORLD_ALIGNED).vector,
                  f"{f} velocity")
            acc = pin.getFrameClassicalAcceleration(model, data, fid, pin.LOCAL_WORLD_ALIGNED)
            close(a6s[6 * k:6 * k + 6], np.r_[acc.linear, acc.angular], f"{f} classical acceleration")
        close(dyn.com(q), pin.centerOfMass(model, data, qp), "centre of mass")
        close(dyn.com_jacobian(q), pin.jacobianCenterOfMass(model, data, qp), "centre-of-mass Jacobian")
        close(dyn.centroidal(q), pin.ccrba(model, data, qp, v), "centroidal momentum matrix (ccrba)")
        q1 = robot.random_configuration(rng)
        close(robot.integrate(q, v), pin.integrate(model, qp, v)[:7].tolist() + list(robot.integrate(q, v)[7:]),
              "integrate (free-flyer part)")
        close(robot.difference(q, q1)[:6], pin.difference(model, qp, _pin_q(robot, model, q1))[:6],
              "difference (free-flyer part)")


@pytestmark_data
@pytest.mark.parametrize("name", sorted(FLOATING))
def test_floating_base_robot_agrees_with_pinocchio_free_flyer(name):
    rel, frames = FLOATING[name]
    path = ROBOTS / rel
    robot = mmgen.load_robot(path, snap=None, root_joint="free-flyer", frames=frames)
    assert robot.spec.joints[0].type == "free-flyer" and robot.spec.adjustments == ()
    model = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
    assert robot.nq == model.nq - sum(1 for j in model.joints[1:] if j.nq == 2)  # continuous joints: one angle
    _compare_floating(robot, model, frames, np.random.default_rng(11))


@pytestmark_data
def test_planar_root_joint_agrees_with_pinocchio():
    path = ROBOTS / "solo_description/robots/solo12.urdf"
    robot = mmgen.load_robot(path, snap=None, root_joint="planar")
    model = pin.buildModelFromUrdf(str(path), pin.JointModelPlanar())
    dyn, data = robot.dynamics(backend="casadi"), model.createData()
    rng = np.random.default_rng(5)
    for _ in range(3):
        q, v, tau = robot.random_configuration(rng), rng.standard_normal(robot.nv), rng.standard_normal(robot.nv)
        M = pin.crba(model, data, q)
        close(dyn.M(q), np.triu(M) + np.triu(M, 1).T, "M")
        close(dyn.fd(q, v, tau), pin.aba(model, data, q, v, tau), "fd")
        close(dyn.C(q, v), pin.computeCoriolisMatrix(model, data, q, v), "C")


# --------------------------------------------------------------------------
# random trees of every joint type, built in Pinocchio joint by joint

def _rotation(rng):
    Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    return Q * np.sign(np.linalg.det(Q))


def _random_tree(rng, types):
    """A TOML-like dict of a random tree with the given joint types, and the same tree as a Pinocchio model."""
    from mmgen.model.geometry import matrix_to_rpy, rpy_to_matrix
    model = pin.Model()
    joints, jids, names, parents = [], [], [], []
    for k, jt in enumerate(types):
        # Depth-first numbering (every subtree's velocities contiguous, which Pinocchio's algorithms
        # assume): the parent is the previous joint, one of its ancestors, or the world.
        line = [k - 1] if k else []
        while line and line[-1] >= 0:
            line.append(parents[line[-1]])
        parent = int(rng.choice(line)) if line else -1
        parents.append(parent)
        R = _rotation(rng)
        rpy = [float(x) for x in matrix_to_rpy(R)]
        R = rpy_to_matrix(rpy)
        xyz = rng.uniform(-0.3, 0.3, 3)
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        m = float(rng.uniform(0.5, 3.0))
        com = rng.uniform(-0.1, 0.1, 3)
        a, b = rng.uniform(0.02, 0.1, 2)
        Q = _rotation(rng)
        Ic = Q @ np.diag([a, b, rng.uniform(abs(a - b), a + b)]) @ Q.T  # principal moments of a real body
        Ic = (Ic + Ic.T) / 2
        link = {"name": f"l{k}", "mass": m, "com": com.tolist(),
                "inertia": {"ixx": Ic[0, 0], "iyy": Ic[1, 1], "izz": Ic[2, 2], "ixy": Ic[0, 1], "ixz": Ic[0, 2],
                            "iyz": Ic[1, 2]}}
        j = {"name": f"j{k}", "type": jt, "xyz": xyz.tolist(), "rpy": rpy, "link": link}
        if jt in ("revolute", "prismatic"):
            j["axis"] = axis.tolist()
        if parent >= 0:
            j["parent"] = f"l{parent}"
        elif k:
            j["parent"] = "world"
        joints.append(j)
        pj = {"revolute": lambda ax=axis: pin.JointModelRevoluteUnaligned(ax),
              "prismatic": lambda ax=axis: pin.JointModelPrismaticUnaligned(ax),
              "planar": pin.JointModelPlanar, "spherical": pin.JointModelSpherical,
              "translation": pin.JointModelTranslation, "free-flyer": pin.JointModelFreeFlyer}[jt]()
        jid = model.addJoint(jids[parent] if parent >= 0 else 0, pj, pin.SE3(R, xyz), f"j{k}")
        model.appendBodyToJoint(jid, pin.Inertia(m, com, Ic), pin.SE3.Identity())
        jids.append(jid)
        names.append(f"l{k}")
    model.gravity.linear = np.array([0.3, -0.2, -9.81])
    return {"name": "tree", "gravity": [0.3, -0.2, -9.81], "joints": joints,
            "end_effector": {"link": f"l{len(types) - 1}"}}, model


@pytest.mark.parametrize("seed, types", [
    (0, ["free-flyer", "revolute", "spherical", "prismatic", "revolute", "planar"]),
    (1, ["planar", "spherical", "revolute", "translation", "spherical"]),
    (2, ["spherical", "revolute", "revolute", "spherical", "prismatic", "translation", "revolute"]),
])
def test_random_tree_of_every_joint_type_agrees_with_pinocchio(seed, types):
    rng = np.random.default_rng(seed)
    d, model = _random_tree(rng, types)
    robot = Robot(spec_from_dict(d, "tree.toml"))
    assert (robot.nq, robot.nv) == (model.nq, model.nv)
    dyn, data = robot.dynamics(backend="casadi"), model.createData()
    for _ in range(4):
        q = robot.random_configuration(rng)
        v, a, tau = rng.standard_normal(robot.nv), rng.standard_normal(robot.nv), rng.standard_normal(robot.nv)
        M = pin.crba(model, data, q)
        close(dyn.M(q), np.triu(M) + np.triu(M, 1).T, "M")
        close(dyn.rnea(q, v, a), pin.rnea(model, data, q, v, a), "rnea")
        close(dyn.fd(q, v, tau), pin.aba(model, data, q, v, tau), "fd")
        close(dyn.C(q, v), pin.computeCoriolisMatrix(model, data, q, v), "C")
        close(dyn.g(q), pin.computeGeneralizedGravity(model, data, q), "g")
        pin.computeJointJacobians(model, data, q)
        jid = model.njoints - 1
        close(dyn.frame_jacobian(q), pin.getJointJacobian(model, data, jid, pin.LOCAL_WORLD_ALIGNED), "J6")
        close(robot.integrate(q, v), pin.integrate(model, q, v), "integrate")
        q1 = robot.random_configuration(rng)
        close(robot.difference(q, q1), pin.difference(model, q, q1), "difference")
        # The energy's kinetic part is 1/2 v^T M v.
        T, _ = dyn.energy(q, v)
        assert T == pytest.approx(0.5 * v @ dyn.M(q) @ v, rel=1e-10)


# --------------------------------------------------------------------------
# the built-in robot's base as one planar joint

def test_builtin_base_as_one_planar_joint_has_the_paper_models_dynamics():
    import tomllib

    src = Path(mmgen.__file__).parent / "model" / "robots" / "mobile_manipulator.toml"
    d = tomllib.loads(src.read_text())
    x, y, psi, *arm = d["joints"]
    assert (x["name"], y["name"], psi["name"]) == ("x", "y", "psi") and not any(psi.get(k) for k in ("xyz", "rpy"))
    planar = {"name": "base", "type": "planar", "link": psi["link"]}
    d2 = dict(d, name="planar_base", joints=[planar, *arm])
    paper = mmgen.load_robot("mobile_manipulator")
    flat = Robot(spec_from_dict(d2, "planar_base.toml"))
    assert (flat.nq, flat.nv, flat.n) == (paper.nq + 1, paper.nv, paper.n - 2)
    D3, D1 = paper.dynamics(backend="casadi"), flat.dynamics(backend="casadi")
    rng = np.random.default_rng(4)
    for _ in range(5):
        q3 = rng.uniform(-1, 1, paper.n)
        v1 = rng.standard_normal(flat.nv)
        a1 = rng.standard_normal(flat.nv)
        c, s = np.cos(q3[2]), np.sin(q3[2])
        q1 = np.r_[q3[0], q3[1], c, s, q3[3:]]
        # The planar joint's linear velocity is in its own (rotated) frame: qd3 = T v1.
        T = np.eye(paper.nv)
        T[:2, :2] = [[c, -s], [s, c]]
        Tdot_v = np.zeros(paper.nv)
        Tdot_v[:2] = v1[2] * np.array([[-s, -c], [c, -s]]) @ v1[:2]
        qd3, qdd3 = T @ v1, T @ a1 + Tdot_v
        close(D1.M(q1), T.T @ D3.M(q3) @ T, "M")
        close(D1.g(q1), T.T @ D3.g(q3), "g")
        close(D1.rnea(q1, v1, a1), T.T @ D3.rnea(q3, qd3, qdd3), "rnea")
        close(D1.fk(q1), D3.fk(q3), "fk")
        close(D1.energy(q1, v1)[0], D3.energy(q3, qd3)[0], "kinetic energy")


# --------------------------------------------------------------------------
# physics

def _floating_robot(gravity):
    path = ROBOTS / "solo_description/robots/solo12.urdf"
    robot = mmgen.load_robot(path, snap=None, root_joint="free-flyer")
    p = robot.params
    for k, g in zip("xyz", gravity):
        p[robot.layout.index(f"gravity.{k}")] = g
    return robot, p


@pytestmark_data
def test_free_floating_robot_keeps_momentum_and_energy_to_fourth_order():
    robot, p = _floating_robot((0.0, 0.0, 0.0))
    dyn = robot.dynamics(backend="casadi")
    rng = np.random.default_rng(2)
    q0, v0 = robot.random_configuration(rng), rng.standard_normal(robot.nv)

    def invariants(q, v):
        # Linear momentum, angular momentum about the world origin (h_G + c x P), kinetic energy.
        h = dyn.centroidal(q, p) @ v
        c = dyn.com(q, p)
        return np.r_[h[:3], h[3:] + np.cross(c, h[:3])], 0.5 * v @ dyn.M(q, p) @ v

    h0, E0 = invariants(q0, v0)
    drift = []
    for dt in (0.02, 0.01):
        run = robot.plant(dt=dt, backend="casadi").run(q0, v0, np.zeros((int(round(0.5 / dt)), robot.nv)), p)
        quat = run.q[:, 3:7]
        assert np.max(np.abs(np.linalg.norm(quat, axis=1) - 1.0)) < 1e-13
        h1, E1 = invariants(run.q[-1], run.v[-1])
        drift.append((np.max(np.abs(h1 - h0)) / np.max(np.abs(h0)), abs(E1 - E0) / E0))
        assert drift[-1][0] < 1e-3 and drift[-1][1] < 1e-3
    # Fourth order: halving the step divides the drift by about 16 (at least 10 here).
    for k in range(2):
        assert drift[0][k] > 10 * drift[1][k], drift


@pytestmark_data
def test_dropped_free_flyer_robot_falls_with_g():
    g = np.array([0.0, 0.0, -9.81])
    robot, p = _floating_robot(g)
    dyn = robot.dynamics(backend="casadi")
    rng = np.random.default_rng(6)
    q0, v0 = robot.random_configuration(rng), 0.5 * rng.standard_normal(robot.nv)
    dt, N = 0.002, 150
    run = robot.plant(dt=dt, backend="casadi", friction=False).run(q0, v0, np.zeros((N, robot.nv)), p)
    c0, vc0 = dyn.com(q0, p), dyn.com_jacobian(q0, p) @ v0
    for k in (50, 100, 150):
        t = k * dt
        close(dyn.com(run.q[k], p), c0 + vc0 * t + 0.5 * g * t * t, f"centre of mass at {t} s", tol=1e-9)


@pytestmark_data
def test_plant_rollout_matches_solve_ivp_on_the_quaternion_ode():
    from scipy.integrate import solve_ivp

    from mmgen.model.joints import quat_to_matrix
    robot, p = _floating_robot((0.0, 0.0, -9.81))
    dyn = robot.dynamics(backend="casadi")
    rng = np.random.default_rng(8)
    q0, v0 = robot.random_configuration(rng), 0.5 * rng.standard_normal(robot.nv)
    tau = 0.05 * rng.standard_normal(robot.nv)
    tau[:6] = 0.0  # the base is unactuated
    T = 0.2

    def rhs(_t, x):
        q, v = x[:robot.nq], x[robot.nq:]
        R = np.array(quat_to_matrix(*q[3:7]))
        w = v[3:6]
        qx, qy, qz, qw = q[3:7]
        # dq/dt = q (x) (w/2, 0), dp/dt = R v_lin, the joints' angles at their rates.
        dquat = 0.5 * np.array([qw * w[0] + qy * w[2] - qz * w[1], qw * w[1] + qz * w[0] - qx * w[2],
                                qw * w[2] + qx * w[1] - qy * w[0], -qx * w[0] - qy * w[1] - qz * w[2]])
        return np.r_[R @ v[:3], dquat, v[6:], dyn.fd(q, v, tau - dyn.friction(v, p), p)]

    ref = solve_ivp(rhs, (0, T), np.r_[q0, v0], rtol=1e-12, atol=1e-13, method="DOP853")
    qf, vf = ref.y[:robot.nq, -1].copy(), ref.y[robot.nq:, -1]
    qf[3:7] /= np.linalg.norm(qf[3:7])
    errors = []
    for dt in (0.001, 0.0005):
        run = robot.plant(dt=dt, backend="c").run(q0, v0, np.tile(tau, (int(round(T / dt)), 1)), p)
        errors.append(np.max(np.abs(robot.difference(qf, run.q[-1]))))
    # The legs reach about 75 rad/s: measured 4.4e-7 and 2.7e-8, fourth order (16-fold per halving).
    assert errors[1] < 1e-7 and errors[0] > 12 * errors[1], errors
    close(run.v[-1], vf, "final velocity", tol=1e-6)
    # The casadi backend computes the same step.
    again = robot.plant(dt=dt, backend="casadi").run(q0, v0, np.tile(tau, (int(round(T / dt)), 1)), p)
    close(again.q, run.q, "casadi and c backends", tol=1e-12)


# --------------------------------------------------------------------------
# the seam: a joint type from outside mmgen

class Helical(Revolute):
    """Rotation about ``axis`` by q and translation along it by ``pitch * q`` (Pinocchio's helical joint)."""

    name, pitch = "test-helical", 0.3

    def placement(self, prog, R0, p0, axis, q):
        E, _ = super().placement(prog, R0, p0, axis, q)
        d = [sum(R0[r][a] * axis[a] for a in range(3)) for r in range(3)]
        return E, prog.vec([p0[a] + d[a] * self.pitch * q[0] for a in range(3)])

    def subspace(self, axis):
        return [(axis, [self.pitch * a for a in axis], True)]


@pytest.fixture
def helical():
    model = register_joint_model(Helical())
    yield model
    del JOINT_MODELS[model.name]


def test_a_joint_type_from_outside_mmgen_agrees_with_pinocchios_helical_joint(helical):
    rng = np.random.default_rng(9)
    d, _ = _random_tree(rng, ["revolute", "revolute", "revolute", "prismatic"])
    d["joints"][1]["type"] = helical.name
    robot = Robot(spec_from_dict(d, "helix.toml"))
    assert isinstance(joint_model(robot.spec.joints[1].type), JointModel)
    model = pin.Model()
    jids = []
    from mmgen.model.geometry import rpy_to_matrix
    for k, j in enumerate(d["joints"]):
        ax = np.array(j["axis"])
        pj = (pin.JointModelHelicalUnaligned(ax, Helical.pitch) if j["type"] == helical.name else
              pin.JointModelRevoluteUnaligned(ax) if j["type"] == "revolute" else pin.JointModelPrismaticUnaligned(ax))
        parent = j.get("parent")
        pid = 0 if parent in (None, "world") and k == 0 or parent == "world" else \
            jids[int(parent[1:])] if parent else jids[-1]
        jid = model.addJoint(pid, pj, pin.SE3(rpy_to_matrix(j["rpy"]), np.array(j["xyz"])), j["name"])
        lk = j["link"]
        I = lk["inertia"]
        Ic = np.array([[I["ixx"], I["ixy"], I["ixz"]], [I["ixy"], I["iyy"], I["iyz"]], [I["ixz"], I["iyz"], I["izz"]]])
        model.appendBodyToJoint(jid, pin.Inertia(lk["mass"], np.array(lk["com"]), Ic), pin.SE3.Identity())
        jids.append(jid)
    model.gravity.linear = np.array(d["gravity"])
    dyn, data = robot.dynamics(backend="casadi"), model.createData()
    for _ in range(4):
        q, v, a = rng.uniform(-2, 2, 4), rng.standard_normal(4), rng.standard_normal(4)
        M = pin.crba(model, data, q)
        close(dyn.M(q), np.triu(M) + np.triu(M, 1).T, "M")
        close(dyn.rnea(q, v, a), pin.rnea(model, data, q, v, a), "rnea")
        close(dyn.fd(q, v, a), pin.aba(model, data, q, v, a), "fd")
        close(dyn.C(q, v), pin.computeCoriolisMatrix(model, data, q, v), "C")


def test_the_recursions_name_no_joint_type():
    src = (Path(mmgen.__file__).parent / "symbolic" / "recursive.py").read_text()
    code = re.sub(r'"""(.|\n)*?"""', "", src)  # docstrings may explain the types; code may not branch on them
    for name in JOINT_MODELS:
        assert f'"{name}"' not in code and f"'{name}'" not in code, f"recursive.py branches on {name!r}"
    # A joint's type only selects its model (joint_model(j.type)); nothing compares it.
    assert not re.search(r"\.type\s*(==|!=|\bin\b|\bnot in\b)", code)


@pytestmark_data
def test_plant_under_a_controller_callback_is_the_plant_under_its_torques():
    robot, p = _floating_robot((0.0, 0.0, -9.81))
    q0 = robot.neutral()
    q0[2] = 0.3
    v0 = np.zeros(robot.nv)
    plant = robot.plant(dt=0.002, backend="casadi")

    def pd(t, q, v):
        # Joint-space PD on the 12 leg joints towards the neutral pose; the base is unactuated.
        tau = np.zeros(robot.nv)
        tau[6:] = -2.0 * q[7:] - 0.1 * v[6:] + 0.05 * np.sin(10 * t)
        return tau

    run = plant.run(q0, v0, pd, p, steps=50)
    assert run.q.shape == (51, robot.nq) and run.tau.shape == (50, robot.nv)
    again = plant.run(q0, v0, run.tau, p)
    close(again.q, run.q, "callback and array runs", tol=1e-12)
    close(again.v, run.v, "callback and array runs (v)", tol=1e-12)
    with pytest.raises(ValueError, match="steps"):
        plant.run(q0, v0, pd, p)
    with pytest.raises(ValueError, match=r"tau must have shape \(N, 18\)"):
        plant.run(q0, v0, np.zeros((5, 12)), p)
    with pytest.raises(ValueError, match=r"q0 must have shape \(19,\)"):
        plant.run(q0[:18], v0, run.tau, p)
    from mmgen.errors import SimulationDiverged
    with pytest.raises(SimulationDiverged, match="not finite from step 1"):
        plant.run(q0, v0, np.full((3, robot.nv), np.inf), p)


# --------------------------------------------------------------------------
# the generated controllers on joints of several coordinates

#: A tree with a free-flyer root and planar, spherical and one-coordinate joints.
CONTROLLED_TREE = (0, ["free-flyer", "revolute", "spherical", "prismatic", "revolute", "planar"])


def test_controllers_are_the_papers_laws_with_pinocchios_difference():
    """tau of CTC, NTSMC (eqs. 7, 12) and PID at random states, from Pinocchio's M, nle, g and difference."""
    from mmgen.controllers import CTCGains, NTSMCGains, PIDGains
    seed, types = CONTROLLED_TREE
    rng = np.random.default_rng(seed)
    d, model = _random_tree(rng, types)
    robot = Robot(spec_from_dict(d, "tree.toml"))
    nv, data = robot.nv, model.createData()
    reg = robot.registry("inputs", controllers=True)
    assert reg["ctc"].inputs[2].shape == (robot.nq, 1) and reg["ctc"].inputs[3].shape == (nv, 1)
    fs = {k: reg[k].function for k in ("ctc", "ntsmc", "pid")}

    def f(name, *args):
        out = fs[name].call([np.asarray(a, float) for a in args])
        return [np.asarray(o).ravel() for o in out]

    p = robot.params
    k1, k2 = rng.uniform(2, 10, nv), rng.uniform(5, 50, nv)
    beta, zeta, phi = rng.uniform(2, 8, nv), rng.uniform(1, 20, nv), rng.uniform(0.01, 0.5, nv)
    kp, ki, kd = rng.uniform(2, 8, nv), rng.uniform(0, 2, nv), rng.uniform(0.5, 2, nv)
    gains = {"ctc": CTCGains(k1=tuple(k1), k2=tuple(k2)).to_vector(nv),
             "ntsmc": NTSMCGains(p=5, q=3, beta=tuple(beta), zeta=tuple(zeta), phi=tuple(phi)).to_vector(nv),
             "pid": PIDGains(kp=tuple(kp), ki=tuple(ki), kd=tuple(kd), form="scaled").to_vector(nv)}
    for _ in range(4):
        q, q_d = robot.random_configuration(rng), robot.random_configuration(rng)
        v, v_d, a_d, z = (rng.standard_normal(nv) for _ in range(4))
        M = pin.crba(model, data, q)
        M = np.triu(M) + np.triu(M, 1).T
        nle, grav = pin.nle(model, data, q, v), pin.computeGeneralizedGravity(model, data, q)
        e, ed = pin.difference(model, q, q_d), v_d - v
        close(f("ctc", q, v, q_d, v_d, a_d, p, gains["ctc"])[0], M @ (a_d + k1 * ed + k2 * e) + nle, "ctc")
        sig = lambda x, r: np.sign(x) * np.abs(x) ** r  # noqa: E731
        s = e + sig(ed, 5 / 3) / beta
        law = a_d + beta * 3 / 5 * sig(ed, 2 - 5 / 3) + zeta * np.clip(s / phi, -1, 1)
        tau, s_got = f("ntsmc", q, v, q_d, v_d, a_d, p, gains["ntsmc"])
        close(s_got, s, "ntsmc s")
        close(tau, M @ law + nle, "ntsmc tau")
        close(f("pid", q, v, q_d, v_d, z, p, gains["pid"])[0], np.diag(M) * (kp * e + ki * z + kd * ed) + grav, "pid")


@pytest.mark.parametrize("controller", ["ctc", "ntsmc"])
def test_generated_controller_tracks_a_reference_on_the_manifold(controller):
    """Exact model: from an offset the error q_d (-) q decays on a reference moving on the group.

    q_d(t) = q_a (+) t w has the constant velocity w (Pinocchio's integrate: q exp(t w)), so
    qd_d = w and qdd_d = 0 exactly; with the error's sign or frame wrong the loop would not settle.
    What remains is the zero-order hold's (CTC: 1.4e-4 rad from 0.61, the torque held over 1 ms
    while the base turns) and NTSMC's boundary layer (|s| <= phi keeps |e| near phi / 30 here).
    """
    from mmgen.controllers import CTCGains, NTSMCGains
    seed, types = CONTROLLED_TREE
    rng = np.random.default_rng(seed)
    d, _ = _random_tree(rng, types)
    robot = Robot(spec_from_dict(d, "tree.toml"))
    nv, dt, N = robot.nv, 1e-3, 3000
    qa, w = robot.random_configuration(rng), 0.3 * rng.standard_normal(nv)
    Qd = np.array([robot.integrate(qa, k * dt * w) for k in range(N)])
    ref = (Qd, np.tile(w, (N, 1)), np.zeros((N, nv)))
    q0 = robot.integrate(qa, 0.2 * rng.standard_normal(nv))
    gains = (CTCGains(k1=10.0, k2=25.0) if controller == "ctc"
             else NTSMCGains(beta=4.0, zeta=5.0, phi=0.05)).to_vector(nv)
    run = robot.plant(dt=dt, backend="casadi", friction=False).track(controller, q0, w.copy(), ref, gains=gains)
    assert run.q.shape == (N + 1, robot.nq) and run.e.shape == (N, nv) and run.tau.shape == (N, nv)
    close(run.e[0], robot.difference(q0, Qd[0]), "error at t = 0", tol=1e-12)
    e_end = np.abs(robot.difference(run.q[-1], robot.integrate(qa, N * dt * w))).max()
    bound = 1e-3 * np.abs(run.e[0]).max() if controller == "ctc" else 0.05 / 10
    assert e_end < bound, f"error {np.abs(run.e[0]).max():.3g} -> {e_end:.3g}"
    qo = robot.spec.q_offsets
    for u in (run.q[-1, 3:7], run.q[-1, qo[2]:qo[3]]):   # the free-flyer's and the spherical joint's quaternion
        assert abs(np.linalg.norm(u) - 1) < 1e-12


def test_floating_closed_loop_refusals_name_the_rule():
    seed, types = CONTROLLED_TREE
    rng = np.random.default_rng(seed)
    d, _ = _random_tree(rng, types)
    robot = Robot(spec_from_dict(d, "tree.toml"))
    with pytest.raises(ValueError, match=r"j0, j2, j5 has several.*plant\(dt=\.\.\.\)\.track"):
        robot.simulator(dt=1e-3, substeps=1, steps=10)
    plant = robot.plant(dt=1e-3, backend="casadi")
    q0, v0, N = robot.neutral(), np.zeros(robot.nv), 3
    ref = (np.tile(q0, (N, 1)), np.zeros((N, robot.nv)), np.zeros((N, robot.nv)))
    with pytest.raises(ValueError, match="unknown controller 'nope'"):
        plant.track("nope", q0, v0, ref)
    with pytest.raises(ValueError, match=r"reference qd_d must have shape \(N, 15\)"):
        plant.track("ctc", q0, v0, (ref[0], ref[1][:, :3], ref[2]))
    with pytest.raises(ValueError, match=r"ctc gains must have shape \(30,\)"):
        plant.track("ctc", q0, v0, ref, gains=np.ones(3))
