"""What the C API adds to CasADi's functions: gain layouts, work and stack sizes.

The C function users call, ``<robot>_<name>``, wraps CasADi's entry point
``<robot>_<name>_casadi``. For most functions the two take the same
arrays. This module describes where the C API says more than CasADi does:

Gain vectors
    :func:`gain_layout` reads a controller's gain-vector layout from its
    dataclass in :mod:`mmgen.controllers` (``unpack`` of ``0, 1, 2, ...``
    gives every part's offsets), so the header's index macros
    (``<ROBOT>_NTSMC_GAIN_BETA`` ...) cannot drift from the Python side, and
    the defaults (``<ROBOT>_NTSMC_DEFAULT_GAINS``) are the dataclass
    defaults, which are the ``paper`` scenario's gains (``mmgen.study.scenario.PAPER``: the
    paper's own for NTSMC, CTC and PID, its NTSMC's analogue for SMC).
    A part the law derives from another one is not asked of C users: the
    registry's NTSMC vector ends with ``p/q, q/p``; the C function takes
    ``p/q`` only and computes ``q/p = 1 / (p/q)`` itself
    (:attr:`GainLayout.derived`, :meth:`GainLayout.to_casadi`).
Work and stack
    :func:`code_work` reads what a generated file's own ``<cname>_work``
    function tells its callers (an SX function keeps its intermediates in
    local variables, so it asks for no ``w`` at all) and how many local
    intermediates it declares; the header turns both into bytes
    (``<ROBOT>_<NAME>_WORK_BYTES``, ``<ROBOT>_<NAME>_STACK_BYTES``).
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from ..controllers.registry import by_controller, controller_specs

__all__ = ["GainPart", "GainLayout", "gain_layout", "GAIN_CLASSES", "code_work", "STACK_SLACK_BYTES", "HELPERS",
           "evaluate_c_api"]

#: Registry name -> gain dataclass, for the controllers whose last input is ``gains``: a live view of the
#: controller registry (:mod:`mmgen.controllers.registry`).
GAIN_CLASSES = by_controller(lambda spec: spec.gains)

#: Bytes every ``<ROBOT>_<NAME>_STACK_BYTES`` bound adds to the arrays and intermediates it counts:
#: return addresses, saved registers and the compiler's own spill slots. Measured on the built-in robot
#: with gcc -fstack-usage on x86-64: at most 212 bytes at -O0, none at -O1 and above (most intermediates
#: then live in registers); the rest is a margin for other compilers and ABIs.
STACK_SLACK_BYTES = 512

@dataclass(frozen=True)
class GainPart:
    """One named part of a gain vector.

    Attributes
    ----------
    name : str
        The field of the gain dataclass's ``unpack`` (``beta``, ``ratio``, ...).
    offset : int
        Index of its first entry in the vector.
    size : int
        Entries: n for a per-joint gain, 1 for a scalar.
    per_joint : bool
    unit, doc : str
        For the header.
    reciprocal_of : str or None
        For a derived part, the part it is ``1 /`` of.
    """

    name: str
    offset: int
    size: int
    per_joint: bool
    unit: str
    doc: str
    reciprocal_of: str | None = None

    @property
    def macro(self) -> str:
        """The part's name as a C macro component (``INV_RATIO``)."""
        return re.sub(r"\W", "_", self.name).upper()


@dataclass(frozen=True)
class GainLayout:
    """The gain vector of one controller as the C API takes it.

    Attributes
    ----------
    controller : str
        Registry name (``"ntsmc"``).
    n : int
        Joints.
    parts : tuple of GainPart
        What C users pass, in order; ``size`` entries in all.
    derived : tuple of GainPart
        Parts of the registry's vector that the C function computes and
        appends (``q/p`` of NTSMC); their offsets follow ``parts``.
    defaults : (size,) array
        The dataclass defaults (the ``paper`` scenario's gains), in the C layout.
    """

    controller: str
    n: int
    parts: tuple[GainPart, ...]
    derived: tuple[GainPart, ...]
    defaults: np.ndarray

    @property
    def size(self) -> int:
        """Entries of the vector C users pass (``<ROBOT>_<CTRL>_NGAIN``)."""
        return sum(p.size for p in self.parts)

    @property
    def casadi_size(self) -> int:
        """Entries of the registry's vector, which the ``_casadi`` entry point takes."""
        return self.size + sum(p.size for p in self.derived)

    def to_casadi(self, v) -> np.ndarray:
        """The registry's vector from a C-layout one: the derived parts appended.

        Parameters
        ----------
        v : (size,) array
            Gains in the layout of the C function.

        Returns
        -------
        (casadi_size,) array
        """
        v = np.asarray(v, dtype=float).ravel()
        if v.shape != (self.size,):
            raise ValueError(f"{self.controller} gains: expected {self.size} entries, got {v.shape}")
        by_name = {p.name: p for p in self.parts}
        extra = [1.0 / v[by_name[d.reciprocal_of].offset] for d in self.derived]
        return np.concatenate([v, np.asarray(extra, dtype=float)])

    def to_c(self, v) -> np.ndarray:
        """The C layout of a registry vector: the derived parts dropped.

        Parameters
        ----------
        v : (casadi_size,) array
            Gains in the registry's layout (``NTSMCGains.to_vector``, ...).

        Returns
        -------
        (size,) array
        """
        v = np.asarray(v, dtype=float).ravel()
        if v.shape != (self.casadi_size,):
            raise ValueError(f"{self.controller} gains: expected {self.casadi_size} entries, got {v.shape}")
        return v[:self.size].copy()

    def describe_defaults(self) -> str:
        """The defaults in words for the header (``beta 8.0, ..., p/q 5/3``); equal entries are listed once."""
        out = []
        for p in self.parts:
            v = self.defaults[p.offset:p.offset + p.size]
            if p.name == "ratio":
                text = str(Fraction(float(v[0])).limit_denominator(99))
            elif np.all(v == v[0]):
                text = repr(float(v[0])) + (" (every joint)" if p.per_joint and p.size > 1 else "")
            else:
                text = "[" + ", ".join(repr(float(x)) for x in v) + "]"
            out.append(f"{'p/q' if p.name == 'ratio' else p.name} {text}")
        return ", ".join(out)


def gain_layout(name: str, n: int, size: int | None = None) -> GainLayout | None:
    """The C layout of controller ``name``'s gain vector, or None for a function without one.

    Parameters
    ----------
    name : str
        Registry name; only registered controllers (:data:`GAIN_CLASSES`) have a layout.
    n : int
        Joints.
    size : int or None
        The registry's ``gains`` port length; a layout that does not match
        it is not used (None is returned).

    Returns
    -------
    GainLayout or None

    Raises
    ------
    ValueError
        If the dataclass's parts do not tile the vector, or a derived part
        is not at its end.
    """
    spec = next((c for c in controller_specs() if c.name == name), None)
    if spec is None or (size is not None and spec.gains.size(n) != size):
        return None
    cls = spec.gains
    total = cls.size(n)
    slices = cls.unpack(np.arange(total), n)
    parts, derived, covered = [], [], []
    for field, sl in zip(slices._fields, slices):
        idx = np.atleast_1d(np.asarray(sl))
        offset, count = int(idx[0]), int(idx.size)
        if not np.array_equal(idx, np.arange(offset, offset + count)):
            raise ValueError(f"{name} gains: part {field} is not contiguous")
        unit, doc = spec.part_docs.get(field, ("see the controller's documentation", field))
        part = GainPart(field, offset, count, np.ndim(sl) > 0, unit, doc, spec.reciprocals.get(field))
        (derived if part.reciprocal_of else parts).append(part)
        covered.extend(range(offset, offset + count))
    if sorted(covered) != list(range(total)):
        raise ValueError(f"{name} gains: the parts do not cover the {total} entries exactly once")
    parts.sort(key=lambda p: p.offset)
    derived.sort(key=lambda p: p.offset)
    c_size = sum(p.size for p in parts)
    if any(p.offset >= c_size for p in parts) or any(d.offset < c_size for d in derived):
        raise ValueError(f"{name} gains: a derived part must follow every part C users pass")
    defaults = np.asarray(cls().to_vector(n), dtype=float)[:c_size]
    return GainLayout(name, n, tuple(parts), tuple(derived), defaults)


_WORK_RE = r"{cname}_work\([^)]*\)\s*\{{\s*" + r"\s*".join(
    rf"if \(sz_{k}\) \*sz_{k} = (\d+);" for k in ("arg", "res", "iw", "w"))
_LOCALS_RE = re.compile(r"^\s*casadi_real (a\d+(?:, a\d+)*);$", re.M)


def code_work(code: str, cname: str, function) -> dict:
    """Work sizes of generated code as its own ``<cname>_work`` function states them.

    Parameters
    ----------
    code : str
        The CasADi-generated C of one function.
    cname : str
        Its entry point.
    function : casadi.Function
        The function as emitted; its own sizes are used where the code
        does not state them (an over-estimate, never too small).

    Returns
    -------
    dict
        ``sz_arg``, ``sz_res``, ``sz_iw``, ``sz_w`` (what a caller of the
        entry point provides) and ``locals`` (the intermediates the code
        declares as local variables, each one real).
    """
    m = re.search(_WORK_RE.format(cname=re.escape(cname)), code)
    if m:
        arg, res, iw, w = (int(x) for x in m.groups())
    else:
        arg, res, iw, w = function.sz_arg(), function.sz_res(), function.sz_iw(), function.sz_w()
    declared = sum(len(d.split(",")) for d in _LOCALS_RE.findall(code))
    return {"sz_arg": arg, "sz_res": res, "sz_iw": iw, "sz_w": w,
            "locals": max(declared, int(function.sz_w()))}


#: The C API's functions that are not registry entries: name -> what they compute.
HELPERS = {"fd_with_friction": "fd(q, qd, tau - friction(qd, p), p): forward dynamics with the plant's friction"}


def evaluate_c_api(registry, name: str, inputs: dict) -> dict[str, np.ndarray]:
    """What the C function ``<robot>_<name>`` returns, computed with the registry's CasADi functions.

    The Python twin of the generated C API, for checking it: gain vectors
    are taken in the C layout (the derived parts are appended, as the C
    function does), and ``fd_with_friction`` is ``fd`` of ``tau`` minus
    ``friction``, as the plant of :mod:`mmgen.sim.plant` applies it.

    Parameters
    ----------
    registry : Registry
        The registry the C tree was generated from.
    name : str
        A registry entry or a name of :data:`HELPERS`.
    inputs : dict of str -> array
        The C function's inputs by port name (flat, column-major).

    Returns
    -------
    dict of str -> array
        Every output by port name, flat and column-major.
    """
    def call(entry, ins):
        res = entry.function(**{p.name: np.asarray(ins[p.name], dtype=float) for p in entry.inputs})
        return {k: np.array(v).ravel(order="F") for k, v in res.items()}

    if name == "fd_with_friction":
        tau_f = call(registry["friction"], inputs)["tau_f"]
        return call(registry["fd"], dict(inputs, tau=np.asarray(inputs["tau"], dtype=float) - tau_f))
    entry = registry[name]
    ins = dict(inputs)
    q = next((p for p in entry.inputs if p.name in ("q", "qd")), None)
    gports = [p for p in entry.inputs if p.name == "gains"]
    layout = gain_layout(name, q.shape[0], gports[0].size) if (q is not None and gports) else None
    if layout is not None:
        ins["gains"] = layout.to_casadi(ins["gains"])
    return call(entry, ins)
