"""Floating-base robots against the cpin anchor and adam-robotics.

For solo12, ANYmal B and TALOS (reduced: 32 joints) of example-robot-data, each under a
free-flyer root (``mmgen.load_robot(path, snap=None, root_joint="free-flyer")`` beside
``pin.buildModelFromUrdf(path, pin.JointModelFreeFlyer())``), and for seeded random floating
trees (:func:`random_floating_tree`: a free-flyer base carrying a random tree of tilted
revolute and prismatic joints, 12 to 36 DOF counting the free-flyer's 6):

1. agreement, before anything is counted or timed: mmgen's ``M``, ``rnea``, ``fd``, ``C``, ``g``
   and one foot's frame Jacobian against Pinocchio called from Python at seeded random states
   (in ``inputs`` mode with a payload on the end-effector body, in ``baked`` mode without);
   the cpin anchor's functions against the same references; adam's ``M``, ``h`` and foot
   Jacobian against Pinocchio's after the change of base-velocity representation (see
   :mod:`mmgen.bench.adam`); everything to :data:`mmgen.bench.cases.AGREE_RTOL` relative;
2. operation counts after ``casadi.cse`` (:func:`mmgen.functions.op_count`) of ``M``, ``rnea``,
   ``fd``, ``C`` and ``g`` by mmgen and by cpin (Pinocchio's crba, rnea, aba,
   computeCoriolisMatrix and computeGeneralizedGravity on CasADi SX, given mmgen's payload:
   a point mass on the end-effector body, inputs of both in ``inputs`` mode), in ``inputs``
   and ``baked`` mode; adam's ``M``, ``h`` and ``J`` beside mmgen's ``baked`` counts (adam's
   inertias are numbers);
3. cold builds (import, derivation, CasADi graphs, C of every dynamics function, compilation)
   in a fresh process with an empty cache (:func:`mmgen.bench.scaling.cold_build`);
4. time per call from Python of solo12's ``dyn.M(q)``, ``dyn.rnea(q, v, a)``, ``dyn.fd(q, v, tau)``
   (compiled C) beside ``pin.crba``, ``pin.rnea`` and ``pin.aba`` on Pinocchio's model of the
   same URDF, with a pre-created ``Data`` and the arrays made once outside the timing.

:func:`floating_section` measures it all and returns a JSON-able dict; the report renders it
as the "Floating base against cpin and adam" section of BENCHMARKS.md
(:func:`mmgen.bench.report.floating_markdown`). ``python -m mmgen.bench.report --markdown
BENCHMARKS.md`` measures this section alone and rewrites only its part of the file.

Pinocchio (PyPI ``pin``) and example-robot-data are test dependencies, adam-robotics an
optional baseline: without Pinocchio the section is skipped, without the anchor or adam their
columns are, each with one message.
"""

from __future__ import annotations

import logging
import os
import sysconfig
import tempfile
import time
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import casadi as ca
import numpy as np

from ..functions.registry import op_count
from ..model.geometry import rpy_to_matrix
from ..robot import Robot
from .chains import random_inertia

if TYPE_CHECKING:  # the cases module is imported on use: a cold build importing this module stays light
    from .cases import Case

log = logging.getLogger(__name__)

__all__ = ["FLOATING_ROBOTS", "TREE_DOFS", "FUNCTIONS", "SECTION_TITLE", "COLD_GOALS", "floating_section",
           "floating_call_cases", "time_interleaved", "floating_tree_robot", "random_floating_tree",
           "pinocchio_tree_model", "robots_dir", "subjects", "measure_robot", "check_agreement", "payload_of"]

#: The section's heading in BENCHMARKS.md.
SECTION_TITLE = "Floating base against cpin and adam"
#: example-robot-data robots: URDF (under its ``robots`` folder) and the foot whose Jacobian is compared.
FLOATING_ROBOTS = {"solo12": ("solo_description/robots/solo12.urdf", "FL_FOOT"),
                   "anymal": ("anymal_b_simple_description/robots/anymal.urdf", "LF_FOOT"),
                   "talos_reduced": ("talos_data/robots/talos_reduced.urdf", "left_sole_link")}
#: Sizes (DOF, the free-flyer's 6 included) of the random floating trees, and their seed.
TREE_DOFS = (12, 24, 36)
TREE_SEED = 1
#: Functions counted for mmgen and cpin; the goals are on the first four (g is shown beside them).
FUNCTIONS = ("M", "rnea", "fd", "C", "g")
GOAL_FUNCTIONS = ("M", "rnea", "fd", "C")
#: Cold-build limits, s.
COLD_GOALS = {"solo12": 10.0, "talos_reduced": 30.0}
#: adam's base-velocity representations counted: its default, and Pinocchio's (the one mmgen's M is in).
ADAM_REPRESENTATIONS = ("mixed", "body")
#: The payload of the agreement check (inputs mode), kg and m in the end-effector frame.
CHECK_PAYLOAD = (0.7, (0.02, -0.01, 0.03))
#: Per-call functions of solo12.
CALLS = ("M", "rnea", "fd")


def robots_dir() -> Path | None:
    """example-robot-data's ``robots`` folder (the ``example-robot-data`` wheel), or None."""
    p = Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix" / "share" / "example-robot-data" / "robots"
    return p if p.is_dir() else None


# --------------------------------------------------------------------------
# seeded random floating trees

def _link(rng: np.random.Generator, name: str, mass_range=(0.5, 5.0)) -> dict:
    mass = float(rng.uniform(*mass_range))
    I = random_inertia(rng, 0.01 * mass)
    return {"name": name, "mass": mass, "com": rng.uniform(-0.1, 0.1, 3).tolist(),
            "inertia": {k: float(getattr(I, k)) for k in ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")}}


def random_floating_tree(dof: int, seed: int = TREE_SEED, prismatic: float = 0.0) -> dict:
    """A seeded random floating-base robot as TOML data (:func:`mmgen.model.toml_reader.spec_from_dict`).

    A free-flyer ``root_joint`` (at the identity, as Pinocchio's URDF reader places one) carries the base
    link ``l0``; below it ``dof - 6`` joints with tilted axes, offsets and rotations on every origin and
    full inertias (:mod:`mmgen.bench.chains`), each hanging from a random link on the path from the
    previous joint up to the base, so that the joints are numbered depth-first (Pinocchio's order). The
    end effector (and its payload, 0 kg here) is on the last link, whose frame is requested.

    The joints are revolute by default, as a legged robot's: adam 0.5.0 cannot build a robot with a
    prismatic joint (its motion subspace is assembled from three 3-vectors of zeros, a 12 x 1 vector, and
    its crba fails on the product).

    Parameters
    ----------
    dof : int
        Size of v, at least 7.
    seed : int
    prismatic : float
        Probability of a prismatic joint (0: none).

    Returns
    -------
    dict
        Named ``ftree<dof>``.
    """
    if dof < 7:
        raise ValueError(f"a floating tree needs at least 7 DOF (6 of the free-flyer), got {dof}")
    rng = np.random.default_rng([seed, dof, 6])
    joints = [{"name": "root_joint", "type": "free-flyer", "link": _link(rng, "l0", (5.0, 15.0))}]
    parents = [-1]
    for k in range(1, dof - 5):
        line = [k - 1]
        while parents[line[-1]] >= 0:
            line.append(parents[line[-1]])
        parent = int(rng.choice(line))
        parents.append(parent)
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        kind = "prismatic" if rng.uniform() < prismatic else "revolute"
        lim = 0.5 if kind == "prismatic" else 3.0
        joints.append({"name": f"j{k}", "type": kind, "axis": axis.tolist(), "parent": f"l{parent}",
                       "xyz": rng.uniform(-0.3, 0.3, 3).tolist(), "rpy": rng.uniform(-np.pi, np.pi, 3).tolist(),
                       "limits": {"lower": -lim, "upper": lim, "effort": 100.0},
                       "link": _link(rng, f"l{k}")})
    last = f"l{dof - 6}"
    return {"name": f"ftree{dof}", "gravity": [0.0, 0.0, -9.81], "frames": [last], "joints": joints,
            "end_effector": {"link": last}}


def floating_tree_robot(dof: int, seed: int = TREE_SEED) -> Robot:
    """The :class:`~mmgen.robot.Robot` of :func:`random_floating_tree`.

    Parameters
    ----------
    dof : int
        Velocities of the tree, the free-flyer's 6 included.
    seed : int
    """
    from ..model.toml_reader import spec_from_dict
    return Robot(spec_from_dict(random_floating_tree(dof, seed), f"<random floating tree {dof}, seed {seed}>"))


def pinocchio_tree_model(data: dict):
    """The Pinocchio model of :func:`random_floating_tree` data, built joint by joint in its order.

    Joint names are mmgen's; each link's frame is added as a joint frame named after its joint.

    Parameters
    ----------
    data : dict
        What :func:`random_floating_tree` returns (a TOML-style description).
    """
    import pinocchio as pin
    m = pin.Model()
    m.gravity.linear = np.asarray(data["gravity"], float)
    jid = {}
    for j in data["joints"]:
        lk = j["link"]
        R = rpy_to_matrix(j.get("rpy", (0.0, 0.0, 0.0)))
        placement = pin.SE3(R, np.asarray(j.get("xyz", (0.0, 0.0, 0.0)), float))
        axis = np.asarray(j.get("axis", (1.0, 0.0, 0.0)), float)
        if j["type"] == "free-flyer":
            model = pin.JointModelFreeFlyer()
        elif j["type"] == "revolute":
            model = pin.JointModelRevoluteUnaligned(axis)
        else:
            model = pin.JointModelPrismaticUnaligned(axis)
        parent = jid[j["parent"]] if "parent" in j else 0
        k = m.addJoint(parent, model, placement, j["name"])
        I = lk["inertia"]
        Ic = np.array([[I["ixx"], I["ixy"], I["ixz"]], [I["ixy"], I["iyy"], I["iyz"]], [I["ixz"], I["iyz"], I["izz"]]])
        m.appendBodyToJoint(k, pin.Inertia(lk["mass"], np.asarray(lk["com"], float), Ic), pin.SE3.Identity())
        m.addJointFrame(k)
        jid[lk["name"]] = k
    m.name = data["name"]
    return m


def _adam_urdf(robot: Robot) -> str:
    """The URDF export (mmgen's) of a floating tree with its ``floating`` root joint and world link removed.

    adam takes the URDF's root link as the floating base; the free-flyer is at the identity, so the
    base pose is the free-flyer's.
    """
    root = ET.fromstring(robot.to_urdf().split("?>", 1)[1])
    ff = next(j for j in root.iter("joint") if j.get("type") == "floating")
    world = ff.find("parent").get("link")
    root.remove(ff)
    for lk in root.findall("link"):
        if lk.get("name") == world:
            root.remove(lk)
    return '<?xml version="1.0"?>\n' + ET.tostring(root, encoding="unicode") + "\n"


# --------------------------------------------------------------------------
# the robots measured

@dataclass
class Subject:
    """One robot of the section: mmgen's, Pinocchio's model of it, the foot and the file adam reads.

    Attributes
    ----------
    name : str
    robot : mmgen.Robot
        With ``frames=[frame]``.
    model : pinocchio.Model
        Joints in mmgen's order (checked).
    frame : str
        The foot (a link) whose Jacobian is compared.
    frame_id : int
        Its Pinocchio frame.
    urdf : str
        Text of the URDF adam reads.
    load : str or None
        Python expression of the robot for :func:`mmgen.bench.scaling.cold_build`.
    kind : str
    """

    name: str
    robot: Robot
    model: object
    frame: str
    frame_id: int
    urdf: str
    load: str | None
    kind: str
    extra: dict = field(default_factory=dict)


def subjects(quick: bool = False, names=None) -> list[Subject]:
    """The robots of the section (Pinocchio needed; example-robot-data for its robots).

    Parameters
    ----------
    quick : bool
        Without talos_reduced and the trees beyond 12 DOF.
    names : iterable of str or None
        Only these (``solo12``, ``anymal``, ``talos_reduced``, ``ftree12`` ...).
    """
    import pinocchio as pin

    import mmgen
    want = set(names) if names is not None else None
    out = []
    robots = robots_dir()
    if robots is None:
        log.warning("floating section without example-robot-data's robots (pip install example-robot-data)")
    for name, (rel, foot) in FLOATING_ROBOTS.items():
        if robots is None or (want is not None and name not in want) or (quick and name == "talos_reduced"):
            continue
        path = robots / rel
        robot = mmgen.load_robot(path, snap=None, root_joint="free-flyer", frames=[foot])
        model = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
        out.append(Subject(name, robot, model, foot, model.getFrameId(foot), path.read_text(),
                           f"mmgen.load_robot({str(path)!r}, snap=None, root_joint='free-flyer')",
                           "example-robot-data"))
    for dof in TREE_DOFS:
        name = f"ftree{dof}"
        if (want is not None and name not in want) or (quick and dof > TREE_DOFS[0]):
            continue
        data = random_floating_tree(dof, TREE_SEED)
        robot = floating_tree_robot(dof, TREE_SEED)
        model = pinocchio_tree_model(data)
        frame = data["frames"][0]
        jname = next(j["name"] for j in data["joints"] if j["link"]["name"] == frame)
        out.append(Subject(name, robot, model, frame, model.getFrameId(jname), _adam_urdf(robot),
                           f"__import__('mmgen.bench.floating', fromlist=['_']).floating_tree_robot({dof}, "
                           f"{TREE_SEED})", f"random tree, seed {TREE_SEED}"))
    for s in out:
        names_pin = [s.model.names[j] for j in range(1, s.model.njoints)]
        if names_pin != s.robot.joint_names:
            raise AssertionError(f"{s.name}: joint order differs from Pinocchio's ({names_pin[:4]} ...)")
    return out


def _pin_q(robot: Robot, model, q) -> np.ndarray:
    """Pinocchio's configuration from mmgen's q: a continuous joint's angle becomes (cos, sin)."""
    import pinocchio as pin
    out = pin.neutral(model)
    qo = robot.spec.q_offsets
    for k, name in enumerate(robot.joint_names):
        jm = model.joints[model.getJointId(name)]
        mine = q[qo[k]:qo[k + 1]]
        out[jm.idx_q:jm.idx_q + jm.nq] = [np.cos(mine[0]), np.sin(mine[0])] if jm.nq == 2 and len(mine) == 1 \
            else mine
    return out


def payload_of(robot: Robot, model, p=None) -> tuple[int, float, np.ndarray]:
    """The payload as the cpin anchor takes it: (Pinocchio joint id, mass, position in that joint's frame).

    The payload is a point mass on the end-effector body (the base link of a free-flyer URDF loaded
    without ``ee=``), at the end-effector frame's origin plus the payload offset in that frame.

    Parameters
    ----------
    robot : Robot
    model : pinocchio.Model
        Pinocchio's model of the same robot (for the joint id).
    p : (np,) array or None
        Parameter vector; default the robot's.
    """
    spec = robot.spec
    d = robot.layout.decode(robot.params if p is None else p)
    cp = np.array(spec.end_effector.xyz) + rpy_to_matrix(spec.end_effector.rpy) @ d.payload_offset
    return model.getJointId(spec.tree[spec.ee_index].joint.name), float(d.payload_mass), cp


def _check_params(robot: Robot) -> np.ndarray:
    """The robot's p with the payload of :data:`CHECK_PAYLOAD`."""
    p = robot.layout.with_payload(robot.params, CHECK_PAYLOAD[0])
    for a, x in zip("xyz", CHECK_PAYLOAD[1]):
        p[robot.layout.index(f"payload.offset_{a}")] = x
    return p


# --------------------------------------------------------------------------
# agreement

def _pin_values(model, qp, v, a, tau, fid) -> dict:
    import pinocchio as pin
    d = model.createData()
    M = pin.crba(model, d, qp)
    out = {"M": np.triu(M) + np.triu(M, 1).T, "rnea": pin.rnea(model, d, qp, v, a).copy(),
           "fd": pin.aba(model, d, qp, v, tau).copy(), "C": pin.computeCoriolisMatrix(model, d, qp, v).copy(),
           "g": pin.computeGeneralizedGravity(model, d, qp).copy()}
    pin.computeJointJacobians(model, d, qp)
    pin.updateFramePlacements(model, d)
    out["J"] = pin.getFrameJacobian(model, d, fid, pin.LOCAL_WORLD_ALIGNED).copy()
    return out


def _adam_expected(model, qp, v, fid, representation) -> tuple[dict, tuple]:
    """Pinocchio's M, h, foot J in adam's representation (``v_b = T v``: ``M' = T^-T M T^-1``), adam's inputs.

    The conversions are those of :mod:`mmgen.bench.adam` (``tests/test_adam.py`` derives them):
    ``body`` is Pinocchio's free-flyer velocity; ``mixed`` has the base velocity in world axes, and
    ``h' = T^-T (h + M dT^-1/dt v_b)``, the extra term an rnea at acceleration ``-w x v_lin`` on the base.
    """
    import pinocchio as pin

    from .adam import adam_inputs
    d = model.createData()
    R = pin.XYZQUATToSE3(qp[:7]).rotation
    T = np.eye(model.nv)
    a0 = np.zeros(model.nv)
    pin.computeJointJacobians(model, d, qp)
    pin.updateFramePlacements(model, d)
    if representation == "body":
        J = pin.getFrameJacobian(model, d, fid, pin.LOCAL)
    elif representation == "mixed":
        T[:3, :3] = T[3:6, 3:6] = R
        a0[:3] = -np.cross(v[3:6], v[:3])
        J = pin.getFrameJacobian(model, d, fid, pin.LOCAL_WORLD_ALIGNED)
    else:
        raise ValueError(representation)
    Ti = np.linalg.inv(T)
    M = pin.crba(model, d, qp)
    M = np.triu(M) + np.triu(M, 1).T
    h = pin.rnea(model, d, qp, v, a0)
    return {"M": Ti.T @ M @ Ti, "h": Ti.T @ h, "J": J @ Ti}, adam_inputs(qp, v, representation)


def _rel_err(got, want) -> float:
    got = np.array(got, float)
    want = np.asarray(want, float).reshape(got.shape)
    return float(np.max(np.abs(got - want))) / max(1.0, float(np.max(np.abs(want))))


def _mmgen_values(reg, q, v, a, tau, p) -> dict:
    f = {k: reg[k].function for k in (*FUNCTIONS, "frames_jacobian")}
    return {"M": f["M"](q, p), "rnea": f["rnea"](q, v, a, p), "fd": f["fd"](q, v, tau, p), "C": f["C"](q, v, p),
            "g": f["g"](q, p), "J": f["frames_jacobian"](q, p)}


def _cpin_values(cm, q, v, a, tau, p) -> dict:
    f = cm.functions
    return {"M": f["M"](q, p), "rnea": f["rnea"](q, v, a, p), "fd": f["fd"](q, v, tau, p), "C": f["C"](q, v, p),
            "g": f["g"](q, p)}


def check_agreement(s: Subject, cpin: dict | None, adam: dict | None, seed: int = 3, states: int = 2) -> dict:
    """Compare mmgen, cpin and adam with Pinocchio at seeded random states; AssertionError on a disagreement.

    Parameters
    ----------
    s : Subject
    cpin : dict or None
        ``{"inputs": CpinModel, "baked": CpinModel}`` (with mmgen's payload), None without the anchor.
    adam : dict or None
        representation -> :class:`mmgen.bench.adam.AdamModel`, None without adam.
    seed, states : int

    Returns
    -------
    dict
        comparison -> largest error relative to max(1, |reference|) over the states and functions.
    """
    import pinocchio as pin

    from .cases import AGREE_RTOL
    rng = np.random.default_rng([seed, s.robot.nv])
    robot, model = s.robot, s.model
    P = _check_params(robot)
    jid, mass, cp = payload_of(robot, model, P)
    loaded = model.copy()  # Pinocchio's model with the payload, as its user adds one
    loaded.inertias[jid] = loaded.inertias[jid] + pin.Inertia(mass, cp, np.zeros((3, 3)))
    errs: dict[str, float] = {}

    def record(what, got, want):
        for k, w in want.items():
            if k not in got:
                continue
            e = _rel_err(got[k], w)
            if not e <= AGREE_RTOL:
                raise AssertionError(f"{s.name}: {what} {k} disagrees with Pinocchio by {e:.3e} relative "
                                     f"(tolerance {AGREE_RTOL:g}); not counting it")
            errs[what] = max(errs.get(what, 0.0), e)

    reg_i, reg_b = robot.registry("inputs"), robot.registry("baked")
    for _ in range(states):
        q = robot.random_configuration(rng)
        v, a, tau = rng.uniform(-2, 2, robot.nv), rng.uniform(-5, 5, robot.nv), rng.uniform(-20, 20, robot.nv)
        qp = _pin_q(robot, model, q)
        ref_loaded = _pin_values(loaded, qp, v, a, tau, s.frame_id)
        ref = _pin_values(model, qp, v, a, tau, s.frame_id)
        record("mmgen inputs (payload 0.7 kg)", _mmgen_values(reg_i, q, v, a, tau, P), ref_loaded)
        record("mmgen baked", _mmgen_values(reg_b, q, v, a, tau, []), ref)
        if cpin is not None:
            pc = cpin["inputs"].params.copy()
            pc[-4:] = [mass, *cp]
            record("cpin inputs (payload 0.7 kg)", _cpin_values(cpin["inputs"], qp, v, a, tau, pc), ref_loaded)
            record("cpin baked", _cpin_values(cpin["baked"], qp, v, a, tau, []), ref)
        for rep, am in (adam or {}).items():
            want, (H, sj, vb, sd) = _adam_expected(model, qp, v, s.frame_id, rep)
            f = am.functions
            record(f"adam {rep}", {"M": f["M"](H, sj), "h": f["h"](H, sj, vb, sd), "J": f["J"](H, sj)}, want)
    return errs


# --------------------------------------------------------------------------
# counts

def _rnea_at_rest(f: ca.Function) -> ca.Function:
    """``rnea(q, qd, 0, p)``: mmgen's rnea with the acceleration 0, folded by CasADi and through cse."""
    q, qd, qdd, p = f.sx_in()
    out = f(q, qd, ca.SX.zeros(qdd.shape), p)
    return ca.Function("nle", [q, qd, p], ca.cse([out]), ["q", "qd", "p"], ["out"])


def _cpin_models(s: Subject) -> dict:
    from .cpin import cpin_functions_for_model
    payload = payload_of(s.robot, s.model)
    return {mode: cpin_functions_for_model(s.model, mode, payload=payload) for mode in ("inputs", "baked")}


def _adam_models(s: Subject) -> dict:
    from .adam import adam_functions
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / f"{s.name}.urdf"
        path.write_text(s.urdf)
        # Pinocchio's joint order (depth-first in file order) for adam's s.
        joints = [s.model.names[j] for j in range(2, s.model.njoints)]
        return {rep: adam_functions(path, joints, s.frame, rep, s.model.gravity.linear)
                for rep in ADAM_REPRESENTATIONS}


def _shape(robot: Robot) -> dict:
    """``depth`` (joints on the longest path from the free-flyer's body to a leaf) and ``base_children``."""
    tree = robot.spec.tree
    depth = []
    for b in tree:
        k, i = 0, b.parent
        while i >= 0:
            k, i = k + 1, tree[i].parent
        depth.append(k)
    return {"depth": max(depth), "base_children": sum(1 for b in tree if b.parent == 0)}


def measure_robot(s: Subject, seed: int = 3) -> tuple[dict, dict]:
    """Agreement, then operation counts, of one robot; returns ``(row, messages)``.

    ``messages`` holds "cpin" or "adam" -> why that baseline is missing here.

    Parameters
    ----------
    s : Subject
        The robot and its Pinocchio model.
    seed : int
        Of the random states of the agreement check.
    """
    from .adam import AdamUnavailable
    from .cpin import AnchorUnavailable
    msgs = {}
    t0 = time.perf_counter()
    reg = {mode: s.robot.registry(mode) for mode in ("inputs", "baked")}
    t1 = time.perf_counter()
    try:
        cpin = _cpin_models(s)
    except AnchorUnavailable as exc:
        msgs["cpin"], cpin = str(exc), None
    adam_error = None
    try:
        adam = _adam_models(s)
    except AdamUnavailable as exc:
        msgs["adam"], adam = str(exc), None
    except RuntimeError as exc:  # adam installed but failing on this robot: said in its row
        log.warning("adam fails on %s: %s", s.name, exc)
        adam, adam_error = None, str(exc).strip().splitlines()[-1][:300]
    errs = check_agreement(s, cpin, adam, seed)
    row = {"robot": s.name, "kind": s.kind, "nq": s.robot.nq, "nv": s.robot.nv, "joints": s.robot.n,
           "frame": s.frame, "agreement": errs, "derive_s": t1 - t0, **_shape(s.robot),
           "payload_joint": s.model.names[payload_of(s.robot, s.model)[0]]}
    row["ops"] = {mode: {"mmgen": {k: op_count(reg[mode][k].function) for k in FUNCTIONS},
                         "cpin": None if cpin is None else {k: op_count(cpin[mode].functions[k]) for k in FUNCTIONS}}
                  for mode in ("inputs", "baked")}
    row["cpin_conventions"] = None if cpin is None else cpin["inputs"].conventions
    row["adam_ops"] = None if adam is None else {rep: am.ops() for rep, am in adam.items()}
    row["adam_error"] = adam_error
    row["mmgen_vs_adam"] = {"M": row["ops"]["baked"]["mmgen"]["M"], "rnea": row["ops"]["baked"]["mmgen"]["rnea"],
                            "rnea_at_rest": op_count(_rnea_at_rest(reg["baked"]["rnea"].function)),
                            "J": op_count(reg["baked"]["frames_jacobian"].function)}
    return row, msgs


# --------------------------------------------------------------------------
# per call

def floating_call_cases(s: Subject, seed: int = 5) -> list[Case]:
    """Per-call cases of ``dyn.M``, ``dyn.rnea``, ``dyn.fd`` beside ``pin.crba``, ``pin.rnea``, ``pin.aba``.

    mmgen's compiled C (inputs and baked mode) and Pinocchio's algorithms on its model of the same URDF,
    each checked against Pinocchio before it is timed. Pinocchio is called as its users call it: a
    ``Data`` made once, the configuration converted once, the arrays made outside the timing;
    ``pin.crba`` fills the upper triangle (the check mirrors it, outside the timing).

    Parameters
    ----------
    s : Subject
        The robot and its Pinocchio model.
    seed : int
        Of the random state.
    """
    import pinocchio as pin

    from .cases import Case, agree
    rng = np.random.default_rng([seed, s.robot.nv])
    robot, model = s.robot, s.model
    data = model.createData()
    q = robot.random_configuration(rng)
    v, a = rng.uniform(-2, 2, robot.nv), rng.uniform(-5, 5, robot.nv)
    tau = rng.uniform(-20, 20, robot.nv)
    qp = _pin_q(robot, model, q)
    dyn = robot.dynamics(backend="c")
    dyn_b = robot.dynamics("baked", backend="c")

    def crba_full():
        M = pin.crba(model, model.createData(), qp)
        return np.triu(M) + np.triu(M, 1).T

    impls = {
        "mmgen C (Python)": {"M": lambda: dyn.M(q), "rnea": lambda: dyn.rnea(q, v, a), "fd": lambda: dyn.fd(q, v, tau)},
        "mmgen C baked (Python)": {"M": lambda: dyn_b.M(q), "rnea": lambda: dyn_b.rnea(q, v, a),
                                   "fd": lambda: dyn_b.fd(q, v, tau)},
        "Pinocchio (Python)": {"M": lambda: pin.crba(model, data, qp), "rnea": lambda: pin.rnea(model, data, qp, v, a),
                               "fd": lambda: pin.aba(model, data, qp, v, tau)},
    }
    reference = {"M": crba_full, "rnea": lambda: pin.rnea(model, model.createData(), qp, v, a).copy(),
                 "fd": lambda: pin.aba(model, model.createData(), qp, v, tau).copy()}
    checked = {"Pinocchio (Python)": {"M": crba_full}}
    cases = []
    for fn in CALLS:
        for impl, fns in impls.items():
            res = checked.get(impl, {}).get(fn, fns[fn])
            note = {"Pinocchio (Python)": "pre-created Data, configuration converted once"
                    + (" (crba: upper triangle)" if fn == "M" else ""),
                    "mmgen C (Python)": "inputs mode, default p"}.get(impl, "p compiled in")
            cases.append(Case(f"{s.name} per call: {fn}", impl, fns[fn],
                              lambda res=res, ref=reference[fn], w=f"{s.name} {fn} {impl}": agree(w, res(), ref()),
                              note=note))
    return cases


def time_interleaved(cases: list[Case], repeats: int, min_time: float = 0.01) -> list:
    """Check every case, then time them in turn, round after round (on a shared machine each sees the same load).

    Parameters
    ----------
    cases : list of Case
    repeats : int
        Rounds; in each, every case runs a batch of calls lasting about ``min_time`` s.
    min_time : float

    Returns
    -------
    list of mmgen.bench.suite.Row
        Median, min and max over the rounds of the seconds per call, in the order of ``cases``.
    """
    from .cases import Row
    batch = []
    for c in cases:
        c.check()
        c.call()
        t0 = time.perf_counter()
        c.call()
        batch.append(max(1, int(min_time / max(time.perf_counter() - t0, 1e-9))))
    samples = [[] for _ in cases]
    for _ in range(repeats):
        for i, c in enumerate(cases):
            fn, k = c.call, batch[i]
            t0 = time.perf_counter()
            for _ in range(k):
                fn()
            samples[i].append((time.perf_counter() - t0) / k)
    return [Row(c.group, c.name, float(np.median(x)), float(np.min(x)), float(np.max(x)), c.note)
            for c, x in zip(cases, samples)]


# --------------------------------------------------------------------------
# the section

def floating_section(quick: bool = False, *, robots=None, cold: bool = True, per_call: bool = True,
                     seed: int = 3) -> dict:
    """Measure the floating-base section (see the module docstring).

    Parameters
    ----------
    quick : bool
        Without talos_reduced and the trees beyond 12 DOF; fewer timing repeats; the cold build of
        solo12 only.
    robots : iterable of str or None
        Only these robots (names of :data:`FLOATING_ROBOTS` and ``ftree<dof>``).
    cold : bool
        Time cold builds in fresh processes (solo12 and talos_reduced, where measured; also anymal and
        the largest tree in a full run).
    per_call : bool
        Time solo12's calls against Pinocchio's (where solo12 is measured).
    seed : int
        Seed of the agreement states.

    Returns
    -------
    dict
        ``rows`` (per robot: ``agreement``, ``ops`` per mode with ``mmgen`` and ``cpin`` counts,
        ``adam_ops`` per representation, ``mmgen_vs_adam``), ``cold_builds`` (robot -> the fields of
        :func:`mmgen.bench.scaling.cold_build`), ``per_call`` (rows of :class:`mmgen.bench.suite.Row`
        as dicts, from :func:`time_interleaved`), ``load_before`` and ``load_after`` (the load averages
        at the start and the end), ``messages`` (baseline -> why it is missing), ``quick``; or ``skipped`` with the
        reason when Pinocchio is not installed.
    """
    try:
        import pinocchio  # noqa: F401
    except ImportError as exc:
        log.warning("floating section skipped: Pinocchio is its reference (pip install pin): %s", exc)
        return {"skipped": f"Pinocchio is not installed ({exc}); pip install '.[test]'", "quick": quick}
    from dataclasses import asdict

    from .scaling import cold_build
    out = {"quick": quick, "rows": [], "cold_builds": {}, "per_call": [], "messages": {},
           "load_before": list(os.getloadavg())}
    subs = subjects(quick, robots)
    for s in subs:
        log.info("floating: %s (nv %d)", s.name, s.robot.nv)
        row, msgs = measure_robot(s, seed)
        for k, m in msgs.items():
            if k not in out["messages"]:
                log.warning("floating section without %s: %s", k, m)
                out["messages"][k] = m
        out["rows"].append(row)
    if per_call:
        for s in subs:
            if s.name == "solo12":
                log.info("floating: per call, %s", s.name)
                out["per_call"] = [asdict(r) for r in time_interleaved(floating_call_cases(s), 15 if quick else 41)]
    if cold:
        want = {"solo12"} if quick else {"solo12", "anymal", "talos_reduced", f"ftree{TREE_DOFS[-1]}"}
        for s in subs:
            if s.name in want and s.load:
                log.info("floating: cold build, %s", s.name)
                out["cold_builds"][s.name] = cold_build(s.load)
    out["load_after"] = list(os.getloadavg())
    return out
