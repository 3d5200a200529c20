"""The analytic derivatives (``rnea_derivatives``, ``fd_derivatives``) against Pinocchio.

* ``dtau/dq``, ``dtau/dqd`` and ``M`` equal ``pin.computeRNEADerivatives``, and
  ``dqdd/dq``, ``dqdd/dqd`` and ``M^-1`` ``pin.computeABADerivatives``, on
  the built-in robot (random physical parameters and payload, compiled C and
  CasADi's virtual machine, ``inputs`` and ``baked`` mode), on seeded random
  trees of every joint type (the q columns along Pinocchio's tangent, so a
  free-flyer's are its local velocities), and on solo12 with a free-flyer.
* With mimic joints, which Pinocchio's derivatives do not take, they equal
  CasADi's automatic differentiation of mmgen's ``rnea`` and ``fd`` (both held
  to Pinocchio by tests/test_pinocchio.py) along the chain rule.
* They equal central finite differences of mmgen's own compiled ``rnea`` and
  ``fd``, with q moved along the joint models' ``integrate``.
"""

from __future__ import annotations

import sysconfig
from pathlib import Path

import casadi as ca
import numpy as np
import pytest
from pinref import PinRef, random_params
from test_floating import _random_tree
from test_floating import close as _close

from mmgen.bench.chains import random_chain
from mmgen.model.toml_reader import spec_from_dict
from mmgen.robot import Robot

RTOL = 1e-10


def close(a, b, what, tol=RTOL):
    """Agreement to ``tol`` relative to max(1, |b|) (test_floating's check, a tighter default)."""
    _close(a, b, what, tol)


@pytest.mark.parametrize("backend", ["c", "casadi"])
def test_builtin_robot_rnea_derivatives_are_pinocchios(mm_robot, backend):
    rng = np.random.default_rng(11)
    dyn = mm_robot.dynamics(backend=backend, derivatives=True)
    assert dyn.backend == backend
    for _ in range(3):
        p = random_params(mm_robot, rng)
        ref = PinRef(mm_robot, p=p)  # gravity and payload too (the URDF carries neither)
        q, qd, qdd = (rng.uniform(-1.5, 1.5, mm_robot.n) for _ in range(3))
        dq, dv, M = dyn.rnea_derivatives(q, qd, qdd, p)
        rq, rv, rM = ref.rnea_derivatives(q, qd, qdd)
        close(dq, rq, "dtau/dq")
        close(dv, rv, "dtau/dqd")
        close(M, rM, "M")
        close(M, dyn.M(q, p), "M against the M function")
        tau = rng.uniform(-20, 20, mm_robot.n)
        ddq, ddv, Minv = dyn.fd_derivatives(q, qd, tau, p)
        fq, fv, fMinv = ref.fd_derivatives(q, qd, tau)
        close(ddq, fq, "dqdd/dq")
        close(ddv, fv, "dqdd/dqd")
        close(Minv, fMinv, "M^-1")


def test_baked_mode_rnea_derivatives_are_pinocchios(mm_robot):
    rng = np.random.default_rng(12)
    dyn = mm_robot.dynamics("baked", backend="casadi", derivatives=True)
    ref = PinRef(mm_robot)
    q, qd, qdd = (rng.uniform(-1.5, 1.5, mm_robot.n) for _ in range(3))
    for got, want, what in zip(dyn.rnea_derivatives(q, qd, qdd), ref.rnea_derivatives(q, qd, qdd),
                               ("dtau/dq", "dtau/dqd", "M")):
        close(got, want, what)


@pytest.mark.parametrize("seed, types", [
    (0, ["free-flyer", "revolute", "spherical", "prismatic", "revolute", "planar"]),
    (1, ["planar", "spherical", "revolute", "translation", "spherical"]),
    (3, ["revolute", "prismatic", "revolute", "revolute", "spherical", "revolute", "prismatic"]),
])
def test_random_tree_rnea_derivatives_are_pinocchios(seed, types):
    pin = pytest.importorskip("pinocchio", reason="Pinocchio (pip install pin, or '.[test]') is the reference here")
    rng = np.random.default_rng(seed)
    d, model = _random_tree(rng, types)
    robot = Robot(spec_from_dict(d, "tree.toml"))
    dyn, data = robot.dynamics(backend="casadi", derivatives=True), model.createData()
    for _ in range(3):
        q = robot.random_configuration(rng)
        v, a = rng.standard_normal(robot.nv), rng.standard_normal(robot.nv)
        rq, rv, ra = pin.computeRNEADerivatives(model, data, q, v, a)
        dq, dv, M = dyn.rnea_derivatives(q, v, a)
        close(dq, rq, "dtau/dq")
        close(dv, rv, "dtau/dqd")
        close(M, np.triu(ra) + np.triu(ra, 1).T, "M")
        tau = rng.standard_normal(robot.nv)
        pin.computeABADerivatives(model, data, q, v, tau)
        for got, want, what in zip(dyn.fd_derivatives(q, v, tau), (data.ddq_dq, data.ddq_dv, data.Minv),
                                   ("dqdd/dq", "dqdd/dqd", "M^-1")):
            close(got, np.triu(want) + np.triu(want, 1).T if what == "M^-1" else want, what, 1e-9)


ROBOTS = Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix" / "share" / "example-robot-data" / "robots"


@pytest.mark.skipif(not ROBOTS.is_dir(), reason="example-robot-data (a test dependency) is missing")
def test_solo12_free_flyer_rnea_derivatives_are_pinocchios():
    pin = pytest.importorskip("pinocchio", reason="Pinocchio (pip install pin, or '.[test]') is the reference here")
    import mmgen
    from mmgen.bench.floating import _pin_q
    path = ROBOTS / "solo_description/robots/solo12.urdf"
    robot = mmgen.load_robot(path, snap=None, root_joint="free-flyer")
    model = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
    data = model.createData()
    dyn = robot.dynamics("baked", backend="casadi", derivatives=True)
    rng = np.random.default_rng(5)
    for _ in range(2):
        q = robot.random_configuration(rng)
        v, a = rng.standard_normal(robot.nv), rng.standard_normal(robot.nv)
        rq, rv, ra = pin.computeRNEADerivatives(model, data, _pin_q(robot, model, q), v, a)
        dq, dv, M = dyn.rnea_derivatives(q, v, a)
        close(dq, rq, "dtau/dq", 1e-9)
        close(dv, rv, "dtau/dqd", 1e-9)
        close(M, np.triu(ra) + np.triu(ra, 1).T, "M", 1e-9)
        tau = rng.standard_normal(robot.nv)
        pin.computeABADerivatives(model, data, _pin_q(robot, model, q), v, tau)
        for got, want, what in zip(dyn.fd_derivatives(q, v, tau), (data.ddq_dq, data.ddq_dv, data.Minv),
                                   ("dqdd/dq", "dqdd/dqd", "M^-1")):
            close(got, np.triu(want) + np.triu(want, 1).T if what == "M^-1" else want, what, 1e-9)


def test_mimic_chain_rnea_derivatives_follow_the_chain_rule():
    robot = Robot(random_chain(5, 2, mimic=2))
    reg = robot.registry("inputs", derivatives=True)
    rng = np.random.default_rng(4)
    for name, ders in (("rnea", "rnea_derivatives"), ("fd", "fd_derivatives")):
        f = reg[name].function
        q, v, a = (ca.SX.sym(k, robot.nv) for k in ("q", "v", "a"))
        p = ca.SX.sym("p", f.size1_in(3))
        out = f(q, v, a, p)
        ad = ca.Function("ad", [q, v, a, p], [ca.jacobian(out, q), ca.jacobian(out, v), ca.jacobian(out, a)])
        for _ in range(3):
            x = [rng.uniform(-1.0, 1.0, robot.nv) for _ in range(3)]
            got = reg[ders].function(*x, robot.params)
            want = ad(*x, robot.params)
            for g, w, what in zip(got, want, ("d/dq", "d/dqd", "d/d(qdd or tau)")):
                close(np.asarray(g), np.asarray(w), f"{ders} {what}")


def test_derivatives_are_central_differences_of_the_compiled_functions():
    """A floating tree in compiled C: columns of the derivatives against (f(q (+) h e_k) - f(q (-) h e_k)) / 2h."""
    rng = np.random.default_rng(8)
    d, _ = _random_tree(rng, ["free-flyer", "revolute", "spherical", "revolute", "prismatic"])
    robot = Robot(spec_from_dict(d, "tree.toml"))
    dyn = robot.dynamics(backend="c", derivatives=True)
    q = robot.random_configuration(rng)
    v, a, tau = (rng.standard_normal(robot.nv) for _ in range(3))
    h, nv = 1e-6, robot.nv
    dq, dv, M = dyn.rnea_derivatives(q, v, a)
    fq, fv, Minv = dyn.fd_derivatives(q, v, tau)
    for k in range(nv):
        e = np.zeros(nv)
        e[k] = h
        qp, qm = robot.integrate(q, e), robot.integrate(q, -e)
        close((dyn.rnea(qp, v, a) - dyn.rnea(qm, v, a)) / (2 * h), dq[:, k], f"dtau/dq column {k}", 1e-7)
        close((dyn.rnea(q, v + e, a) - dyn.rnea(q, v - e, a)) / (2 * h), dv[:, k], f"dtau/dqd column {k}", 1e-7)
        close((dyn.fd(qp, v, tau) - dyn.fd(qm, v, tau)) / (2 * h), fq[:, k], f"dqdd/dq column {k}", 1e-7)
        close((dyn.fd(q, v + e, tau) - dyn.fd(q, v - e, tau)) / (2 * h), fv[:, k], f"dqdd/dqd column {k}", 1e-7)
        close((dyn.fd(q, v, tau + e) - dyn.fd(q, v, tau - e)) / (2 * h), Minv[:, k], f"M^-1 column {k}", 1e-7)
    close(M @ Minv, np.eye(nv), "M M^-1", 1e-12)
