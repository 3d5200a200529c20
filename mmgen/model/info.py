"""What later stages need to know of a robot, without the robot object.

Code generation, the compiled cache, export and the simulator need a name
(the C prefix), the joints with their units, the parameter layout and a
hash of the description; :class:`ModelInfo` carries exactly that, so those
stages never take the whole :class:`mmgen.Robot`.
"""

from __future__ import annotations

import copy
import dataclasses
import hashlib
import json
from dataclasses import dataclass

from .joints import joint_model
from .params import ParamLayout, layout
from .spec import RobotSpec

__all__ = ["ModelInfo", "spec_dict", "hash_json", "INPUTS_MODE_IGNORED_FIELDS"]

#: Fields of the description that ``inputs``-mode code does not depend on
#: (they are entries of the runtime parameter vector, or not in the code at
#: all). ``*`` stands for every joint. Each link's mass is replaced by
#: whether it is massless, which does change the code.
INPUTS_MODE_IGNORED_FIELDS = (
    "joints[*].friction", "joints[*].limits", "joints[*].link.mass", "joints[*].link.com",
    "joints[*].link.inertia", "payload", "gravity",
    "mimics[*].joint.friction", "mimics[*].joint.limits", "mimics[*].joint.link.mass", "mimics[*].joint.link.com",
    "mimics[*].joint.link.inertia",
)


def spec_dict(spec: RobotSpec) -> dict:
    """The robot description as plain JSON-able data (source path excluded).

    Parameters
    ----------
    spec : RobotSpec
        The description.

    Returns
    -------
    dict
        Nested dicts and lists (tuples become lists), without the ``source`` field.
    """
    d = dataclasses.asdict(spec)
    d.pop("source", None)
    if not d["mimics"]:
        del d["mimics"]  # so that robots without mimic joints keep the hashes of mmgen before them
    return json.loads(json.dumps(d))  # tuples -> lists, as read back from manifest.json


def hash_json(obj) -> str:
    """SHA-256 of a JSON-able object, keys sorted (stable across runs).

    Parameters
    ----------
    obj : JSON-able object
        Dicts, lists, strings, numbers, booleans or None.

    Returns
    -------
    str
        Hexadecimal digest of the compact, key-sorted JSON text.
    """
    return hashlib.sha256(json.dumps(obj, sort_keys=True, separators=(",", ":")).encode()).hexdigest()


def _drop(d: dict, path: str) -> None:
    head, _, rest = path.partition(".")
    if head.endswith("[*]"):
        for item in d[head[:-3]]:
            _drop(item, rest)
    elif rest:
        _drop(d[head], rest)
    else:
        d[head] = None


@dataclass(frozen=True)
class ModelInfo:
    """A robot's identity as code generation sees it.

    Attributes
    ----------
    name : str
        C identifier prefixing every generated symbol.
    joint_names : tuple of str
    joint_units : tuple of str
        ``"m"`` or ``"rad"`` per velocity (per joint where every joint has one coordinate): the
        position unit that entry of qd is the rate of.
    nq, nv : int
        Sizes of q and of qd (equal, and equal to the number of joints, for one-coordinate joints).
    q_names, v_names : tuple of str
        A name per entry of q and of qd (``joint[k]`` for a joint of several coordinates).
    layout : ParamLayout
    spec_data : dict
        :func:`spec_dict` of the description (recorded in manifests).
    """

    name: str
    joint_names: tuple[str, ...]
    joint_units: tuple[str, ...]
    layout: ParamLayout
    spec_data: dict
    nq: int = 0
    nv: int = 0
    q_names: tuple[str, ...] = ()
    v_names: tuple[str, ...] = ()

    @classmethod
    def from_spec(cls, spec: RobotSpec) -> "ModelInfo":
        """The information of a validated description.

        Parameters
        ----------
        spec : RobotSpec
        """
        return cls(name=spec.name, joint_names=tuple(j.name for j in spec.joints),
                   joint_units=tuple(spec.v_units()), layout=layout(spec), spec_data=spec_dict(spec),
                   nq=spec.nq, nv=spec.nv, q_names=tuple(spec.q_names()), v_names=tuple(spec.v_names()))

    def normalize_q(self, q):
        """``q`` with every joint's coordinates projected onto its configuration space (unit quaternions).

        Parameters
        ----------
        q : (nq,) array

        Returns
        -------
        list of float
        """
        out, k = [], 0
        for j in self.spec_data["joints"]:
            jm = joint_model(j["type"])
            out += jm.normalize(list(q[k:k + jm.nq]))
            k += jm.nq
        return out

    @property
    def n(self) -> int:
        """Number of joints."""
        return len(self.joint_names)

    @property
    def spec_hash(self) -> str:
        """Hash of the whole description (every number counts)."""
        return hash_json(self.spec_data)

    def structure_hash(self, mode: str) -> str:
        """Hash of what the generated code of ``mode`` depends on.

        In ``inputs`` mode the fields in :data:`INPUTS_MODE_IGNORED_FIELDS`
        are left out: editing a mass, inertia, friction coefficient or the
        payload keeps the hash, so the compiled artifact is reused. In
        ``baked`` mode every number counts.

        Parameters
        ----------
        mode : str
            ``"inputs"`` or ``"baked"`` (any other value hashes the whole description, as ``"baked"``).

        Returns
        -------
        str
            Hexadecimal SHA-256 digest.
        """
        d = copy.deepcopy(self.spec_data)
        if mode == "inputs":
            joints = d["joints"] + [m["joint"] for m in d.get("mimics", ())]
            massless = [j["link"]["mass"] == 0.0 and not any(j["link"]["inertia"].values()) for j in joints]
            for path in INPUTS_MODE_IGNORED_FIELDS:
                if path.partition("[")[0] in d:
                    _drop(d, path)
            for j, m in zip(joints, massless):
                j["link"]["massless"] = m
        return hash_json(d)
