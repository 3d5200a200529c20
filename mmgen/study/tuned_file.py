"""Tuned-gains files (``mmgen tune`` writes them, the ``tuned`` rule reads them): reading and checking.

:func:`load_tuned` reads one against the scenario that supplies what the file
leaves out; :func:`check_tuned_fit` refuses gains tuned for another number of
joints before any run. Writing is :func:`mmgen.study.tune.write_tuned`'s.
"""

from __future__ import annotations

import dataclasses
import logging
from pathlib import Path

import numpy as np

from ..controllers.registry import by_controller
from ..errors import SpecError
from ..model.toml_reader import Table, read_source, toml_data
from .scenario import Scenario, scenario_gains

__all__ = ["load_tuned", "check_tuned_fit", "tuned_vectors", "FREE", "TUNED_FORMAT"]

log = logging.getLogger(__name__)

#: The gains tuned per controller (the others keep the scenario's values): each registered controller's
#: ``free`` (:mod:`mmgen.controllers.registry`), a live view.
FREE = by_controller(lambda spec: spec.free)
#: The ``format`` line of a tuned-gains file.
TUNED_FORMAT = "mmgen-tuned/1"


def tuned_vectors(tuned: dict, n: int) -> dict:
    """The gain vectors of a tuned-gains file for an n-joint robot.

    Parameters
    ----------
    tuned : dict
        :func:`load_tuned`'s result.
    n : int
        Joints of the robot the gains are used on.

    Returns
    -------
    dict
        controller -> gain vector, for every registered controller.

    Raises
    ------
    SpecError
        Naming the file and the controller's table when one is missing or does not fit the robot.
    """
    src = tuned.get("source", "<tuned gains>")
    out = {}
    for ctrl in FREE:
        if ctrl not in tuned:
            raise SpecError(src, ctrl, "no tuned gains for this controller (the tuned rule runs every registered one)")
        try:
            out[ctrl] = tuned[ctrl].to_vector(n)
        except ValueError as exc:
            raise SpecError(src, ctrl, f"{exc} (the robot has {n} joints)") from None
    return out


def check_tuned_fit(tuned: dict, n: int, robot: str = "the robot") -> None:
    """Refuse tuned gains whose per-joint lists do not fit an n-joint robot, before any run.

    Parameters
    ----------
    tuned : dict
        :func:`load_tuned`'s result (the controllers it holds are checked).
    n : int
        Joints of the robot the gains are to be used on.
    robot : str
        Its name, for the message.

    Raises
    ------
    SpecError
        Naming the file, the gain, its length, the robot's joints and the scenario the gains were tuned for.
    """
    src = tuned.get("source", "<tuned gains>")
    tables = [(ctrl, tuned.get(ctrl)) for ctrl in FREE]
    tables += [(f"starts.{ctrl}", g) for ctrl, rows in tuned.get("starts", {}).items() for g in rows]
    for where, g in tables:
        ctrl = where.rpartition(".")[2]
        for name in FREE[ctrl] if g is not None else ():
            v = getattr(g, name)
            if np.ndim(v) and len(v) != n:
                raise SpecError(src, f"{where}.{name}", f"has {len(v)} entries, one per joint of the robot it was "
                                                        f"tuned on (scenario {tuned.get('scenario')!r}); {robot} has "
                                                        f"{n} joints: tune gains for it with mmgen tune")


def load_tuned(path: str | Path, sc: Scenario) -> dict:
    """Read a tuned-gains file: controller -> gains (the scenario's gains with the file's values).

    Parameters
    ----------
    path : str or Path
    sc : Scenario
        Supplies what the file leaves out (p, q, form).

    Returns
    -------
    dict
        controller -> gains (``{"ntsmc": NTSMCGains, ...}``) for the tables present, plus
        ``tune`` and ``result`` (the file's records), ``scenario`` and ``source`` (the path), and ``starts``
        (controller -> list of gains, one per start of a multi-start tuning; empty without one).

    Raises
    ------
    SpecError
        Naming the file and field.
    """
    from .scenario import _read_fields
    src = str(path)
    data = toml_data(read_source(src), src)
    top = Table(data, "", src)
    top.declare(["format", "scenario", "tune", "result", "starts", *FREE])
    if top.raw("format") != TUNED_FORMAT:
        raise top.error("format", f"must be {TUNED_FORMAT!r} (a file written by mmgen tune)")
    name = top.string("scenario")
    for key in ("tune", "result", "starts"):
        if top.has(key) and not isinstance(top.raw(key), dict):
            raise top.error(key, "must be a table")
    if isinstance(data.get("result"), dict) and not all(isinstance(v, dict) for v in data["result"].values()):
        raise top.error("result", "must hold one table per controller")
    top.finish()
    if name != sc.name:
        log.warning("%s: gains tuned for scenario %r, used with scenario %r", src, name, sc.name)
    values = _read_fields({k: data[k] for k in FREE if k in data}, src)
    out: dict = {"tune": dict(data.get("tune", {})), "result": dict(data.get("result", {})),
                 "scenario": data["scenario"], "source": src}
    for ctrl in FREE:
        if ctrl not in data:
            continue
        kw = {attr.partition(".")[2]: v for attr, (v, _) in values.items() if attr.startswith(ctrl + ".")}
        missing = [name for name in FREE[ctrl] if name not in kw]
        if missing:
            raise SpecError(src, f"{ctrl}.{missing[0]}", "is required in a tuned-gains file")
        out[ctrl] = dataclasses.replace(scenario_gains(sc, ctrl), **kw)
    out["starts"] = _read_starts(data.get("starts", {}), out, src)
    return out


def _read_starts(starts: dict, tuned: dict, src: str) -> dict:
    """The ``[starts.<controller>]`` tables: every start's gains, one row per start, each row like the table's."""
    out = {}
    for ctrl, table in starts.items():
        where = f"starts.{ctrl}"
        if ctrl not in FREE or ctrl not in tuned or not isinstance(table, dict):
            raise SpecError(src, where, "must be a table of a controller the file holds")
        rows = None
        for name in FREE[ctrl]:
            v = table.get(name)
            if not isinstance(v, list) or not v or not all(isinstance(r, list) for r in v):
                raise SpecError(src, f"{where}.{name}", "must be a list of per-start gain lists")
            if rows is not None and len(v) != rows:
                raise SpecError(src, f"{where}.{name}", f"must have one row per start ({rows}), got {len(v)}")
            rows = len(v)
        extra = sorted(set(table) - set(FREE[ctrl]))
        if extra:
            raise SpecError(src, f"{where}.{extra[0]}", f"unknown field; expected {', '.join(FREE[ctrl])}")
        try:
            out[ctrl] = [dataclasses.replace(tuned[ctrl], **{name: tuple(float(x) for x in table[name][k])
                                                            for name in FREE[ctrl]}) for k in range(rows)]
        except (TypeError, ValueError) as exc:
            raise SpecError(src, where, f"every entry must be a gain list like [{ctrl}]'s ({exc})") from None
    return out
