"""Joint and link names, and the C names they become.

The Python API keeps every name as the file wrote it (``joint_names``,
frames, the parameter names ``link.<link>.<key>``, the description).
Where a name reaches C (the parameter index macros of the generated header,
``<ROBOT>_P_LINK_<LINK>_MASS``) it goes through one mapping,
:func:`c_name`: every character other than an ASCII letter, a digit or
``_`` becomes ``_``, and macros are upper case (:func:`c_macro`). So
``joint_8.0`` becomes ``joint_8_0`` and ``iris__/imu_link`` becomes
``iris___imu_link``. Symbols (sympy) and CasADi inputs do not need it: they
are matched by object, not by name, and the names are unique. No file is
named after a joint or link today; a stage that names one must use
:func:`c_name` too (``/`` would make a folder).

The mapping is deterministic and has no state: two names of the same kind
whose :func:`c_key` (the upper-case C name) is the same would give the same
macro, so :func:`mmgen.model.spec.validate` refuses them, naming both; this
covers names that differ only in case, in ``-``/``_`` (the rule of old) or
in ``.``/``/``.
"""

from __future__ import annotations

import re

__all__ = ["NAME_RE", "NAME_RULE", "c_name", "c_key", "c_macro", "c_renames", "c_renames_line"]

#: Joint and link names: 1 to 64 ASCII letters, digits, ``_``, ``-``, ``.`` or ``/``, starting with a
#: letter or digit. ``.`` and ``/`` are in real files (``joint_8.0`` in the Allegro hand,
#: ``iris__/imu_link``, ``LFoot/FSR/...`` in Romeo); spaces, quotes, ``*`` and the like are not: they
#: would break field paths (``joint[@name='...']``), C comments (``*/``) or command lines.
NAME_RE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_./-]{0,63}$")
NAME_RULE = ("must be 1 to 64 ASCII letters, digits, '_', '-', '.' or '/', starting with a letter or digit "
             "(in C macros every character but letters, digits and '_' becomes '_')")

_NOT_C = re.compile(r"[^A-Za-z0-9_]")


def c_name(name: str) -> str:
    """The C-safe form of a name: every character outside ``[A-Za-z0-9_]`` becomes ``_``.

    The result is a component of a C identifier or macro (it follows a
    prefix such as ``<ROBOT>_P_LINK_``), so it may start with a digit.

    Parameters
    ----------
    name : str
        A joint or link name (or any text, such as a parameter name).

    Returns
    -------
    str
        Of the same length as ``name``.
    """
    return _NOT_C.sub("_", name)


def c_key(name: str) -> str:
    """What a name becomes in C macros (upper case): two names with the same key would collide.

    Parameters
    ----------
    name : str

    Returns
    -------
    str
    """
    return c_name(name).upper()


def c_macro(text: str) -> str:
    """A C macro component of any text, e.g. ``link.joint_8.0.mass`` -> ``LINK_JOINT_8_0_MASS``.

    Parameters
    ----------
    text : str
        A parameter name, a robot name, ...

    Returns
    -------
    str
    """
    return c_key(text)


def c_renames(spec) -> list[tuple[str, str]]:
    """The names of the robot that reach C and change there, with their C names.

    Joints (mimic joints too) and the links they carry reach C through the
    parameter names; frames and the base do not.

    Parameters
    ----------
    spec : mmgen.model.spec.RobotSpec
        (Not imported here: spec.py imports this module for its name rules.)

    Returns
    -------
    list of (str, str)
        (name, :func:`c_name` of it), in tree order, joints before links, each name once.
    """
    tree = [b.joint for b in spec.tree]
    out: dict[str, str] = {}
    for nm in [j.name for j in tree] + [j.link.name for j in tree]:
        if c_name(nm) != nm:
            out.setdefault(nm, c_name(nm))
    return list(out.items())


def c_renames_line(spec, limit: int = 8) -> str | None:
    """One line for ``mmgen info`` saying which names C sees differently, or None if none changes.

    Parameters
    ----------
    spec : mmgen.model.spec.RobotSpec
    limit : int
        Pairs shown before "and k more".

    Returns
    -------
    str or None
        For example ``C names: 'joint_8.0' -> joint_8_0, 'joint_9.0' -> joint_9_0``.
    """
    pairs = c_renames(spec)
    if not pairs:
        return None
    shown = ", ".join(f"{nm!r} -> {c}" for nm, c in pairs[:limit])
    more = f" and {len(pairs) - limit} more" if len(pairs) > limit else ""
    return f"C names: {shown}{more} (characters other than letters, digits and '_' become '_')"
