"""Seeded random chains and trees (tilted axes, offsets on every axis, full inertias) against Pinocchio.

Pinocchio reads each robot's URDF export; every function is compared at the
default and at random physical parameters, relative to 1e-9 of the values'
scale. Mdot - 2C is checked skew-symmetric with Mdot from central differences.

Trees with mimic joints are read by Pinocchio as mimic models
(``mimic=True``); their Coriolis matrix is compared with ``A^T C A`` of the
model without mimic joints, as ``computeCoriolisMatrix`` of Pinocchio 4.1
ignores the coupling (see :class:`mmgen.bench.pinocchio.PinRef`).
"""

from __future__ import annotations

import numpy as np
import pytest
from pinref import PinRef, random_params
from test_pinocchio import assert_close

import mmgen
from mmgen.bench.chains import random_chain

#: (joints, tree, mimic joints)
CASES = [(2, False, 0), (4, False, 0), (7, False, 0), (10, False, 0), (14, False, 0), (20, False, 0), (30, False, 0),
         (12, True, 0), (30, True, 0), (8, True, 4), (20, True, 8)]


@pytest.fixture(scope="module", params=CASES,
                ids=[f"{'tree' if t else 'chain'}{n}" + (f"m{m}" if m else "") for n, t, m in CASES])
def random_robot(request):
    n, tree, mimic = request.param
    return mmgen.Robot(random_chain(n, seed=11, tree=tree, mimic=mimic))


def _check(dyn, ref, rng, n, p):
    for _ in range(4):
        q, qd = rng.uniform(-np.pi, np.pi, n), rng.uniform(-2, 2, n)
        qdd, tau = rng.uniform(-5, 5, n), rng.uniform(-20, 20, n)
        assert_close(dyn.M(q, p), ref.M(q), "M")
        assert_close(dyn.C(q, qd, p), ref.C(q, qd), "C (computeCoriolisMatrix)")
        assert_close(dyn.Cqd(q, qd, p), ref.Cqd(q, qd), "C qd")
        assert_close(dyn.g(q, p), ref.g(q), "g")
        assert_close(dyn.rnea(q, qd, qdd, p), ref.rnea(q, qd, qdd), "rnea")
        assert_close(dyn.fd(q, qd, tau, p), ref.fd(q, qd, tau), "fd")
        assert_close(dyn.fk(q, p), ref.fk(q), "fk")
        assert_close(dyn.jacobian(q, p), ref.jacobian(q), "jacobian")
        R, pos = dyn.frame_pose(q, p)
        Rr, pr = ref.frame_pose(q)
        assert_close(R, Rr, "frame rotation")
        assert_close(dyn.frame_jacobian(q, p), ref.frame_jacobian(q), "6 x n frame Jacobian")


def test_random_robot_matches_pinocchio(random_robot):
    rng = np.random.default_rng(3)
    ref = PinRef(random_robot)
    dyn = random_robot.dynamics(backend="casadi")
    _check(dyn, ref, rng, random_robot.n, None)
    p = random_params(random_robot, rng)
    ref.set_params(p)
    _check(dyn, ref, rng, random_robot.n, p)


def test_random_robot_mdot_minus_2c_is_skew(random_robot):
    rng = np.random.default_rng(4)
    dyn = random_robot.dynamics(backend="casadi")
    n = random_robot.n
    for _ in range(3):
        q, qd = rng.uniform(-np.pi, np.pi, n), rng.uniform(-2, 2, n)
        h = 1e-6
        Mdot = (dyn.M(q + h * qd) - dyn.M(q - h * qd)) / (2 * h)
        N = Mdot - 2 * dyn.C(q, qd)
        # Christoffel consistency is stronger: Mdot = C + C^T.
        scale = max(np.abs(Mdot).max(), 1.0)
        assert np.abs(N + N.T).max() <= 1e-6 * scale
        assert np.abs(Mdot - dyn.C(q, qd) - dyn.C(q, qd).T).max() <= 1e-6 * scale


def test_random_tree_has_branch_sparsity():
    """M_ij is exactly 0 where neither joint is an ancestor of the other."""
    spec = random_chain(12, seed=11, tree=True)
    robot = mmgen.Robot(spec)
    par = spec.parents

    def ancestors(i):
        out = set()
        while i >= 0:
            out.add(i)
            i = par[i]
        return out

    M = robot.dynamics(backend="casadi").M(np.linspace(-1, 1, 12))
    pairs = [(i, j) for i in range(12) for j in range(12) if i not in ancestors(j) and j not in ancestors(i)]
    assert pairs, "the seeded tree has branches"
    assert all(M[i, j] == 0.0 for i, j in pairs)


@pytest.mark.parametrize("mimic", [0, 3], ids=["tree8", "tree8m3"])
def test_random_tree_free_motion_conserves_energy(mimic):
    """Free motion (no friction, no torque) of a random tree, integrated by scipy: T + V stays constant.

    With mimic joints the energies are summed over every body (mimic links
    too), independently of M, so this also checks the reduction of the dynamics.
    """
    from scipy.integrate import solve_ivp
    robot = mmgen.Robot(random_chain(8, seed=11, tree=True, mimic=mimic))
    dyn = robot.dynamics(backend="casadi")
    n = robot.n
    rng = np.random.default_rng(5)
    x0 = np.concatenate([rng.uniform(-1, 1, n), rng.uniform(-1, 1, n)])
    zero = np.zeros(n)

    def rhs(_t, x):
        return np.concatenate([x[n:], dyn.fd(x[:n], x[n:], zero)])

    sol = solve_ivp(rhs, (0.0, 1.0), x0, rtol=1e-10, atol=1e-10, dense_output=True)
    assert sol.success
    E = [sum(dyn.energy(x[:n], x[n:])) for x in sol.sol(np.linspace(0, 1, 11)).T]
    T0 = dyn.energy(x0[:n], x0[n:])[0]
    assert max(abs(e - E[0]) for e in E) <= 1e-6 * max(T0, 1.0)


@pytest.mark.parametrize("n, tree, mimic", [(7, False, 0), (12, True, 0), (8, True, 4)],
                         ids=["chain7", "tree12", "tree8m4"])
def test_every_mass_matrix_and_forward_dynamics_candidate_matches_pinocchio(n, tree, mimic):
    """Not only the cheapest: each algorithm mmgen may choose agrees with Pinocchio."""
    robot = mmgen.Robot(random_chain(n, seed=11, tree=tree, mimic=mimic))
    ref = PinRef(robot)
    sm = robot.symbolic("inputs")
    names = list(sm.fd_candidates) + list(sm.M_candidates)
    assert ("aba" in names and "aba-world" in names) == (not mimic)
    f = sm.lambdify([*sm.fd_candidates.values(), *sm.M_candidates.values()])
    rng = np.random.default_rng(6)
    for _ in range(2):
        q, qd, tau = rng.uniform(-np.pi, np.pi, n), rng.uniform(-2, 2, n), rng.uniform(-20, 20, n)
        out = f(*q, *qd, *np.zeros(n), *tau, *robot.params)
        for name, v in zip(names, out):
            want = ref.fd(q, qd, tau) if name in sm.fd_candidates else ref.M(q)
            assert_close(np.asarray(v, float).reshape(want.shape), want, name)


def _with_fixed_branches(urdf: str, rng, k: int) -> str:
    """``urdf`` with ``k`` massive links on fixed joints (sensors, tools) hung from random links."""
    import xml.etree.ElementTree as ET

    def vec(lo, hi):
        return " ".join(repr(float(v)) for v in rng.uniform(lo, hi, 3))
    root = ET.fromstring(urdf.split("?>", 1)[1])
    links = [el.get("name") for el in root.findall("link")]
    for i in range(k):
        parent = links[int(rng.integers(1, len(links)))]
        link = ET.SubElement(root, "link", name=f"fixed{i}")
        inert = ET.SubElement(link, "inertial")
        ET.SubElement(inert, "origin", xyz=vec(-0.1, 0.1), rpy=vec(-1, 1))
        ET.SubElement(inert, "mass", value=repr(float(rng.uniform(0.1, 1.0))))
        ET.SubElement(inert, "inertia", ixx="0.002", iyy="0.003", izz="0.004", ixy="0.0002", ixz="0", iyz="0")
        joint = ET.SubElement(root, "joint", name=f"fixed{i}_joint", type="fixed")
        ET.SubElement(joint, "parent", link=parent)
        ET.SubElement(joint, "child", link=f"fixed{i}")
        ET.SubElement(joint, "origin", xyz=vec(-0.2, 0.2), rpy=vec(-3, 3))
        links.append(f"fixed{i}")  # a fixed branch may grow from another fixed link
    return ET.tostring(root, encoding="unicode")


@pytest.mark.parametrize("mimic", [0, 4], ids=["tree10", "tree10m4"])
def test_random_tree_with_fixed_branches_read_from_urdf_matches_pinocchio(mimic):
    """Fixed subtrees folded into their moving parents, as Pinocchio reads the same file."""
    from mmgen.model.urdf import parse_urdf
    rng = np.random.default_rng(9)
    spec = random_chain(10, seed=5, tree=True, mimic=mimic)
    text = _with_fixed_branches(mmgen.Robot(spec).to_urdf(), rng, 6)
    robot = mmgen.Robot(parse_urdf(text, "fixed.urdf", snap=None))
    assert robot.n == 10 and len(robot.spec.mimics) == mimic
    assert {f"fixed{i}" for i in range(6)} <= {f.name for f in robot.spec.frames}
    ref = PinRef(robot, urdf_text=text)
    dyn = robot.dynamics(backend="casadi")
    _check(dyn, ref, np.random.default_rng(3), robot.n, None)


def test_mimic_joint_of_another_type_matches_pinocchio_on_the_model_without_mimic_joints():
    """A prismatic joint following a revolute one (rack and pinion), which Pinocchio's mimic model refuses.

    Reference: Pinocchio on the robot with every mimic joint made a free joint, reduced numerically with
    ``q_full = A q + b`` (``M = A^T M_full A``, ``tau = A^T tau_full``, ``J = J_full A``).
    """
    import dataclasses

    from mmgen.model.spec import validate
    spec = random_chain(6, seed=4, mimic=3)
    flip = {"revolute": "prismatic", "prismatic": "revolute"}
    spec = validate(dataclasses.replace(spec, mimics=tuple(
        dataclasses.replace(m, joint=dataclasses.replace(m.joint, type=flip[m.joint.type])) for m in spec.mimics)))
    kinds = {j.name: j.type for j in spec.joints}
    assert any(m.joint.type != kinds[m.leader] for m in spec.mimics)
    tree = spec.tree
    free = validate(dataclasses.replace(spec, mimics=(), end_effector=dataclasses.replace(
        spec.end_effector, link=tree[spec.ee_index].joint.link.name), joints=tuple(
        dataclasses.replace(b.joint, parent=tree[b.parent].joint.link.name if b.parent >= 0 else spec.base)
        for b in tree)))
    A = np.zeros((len(tree), spec.n))
    for i, b in enumerate(tree):
        A[i, b.coord] = b.multiplier
    off = np.array([b.offset for b in tree])
    coupled, full = mmgen.Robot(spec), mmgen.Robot(free)
    ref = PinRef(full)
    dyn = coupled.dynamics(backend="casadi")
    rng = np.random.default_rng(2)
    for _ in range(3):
        q, qd, tau = rng.uniform(-2, 2, spec.n), rng.uniform(-2, 2, spec.n), rng.uniform(-20, 20, spec.n)
        qf, vf = A @ q + off, A @ qd
        M = A.T @ ref.M(qf) @ A
        assert_close(dyn.M(q), M, "M")
        assert_close(dyn.C(q, qd), A.T @ ref.C(qf, vf) @ A, "C")
        assert_close(dyn.g(q), A.T @ ref.g(qf), "g")
        assert_close(dyn.Cqd(q, qd), A.T @ ref.Cqd(qf, vf), "C qd")
        assert_close(dyn.fd(q, qd, tau), np.linalg.solve(M, tau - A.T @ (ref.Cqd(qf, vf) + ref.g(qf))), "fd")
        assert_close(dyn.fk(q), ref.fk(qf), "fk")
        assert_close(dyn.frame_jacobian(q), ref.frame_jacobian(qf) @ A, "6 x n frame Jacobian")
