"""Robot description files in TOML (stdlib :mod:`tomllib`).

Format (every number in SI units; see ``mmgen/model/robots/mobile_manipulator.toml``
for a commented example)::

    name = "my_robot"              # C identifier, prefixes generated symbols
    gravity = [0.0, 0.0, -9.81]    # m/s^2, world frame        (optional)
    base = "world"                 # name of the fixed link    (optional)
    frames = ["upper_arm"]         # links whose poses and Jacobians are generated too (optional)

    [[joints]]                     # one table per joint, world outwards
    name = "shoulder"
    type = "revolute"              # or "continuous", "prismatic" (one coordinate about or along axis),
                                   # "translation", "planar", "spherical", "free-flyer" (several
                                   # coordinates, Pinocchio's conventions: mmgen.model.joints)
    axis = [0.0, 0.0, 1.0]         # unit vector, joint frame (one-coordinate types only)
    parent = "torso"               # parent link (optional; default: the previous joint's link,
                                   # the base for the first joint); naming one makes a tree
    xyz = [0.0, 0.0, 0.1]          # joint origin in parent link, m (optional)
    rpy = [0.0, 0.0, 0.0]          # rad, URDF convention       (optional)
    limits = { lower = -3.0, upper = 3.0, effort = 50.0, velocity = 2.0 }   # optional
    friction = { viscous = 0.5, coulomb = 0.3, static = 0.4, stribeck_velocity = 0.05 }  # optional
    mimic = { joint = "elbow", multiplier = 1.0, offset = 0.0 }  # optional: q = multiplier q_elbow + offset,
                                   # a coupled joint (not a coordinate; no friction or limits of its own)

    [joints.link]                  # the link this joint carries
    name = "upper_arm"
    mass = 2.0                     # kg; 0 (and no inertia) declares a massless virtual link
    com = [0.0, 0.0, 0.15]         # m, link frame             (optional)
    inertia = { ixx = 0.02, iyy = 0.02, izz = 0.003, ixy = 0.0, ixz = 0.0, iyz = 0.0 }  # kg m^2 about the COM

    [end_effector]                 # in the last link frame    (optional)
    link = "upper_arm"             # the link it is fixed to   (optional; default: the last joint's)
    xyz = [0.0, 0.0, 0.2]
    rpy = [0.0, 0.0, 0.0]

    [payload]                      # point mass held at the end effector (optional)
    mass = 0.0                     # kg
    offset = [0.0, 0.0, 0.0]       # m, end-effector frame

Unknown keys are errors (they are almost always typos).
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
from pathlib import Path
from typing import Any

from ..errors import SpecError
from .joints import JOINT_MODELS
from .spec import EndEffector, Friction, Inertia, Joint, Limits, Link, Mimic, Payload, RobotSpec, validate

__all__ = ["load_toml", "parse_toml", "spec_from_dict", "Table", "read_source", "toml_data"]


#: Largest robot or scenario file read (a real robot's URDF is well below).
MAX_FILE_BYTES = 16 * 2**20


class Table:
    """Reads one TOML table, checking types and rejecting unknown keys.

    Shared by robot and scenario loaders so that both give the same errors.

    Parameters
    ----------
    data : dict
        The parsed table.
    path : str
        Dotted location of the table in the file (``""`` for the top level), used in error messages.
    source : str
        File name (or ``"<string>"``) named in error messages.

    Raises
    ------
    SpecError
        If ``data`` is not a table.
    """

    def __init__(self, data: Any, path: str, source: str):
        if not isinstance(data, dict):
            raise SpecError(source, path or "<top level>", f"must be a table, got {type(data).__name__}")
        self.data = data
        self.path = path
        self.source = source
        self.seen: set[str] = set()
        self.allowed: set[str] = set()

    def _p(self, key: str) -> str:
        return f"{self.path}.{key}" if self.path else key

    def error(self, key: str, rule: str) -> SpecError:
        """A SpecError for ``key`` of this table.

        Parameters
        ----------
        key : str
            Key in this table.
        rule : str
            The message: what the value broke.

        Returns
        -------
        SpecError
            Naming the file and the dotted path of ``key`` (not raised here).
        """
        return SpecError(self.source, self._p(key), rule)

    def has(self, key: str) -> bool:
        """Whether ``key`` is present.

        Parameters
        ----------
        key : str
            Key in this table.
        """
        return key in self.data

    def declare(self, keys) -> None:
        """Name keys that are allowed here although this reader may not read them.

        Parameters
        ----------
        keys : iterable of str
            Keys that :meth:`finish` accepts even if unread.
        """
        self.allowed.update(keys)

    def raw(self, key: str, required: bool = True, default: Any = None) -> Any:
        """The value of ``key`` as parsed (SpecError if required and missing).

        Parameters
        ----------
        key : str
            Key in this table.
        required : bool
            Whether a missing key is an error; if False, a missing key gives ``default``.
        default : object
            Value returned when the key is absent and not required.

        Returns
        -------
        object
        """
        self.seen.add(key)
        if key not in self.data:
            if required:
                raise self.error(key, "required key is missing")
            return default
        return self.data[key]

    def number(self, key: str, required: bool = True, default: float | None = None) -> float | None:
        """A finite number (int or float in the file).

        Parameters
        ----------
        key : str
            Key in this table.
        required : bool
            Whether a missing key is an error; if False, a missing key gives ``default``.
        default : float or None
            Value returned when the key is absent and not required.

        Returns
        -------
        float or None

        Raises
        ------
        SpecError
            If the key is required and missing, or the value is not a finite number (booleans are refused).
        """
        v = self.raw(key, required, default)
        if v is None and not required:
            return default
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise self.error(key, f"must be a number, got {type(v).__name__} {v!r}")
        if not math.isfinite(v):
            raise self.error(key, f"must be finite, got {v!r}")
        return float(v)

    def string(self, key: str, required: bool = True, default: str | None = None) -> str | None:
        """A string.

        Parameters
        ----------
        key : str
            Key in this table.
        required : bool
            Whether a missing key is an error; if False, a missing key gives ``default``.
        default : str or None
            Value returned when the key is absent and not required.

        Returns
        -------
        str or None

        Raises
        ------
        SpecError
            If the key is required and missing, or the value is not a string.
        """
        v = self.raw(key, required, default)
        if v is None and not required:
            return default
        if not isinstance(v, str):
            raise self.error(key, f"must be a string, got {type(v).__name__} {v!r}")
        return v

    def boolean(self, key: str, required: bool = True, default: bool | None = None) -> bool | None:
        """A boolean (TOML true or false).

        Parameters
        ----------
        key : str
            Key in this table.
        required : bool
            Whether a missing key is an error; if False, a missing key gives ``default``.
        default : bool or None
            Value returned when the key is absent and not required.

        Returns
        -------
        bool or None

        Raises
        ------
        SpecError
            If the key is required and missing, or the value is not a boolean.
        """
        v = self.raw(key, required, default)
        if v is None and not required:
            return default
        if not isinstance(v, bool):
            raise self.error(key, f"must be true or false, got {v!r}")
        return v

    def vector(self, key: str, size: int | None = 3, required: bool = True,
               default: tuple[float, ...] | None = None) -> tuple[float, ...] | None:
        """A list of finite numbers, of ``size`` entries unless None.

        Parameters
        ----------
        key : str
            Key in this table.
        size : int or None
            Required number of entries; None accepts any length.
        required : bool
            Whether a missing key is an error; if False, a missing key gives ``default``.
        default : tuple of float or None
            Value returned when the key is absent and not required.

        Returns
        -------
        tuple of float or None

        Raises
        ------
        SpecError
            If the key is required and missing, the value is not a list, has the wrong length,
            or holds an entry that is not a finite number.
        """
        v = self.raw(key, required, default)
        if v is default and not required:
            return default
        if not isinstance(v, list):
            raise self.error(key, f"must be a list of numbers, got {type(v).__name__} {v!r}")
        if size is not None and len(v) != size:
            raise self.error(key, f"must have {size} entries, got {len(v)}")
        out = []
        for i, x in enumerate(v):
            if isinstance(x, bool) or not isinstance(x, (int, float)):
                raise SpecError(self.source, f"{self._p(key)}[{i}]", f"must be a number, got {x!r}")
            if not math.isfinite(x):
                raise SpecError(self.source, f"{self._p(key)}[{i}]", f"must be finite, got {x!r}")
            out.append(float(x))
        return tuple(out)

    def table(self, key: str, required: bool = True) -> "Table | None":
        """A sub-table, or None when absent and not required.

        Parameters
        ----------
        key : str
            Key in this table.
        required : bool
            Whether a missing key is an error.

        Returns
        -------
        Table or None
        """
        v = self.raw(key, required, None)
        if v is None:
            return None
        return Table(v, self._p(key), self.source)

    def tables(self, key: str) -> list["Table"]:
        """An array of tables ([[key]]).

        Parameters
        ----------
        key : str
            Key in this table; it is required.

        Returns
        -------
        list of Table
            One per entry, with paths ``key[i]``.

        Raises
        ------
        SpecError
            If the key is missing or is not an array.
        """
        v = self.raw(key)
        if not isinstance(v, list):
            raise self.error(key, f"must be an array of tables ([[{key}]]), got {type(v).__name__}")
        return [Table(x, f"{self._p(key)}[{i}]", self.source) for i, x in enumerate(v)]

    def finish(self) -> None:
        """Raise on keys that were never read (typos, unsupported fields)."""
        extra = sorted(set(self.data) - self.seen - self.allowed)
        if extra:
            raise self.error(extra[0], f"unknown key (allowed here: {', '.join(sorted(self.seen | self.allowed))})")


def _link(t: Table) -> Link:
    name = t.string("name")
    mass = t.number("mass")
    com = t.vector("com", required=False, default=(0.0, 0.0, 0.0))
    it = t.table("inertia", required=False)
    if it is None:
        if mass != 0.0:
            raise t.error("inertia", "required key is missing (only a massless link may omit it)")
        inertia = Inertia()
    else:
        inertia = Inertia(*(it.number(k) for k in ("ixx", "iyy", "izz")),
                          *(it.number(k, required=False, default=0.0) for k in ("ixy", "ixz", "iyz")))
        it.finish()
    t.finish()
    return Link(name=name, mass=mass, com=com, inertia=inertia)


def _joint(t: Table) -> tuple[Joint, tuple | None]:
    name = t.string("name")
    jtype = t.string("type")
    parent = t.string("parent", required=False, default=None)
    several = jtype in JOINT_MODELS and not JOINT_MODELS[jtype].one_dof
    if several and t.has("axis"):
        raise t.error("axis", f"a {jtype} joint has no axis (it moves along or about all of its frame's)")
    axis = (0.0, 0.0, 1.0) if several else t.vector("axis")
    xyz = t.vector("xyz", required=False, default=(0.0, 0.0, 0.0))
    rpy = t.vector("rpy", required=False, default=(0.0, 0.0, 0.0))
    lt = t.table("limits", required=False)
    limits = Limits()
    if lt is not None:
        limits = Limits(*(lt.number(k, required=False) for k in ("lower", "upper", "effort", "velocity")))
        lt.finish()
    ft = t.table("friction", required=False)
    friction = Friction()
    if ft is not None:
        coul = ft.number("coulomb", required=False, default=0.0)
        friction = Friction(
            viscous=ft.number("viscous", required=False, default=0.0),
            coulomb=coul,
            static=ft.number("static", required=False, default=coul),
            stribeck_velocity=ft.number("stribeck_velocity", required=False, default=0.01),
        )
        ft.finish()
    mt = t.table("mimic", required=False)
    follows = None
    if mt is not None:
        for key in ("friction", "limits"):
            if t.has(key):
                raise t.error(key, "a mimic joint has no friction or limits of its own (its leader's apply)")
        follows = (mt.string("joint"), mt.number("multiplier", required=False, default=1.0),
                   mt.number("offset", required=False, default=0.0))
        mt.finish()
    link = _link(t.table("link"))
    t.finish()
    joint = Joint(name=name, type=jtype, axis=axis, link=link, xyz=xyz, rpy=rpy,
                  limits=limits, friction=friction, parent=parent)
    return joint, follows


def spec_from_dict(data: Any, source: str = "<string>") -> RobotSpec:
    """Build and validate a :class:`RobotSpec` from parsed TOML data.

    Parameters
    ----------
    data : dict
        The parsed file, laid out as in the module docstring.
    source : str
        File name named in error messages and recorded as the spec's ``source``.

    Returns
    -------
    RobotSpec

    Raises
    ------
    SpecError
        On any missing, unknown, mistyped or physically impossible field.
    """
    top = Table(data, "", source)
    name = top.string("name")
    gravity = top.vector("gravity", required=False, default=(0.0, 0.0, -9.81))
    base = top.string("base", required=False, default="world")
    frames = top.raw("frames", required=False, default=[])
    if not isinstance(frames, list) or not all(isinstance(f, str) for f in frames):
        raise top.error("frames", f"must be a list of link names, got {frames!r}")
    entries = [_joint(t) for t in top.tables("joints")]
    joints, mimics, at, mimic_at = [], [], [], []
    prev = base
    for k, (j, follows) in enumerate(entries):
        if follows is None:
            # "The previous joint's link" is the previous entry's, a mimic joint's too.
            last = joints[-1].link.name if joints else base
            parent = j.parent if j.parent is not None else (None if prev == last else prev)
            joints.append(dataclasses.replace(j, parent=parent))
            at.append(k)
        else:
            mimics.append(Mimic(dataclasses.replace(j, parent=j.parent if j.parent is not None else prev), *follows))
            mimic_at.append(k)
        prev = j.link.name
    ee = EndEffector()
    et = top.table("end_effector", required=False)
    if et is not None:
        ee = EndEffector(xyz=et.vector("xyz", required=False, default=(0.0, 0.0, 0.0)),
                         rpy=et.vector("rpy", required=False, default=(0.0, 0.0, 0.0)),
                         link=et.string("link", required=False, default=None))
        et.finish()
    payload = Payload()
    pt = top.table("payload", required=False)
    if pt is not None:
        payload = Payload(mass=pt.number("mass", required=False, default=0.0),
                          offset=pt.vector("offset", required=False, default=(0.0, 0.0, 0.0)))
        pt.finish()
    top.finish()
    spec = RobotSpec(name=name, joints=tuple(joints), end_effector=ee, payload=payload,
                     gravity=gravity, base=base, source=source, requested_frames=tuple(frames), mimics=tuple(mimics))

    def path_of(i: int, field: str) -> str:
        return f"joints[{at[i]}].{field}" if i >= 0 else field

    def mimic_path_of(k: int, field: str) -> str:
        if field.startswith("joint."):
            return f"joints[{mimic_at[k]}].{field[6:]}"
        return f"joints[{mimic_at[k]}].mimic." + {"leader": "joint"}.get(field, field)

    return validate(spec, path_of, mimic_path_of)


def read_source(path: str | Path) -> str:
    """The text of a description file; SpecError if it cannot be read.

    Parameters
    ----------
    path : str or Path
        The file, read as UTF-8.

    Returns
    -------
    str
    """
    try:
        size = Path(path).stat().st_size
        if size > MAX_FILE_BYTES:
            raise SpecError(str(path), "<file>", f"is {size} bytes; description files are at most "
                                                 f"{MAX_FILE_BYTES} bytes")
        return Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise SpecError(str(path), "<file>", f"cannot read: {exc}") from None


def toml_data(text: str, source: str) -> dict:
    """Parsed TOML; SpecError naming the file on a syntax error.

    Parameters
    ----------
    text : str
        TOML text.
    source : str
        File name named in error messages.

    Returns
    -------
    dict
    """
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SpecError(source, "<syntax>", f"not valid TOML: {exc}") from None
    except RecursionError:
        raise SpecError(source, "<syntax>", "arrays or tables nested too deeply") from None


def parse_toml(text: str, source: str = "<string>") -> RobotSpec:
    """Parse a robot description from TOML text (see the module docstring).

    Parameters
    ----------
    text : str
        TOML text.
    source : str
        File name named in error messages and recorded as the spec's ``source``.

    Returns
    -------
    RobotSpec
        The validated description.

    Raises
    ------
    SpecError
        On a syntax error or any invalid field.
    """
    return spec_from_dict(toml_data(text, source), source)


def load_toml(path: str | Path) -> RobotSpec:
    """Load and validate a robot description file.

    Parameters
    ----------
    path : str or Path
        A TOML file laid out as in the module docstring.

    Returns
    -------
    RobotSpec

    Raises
    ------
    SpecError
        If the file cannot be read, is not valid TOML, or breaks a rule of the description.
    """
    return parse_toml(read_source(path), str(path))
