"""adam-robotics as a floating-base baseline: its CasADi rigid-body algorithms.

`adam <https://github.com/ami-iit/ADAM>`_ (PyPI ``adam-robotics``, CasADi
backend from the ``casadi`` extra) reads a URDF and builds symbolic
floating-base dynamics: the mass matrix (CRBA), the bias force
``h = C(q, v) v + g(q)`` (RNEA with zero acceleration) and frame Jacobians.
:func:`adam_functions` wraps them as CasADi SX functions passed through
``casadi.cse`` like mmgen's, so their :func:`mmgen.functions.op_count` is
comparable with mmgen's and the cpin anchor's.

adam's inputs are the base pose as a 4x4 homogeneous transform ``H`` (base
link frame to world), the joint positions ``s`` in the order of the joint
list it is given, the base velocity ``v_b`` (linear, angular: 6) and the
joint velocities ``s_dot``. The base velocity is in adam's frame-velocity
representation: ``"mixed"`` (adam's default: velocity of the base origin and
angular velocity, both in world axes) or ``"body"`` (both in the base frame:
Pinocchio's free-flyer ``v[:6]``, so that M, h and a LOCAL frame Jacobian
agree with Pinocchio's with no conversion). :func:`adam_inputs` converts a
Pinocchio free-flyer state (``q = x y z qx qy qz qw``, ``v`` in the base
frame) to adam's inputs in either representation.

adam is optional: without it, :func:`adam_functions` raises
:class:`AdamUnavailable`, and the rest of mmgen works as before.
"""

from __future__ import annotations

import importlib
import logging
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import casadi as ca
import numpy as np

from ..functions.registry import op_count

log = logging.getLogger(__name__)

__all__ = ["REPRESENTATIONS", "AdamModel", "AdamUnavailable", "adam_functions", "adam_inputs"]

#: adam's frame-velocity representations by the short names used here.
REPRESENTATIONS = {"mixed": "MIXED_REPRESENTATION", "body": "BODY_FIXED_REPRESENTATION",
                   "inertial": "INERTIAL_FIXED_REPRESENTATION"}


class AdamUnavailable(ImportError):
    """adam-robotics (with its CasADi backend) is not installed; the message says what to install."""


def _adam():
    """``(adam.casadi, adam.Representations)``, or AdamUnavailable."""
    try:
        adam_casadi = importlib.import_module("adam.casadi")
        representations = importlib.import_module("adam").Representations
    except ImportError as exc:
        # adam.casadi also imports liecasadi, which only the "casadi" extra brings.
        raise AdamUnavailable(f"the adam baseline needs adam-robotics with its CasADi backend "
                              f"(pip install 'adam-robotics[casadi]>=0.5'): {exc}") from exc
    return adam_casadi, representations


def _normalized_urdf(urdf: str | Path) -> str:
    """The URDF's text with the defaults the URDF spec gives written out.

    adam 0.5.0 reads ``<inertial>`` and ``<joint>`` origins and joint axes
    unconditionally, and fails on URDFs that omit them (the ANYmal B of
    example-robot-data has inertials without an origin). The spec's defaults
    are the identity pose and the x axis; writing them out changes nothing
    for a URDF that has them.
    """
    root = ET.fromstring(Path(urdf).read_text())
    added = 0
    for parent in [*root.iter("inertial"), *root.iter("joint")]:
        if parent.find("origin") is None:
            ET.SubElement(parent, "origin")
            added += 1
    for parent in root.iter("joint"):
        if parent.get("type") not in ("fixed", "floating", "planar") and parent.find("axis") is None:
            ET.SubElement(parent, "axis", xyz="1 0 0")
            added += 1
    for origin in root.iter("origin"):
        for key in ("xyz", "rpy"):
            if origin.get(key) is None:
                origin.set(key, "0 0 0")
                added += 1
    if added:
        log.debug("%s: wrote out %d URDF defaults for adam", urdf, added)
    return ET.tostring(root, encoding="unicode")


@dataclass(frozen=True)
class AdamModel:
    """adam's floating-base algorithms of one robot as CasADi functions.

    Attributes
    ----------
    functions : dict of str -> casadi.Function
        ``M`` (H, s) -> (6 + n, 6 + n) mass matrix; ``h`` (H, s, v_b, s_dot)
        -> (6 + n,) bias force, N and N m; ``J`` (H, s) -> (6, 6 + n) Jacobian
        of ``frame`` (rows linear, angular), where a frame was asked for.
        ``H`` is (4, 4), ``s`` and ``s_dot`` (n,) in rad (m for prismatic
        joints) and rad/s, ``v_b`` (6,) in m/s and rad/s.
    joints : tuple of str
        The joint order of ``s``, ``s_dot`` and of the last n rows and
        columns.
    representation : str
        ``"mixed"``, ``"body"`` or ``"inertial"``: the frame of ``v_b``,
        of the first six rows of M and h, and of J's velocity.
    frame : str or None
        The link whose Jacobian is ``J``.
    gravity : (3,) array
        m/s^2, in world axes.
    """

    functions: dict
    joints: tuple
    representation: str
    frame: str | None
    gravity: np.ndarray

    def ops(self) -> dict:
        """Operation counts of every function (as :func:`mmgen.functions.op_count`)."""
        return {k: op_count(f) for k, f in self.functions.items()}


def _cse(f: ca.Function, name: str, names_in: Sequence[str]) -> ca.Function:
    ins = f.sx_in()
    return ca.Function(name, ins, ca.cse(f.call(ins)), list(names_in), ["out"])


def adam_functions(urdf: str | Path, joints: Sequence[str], frame: str | None = None,
                   representation: str = "mixed", gravity=(0.0, 0.0, -9.81)) -> AdamModel:
    """The floating-base mass matrix, bias force and a frame Jacobian of a URDF, as adam builds them.

    Parameters
    ----------
    urdf : str or Path
        Path of the URDF file. The root link is the floating base.
    joints : sequence of str
        The actuated joints, in the order adam's ``s`` takes them. A
        Pinocchio free-flyer model orders its joints depth-first in file
        order: ``list(model.names[2:])`` matches it.
    frame : str or None
        A link whose Jacobian is built as ``J``.
    representation : {"mixed", "body", "inertial"}
        adam's frame-velocity representation: ``"mixed"`` is adam's default,
        ``"body"`` Pinocchio's LOCAL free-flyer velocity.
    gravity : (3,) array_like
        m/s^2 in world axes. Pinocchio's default; adam's own is
        (0, 0, -9.80665), which would make h differ from Pinocchio's.

    Returns
    -------
    AdamModel

    Raises
    ------
    AdamUnavailable
        Without adam-robotics and its CasADi backend.
    ValueError
        For an unknown representation.
    """
    if representation not in REPRESENTATIONS:
        raise ValueError(f"representation must be one of {sorted(REPRESENTATIONS)}, got {representation!r}")
    adam_casadi, representations = _adam()
    text = _normalized_urdf(urdf)
    g = np.asarray(gravity, float).reshape(3)
    # urdf_parser_py writes a line on stderr for each tag it does not model (<contact>, link <material>):
    # noise here, so it goes to this module's debug log while adam reads the file.
    core = importlib.import_module("urdf_parser_py.xml_reflection.core")
    saved = core.on_error
    core.on_error = log.debug
    try:
        kd = adam_casadi.KinDynComputations(text, list(joints), gravity=np.r_[g, 0.0, 0.0, 0.0])
    finally:
        core.on_error = saved
    kd.set_frame_velocity_representation(getattr(representations, REPRESENTATIONS[representation]))
    fs = {"M": _cse(kd.mass_matrix_fun(), "M", ["H", "s"]),
          "h": _cse(kd.bias_force_fun(), "h", ["H", "s", "v_b", "s_dot"])}
    if frame is not None:
        fs["J"] = _cse(kd.jacobian_fun(frame), "J", ["H", "s"])
    return AdamModel(fs, tuple(joints), representation, frame, g)


def adam_inputs(q, v, representation: str = "mixed"):
    """The inputs of adam's functions for a Pinocchio free-flyer state.

    Parameters
    ----------
    q : (7 + n,) array_like
        Pinocchio's configuration: base position (m), base orientation as a
        unit quaternion (qx, qy, qz, qw), joint positions.
    v : (6 + n,) array_like
        Pinocchio's velocity: base linear (m/s) and angular (rad/s) velocity
        in the base frame, joint velocities.
    representation : {"mixed", "body", "inertial"}

    Returns
    -------
    H : (4, 4) array
        Base pose, base frame to world.
    s : (n,) array
    v_b : (6,) array
        The base velocity in ``representation``.
    s_dot : (n,) array
    """
    q = np.asarray(q, float)
    v = np.asarray(v, float)
    x, y, z, w = q[3:7] / np.linalg.norm(q[3:7])
    R = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                  [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                  [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
    H = np.eye(4)
    H[:3, :3], H[:3, 3] = R, q[:3]
    lin, ang = v[:3], v[3:6]
    if representation == "body":
        vb = np.r_[lin, ang]
    elif representation == "mixed":  # the base origin's velocity and the angular velocity, in world axes
        vb = np.r_[R @ lin, R @ ang]
    elif representation == "inertial":  # the velocity of the base-fixed point at the world origin: R v - w x p
        vb = np.r_[R @ lin - np.cross(R @ ang, q[:3]), R @ ang]
    else:
        raise ValueError(f"representation must be one of {sorted(REPRESENTATIONS)}, got {representation!r}")
    return H, q[7:].copy(), vb, v[6:].copy()
