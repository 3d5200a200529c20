"""Tables and files of a comparison: printed Table 1, results.json, table.csv.

JSON output is strict: a value that is not a finite number (after a
divergence, say) is written as ``null``, never as ``NaN`` or ``Infinity``.
"""

from __future__ import annotations

import csv
import dataclasses
import io
import json
import math
from pathlib import Path

from ..controllers import RandomPerLink, Uniform
from ..fsutil import atomic_write
from .compare import Result

__all__ = ["format_table", "result_dict", "write_outputs", "strict_json", "AXES", "KINDS", "CONVENTIONS"]

AXES, KINDS, CONVENTIONS = "xyz", ("RMS", "IAE", "ITAE"), ("continuous", "paper")


def _finite(obj):
    """``obj`` with every non-finite float replaced by None (recursively)."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: _finite(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_finite(v) for v in obj]
    return obj


def strict_json(obj) -> str:
    """Indented, key-sorted JSON that every strict reader accepts (no NaN/Infinity)."""
    return json.dumps(_finite(obj), indent=2, sort_keys=True, allow_nan=False, default=str)


def _label_width(res: Result) -> int:
    return max([24] + [len(r.label) + 2 for r in res.runs])


def format_table(res: Result, convention: str) -> str:
    """Table 1's shape: rows controllers, columns x, y, z x RMS, IAE, ITAE."""
    w = _label_width(res)
    head = f"{'controller':<{w}}" + "".join(f"{a + ' ' + k:>12}" for a in AXES for k in KINDS)
    lines = [head, "-" * len(head)]
    for run in res.runs:
        if run.diverged:
            lines.append(f"{run.label:<{w}} diverged: {run.diverged}")
            continue
        vals = [run.indices[a][convention][k] for a in AXES for k in KINDS]
        lines.append(f"{run.label:<{w}}" + "".join(f"{v:>12.4g}" for v in vals))
    return "\n".join(lines)


def factor_dict(factor) -> dict:
    """The typed uncertainty factor as JSON-able data."""
    if isinstance(factor, Uniform):
        return {"kind": "uniform", "value": factor.value}
    if isinstance(factor, RandomPerLink):
        return {"kind": "random_per_link", "range": factor.range}
    raise TypeError(f"unknown uncertainty factor {factor!r}")


def result_dict(res: Result) -> dict:
    """The result as JSON-able data (what ``results.json`` and ``--json`` hold)."""
    sc = res.scenario
    return _finite({
        "scenario": json.loads(json.dumps(dataclasses.asdict(sc), default=str)),
        "joint_names": res.joint_names,
        "uncertainty_factor": factor_dict(res.uncertainty_factor),
        "payload_release_time": res.t_release,
        "reference_fk_error": res.reference_fk_error,
        "eq21": res.eq21,
        "seconds": res.seconds,
        "diverged": [r.label for r in res.runs if r.diverged],
        "runs": [{
            "label": r.label, "controller": r.controller, "gains": r.gains, "diverged": r.diverged,
            "indices": r.indices or None, "effort": r.effort, "chattering": r.chattering,
            "eq21_observed_ratio": r.eq21_observed_ratio, "boundary_layer": r.boundary_layer,
            "rollout_wall_seconds": r.rollout.wall_seconds if r.rollout else None,
        } for r in res.runs],
    })


def table_csv(res: Result) -> str:
    """One row per controller and convention with every index (blank after a divergence)."""
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(["controller", "convention"] + [f"{a}_{k}" for a in AXES for k in KINDS]
               + ["effort_N2s", "chattering_N", "diverged"])
    for r in res.runs:
        for conv in CONVENTIONS:
            vals = [r.indices[a][conv][k] for a in AXES for k in KINDS] if r.indices else [""] * 9
            w.writerow([r.label, conv] + vals + ["" if r.effort is None else r.effort,
                                                 "" if r.chattering is None else r.chattering, r.diverged or ""])
    return buf.getvalue()


def write_outputs(res: Result, out: Path) -> list[Path]:
    """results.json, table.csv and the figures (:mod:`mmgen.study.figures`); returns the written paths."""
    from .figures import write_figures
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    written = [atomic_write(out / "results.json", strict_json(result_dict(res)) + "\n"),
               atomic_write(out / "table.csv", table_csv(res))]
    written += write_figures(res, out)
    return written
