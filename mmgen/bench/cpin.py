"""The "cpin" anchor: Pinocchio's own algorithms evaluated on CasADi SX.

The PyPI ``pin`` wheel has no ``pinocchio.casadi`` module, so the anchor is
a small C++ program (``codegen_templates/cpp/cpin_anchor.cpp``) compiled on
demand against the headers that the wheels ship: Pinocchio's under
``cmeel.prefix/include`` (``pin``), Eigen's (``cmeel-eigen``, or Debian's
``libeigen3-dev``), and CasADi's headers and library (``casadi``). It is
built once into mmgen's cache (about 8 minutes on 2 cores) and reused.

:func:`cpin_functions` hands the program a robot as Pinocchio reads it (the
robot's URDF export, so joints, frames and inertias are Pinocchio's own
reading), and loads back the SX functions of ``crba``, ``rnea``, ``aba``,
``nonLinearEffects``, ``computeGeneralizedGravity`` and
``computeCoriolisMatrix``, with every inertia and gravity as inputs as in
mmgen's ``inputs`` mode; ``crba`` and ``aba`` are kept in whichever of
Pinocchio's LOCAL or WORLD conventions needs fewer operations. Their
outputs pass through ``casadi.cse`` like mmgen's.

:func:`cpin_functions_for_model` does the same for a plain Pinocchio
``Model`` (say ``pin.buildModelFromUrdf(path, pin.JointModelFreeFlyer())``),
with its inertias as given and, optionally, a point-mass payload on one
joint's body (as mmgen's); there ``q`` is Pinocchio's own
configuration vector (``nq`` entries: a free-flyer's ``x y z qx qy qz qw``)
and ``qd``, ``qdd``, ``tau`` have ``nv``. Besides the 1-DOF joint models the
anchor rebuilds Pinocchio's free-flyer, spherical and planar joints.

Where a piece is missing (no C++ compiler, no Eigen headers, no Pinocchio
headers), :class:`AnchorUnavailable` says which, once, and the benchmarks
skip the anchor.
"""

from __future__ import annotations

import hashlib
import logging
import os
import shutil
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

import casadi as ca
import numpy as np

from ..codegen.build import cache_dir
from ..codegen.templates import template_dir
from ..functions.registry import op_count
from ..model.geometry import rpy_to_matrix

log = logging.getLogger(__name__)

__all__ = ["AnchorUnavailable", "CpinModel", "anchor_binary", "cpin_functions", "cpin_functions_for_model",
           "cpin_registry", "model_text", "model_text_from_pinocchio"]

#: Compile definitions of Pinocchio's CMake target (boost.variant of 25 joint types,
#: and the explicit template instantiations of the ``pin`` wheel's library).
DEFINES = ("-DBOOST_MPL_LIMIT_LIST_SIZE=30", "-DBOOST_MPL_LIMIT_VECTOR_SIZE=30",
           "-DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS", "-DBOOST_FUSION_INVOKE_MAX_ARITY=12",
           "-DPINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION")
CXXFLAGS = ("-std=c++17", "-O1")

#: Pinocchio joint models the anchor rebuilds (``JointModel<kind>``): the 1-DOF ones, and the free-flyer
#: (q = x y z qx qy qz qw, v = linear and angular velocity in the joint frame), spherical (q a unit
#: quaternion qx qy qz qw, v the angular velocity) and planar (q = x y cos sin, v = vx vy wz) joints.
KINDS = ("RX", "RY", "RZ", "RUBX", "RUBY", "RUBZ", "RevoluteUnaligned", "RevoluteUnboundedUnaligned",
         "PX", "PY", "PZ", "PrismaticUnaligned", "FreeFlyer", "Spherical", "Planar")
_SHORT = {"RevoluteUnaligned": "RU", "RevoluteUnboundedUnaligned": "RUBU", "PrismaticUnaligned": "PU",
          "FreeFlyer": "FF", "Spherical": "SPH", "Planar": "PLANAR"}
_HEADER = "# parent kind axis(3) R(9, row-major) p(3) mass com(3) I_com(xx xy yy xz yz zz)"


class AnchorUnavailable(RuntimeError):
    """The cpin anchor cannot be built here; the message names what is missing."""


def _prefixes() -> list[Path]:
    """``cmeel.prefix`` folders on the path (where the ``pin`` and ``cmeel-eigen`` wheels install)."""
    out = []
    for p in sys.path:
        c = Path(p) / "cmeel.prefix"
        if c.is_dir() and c not in out:
            out.append(c)
    return out


def _toolchain() -> tuple[str, list[str], list[str]]:
    """(C++ compiler, include flags, link flags), or AnchorUnavailable naming the missing piece."""
    cxx = os.environ.get("CXX") or shutil.which("g++") or shutil.which("c++") or shutil.which("clang++")
    if not cxx:
        raise AnchorUnavailable("no C++ compiler (g++, c++ or clang++; or set CXX)")
    prefixes = _prefixes()
    pin_inc = next((p / "include" for p in prefixes if (p / "include" / "pinocchio" / "fwd.hpp").is_file()), None)
    if pin_inc is None:
        raise AnchorUnavailable("no Pinocchio headers (the PyPI 'pin' wheel installs them under cmeel.prefix)")
    eigen = next((d for d in [p / "include" / "eigen3" for p in prefixes] + [Path("/usr/include/eigen3")]
                  if (d / "Eigen" / "Core").is_file()), None)
    if eigen is None:
        raise AnchorUnavailable("no Eigen headers (pip install cmeel-eigen, or apt-get install libeigen3-dev)")
    cas = Path(ca.__file__).parent
    if not (cas / "include" / "casadi" / "casadi.hpp").is_file():
        raise AnchorUnavailable(f"no CasADi headers in {cas / 'include'}")
    lib = pin_inc.parent / "lib"
    incs = [f"-I{pin_inc}", f"-I{eigen}", f"-I{cas / 'include'}"]
    links = [f"-L{cas}", "-lcasadi", f"-L{lib}", "-lpinocchio_default",
             f"-Wl,-rpath,{cas}", f"-Wl,-rpath,{lib}"]
    return cxx, incs, links


#: What the one-time anchor build takes on 2 cores (said before it starts; measured 7.5 minutes with the
#: derivative algorithms, 2.5-3 without).
ANCHOR_BUILD_MINUTES = "about 8 minutes"


def _anchor_build():
    """(source, compiler, include flags, link flags, Pinocchio version, cached binary path) of the anchor."""
    cxx, incs, links = _toolchain()
    src = (template_dir() / "cpp" / "cpin_anchor.cpp").read_text()
    try:
        import pinocchio
        pin_version = pinocchio.__version__
    except ImportError:  # pragma: no cover - the headers come with the wheel
        pin_version = "?"
    key = hashlib.sha256("\0".join([src, cxx, *incs, *links, *DEFINES, *CXXFLAGS, pin_version,
                                    ca.__version__]).encode()).hexdigest()[:24]
    return src, cxx, incs, links, pin_version, cache_dir() / "cpin" / key / "cpin_anchor"


def anchor_is_built() -> bool | None:
    """Whether the anchor program is in the cache already.

    Returns
    -------
    bool or None
        None where it cannot be built (no C++ compiler or headers), which the suite reports when it skips
        the anchor's rows.
    """
    try:
        return _anchor_build()[-1].is_file()
    except AnchorUnavailable:
        return None


def anchor_binary() -> Path:
    """The compiled anchor program, built into the cache on first use.

    Returns
    -------
    Path

    Raises
    ------
    AnchorUnavailable
        When the compiler, the headers or the build fail (the message says which).
    """
    src, cxx, incs, links, pin_version, dest = _anchor_build()
    if dest.is_file():
        return dest
    dest.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=dest.parent) as tmp:
        cpp = Path(tmp) / "cpin_anchor.cpp"
        cpp.write_text(src)
        out = Path(tmp) / "cpin_anchor"
        log.warning("building the cpin anchor (Pinocchio %s on CasADi SX), once: %s", pin_version,
                    ANCHOR_BUILD_MINUTES)
        r = subprocess.run([cxx, *CXXFLAGS, *DEFINES, *incs, str(cpp), "-o", str(out), *links],
                           capture_output=True, text=True)
        if r.returncode != 0:
            raise AnchorUnavailable(f"the cpin anchor did not compile ({cxx}):\n{r.stderr[-3000:]}")
        os.replace(out, dest)  # atomic: a concurrent build of the same key writes the same program
    return dest


def _joint_lines(m, axis_of) -> list[str]:
    """One anchor line per joint of Pinocchio model ``m``; ``axis_of(jid)`` gives an unaligned joint's axis."""
    lines = []
    for jid in range(1, m.njoints):
        kind = m.joints[jid].shortname().removeprefix("JointModel")
        if kind not in KINDS:
            raise ValueError(f"joint {m.names[jid]!r}: Pinocchio joint model {kind} is not rebuilt by the anchor")
        axis = np.zeros(3)
        if kind.endswith("Unaligned"):
            axis = np.asarray(axis_of(jid), float)
            axis /= np.linalg.norm(axis)
        pl = m.jointPlacements[jid]
        I = m.inertias[jid]
        J = I.inertia
        vals = [*axis, *pl.rotation.ravel(), *pl.translation, I.mass, *I.lever,
                J[0, 0], J[0, 1], J[1, 1], J[0, 2], J[1, 2], J[2, 2]]
        lines.append(f"{m.parents[jid]} {_SHORT.get(kind, kind)} " + " ".join(repr(float(v)) for v in vals))
    return lines


def model_text(ref) -> str:
    """The anchor's model description of a Pinocchio model: one line per joint.

    Parameters
    ----------
    ref : mmgen.bench.pinocchio.PinRef
        Pinocchio's model of the robot, with its link inertias set (without the payload).

    Returns
    -------
    str
        Lines ``payload <joint> m cx cy cz`` (the payload in that joint's frame), ``gravity gx gy gz``,
        then one line per joint.
    """
    m = ref.model
    robot = ref.robot
    spec = robot.spec
    if spec.mimics:
        # Pinocchio's aba refuses mimic joints, and the anchor's joint list has no coupling.
        raise ValueError(f"{robot.name}: the cpin anchor does not model mimic joints "
                         f"({', '.join(m.joint.name for m in spec.mimics)})")
    d = robot.layout.decode(robot.params)
    cp = np.array(spec.end_effector.xyz) + rpy_to_matrix(spec.end_effector.rpy) @ d.payload_offset
    lines = [_HEADER,
             f"payload {ref.jid[spec.ee_index]} " + " ".join(repr(float(v)) for v in (d.payload_mass, *cp)),
             "gravity " + " ".join(repr(float(v)) for v in d.gravity)]

    def axis_of(jid):
        # The robot's own axis, by name (Pinocchio's generic joint model hides it in Python).
        return robot.spec.joints[robot.joint_names.index(m.names[jid])].axis

    return "\n".join(lines + _joint_lines(m, axis_of)) + "\n"


def _pin_axis(m, jid) -> np.ndarray:
    """The axis of an unaligned 1-DOF joint of a plain Pinocchio model."""
    joint = m.joints[jid].extract()
    axis = getattr(joint, "axis", None)
    if axis is not None:
        return np.asarray(axis, float)
    # Python bindings without the axis (the unbounded unaligned joint): read it off the motion subspace.
    import pinocchio as pin
    jd = m.joints[jid].createData()
    m.joints[jid].calc(jd, pin.neutral(m))
    S = np.asarray(jd.S).ravel()
    return S[3:] if np.abs(S[3:]).max() > 0 else S[:3]


def model_text_from_pinocchio(model, gravity=None, payload=None) -> str:
    """The anchor's model description of a plain Pinocchio model, with its inertias as given.

    Parameters
    ----------
    model : pinocchio.Model
        E.g. ``pin.buildModelFromUrdf(path, pin.JointModelFreeFlyer())``; joint models among :data:`KINDS`.
    gravity : (3,) array_like or None
        m/s^2 in world axes; default the model's (Pinocchio's default is (0, 0, -9.81)).
    payload : (int, float, (3,) array_like) or None
        ``(joint id, mass in kg, position in m in that joint's frame)``: a point mass added to that joint's
        body (an input of ``p`` in ``inputs`` mode, as mmgen's payload); None: no payload line.

    Returns
    -------
    str
        ``configuration pinocchio`` (q is Pinocchio's own configuration vector), ``gravity gx gy gz``, the
        ``payload <joint> m cx cy cz`` line where a payload is given, then one line per joint.

    Raises
    ------
    ValueError
        For a joint model the anchor does not rebuild (mimic joints among them).
    """
    g = np.asarray(model.gravity.linear if gravity is None else gravity, float).reshape(3)
    lines = [_HEADER, "configuration pinocchio", "gravity " + " ".join(repr(float(v)) for v in g)]
    if payload is not None:
        jid, mass, c = _payload(model, payload)
        lines.append(f"payload {jid} " + " ".join(repr(float(v)) for v in (mass, *c)))
    return "\n".join(lines + _joint_lines(model, lambda jid: _pin_axis(model, jid))) + "\n"


def _payload(model, payload) -> tuple[int, float, np.ndarray]:
    """``(joint id, mass, position)`` of a payload argument, checked against the model."""
    jid, mass, c = payload
    jid, c = int(jid), np.asarray(c, float).reshape(3)
    if not 1 <= jid < model.njoints:
        raise ValueError(f"payload joint {jid} is not a joint of the model (1..{model.njoints - 1})")
    return jid, float(mass), c


@dataclass(frozen=True)
class CpinModel:
    """Pinocchio's algorithms of one robot as CasADi functions.

    Attributes
    ----------
    functions : dict of str -> casadi.Function
        ``M`` (crba), ``rnea``, ``fd`` (aba), ``nle``, ``g``, ``C``
        (computeCoriolisMatrix), ``Cqd`` (nle - g); inputs named like mmgen's
        (``q``, ``qd``, ``qdd``/``tau``, ``p``), in Pinocchio's joint order.
    params : (10 nb + 7,) or (10 nb + 3,) array
        The anchor's ``p``: the robot's link inertias (mass, com, inertia
        about the com: xx xy yy xz yz zz per body), gravity, and the payload
        (mass, position in the frame of the joint that carries it) where the
        model has one (for :func:`cpin_functions_for_model`, where a payload
        is given).
        Empty in ``baked`` mode.
    order : (n,) array of int
        Pinocchio's velocity index of each mmgen joint (for a plain
        Pinocchio model, ``arange(nv)``).
    conventions : dict of str -> str
        ``"LOCAL"`` or ``"WORLD"`` for ``M`` and ``fd``: the cheaper one.
    """

    functions: dict
    params: np.ndarray
    order: np.ndarray
    conventions: dict

    def ops(self) -> dict:
        """Operation counts of every function (as :func:`mmgen.functions.op_count`)."""
        return {k: op_count(f) for k, f in self.functions.items()}


def _cse(f: ca.Function, name: str) -> ca.Function:
    ins = f.sx_in()
    return ca.Function(name, ins, ca.cse(f.call(ins)), f.name_in(), f.name_out())


def _run_anchor(text: str, mode: str, label: str) -> dict:
    """The anchor's functions of one model description, through ``casadi.cse``."""
    exe = anchor_binary()
    with tempfile.TemporaryDirectory() as tmp:
        (Path(tmp) / "model.txt").write_text(text)
        argv = [str(exe), str(Path(tmp) / "model.txt"), tmp] + (["baked"] if mode == "baked" else [])
        r = subprocess.run(argv, capture_output=True, text=True)
        if r.returncode != 0:
            raise AnchorUnavailable(f"the cpin anchor failed on {label}: {r.stderr.strip()[-2000:]}")
        raw = {p.stem: ca.Function.load(str(p)) for p in Path(tmp).glob("*.casadi")}
    return {k: _cse(f, k) for k, f in raw.items()}


def _assemble(fs: dict, nb: int, mode: str) -> tuple[dict, dict]:
    """(functions, conventions): the anchor's functions under mmgen's names, and ``Cqd``."""
    conv = {}
    out = {}
    for mine, theirs in (("M", "crba"), ("fd", "aba")):
        loc, wor = fs[f"{theirs}_local"], fs[f"{theirs}_world"]
        pick = "LOCAL" if op_count(loc) <= op_count(wor) else "WORLD"
        conv[mine] = pick
        chosen = loc if pick == "LOCAL" else wor  # already through cse: only the name changes
        out[mine] = ca.Function(mine, chosen.sx_in(), chosen.call(chosen.sx_in()), chosen.name_in(),
                                chosen.name_out())
    out["rnea"], out["g"], out["C"], out["nle"] = fs["rnea"], fs["g"], fs["coriolis"], fs["nle"]
    out["rnea_derivatives"], out["fd_derivatives"] = fs["rnea_derivatives"], fs["aba_derivatives"]
    nle = out["nle"]
    # q has nq entries where the model has multi-DOF joints (or Pinocchio's own configuration), qd nv.
    q, qd, p = (ca.SX.sym(k, nle.numel_in(i)) for i, k in enumerate(("q", "qd", "p")))
    if mode == "inputs":
        # C(q, qd) qd as a Pinocchio user gets it without paying for gravity twice: nonLinearEffects
        # with the gravity inputs at 0 (CasADi drops the zero terms).
        p0 = ca.vertcat(p[:10 * nb], ca.SX.zeros(3), p[10 * nb + 3:])
        cqd = nle(q, qd, p0)
    else:  # gravity is a number here: subtract it
        cqd = nle(q, qd, p) - out["g"](q, p)
    out["Cqd"] = ca.Function("Cqd", [q, qd, p], ca.cse([cqd]), ["q", "qd", "p"], ["out"])
    return out, conv


def _inertia_params(m) -> list[float]:
    """The anchor's 10 inertia inputs of every joint's body of Pinocchio model ``m``."""
    params = []
    for jid in range(1, m.njoints):
        I = m.inertias[jid]
        J = I.inertia
        params += [I.mass, *I.lever, J[0, 0], J[0, 1], J[1, 1], J[0, 2], J[1, 2], J[2, 2]]
    return params


def cpin_functions(robot, mode: str = "inputs") -> CpinModel:
    """Build (once) and run the anchor on ``robot``.

    Parameters
    ----------
    robot : mmgen.Robot
    mode : {"inputs", "baked"}
        ``baked``: the robot's inertias, gravity and payload are numbers and ``p`` is empty.

    Returns
    -------
    CpinModel

    Raises
    ------
    AnchorUnavailable
        Where the anchor cannot be built or run.
    """
    from .pinocchio import PinRef

    if mode not in ("inputs", "baked"):
        raise ValueError(f"mode must be 'inputs' or 'baked', got {mode!r}")
    ref = PinRef(robot)
    # The link inertias without the payload: the anchor adds the payload itself, as an input.
    ref.set_params(robot.layout.with_payload(robot.params, 0.0))
    m = ref.model
    out, conv = _assemble(_run_anchor(model_text(ref), mode, robot.name), m.njoints - 1, mode)
    params = _inertia_params(m)
    spec = robot.spec
    d = robot.layout.decode(robot.params)
    params += list(d.gravity)
    R_ee = rpy_to_matrix(spec.end_effector.rpy)
    params += [d.payload_mass, *(np.array(spec.end_effector.xyz) + R_ee @ d.payload_offset)]
    return CpinModel(out, np.array(params) if mode == "inputs" else np.zeros(0), ref.iv.copy(), conv)


def cpin_functions_for_model(model, mode: str = "inputs", gravity=None, payload=None) -> CpinModel:
    """Build (once) and run the anchor on a plain Pinocchio model, e.g. a floating-base robot.

    Parameters
    ----------
    model : pinocchio.Model
        E.g. ``pin.buildModelFromUrdf(path, pin.JointModelFreeFlyer())``: its joints (free-flyer,
        spherical, planar and the 1-DOF models of :data:`KINDS`), placements and inertias as given.
    mode : {"inputs", "baked"}
        ``inputs``: every body's inertia and gravity are the input ``p`` (:attr:`CpinModel.params` holds the
        model's values); ``baked``: they are numbers and ``p`` is empty.
    gravity : (3,) array_like or None
        m/s^2 in world axes; default the model's.
    payload : (int, float, (3,) array_like) or None
        ``(joint id, mass in kg, position in m in that joint's frame)``: a point mass on that joint's body,
        as mmgen's payload (for an mmgen robot, the end-effector body's joint and mmgen's payload
        position there); in ``inputs`` mode its mass and position are the last four entries of ``p``.
        None: no payload (and no payload entries in ``p``).

    Returns
    -------
    CpinModel
        Functions of Pinocchio's configuration ``q`` (``model.nq``: a free-flyer's position in m and unit
        quaternion qx qy qz qw first) and of ``qd``, ``qdd``, ``tau`` (``model.nv``: a free-flyer's
        linear and angular velocity in its own frame first), in Pinocchio's joint order; ``order`` is
        ``arange(nv)``. Outputs as Pinocchio's: ``M`` (nv, nv), ``C`` (nv, nv), the vectors (nv,).

    Raises
    ------
    AnchorUnavailable
        Where the anchor cannot be built or run.
    ValueError
        For a joint model the anchor does not rebuild.
    """
    if mode not in ("inputs", "baked"):
        raise ValueError(f"mode must be 'inputs' or 'baked', got {mode!r}")
    g = np.asarray(model.gravity.linear if gravity is None else gravity, float).reshape(3)
    text = model_text_from_pinocchio(model, g, payload)
    out, conv = _assemble(_run_anchor(text, mode, model.name or "a Pinocchio model"), model.njoints - 1, mode)
    extra = [] if payload is None else [_payload(model, payload)[1], *_payload(model, payload)[2]]
    params = np.array(_inertia_params(model) + list(g) + extra) if mode == "inputs" else np.zeros(0)
    return CpinModel(out, params, np.arange(model.nv), conv)


def _param_map(robot, ref_model) -> ca.Function:
    """The anchor's parameter vector (link inertias per Pinocchio joint, gravity, payload) from mmgen's p."""
    from ..model.params import gravity_param, link_param, payload_param
    lay = robot.layout
    spec = robot.spec
    p = ca.SX.sym("p", len(lay))

    def val(name):
        return p[lay.index(name)]

    out = []
    for jid in range(1, ref_model.njoints):
        lk = spec.joints[robot.joint_names.index(ref_model.names[jid])].link
        if lk.massless:
            out += [0.0] * 10
            continue
        out += [val(link_param(lk.name, k)) for k in ("mass", "com_x", "com_y", "com_z",
                                                       "ixx", "ixy", "iyy", "ixz", "iyz", "izz")]
    out += [val(gravity_param(a)) for a in "xyz"]
    R_ee = rpy_to_matrix(spec.end_effector.rpy)
    off = ca.vertcat(*(val(payload_param(f"offset_{a}")) for a in "xyz"))
    cp = ca.DM(list(spec.end_effector.xyz)) + ca.DM(R_ee) @ off
    out += [val(payload_param("mass")), cp[0], cp[1], cp[2]]
    return ca.Function("cpin_params", [p], [ca.vertcat(*out)], ["p"], ["p_cpin"])


def cpin_registry(robot, cm: CpinModel | None = None):
    """The dynamics registry of mmgen with ``M``, ``Cqd``, ``g`` and ``fd`` computed by cpin.

    The replaced functions keep mmgen's signatures (joint order, parameter
    vector), so controllers and closed-loop steps built on this registry
    run the same plant and laws on Pinocchio's algorithms: the "cpin-built
    step" of the benchmarks. Friction, Jacobian and fk stay mmgen's.

    Parameters
    ----------
    robot : mmgen.Robot
    cm : CpinModel or None
        From :func:`cpin_functions` (computed when None).

    Returns
    -------
    mmgen.functions.Registry
        Dynamics followed by the NTSMC, CTC and PID laws built on it.
    """
    from ..controllers.laws import build_controllers
    from ..functions.registry import Entry, Registry
    from .pinocchio import PinRef

    cm = cm or cpin_functions(robot)
    n = robot.n
    pmap = _param_map(robot, PinRef(robot).model)
    base = robot.registry()
    iv = [int(k) for k in cm.order]
    perm = ca.DM.zeros(n, n)  # (mmgen vector) = perm @ (Pinocchio vector)
    for i, k in enumerate(iv):
        perm[i, k] = 1.0
    entries = []
    for name, e in base.items():
        if name not in ("M", "Cqd", "g", "fd"):
            entries.append(e)
            continue
        f = e.function
        ins = f.sx_in()
        named = dict(zip(f.name_in(), ins))
        pp = pmap(named["p"])
        to_pin = {k: perm.T @ v for k, v in named.items() if k != "p"}
        if name == "M":
            out = perm @ cm.functions["M"](to_pin["q"], pp) @ perm.T
        elif name == "Cqd":
            out = perm @ cm.functions["Cqd"](to_pin["q"], to_pin["qd"], pp)
        elif name == "g":
            out = perm @ cm.functions["g"](to_pin["q"], pp)
        else:
            out = perm @ cm.functions["fd"](to_pin["q"], to_pin["qd"], to_pin["tau"], pp)
        g = ca.Function(name, ins, ca.cse([out]), f.name_in(), f.name_out())
        entries.append(Entry(g, f"{e.doc} (cpin)", e.inputs, e.outputs))
    dyn = Registry(entries)
    return dyn.merged(build_controllers(dyn, n))
