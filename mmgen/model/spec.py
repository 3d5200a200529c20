"""Robot description: frozen dataclasses for a kinematic tree, and their rules.

The description follows URDF conventions, so that the same robot can be
handed to Pinocchio or RViz through :func:`mmgen.urdf.to_urdf`:

* joint ``i`` connects its parent link to link ``i``: the parent is the
  link of joint ``i-1`` (the base for ``i = 0``) unless ``Joint.parent``
  names another link that comes earlier (or the base), which makes a tree;
* its ``origin`` (xyz in m, rpy in rad, fixed-axis roll-pitch-yaw,
  ``R = Rz(yaw) Ry(pitch) Rx(roll)``) places the joint frame in the parent
  link frame;
* the joint moves along (prismatic) or about (revolute) its unit ``axis``,
  expressed in the joint frame; the child link frame is the joint frame
  after that motion;
* a link's centre of mass and inertia tensor (about the centre of mass, axes
  parallel to the link frame) are given in the link frame;
* a mimic joint (:class:`Mimic`, in ``RobotSpec.mimics``) is a joint of the
  tree that follows one of ``joints``: ``q = multiplier q_leader + offset``.
  The coordinates are ``joints``; :attr:`RobotSpec.tree` lists every moving
  body, mimic joints included.

Every rule is checked once by :func:`validate`, which both loaders call;
a broken rule raises :class:`mmgen.SpecError` naming the file and field.

Names keep their spelling in the Python API, and reach C through one
mapping (:mod:`mmgen.model.names`): joint and link names are 1 to 64 ASCII
letters, digits, ``_``, ``-``, ``.`` or ``/``, starting with a letter or
digit (:data:`NAME_RULE`); in C macros every character but letters, digits
and ``_`` becomes ``_`` (``joint_8.0`` -> ``JOINT_8_0``). Two names of the
same kind may not map to the same macro, so they may not differ only in
case or in ``-``, ``_``, ``.``, ``/``; a joint may share its name with a
link, as URDF allows, because the two never meet in one namespace. The
robot name is a C identifier without leading, trailing or doubled
underscores, at most 48 characters.
A robot has at most :data:`MAX_JOINTS` joints, mimic joints included.

A link with mass may have a singular inertia tensor (a point mass, or a
thin rod): it is accepted with a warning, unless it ends a branch and its
joint moves none of its inertia in some direction (a point mass on the
axis of a revolute joint), which would make M(q) singular everywhere.
"""

from __future__ import annotations

import functools
import logging
import math
import re
from dataclasses import dataclass, field
from typing import Callable, Literal

import numpy as np

from ..errors import SpecError
from .joints import JOINT_MODELS, joint_model
from .names import NAME_RE, NAME_RULE, c_key

log = logging.getLogger(__name__)

__all__ = [
    "Friction",
    "Limits",
    "Inertia",
    "Link",
    "Joint",
    "EndEffector",
    "Frame",
    "Mimic",
    "TreeBody",
    "Payload",
    "RobotSpec",
    "validate",
    "JOINT_TYPES",
    "FRICTION_SMOOTHING",
    "FRICTION_KEYS",
    "NAME_RE",
    "NAME_RULE",
    "ROBOT_NAME_RE",
    "ROBOT_NAME_RULE",
    "MAX_JOINTS",
    "name_key",
]

#: The built-in joint types (:mod:`mmgen.model.joints`); :func:`mmgen.model.joints.register_joint_model` adds more.
JOINT_TYPES = ("revolute", "continuous", "prismatic", "translation", "planar", "spherical", "free-flyer")
JointType = Literal["revolute", "continuous", "prismatic", "translation", "planar", "spherical", "free-flyer"]

#: Tolerance on the norm of a joint axis (URDF files print axes to a few digits).
AXIS_UNIT_TOL = 1e-6

#: The robot name prefixes every C symbol and names the generated files.
ROBOT_NAME_RE = re.compile(r"^[A-Za-z][A-Za-z0-9]*(_[A-Za-z0-9]+)*$")
ROBOT_NAME_RULE = ("must be a C identifier of at most 48 characters: letters and digits in words joined by "
                   "single underscores, starting with a letter (it prefixes every generated C symbol)")
#: Most joints (mimic joints included) the loader accepts: the cold derivation (sympy recursions and
#: CasADi translation, before any C compiler) grows faster than n. Measured on a 2-core AMD EPYC:
#: the 101-joint tiago_dual of example-robot-data derives in 30 s (43 s on a free-flyer root,
#: 102 joints), tiago (48) in 16 s, talos_full_v2 on a free-flyer (33 + 12 mimic) in 9 s; seeded
#: random trees (mmgen.bench.chains: tilted axes, full inertias, harder than real files) of 200
#: joints in 111 s and of 300 in 268 s. 200 keeps real robots twice as large as any in
#: example-robot-data at a few minutes at most. Depth counts more than size: a random serial
#: chain of 100 joints already takes 270 s.
MAX_JOINTS = 200

Vec3 = tuple[float, float, float]

#: Velocity (m/s or rad/s) below which Coulomb friction is smoothed by tanh,
#: so that the plant stays a smooth ODE that RK4 integrates at its order.
#: A narrower band makes the ODE stiff near rest (1e-3 gave eigenvalues of
#: about 3000 1/s on the forearm, and RK4 at 1 kHz lost accuracy there).
FRICTION_SMOOTHING = 1e-2

#: The friction coefficients of a joint, in parameter-vector order.
FRICTION_KEYS = ("viscous", "coulomb", "static", "stribeck_velocity")


@dataclass(frozen=True)
class Friction:
    """Joint friction coefficients (all optional in files, default 0).

    The friction force model (used by the plant) is smooth::

        tau_f = viscous * qd
              + (coulomb + (static - coulomb) * exp(-(qd / stribeck_velocity)**2))
                * tanh(qd / FRICTION_SMOOTHING)    # 0.01 m/s or rad/s

    Parameters
    ----------
    viscous : float
        N s/m (prismatic) or N m s/rad (revolute), >= 0.
    coulomb : float
        N or N m, >= 0.
    static : float
        Break-away (Stribeck) level, N or N m, >= coulomb.
    stribeck_velocity : float
        m/s or rad/s, > 0.
    """

    viscous: float = 0.0
    coulomb: float = 0.0
    static: float = 0.0
    stribeck_velocity: float = 0.01


@dataclass(frozen=True)
class Limits:
    """Joint limits; ``None`` means unlimited. Units m or rad, N or N m, m/s or rad/s.

    Parameters
    ----------
    lower, upper : float or None
        Position range, m (prismatic) or rad (revolute); ``lower < upper`` when both are given.
    effort : float or None
        Largest force or torque, N or N m, > 0.
    velocity : float or None
        Largest speed, m/s or rad/s, > 0.
    """

    lower: float | None = None
    upper: float | None = None
    effort: float | None = None
    velocity: float | None = None


@dataclass(frozen=True)
class Inertia:
    """Inertia tensor about the centre of mass, kg m^2, in link-frame axes.

    Parameters
    ----------
    ixx, iyy, izz : float
        Moments of inertia, kg m^2.
    ixy, ixz, iyz : float
        Products of inertia (the off-diagonal entries of the tensor), kg m^2.
    """

    ixx: float = 0.0
    iyy: float = 0.0
    izz: float = 0.0
    ixy: float = 0.0
    ixz: float = 0.0
    iyz: float = 0.0

    def matrix(self) -> np.ndarray:
        """The tensor as a symmetric (3, 3) array, kg m^2."""
        return np.array(
            [
                [self.ixx, self.ixy, self.ixz],
                [self.ixy, self.iyy, self.iyz],
                [self.ixz, self.iyz, self.izz],
            ]
        )

    @classmethod
    def from_matrix(cls, m: np.ndarray) -> "Inertia":
        """The tensor of a (3, 3) array, symmetrised, kg m^2.

        Parameters
        ----------
        m : (3, 3) array
        """
        m = 0.5 * (np.asarray(m, dtype=float) + np.asarray(m, dtype=float).T)
        return cls(
            float(m[0, 0]), float(m[1, 1]), float(m[2, 2]),
            float(m[0, 1]), float(m[0, 2]), float(m[1, 2]),
        )


@dataclass(frozen=True)
class Link:
    """A rigid link.

    ``mass = 0`` (with zero inertia) declares a massless virtual link, such as
    the x and y stages of a planar holonomic base; it has no inertial
    parameters in the runtime parameter vector.

    Parameters
    ----------
    name : str
    mass : float
        kg, > 0, or exactly 0 for a massless virtual link.
    com : (3,) tuple of float
        Centre of mass in the link frame, m.
    inertia : Inertia
        About the centre of mass, kg m^2.
    """

    name: str
    mass: float
    com: Vec3 = (0.0, 0.0, 0.0)
    inertia: Inertia = field(default_factory=Inertia)

    @property
    def massless(self) -> bool:
        """Whether this is a massless virtual link (mass and inertia exactly 0).

        Such a link has no inertial parameters in the parameter vector.
        """
        return self.mass == 0.0 and self.inertia == Inertia()


@dataclass(frozen=True)
class Joint:
    """A joint and the link it carries.

    Parameters
    ----------
    name : str
    type : str
        A joint type of :mod:`mmgen.model.joints`: ``"revolute"``,
        ``"continuous"``, ``"prismatic"`` (one coordinate along or about
        ``axis``), ``"translation"``, ``"planar"``, ``"spherical"`` or
        ``"free-flyer"`` (several coordinates, Pinocchio's conventions), or a
        registered one.
    axis : (3,) tuple of float
        Unit vector in the joint frame (read by one-coordinate types only).
    xyz, rpy : (3,) tuple of float
        Origin of the joint frame in the parent link frame, m and rad.
    link : Link
        The child link.
    limits : Limits
    friction : Friction
    parent : str or None
        Name of the parent link (or the base); None: the previous joint's link
        (the base for the first joint), which makes a serial chain.
    """

    name: str
    type: JointType
    axis: Vec3
    link: Link
    xyz: Vec3 = (0.0, 0.0, 0.0)
    rpy: Vec3 = (0.0, 0.0, 0.0)
    limits: Limits = field(default_factory=Limits)
    friction: Friction = field(default_factory=Friction)
    parent: str | None = None


@dataclass(frozen=True)
class Mimic:
    """A joint that follows another: ``q = multiplier * q_leader + offset``.

    URDF's ``<mimic>`` and Pinocchio's convention. The joint is a body of the
    tree (it moves its link and everything below) but not a coordinate: its
    velocity and acceleration are ``multiplier`` times the leader's, and the
    forces it transmits add ``multiplier`` times their projection to the
    leader's joint force. Its limits and friction are not modelled (the
    leader's are).

    Parameters
    ----------
    joint : Joint
        The joint and its link; ``joint.parent`` must name its parent link.
    leader : str
        Name of the joint it follows, one of ``RobotSpec.joints`` (not another mimic).
    multiplier : float
        Nonzero (a zero multiplier is a fixed joint: lock it instead); default 1.
    offset : float
        rad or m; default 0.
    """

    joint: Joint
    leader: str
    multiplier: float = 1.0
    offset: float = 0.0


@dataclass(frozen=True)
class TreeBody:
    """One moving body of the kinematic tree (see :attr:`RobotSpec.tree`).

    Attributes
    ----------
    joint : Joint
        The joint and the link it carries.
    parent : int
        Index of the parent body in the tree, -1 for the base.
    coord : int
        Index in ``RobotSpec.joints`` of the coordinate that moves the joint.
    multiplier, offset : float
        The joint's position is ``multiplier * q[coord] + offset`` (1 and 0
        except for a mimic joint).
    mimic : bool
        Whether the joint is a :class:`Mimic`.
    """

    joint: Joint
    parent: int
    coord: int
    multiplier: float = 1.0
    offset: float = 0.0
    mimic: bool = False


@dataclass(frozen=True)
class Frame:
    """A named frame fixed to a link (a sensor, tool flange or folded fixed link).

    Parameters
    ----------
    name : str
    link : str
        The link (or the base) it is fixed to.
    xyz, rpy : (3,) tuple of float
        Its placement in that link's frame, m and rad.
    """

    name: str
    link: str
    xyz: Vec3 = (0.0, 0.0, 0.0)
    rpy: Vec3 = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class EndEffector:
    """End-effector frame, fixed in a link: xyz in m, rpy in rad.

    It carries the payload and is the point of ``fk``, ``jacobian`` and the
    task-space study.

    Parameters
    ----------
    xyz : (3,) tuple of float
        Origin of the frame in the link frame, m.
    rpy : (3,) tuple of float
        Its orientation, fixed-axis roll-pitch-yaw, rad.
    link : str or None
        The link it is fixed to; None: the last joint's link.
    frame : str or None
        The named frame it was chosen as, if any (for messages and export).
    """

    xyz: Vec3 = (0.0, 0.0, 0.0)
    rpy: Vec3 = (0.0, 0.0, 0.0)
    link: str | None = None
    frame: str | None = None


@dataclass(frozen=True)
class Payload:
    """A point mass held by the end effector.

    Parameters
    ----------
    mass : float
        kg, >= 0.
    offset : (3,) tuple of float
        Position of the mass in the end-effector frame, m.
    """

    mass: float = 0.0
    offset: Vec3 = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class RobotSpec:
    """A robot: a tree of one-degree-of-freedom joints fixed to the world.

    Parameters
    ----------
    name : str
        A C identifier: it prefixes every generated C symbol.
    joints : tuple of Joint
        From the world outwards: every joint comes after its parent's.
    end_effector : EndEffector
    payload : Payload
    gravity : (3,) tuple of float
        Gravitational acceleration in the world frame, m/s^2.
    base : str
        Name of the fixed world link (used in URDF export).
    source : str
        Where the description came from (for error messages).
    frames : tuple of Frame
        Named frames fixed to links (from folded fixed joints).
    adjustments : tuple of (str, float)
        What the loader changed in the model, as (field, size of the change in
        rad or 1): rounded angles and axis components snapped to exact values.
    locked : tuple of str
        Joints of the file that the loader locked (folded as fixed).
    requested_frames : tuple of str
        Links or frames whose poses and 6 x n Jacobians are generated besides
        the end effector's (``frames_pose``, ``frames_jacobian``), in this order.
    mimics : tuple of Mimic
        Joints that follow a joint of ``joints`` (coupled coordinates). They
        are bodies of :attr:`tree` but not coordinates: ``n`` counts
        ``joints`` only.
    """

    name: str
    joints: tuple[Joint, ...]
    end_effector: EndEffector = field(default_factory=EndEffector)
    payload: Payload = field(default_factory=Payload)
    gravity: Vec3 = (0.0, 0.0, -9.81)
    base: str = "world"
    source: str = "<memory>"
    frames: tuple[Frame, ...] = ()
    adjustments: tuple[tuple[str, float], ...] = ()
    locked: tuple[str, ...] = ()
    requested_frames: tuple[str, ...] = ()
    mimics: tuple[Mimic, ...] = ()

    @property
    def n(self) -> int:
        """Number of joints (mimic joints are not counted); equals nq and nv when every joint has one coordinate."""
        return len(self.joints)

    @functools.cached_property
    def q_offsets(self) -> tuple[int, ...]:
        """Where each joint's coordinates start in ``q`` (Pinocchio's ``idx_q``), then nq."""
        out = [0]
        for j in self.joints:
            out.append(out[-1] + joint_model(j.type).nq)
        return tuple(out)

    @functools.cached_property
    def v_offsets(self) -> tuple[int, ...]:
        """Where each joint's velocities start in ``v`` (Pinocchio's ``idx_v``), then nv."""
        out = [0]
        for j in self.joints:
            out.append(out[-1] + joint_model(j.type).nv)
        return tuple(out)

    @property
    def nq(self) -> int:
        """Size of the configuration vector ``q``."""
        return self.q_offsets[-1]

    @property
    def nv(self) -> int:
        """Size of the velocity vector ``v`` (and of ``qdd``, ``tau``; M is nv x nv)."""
        return self.v_offsets[-1]

    @property
    def one_dof(self) -> bool:
        """Whether every joint has one coordinate (nq = nv = n)."""
        return all(joint_model(j.type).one_dof for j in self.joints)

    def q_names(self) -> list[str]:
        """A name per entry of ``q``: the joint's name, or ``<joint>[<label>]`` (``root_joint[qw]``) for several."""
        return _entry_names(self, "nq")

    def v_names(self) -> list[str]:
        """A name per entry of ``v``: the joint's name, or ``<joint>[<label>]`` (``root_joint[wz]``) for several."""
        return _entry_names(self, "nv")

    def v_units(self) -> list[str]:
        """``"m"`` or ``"rad"`` per entry of ``v`` (the position unit it is the rate of)."""
        out = []
        for j in self.joints:
            jm = joint_model(j.type)
            out += list(jm.v_units) if not jm.one_dof else ["m" if j.type == "prismatic" else "rad"]
        return out

    def parent_link(self, i: int) -> str:
        """Name of the parent link of ``joints[i]`` (the base for the first joint without a parent).

        Parameters
        ----------
        i : int
            Index in :attr:`joints`.
        """
        j = self.joints[i]
        if j.parent is not None:
            return j.parent
        return self.joints[i - 1].link.name if i > 0 else self.base

    @functools.cached_property  # a frozen spec never changes; replace() makes a new one
    def tree(self) -> tuple[TreeBody, ...]:
        """Every moving body, joints and mimic joints, parents before children (needs a validated spec).

        Without mimic joints this is ``joints`` in order. A mimic joint comes
        right before the first joint that hangs below it, else after all
        joints (in the order of ``mimics``).
        """
        coord = {j.name: i for i, j in enumerate(self.joints)}
        by_link = {m.joint.link.name: k for k, m in enumerate(self.mimics)}
        out: list[TreeBody] = []
        index: dict[str, int] = {self.base: -1}

        def place_mimic(k: int) -> None:
            m = self.mimics[k]
            if m.joint.link.name in index:
                return
            if m.joint.parent not in index:
                place_mimic(by_link[m.joint.parent])
            index[m.joint.link.name] = len(out)
            out.append(TreeBody(m.joint, index[m.joint.parent], coord[m.leader], m.multiplier, m.offset, True))

        for i, j in enumerate(self.joints):
            pl = self.parent_link(i)
            if pl not in index:
                place_mimic(by_link[pl])
            index[j.link.name] = len(out)
            out.append(TreeBody(j, index[pl], i))
        for k in range(len(self.mimics)):
            place_mimic(k)
        return tuple(out)

    @property
    def parents(self) -> tuple[int, ...]:
        """Index of each joint's nearest ancestor among ``joints``, -1 for the base (needs a validated spec).

        Mimic joints in between are skipped: see :attr:`tree` for the bodies.
        """
        tree = self.tree
        out = []
        for b in tree:
            if b.mimic:
                continue
            p = b.parent
            while p >= 0 and tree[p].mimic:
                p = tree[p].parent
            out.append(-1 if p < 0 else tree[p].coord)
        return tuple(out)

    @property
    def ee_index(self) -> int:
        """Index in :attr:`tree` of the body that carries the end effector."""
        lk = self.end_effector.link
        if lk is None:
            lk = self.joints[-1].link.name
        return next(i for i, b in enumerate(self.tree) if b.joint.link.name == lk)

    def frame_placement(self, name: str) -> tuple[int, tuple, tuple]:
        """Where a link or frame sits: (index in :attr:`tree` of its body, -1 for the base; xyz, m; rpy, rad).

        Parameters
        ----------
        name : str
            A link of a joint, a frame of :attr:`frames`, or the base.

        Returns
        -------
        tuple

        Raises
        ------
        KeyError
            If there is no such link or frame.
        """
        index = {b.joint.link.name: i for i, b in enumerate(self.tree)}
        if name in index:
            return index[name], (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)
        if name == self.base:
            return -1, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)
        for f in self.frames:
            if f.name == name:
                return index.get(f.link, -1), f.xyz, f.rpy
        raise KeyError(name)

    @property
    def is_chain(self) -> bool:
        """Whether every moving body (mimic joints included) hangs from the previous one."""
        return all(b.parent == i - 1 for i, b in enumerate(self.tree))


def _entry_names(spec: RobotSpec, size: str) -> list[str]:
    out = []
    for j in spec.joints:
        jm = joint_model(j.type)
        k = getattr(jm, size)
        labels = (jm.q_labels if size == "nq" else jm.v_labels) or [str(i) for i in range(k)]
        out += [j.name] if k == 1 else [f"{j.name}[{a}]" for a in labels]
    return out


# --------------------------------------------------------------------------
# validation

PathOf = Callable[[int, str], str]


def _toml_path(i: int, fieldname: str) -> str:
    return f"joints[{i}].{fieldname}" if i >= 0 else fieldname


def _mimic_path(k: int, fieldname: str) -> str:
    return f"mimics[{k}].{fieldname}"


def _finite(v: float) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def check_inertia(src: str, path: str, inertia: Inertia, mass: float) -> bool:
    """Raise SpecError unless ``inertia`` is physically possible for ``mass``.

    The tensor must be positive semi-definite and obey the triangle
    inequality of principal moments. A body of mass 0 may carry rotational
    inertia (a rotor, say: Pinocchio keeps it too). A body with mass
    normally has a positive definite tensor, but a singular one is a real
    model too (a point mass, tensor 0; a thin rod, one zero moment): it is
    accepted, and the caller says so (:func:`validate` warns once per link).
    M(q) stays positive definite as long as every direction of motion moves
    some inertia, which :func:`validate` checks where it can fail everywhere
    (a branch that ends in such a link).

    Parameters
    ----------
    src : str
        The file, for the message.
    path : str
        The field, for the message.
    inertia : Inertia
        About the centre of mass, kg m^2.
    mass : float
        kg.

    Returns
    -------
    bool
        Whether a body with mass has a singular tensor: a principal moment
        within round-off of 0 (1e-12 of the largest moment, or of ``mass``
        times 1 m^2, whichever is larger; a slightly negative one too).
    """
    m = inertia.matrix()
    if not np.all(np.isfinite(m)):
        raise SpecError(src, path, "inertia entries must be finite numbers")
    if not np.any(m != 0.0):
        return mass > 0.0  # a massless virtual link, or a point mass
    eig = np.linalg.eigvalsh(m)
    # Round-off: 1e-12 of the largest moment, or the moment of the mass at 1 um from an axis
    # (exporters write a point mass as -5.4e-20, iCub's r_hip_2).
    tol = 1e-12 * max(float(np.max(np.abs(eig))), mass * 1.0)
    if eig[0] < -tol:
        raise SpecError(
            src, path,
            f"inertia must be positive semi-definite (no negative principal moment), eigenvalues "
            f"{np.array2string(eig, precision=6)}",
        )
    # Principal moments of a real body obey the triangle inequality
    # (I1 + I2 >= I3 for every permutation); the tolerance absorbs round-off
    # in files that give a thin rod or a flat plate exactly.
    if eig[0] + eig[1] < eig[2] * (1.0 - 1e-9) - tol:
        raise SpecError(
            src, path,
            "principal moments break the triangle inequality "
            f"({eig[0]:.6g} + {eig[1]:.6g} < {eig[2]:.6g}): no rigid body has this inertia",
        )
    return mass > 0.0 and eig[0] <= tol


def name_key(name: str) -> str:
    """What a name becomes in C macros (:func:`mmgen.model.names.c_key`): two names with the same key would collide.

    Parameters
    ----------
    name : str

    Returns
    -------
    str
        ``joint_8.0`` -> ``JOINT_8_0``.
    """
    return c_key(name)


def validate(spec: RobotSpec, path_of: PathOf = _toml_path, mimic_path_of: PathOf = _mimic_path, *,
             warn: bool = True) -> RobotSpec:
    """Check every rule of a robot description.

    Parameters
    ----------
    spec : RobotSpec
    path_of : callable (joint index, field) -> str
        Formats a field path in the notation of the source file
        (index ``-1`` for fields outside the joint list).
    mimic_path_of : callable (mimic index, field) -> str
        The same for the fields of ``spec.mimics[k]`` (``joint.`` prefixes
        the fields of its joint).
    warn : bool
        Log a warning for each link with mass and a singular inertia tensor
        (a point mass or a thin rod). Loaders warn; re-checks of a
        description already read (:meth:`mmgen.model.params.ParamLayout.apply`) do not.

    Returns
    -------
    RobotSpec
        ``spec`` itself, so that loaders can ``return validate(spec)``.

    Raises
    ------
    SpecError
    """
    src = spec.source
    if not isinstance(spec.name, str) or not ROBOT_NAME_RE.fullmatch(spec.name) or len(spec.name) > 48:
        raise SpecError(src, path_of(-1, "name"), f"{ROBOT_NAME_RULE}; got {_shown(spec.name)}")
    if len(spec.joints) == 0:
        raise SpecError(src, path_of(-1, "joints"), "the chain is empty: at least one joint is needed")
    if len(spec.joints) + len(spec.mimics) > MAX_JOINTS:
        raise SpecError(src, path_of(-1, "joints"),
                        f"{len(spec.joints) + len(spec.mimics)} joints: at most {MAX_JOINTS} are supported")
    _check_names(spec, path_of, mimic_path_of)
    _check_mimics(spec, mimic_path_of)
    _check_tree(spec, path_of, mimic_path_of)
    singular = []
    for i, j in enumerate(spec.joints):
        if _check_joint(src, j, lambda fld, i=i: path_of(i, fld)):
            singular.append((j.link, path_of(i, "link.inertia")))
    for k, m in enumerate(spec.mimics):
        if _check_joint(src, m.joint, lambda fld, k=k: mimic_path_of(k, f"joint.{fld}")):
            singular.append((m.joint.link, mimic_path_of(k, "joint.link.inertia")))
    _check_masses(spec, path_of, mimic_path_of)
    _check_leaves(spec, path_of, mimic_path_of)
    if warn:
        for lk, where in singular:
            moments = np.linalg.eigvalsh(lk.inertia.matrix())
            point = float(np.max(np.abs(moments))) <= 1e-12 * lk.mass
            what = "a point mass" if point else "a body with a singular inertia tensor (a thin rod, say)"
            log.warning("%s: %s: link %r of mass %g kg is %s, principal moments %s kg m^2; accepted, as "
                        "Pinocchio does", src, where, lk.name, lk.mass, what,
                        np.array2string(moments, precision=4))
    _check_globals(spec, path_of)
    return spec


def _shown(v) -> str:
    """A value for a message: repr, cut to 80 characters."""
    r = repr(v)
    return r if len(r) <= 80 else r[:60] + f"... ({len(v) if isinstance(v, str) else '?'} characters)"


def _check_names(spec: RobotSpec, path_of: PathOf, mimic_path_of: PathOf) -> None:
    """Names follow :data:`NAME_RULE` and are unique per kind, also up to case and ``-``/``_``.

    Joints (mimic joints too) are one kind; links, frames and the base another
    (they share the frame namespace of ``fk`` and URDF export).
    """
    joints = [(j.name, path_of(i, "name")) for i, j in enumerate(spec.joints)]
    joints += [(m.joint.name, mimic_path_of(k, "joint.name")) for k, m in enumerate(spec.mimics)]
    links = [(spec.base, path_of(-1, "base"))] + [(j.link.name, path_of(i, "link.name"))
                                                 for i, j in enumerate(spec.joints)]
    links += [(m.joint.link.name, mimic_path_of(k, "joint.link.name")) for k, m in enumerate(spec.mimics)]
    links += [(f.name, path_of(-1, f"frames[{k}].name")) for k, f in enumerate(spec.frames)]
    _check_unique(spec, joints)
    _check_unique(spec, links)


def _check_unique(spec: RobotSpec, items) -> None:
    keys: dict[str, tuple[str, str]] = {}
    for nm, where in items:
        if not isinstance(nm, str) or not NAME_RE.fullmatch(nm):
            raise SpecError(spec.source, where, f"{NAME_RULE}; got {_shown(nm)}")
        key = name_key(nm)
        if key in keys:
            other, at = keys[key]
            what = f"duplicate name {nm!r}" if other == nm else \
                (f"name {nm!r} collides with {other!r}: both are {key} in C macros (names may not differ "
                 f"only in case or in '-', '_', '.', '/')")
            raise SpecError(spec.source, where, f"{what} (also at {at})")
        keys[key] = (nm, where)


def _check_vec3(src: str, where: str, v) -> None:
    if len(v) != 3 or not all(_finite(x) for x in v):
        raise SpecError(src, where, f"must be 3 finite numbers, got {v!r}")


def _check_joint(src: str, j: Joint, at: Callable[[str], str]) -> bool:
    """Rules of one joint and its link; ``at(field)`` formats the field path.

    Returns whether the link has mass and a singular inertia tensor (see :func:`check_inertia`).
    """
    if j.type not in JOINT_MODELS:
        raise SpecError(src, at("type"),
                        f"unknown joint type {j.type!r}; expected one of {', '.join(JOINT_MODELS)}")
    for fld in ("axis", "xyz", "rpy"):
        _check_vec3(src, at(fld), getattr(j, fld))
    jm = joint_model(j.type)
    na = math.sqrt(sum(x * x for x in j.axis))
    if jm.one_dof:
        if na == 0.0:
            raise SpecError(src, at("axis"), "axis must not be the zero vector")
        if abs(na - 1.0) > AXIS_UNIT_TOL:
            raise SpecError(src, at("axis"), f"axis must be a unit vector, its norm is {na:.9g}")
    else:
        # Position limits, friction and an axis belong to one-coordinate joints; refuse rather than ignore them.
        lim = j.limits
        if lim.lower is not None or lim.upper is not None:
            raise SpecError(src, at("limits"), f"a {j.type} joint has no position limits (it has {jm.nq} coordinates)")
        if j.friction != Friction():
            raise SpecError(src, at("friction"), f"joint friction is modelled for one-coordinate joints only, "
                                                 f"not for a {j.type} joint")
    lk = j.link
    if not _finite(lk.mass):
        raise SpecError(src, at("link.mass"), f"must be a finite number, got {lk.mass!r}")
    if lk.mass < 0.0:
        raise SpecError(src, at("link.mass"), f"must be positive (or 0 for a massless link), got {lk.mass!r}")
    _check_vec3(src, at("link.com"), lk.com)
    singular = check_inertia(src, at("link.inertia"), lk.inertia, lk.mass)
    _check_limits(src, j.limits, at)
    _check_friction(src, j.friction, at)
    return singular


def _check_limits(src: str, lim: Limits, at: Callable[[str], str]) -> None:
    for fld in ("lower", "upper", "effort", "velocity"):
        v = getattr(lim, fld)
        if v is not None and not _finite(v):
            raise SpecError(src, at(f"limits.{fld}"), f"must be a finite number, got {v!r}")
    if lim.lower is not None and lim.upper is not None and not lim.lower < lim.upper:
        raise SpecError(src, at("limits"), f"lower ({lim.lower}) must be below upper ({lim.upper})")
    for fld in ("effort", "velocity"):
        v = getattr(lim, fld)
        if v is not None and v <= 0:
            raise SpecError(src, at(f"limits.{fld}"), f"must be positive, got {v}")


def _check_friction(src: str, fr: Friction, at: Callable[[str], str]) -> None:
    for fld in FRICTION_KEYS:
        v = getattr(fr, fld)
        if not _finite(v) or v < 0:
            raise SpecError(src, at(f"friction.{fld}"), f"must be a finite number >= 0, got {v!r}")
    if fr.stribeck_velocity <= 0:
        raise SpecError(src, at("friction.stribeck_velocity"), "must be positive")
    if fr.static < fr.coulomb:
        raise SpecError(src, at("friction.static"),
                        f"static friction ({fr.static}) must be >= Coulomb friction ({fr.coulomb})")


def _check_mimics(spec: RobotSpec, mimic_path_of: PathOf) -> None:
    """A mimic joint follows a joint of ``joints`` with a finite, nonzero multiplier."""
    names = {j.name for j in spec.joints}
    mimic_names = {m.joint.name for m in spec.mimics}
    for k, m in enumerate(spec.mimics):
        if m.joint.type in JOINT_MODELS and not joint_model(m.joint.type).one_dof:
            raise SpecError(spec.source, mimic_path_of(k, "joint.type"),
                            f"a mimic joint has one coordinate; {m.joint.type!r} has several")
        lead = next((j for j in spec.joints if j.name == m.leader), None)
        if lead is not None and lead.type in JOINT_MODELS and not joint_model(lead.type).one_dof:
            raise SpecError(spec.source, mimic_path_of(k, "leader"),
                            f"{m.leader!r} is a {lead.type} joint: a mimic joint follows a one-coordinate joint")
        if m.leader not in names:
            what = "another mimic joint: name the joint that one follows" if m.leader in mimic_names \
                else "not a joint of the robot"
            raise SpecError(spec.source, mimic_path_of(k, "leader"), f"{m.leader!r} is {what}")
        if not _finite(m.multiplier) or m.multiplier == 0.0:
            raise SpecError(spec.source, mimic_path_of(k, "multiplier"),
                            f"must be a finite nonzero number (a zero multiplier makes a fixed joint: lock it), "
                            f"got {m.multiplier!r}")
        if not _finite(m.offset):
            raise SpecError(spec.source, mimic_path_of(k, "offset"), f"must be a finite number, got {m.offset!r}")


def _check_tree(spec: RobotSpec, path_of: PathOf, mimic_path_of: PathOf) -> None:
    """Parents exist and come first; the end effector and the frames sit on links that exist.

    A joint's parent is the base or the link of an earlier joint, or of a
    mimic joint that hangs (through other mimic joints) from one of those; a
    mimic joint's parent is named and may not lie below it.
    """
    mimic_of = {m.joint.link.name: k for k, m in enumerate(spec.mimics)}
    for k, m in enumerate(spec.mimics):
        if m.joint.parent is None:
            raise SpecError(spec.source, mimic_path_of(k, "joint.parent"), "a mimic joint must name its parent link")
    seen = {spec.base}

    def reaches(link: str, k0: int | None = None) -> bool:
        """Whether ``link`` is seen, or a mimic link whose parents lead to a seen link (no loop)."""
        steps = 0
        while link not in seen:
            k = mimic_of.get(link)
            if k is None or steps > len(spec.mimics) or k == k0:
                return False
            link, steps = spec.mimics[k].joint.parent, steps + 1
        return True

    for i, j in enumerate(spec.joints):
        if j.parent is not None and not reaches(j.parent):
            raise SpecError(spec.source, path_of(i, "parent"),
                            f"parent link {j.parent!r} must be the base or the link of an earlier joint")
        seen.add(j.link.name)
    for k, m in enumerate(spec.mimics):
        if not reaches(m.joint.parent, k):
            raise SpecError(spec.source, mimic_path_of(k, "joint.parent"),
                            f"parent link {m.joint.parent!r} must be the base or the link of a joint above this one")
    seen |= set(mimic_of)
    lk = spec.end_effector.link
    if lk is not None and lk not in seen - {spec.base}:
        raise SpecError(spec.source, path_of(-1, "end_effector.link"),
                        f"{lk!r} is not the link of a joint")
    for k, f in enumerate(spec.frames):
        if f.link not in seen:
            raise SpecError(spec.source, path_of(-1, f"frames[{k}].link"), f"{f.link!r} is not a link")
        for fld in ("xyz", "rpy"):
            _check_vec3(spec.source, path_of(-1, f"frames[{k}].{fld}"), getattr(f, fld))
    names = seen | {f.name for f in spec.frames}
    for k, nm in enumerate(spec.requested_frames):
        if nm not in names:
            near = sorted(n for n in names if n[:3].lower() == str(nm)[:3].lower())[:6]
            raise SpecError(spec.source, path_of(-1, f"frames[{k}]"),
                            f"{nm!r} is neither a link nor a frame" + (f" (close: {', '.join(near)})" if near else ""))
    if len(set(spec.requested_frames)) != len(spec.requested_frames):
        raise SpecError(spec.source, path_of(-1, "frames"), "a frame is requested twice")


def _check_masses(spec: RobotSpec, path_of: PathOf, mimic_path_of: PathOf) -> None:
    """Every coordinate must move some mass, or M(q) is singular."""
    tree = spec.tree
    if all(b.joint.link.massless for b in tree):
        raise SpecError(spec.source, path_of(-1, "joints"),
                        "every link is massless: the mass matrix would be singular")
    heavy = [not b.joint.link.massless for b in tree]
    for i in reversed(range(len(tree))):
        if heavy[i] and tree[i].parent >= 0:
            heavy[tree[i].parent] = True
    moves = [False] * spec.n
    for i, b in enumerate(tree):
        moves[b.coord] |= heavy[i]
    # Reported at the last body that moves nothing: a leaf (the payload may be 0).
    for i in reversed(range(len(tree))):
        b = tree[i]
        if not moves[b.coord] and not heavy[i]:
            where = (mimic_path_of(next(k for k, m in enumerate(spec.mimics) if m.joint is b.joint), "joint.link.mass")
                     if b.mimic else path_of(b.coord, "link.mass"))
            raise SpecError(spec.source, where,
                            "a link at the end of a branch must have mass, or its joint moves nothing")


def _kinetic_matrix(j: Joint) -> np.ndarray:
    """Twice the kinetic energy of ``j``'s link per unit joint velocity: ``S^T I S``, (nv, nv).

    ``S`` is the joint's motion subspace in the link frame (angular,
    linear at the link origin) and ``I`` the link's spatial inertia there: a
    column moves the centre of mass at ``v + w x c`` and turns the body at
    ``w``, so its energy is ``m |v + w x c|^2 + w^T Ic w``.
    """
    lk = j.link
    cols = joint_model(j.type).subspace([float(a) for a in j.axis])
    w = np.array([[float(x) for x in col[0]] for col in cols])  # (nv, 3)
    v = np.array([[float(x) for x in col[1]] for col in cols])
    u = v + np.cross(w, np.asarray(lk.com, dtype=float))
    return lk.mass * u @ u.T + w @ lk.inertia.matrix() @ w.T


def _check_leaves(spec: RobotSpec, path_of: PathOf, mimic_path_of: PathOf) -> None:
    """A coordinate that moves only links at the ends of branches must move inertia in every direction.

    Otherwise M(q) is singular at every configuration: a point mass on the
    axis of a revolute joint, a point mass on a spherical joint, a rotor of
    mass 0 on a prismatic joint. Deeper in the tree, what a joint moves
    depends on the configuration of the joints below, and a link with
    inertia in its subtree (which :func:`_check_masses` requires) leaves M
    singular at most where the robot is at a kinematic singularity.
    """
    tree = spec.tree
    has_child = {b.parent for b in tree}
    by_coord: dict[int, list[int]] = {}
    for i, b in enumerate(tree):
        by_coord.setdefault(b.coord, []).append(i)
    for idx in by_coord.values():
        if any(i in has_child for i in idx):
            continue
        links = [tree[i].joint.link for i in idx]
        # A link with mass and a positive definite tensor moves inertia in every direction; only
        # the others need the motion subspace (which imports sympy).
        if any(lk.mass > 0.0 and not check_inertia(spec.source, "", lk.inertia, lk.mass) for lk in links):
            continue
        K = sum(tree[i].multiplier ** 2 * _kinetic_matrix(tree[i].joint) for i in idx)
        lk = links[0]
        scale = max(lk.mass * (1.0 + float(np.dot(lk.com, lk.com))), float(np.trace(lk.inertia.matrix())))
        if float(np.linalg.eigvalsh(K)[0]) > 1e-12 * scale:
            continue
        b = tree[idx[0]]
        j = b.joint
        where = (mimic_path_of(next(m for m, mm in enumerate(spec.mimics) if mm.joint is j), "joint.link.inertia")
                 if b.mimic else path_of(b.coord, "link.inertia"))
        if j.type in ("revolute", "continuous"):
            why = ("turning its joint moves none of its inertia (its centre of mass is on the joint axis and its "
                   "moment about the axis is 0)")
            fix = "move the centre of mass off the axis or give the link inertia about it"
        else:
            why = f"some motion of its {j.type} joint moves none of its inertia"
            fix = "give the link mass and a positive definite inertia tensor"
        raise SpecError(spec.source, where,
                        f"link {lk.name!r} ends a branch and {why}, so the mass matrix would be singular at every "
                        f"configuration; {fix}")


def _check_globals(spec: RobotSpec, path_of: PathOf) -> None:
    for fld, v in (("end_effector.xyz", spec.end_effector.xyz), ("end_effector.rpy", spec.end_effector.rpy),
                   ("payload.offset", spec.payload.offset), ("gravity", spec.gravity)):
        _check_vec3(spec.source, path_of(-1, fld), v)
    if not _finite(spec.payload.mass) or spec.payload.mass < 0:
        raise SpecError(spec.source, path_of(-1, "payload.mass"),
                        f"must be a finite number >= 0, got {spec.payload.mass!r}")
