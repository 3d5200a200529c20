"""MuJoCo as an independent reference: the MJCF export, the plant's rollouts and its batches.

MuJoCo (PyPI ``mujoco``) computes the mass matrix and bias forces of the exported model with its own
algorithms, and integrates it with its own RK4: nothing here compares mmgen with itself, except the
batched rollouts against single rollouts: the SIMD lanes are different C (the lane rewrite), the scalar
batch and the threads check the runs' offsets and the split of the batch.
"""

from __future__ import annotations

import dataclasses
import logging

import numpy as np
import pytest

import mmgen
from mmgen.bench.chains import random_chain
from mmgen.errors import SimulationDiverged
from mmgen.model.geometry import rpy_to_matrix
from mmgen.model.spec import Inertia, Joint, Link, Payload, RobotSpec

mujoco = pytest.importorskip("mujoco", reason="MuJoCo (PyPI mujoco, a test dependency) is not installed")

from mmgen.bench.mujoco_anchor import agreement, comparison_robot, initial_state, mujoco_rollout, open_loop_torques  # noqa: E402


def _folded_chain() -> mmgen.Robot:
    """A seeded random chain whose second and third links are massless: MJCF folds them into the fourth."""
    spec = random_chain(6, seed=3)
    joints = list(spec.joints)
    for k in (1, 2):
        joints[k] = dataclasses.replace(joints[k], link=Link(joints[k].link.name, 0.0))
    return mmgen.Robot(dataclasses.replace(spec, joints=tuple(joints)))


def _with_payload() -> mmgen.Robot:
    spec = mmgen.load_robot("mobile_manipulator").spec
    return mmgen.Robot(dataclasses.replace(spec, payload=dataclasses.replace(spec.payload, mass=3.0)))


def _tilted_payload() -> mmgen.Robot:
    """A seeded chain whose end-effector frame is offset and turned, holding a 2 kg payload off its origin."""
    spec = random_chain(6, seed=4)
    ee = dataclasses.replace(spec.end_effector, xyz=(0.05, 0.02, 0.1), rpy=(0.3, -0.2, 0.5))
    return mmgen.Robot(dataclasses.replace(spec, end_effector=ee, payload=Payload(2.0, (0.03, -0.02, 0.05))))


def _flat_plate() -> mmgen.Robot:
    """A chain whose third link is a flat plate (principal moments A + B = C), turned so that round-off breaks it."""
    spec = random_chain(5, seed=6)
    R = rpy_to_matrix((-0.6, 0.25, 1.7))  # numpy gave C - A - B = 3.5e-18 > 0 here (LAPACK may differ)
    plate = Inertia.from_matrix(R @ np.diag([0.01, 0.02, 0.03]) @ R.T)
    joints = list(spec.joints)
    joints[2] = dataclasses.replace(joints[2], link=dataclasses.replace(joints[2].link, inertia=plate))
    return mmgen.Robot(dataclasses.replace(spec, joints=tuple(joints)))


ROBOTS = {"builtin with a 3 kg payload": _with_payload, "chain with two folded massless links": _folded_chain,
          "branched tree": lambda: mmgen.Robot(random_chain(9, seed=5, tree=True)),
          "payload on a turned end-effector frame": _tilted_payload, "flat plate link": _flat_plate}


@pytest.mark.parametrize("which", list(ROBOTS))
def test_mujoco_computes_the_same_mass_matrix_and_bias_forces(which):
    robot = ROBOTS[which]()
    model = mujoco.MjModel.from_xml_string(robot.to_mjcf())
    data = mujoco.MjData(model)
    assert model.nv == robot.nv
    # MuJoCo orders coordinates depth-first through the document: map them by joint name.
    idx = np.array([model.joint(j.name).qposadr[0] for j in robot.spec.joints])
    dyn = robot.dynamics(backend="casadi")
    rng = np.random.default_rng(7)
    for _ in range(5):
        q, v = rng.uniform(-1.5, 1.5, robot.nq), rng.uniform(-2, 2, robot.nv)
        data.qpos[idx], data.qvel[idx] = q, v
        mujoco.mj_forward(model, data)
        M = np.zeros((model.nv, model.nv))
        mujoco.mj_fullM(model, data, M)
        M_mine = np.asarray(dyn.M(q))
        bias = np.asarray(dyn.Cqd(q, v)).ravel() + np.asarray(dyn.g(q)).ravel()
        assert np.abs(M[np.ix_(idx, idx)] - M_mine).max() <= 1e-12 * np.abs(M_mine).max()
        assert np.abs(data.qfrc_bias[idx] - bias).max() <= 1e-12 * max(1.0, np.abs(bias).max())


def test_folded_massless_links_become_joints_of_one_body():
    robot = _folded_chain()
    model = mujoco.MjModel.from_xml_string(robot.to_mjcf())
    names = [j.name for j in robot.spec.joints]
    body = model.jnt_bodyid[model.joint(names[3]).id]
    assert [model.jnt_bodyid[model.joint(n).id] for n in names[1:4]] == [body] * 3
    assert model.nbody == 1 + 6 - 2


def test_trajectories_agree_far_below_the_integrators_error():
    """20 s at 1 kHz under the seeded open-loop torques; the step halved on both sides."""
    a = agreement(comparison_robot(), seconds=20.0, dt=1e-3)
    assert a["integrator"] > 1e-12  # halving the step does move the trajectory: the comparison has resolution
    for s in ("1", "2"):
        assert a["diff"][s] <= 1e-9
        assert a["diff"][s] <= 1e-2 * a["integrator"]


def test_damping_is_mujocos_and_coulomb_friction_is_refused_with_a_warning(caplog):
    robot = mmgen.load_robot("mobile_manipulator")
    with caplog.at_level(logging.WARNING, logger="mmgen.model.mjcf"):
        model = mujoco.MjModel.from_xml_string(robot.to_mjcf(dt=2e-3))
    assert "Coulomb" in caplog.text and "theta4" in caplog.text and "mobile_manipulator" in caplog.text
    assert model.opt.timestep == 2e-3 and model.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4
    assert list(model.dof_damping) == [j.friction.viscous for j in robot.spec.joints]
    assert not model.dof_frictionloss.any() and not model.dof_armature.any()
    caplog.clear()
    with caplog.at_level(logging.WARNING, logger="mmgen.model.mjcf"):
        comparison_robot().to_mjcf()
    assert not caplog.text


def test_joints_mjcf_cannot_carry_are_refused_by_name():
    with pytest.raises(ValueError, match=r"mimic joint"):
        mmgen.Robot(random_chain(4, seed=1, mimic=1)).to_mjcf()
    base = mmgen.load_robot("mobile_manipulator").spec
    ff = dataclasses.replace(base.joints[0], type="free-flyer", name="root")
    with pytest.raises(ValueError, match=r"'root' is free-flyer"):
        mmgen.Robot(dataclasses.replace(base, joints=(ff, *base.joints[1:]))).to_mjcf()
    hub = Joint("hub", "revolute", (0.0, 0.0, 1.0), Link("hub_link", 0.0))
    arms = tuple(Joint(f"j{k}", "revolute", (1.0, 0.0, 0.0), Link(f"l{k}", 1.0, inertia=base.joints[2].link.inertia),
                       xyz=(0.1 * k, 0.0, 0.0), parent="hub_link") for k in (1, 2))
    with pytest.raises(ValueError, match=r"'hub_link' is massless and carries 2 moving links"):
        mmgen.Robot(RobotSpec("hubbed", (hub, *arms))).to_mjcf()
    with pytest.raises(ValueError, match="dt"):
        comparison_robot().to_mjcf(dt=0.0)


def _with_link(k: int, **link) -> mmgen.Robot:
    spec = random_chain(4, seed=2)
    joints = list(spec.joints)
    joints[k] = dataclasses.replace(joints[k], link=dataclasses.replace(joints[k].link, **link))
    return mmgen.Robot(dataclasses.replace(spec, joints=tuple(joints)))


def test_bodies_mujoco_would_refuse_are_refused_by_link_and_rule():
    point = _with_link(1, inertia=Inertia(), com=(0.1, 0.0, 0.0))      # a point mass off the axis: mmgen takes it
    with pytest.raises(ValueError, match=r"link '.*': principal moments .* point mass or a thin rod"):
        point.to_mjcf()
    rotor = _with_link(3, mass=0.0)                                     # inertia, no mass
    with pytest.raises(ValueError, match=r"link '.*' has no mass but an inertia"):
        rotor.to_mjcf()


def test_a_massless_end_effector_link_without_payload_folds_like_any_other():
    spec = mmgen.load_robot("mobile_manipulator").spec
    ee = dataclasses.replace(spec.end_effector, link="base_y_stage", xyz=(0.0, 0.0, 0.0))
    robot = mmgen.Robot(dataclasses.replace(spec, end_effector=ee, payload=Payload(0.0)))
    model = mujoco.MjModel.from_xml_string(robot.to_mjcf())
    assert model.nv == robot.nv and model.nbody == 1 + robot.nv - 2


@pytest.fixture(scope="module")
def plant_batch():
    robot = comparison_robot()
    plant = robot.plant(dt=1e-3)
    q0 = initial_state(robot)
    U = open_loop_torques(robot, q0, 3000, 1e-3)
    rng = np.random.default_rng(11)
    B = 6  # a full group of lanes and a partial one
    Q0 = q0 + rng.normal(0.0, 0.05, (B, robot.nq))
    V0 = rng.normal(0.0, 0.1, (B, robot.nv))
    Us = U + rng.normal(0.0, 1.0, (B, *U.shape))
    return robot, plant, Q0, V0, Us


def test_batched_plant_rollouts_equal_single_ones_bitwise_in_lanes_and_threads(plant_batch):
    robot, plant, Q0, V0, Us = plant_batch
    single = [plant.run(Q0[b], V0[b], Us[b]) for b in range(len(Q0))]
    for lanes, threads in ((True, 1), (False, 1), (True, 2), (False, 2)):
        runs = plant.run_batch(Q0, V0, Us, lanes=lanes, threads=threads)
        for b, run in enumerate(runs):
            assert np.array_equal(run.q, single[b].q) and np.array_equal(run.v, single[b].v), (lanes, threads, b)
    # One parameter vector per run: a heavier payload on run 2 only changes run 2.
    P = np.tile(robot.params, (len(Q0), 1))
    P[2, robot.layout.payload_index] = 2.0
    runs = plant.run_batch(Q0, V0, Us, P)
    assert np.array_equal(runs[1].q, single[1].q) and not np.array_equal(runs[2].q, single[2].q)
    assert np.array_equal(runs[2].q, plant.run(Q0[2], V0[2], Us[2], p=P[2]).q)


def test_a_run_that_diverges_in_a_batch_spoils_only_itself(plant_batch):
    robot, plant, Q0, V0, Us = plant_batch
    bad = Us.copy()
    bad[4, 1000:, 2] = np.nan
    runs = plant.run_batch(Q0, V0, bad)
    assert isinstance(runs[4], SimulationDiverged) and "run 4" in str(runs[4]) and "step 1001" in str(runs[4])
    for b in (0, 1, 2, 3, 5):
        assert np.array_equal(runs[b].q, plant.run(Q0[b], V0[b], Us[b]).q)


def test_the_batch_refuses_shapes_it_cannot_use(plant_batch):
    robot, plant, Q0, V0, Us = plant_batch
    with pytest.raises(ValueError, match=r"tau must have shape \(B, N, 7\)"):
        plant.run_batch(Q0, V0, Us[0])
    with pytest.raises(ValueError, match="q0 must have shape"):
        plant.run_batch(Q0[:2], V0, Us)
    with pytest.raises(ValueError, match="p must have shape"):
        plant.run_batch(Q0, V0, Us, p=np.ones(3))
    with pytest.raises(ValueError, match="threads"):
        plant.run_batch(Q0, V0, Us, threads=0)


def test_mujoco_rollout_helper_holds_the_torque_over_substeps():
    """Two MuJoCo steps of dt/2 per period under the same torque: mmgen's plant with substeps=2."""
    robot = comparison_robot()
    q0 = initial_state(robot)
    U = open_loop_torques(robot, q0, 200, 1e-3)
    Q, V, _ = mujoco_rollout(mujoco.MjModel.from_xml_string(robot.to_mjcf(5e-4)), q0[None], np.zeros((1, robot.nv)),
                             U[None], substeps=2)
    run = robot.plant(dt=1e-3, substeps=2).run(q0, np.zeros(robot.nv), U)
    assert np.abs(Q[0] - run.q[1:]).max() < 1e-12 and np.abs(V[0] - run.v[1:]).max() < 1e-10


def test_plant_batches_with_glibcs_vector_math_are_bitwise_their_single_runs(plant_batch):
    """``vector_math=True``: the lanes call glibc's four-lane functions, the single runs the same for one value."""
    from mmgen.codegen.lanes import vector_math
    if not vector_math():
        pytest.skip("no glibc vector math here (glibc 2.35+, x86-64)")
    robot, libm, Q0, V0, Us = plant_batch
    plant = robot.plant(dt=1e-3, vector_math=True)
    assert plant.vector_math and not libm.vector_math
    runs = plant.run_batch(Q0, V0, Us, threads=2)
    for b, run in enumerate(runs):
        one = plant.run(Q0[b], V0[b], Us[b])
        assert np.array_equal(run.q, one.q) and np.array_equal(run.v, one.v), b
        # Another implementation of sin, tanh, ...: not libm's bits, the same trajectory to round-off.
        ref = libm.run(Q0[b], V0[b], Us[b])
        assert not np.array_equal(one.q, ref.q)
        np.testing.assert_allclose(one.q, ref.q, rtol=0, atol=1e-9)
