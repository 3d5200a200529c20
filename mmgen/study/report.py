"""Tables and files of a comparison: printed Table 1, results.json, table.csv.

JSON output is strict: a value that is not a finite number (after a
divergence, say) is written as ``null``, never as ``NaN`` or ``Infinity``.
"""

from __future__ import annotations

import csv
import dataclasses
import io
import json
import logging
import math
import re
from pathlib import Path

import numpy as np

from ..controllers import RandomPerLink, Uniform
from ..controllers.registry import controller_spec, proposed_spec
from ..fsutil import atomic_write, describe, output_target
from .compare import Result
from .metrics import TIE_RTOL, TRACKING_FROM
from .rules import rms_norm
from .runs_table import RUN_COLUMNS, RUNS_FORMAT

__all__ = ["format_table", "result_dict", "write_outputs", "strict_json", "markdown_tables", "update_markdown",
           "check_markdown", "AXES", "KINDS", "CONVENTIONS"]

AXES, KINDS, CONVENTIONS = "xyz", ("RMS", "IAE", "ITAE"), ("continuous", "paper")

log = logging.getLogger(__name__)


def _finite(obj):
    """``obj`` with every non-finite float replaced by None (recursively); numpy values become Python ones."""
    if isinstance(obj, np.ndarray):
        obj = obj.tolist()
    elif isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: _finite(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_finite(v) for v in obj]
    return obj


def strict_json(obj) -> str:
    """Indented, key-sorted JSON that every strict reader accepts (no NaN/Infinity).

    Parameters
    ----------
    obj : JSON-able object
        Non-finite floats become null.
    """
    return json.dumps(_finite(obj), indent=2, sort_keys=True, allow_nan=False)


def _label_width(res: Result) -> int:
    return max([24] + [len(r.label) + 2 for r in res.runs])


def format_table(res: Result, convention: str) -> str:
    """Table 1's shape: rows controllers, columns x, y, z x RMS, IAE, ITAE.

    Parameters
    ----------
    res : Result
    convention : {"continuous", "paper"}
    """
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
    """The typed uncertainty factor as JSON-able data.

    Parameters
    ----------
    factor : Uniform or RandomPerLink
    """
    if isinstance(factor, Uniform):
        return {"kind": "uniform", "value": factor.value}
    if isinstance(factor, RandomPerLink):
        return {"kind": "random_per_link", "range": factor.range}
    raise TypeError(f"unknown uncertainty factor {factor!r}")


def result_dict(res: Result) -> dict:
    """The result as JSON-able data (what ``results.json`` and ``--json`` hold).

    Parameters
    ----------
    res : Result
    """
    sc = res.scenario
    return _finite({
        "format": RESULTS_FORMAT,
        "scenario": json.loads(json.dumps(_finite(dataclasses.asdict(sc)))),
        "joint_names": res.joint_names,
        "rules": list(res.rules),
        "interrupted": res.interrupted,
        "tuned_start_indices": res.start_indices,
        "runs_format": RUNS_FORMAT,
        "uncertainty_factor": factor_dict(res.uncertainty_factor),
        "payload_release_time": res.t_release,
        "reference_fk_error": res.reference_fk_error,
        "eq21": res.eq21,
        "seconds": res.seconds,
        "diverged": [r.label for r in res.runs if r.diverged],
        "runs": [{
            "label": r.label, "controller": r.controller, "rule": r.rule, "calibration": r.calibration,
            "gains": r.gains, "diverged": r.diverged,
            "indices": r.indices or None, "effort": r.effort, "chattering": r.chattering,
            "eq21_observed_ratio": r.eq21_observed_ratio, "boundary_layer": r.boundary_layer, "limits": r.limits,
            "rollout_wall_seconds": r.rollout.wall_seconds if r.rollout else None,
        } for r in res.runs],
    })


def table_csv(res: Result) -> str:
    """One row per controller and convention with every index (blank after a divergence).

    Parameters
    ----------
    res : Result
    """
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(["controller", "rule", "convention"] + [f"{a}_{k}" for a in AXES for k in KINDS]
               + ["effort_N2s", "chattering_N", "peak_tau_over_limit", "saturated_percent_max",
                  "limit_contacts", "diverged"])

    def cell(v):
        return "" if v is None else v

    for r in res.runs:
        lim = r.limits or {}
        for conv in CONVENTIONS:
            vals = [r.indices[a][conv][k] for a in AXES for k in KINDS] if r.indices else [""] * 9
            w.writerow([r.label, r.rule, conv] + vals + [cell(r.effort), cell(r.chattering),
                                                 cell(lim.get("max_peak_tau_over_limit")),
                                                 cell(lim.get("max_saturated_percent")),
                                                 cell(lim.get("total_limit_contacts")), r.diverged or ""])
    return buf.getvalue()


def _conditions(res: Result) -> dict:
    """The run's condition in the schema's condition columns (:mod:`mmgen.study.runs_table`)."""
    sc, f = res.scenario, res.uncertainty_factor
    factor = getattr(f, "value", None)  # Uniform(value); random per-link factors have no one number
    return {"payload_mass": sc.payload_mass, "uncertainty_factor": factor, "random_seed": None,
            "disturbance_frequency": sc.disturbance_frequency, "disturbance_amplitude": sc.disturbance_amplitude,
            "noise_scale": 1.0, "offset_scale": 1.0}


def runs_csv(res: Result) -> str:
    """A tidy table: one row per run (controller x rule), the columns of :mod:`mmgen.study.runs_table`.

    The shared columns (a sweep's too) come first, then the paper convention's indices (``x_RMS_paper``,
    ...) and the calibration of each run's rule.

    Parameters
    ----------
    res : Result
    """
    paper = [f"{a}_{k}_paper" for a in AXES for k in KINDS]
    extra = ["frequency_scale", "nominal_rms_m", "target_nominal_rms_m", "calibration_matched", "tuning_cost",
             "tuning_feasible"]
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(RUN_COLUMNS + paper + extra)
    cond = _conditions(res)
    for r in res.runs:
        lim, cal = r.limits or {}, r.calibration or {}
        row = {"label": r.label, "controller": r.controller, "rule": r.rule, **cond,
               "diverged": 1 if r.diverged else 0}
        if r.indices:
            row["rms_norm"] = rms_norm(r.indices)
            row.update({f"{a}_{k}": r.indices[a]["continuous"][k] for a in AXES for k in KINDS})
            row.update({f"{a}_{k}_paper": r.indices[a]["paper"][k] for a in AXES for k in KINDS})
            row.update({"effort_N2s": r.effort, "chattering_N": r.chattering,
                        "peak_tau_over_limit": lim.get("max_peak_tau_over_limit"),
                        "saturated_percent_max": lim.get("max_saturated_percent"),
                        "limit_contacts": lim.get("total_limit_contacts"),
                        "peak_tau_over_limit_tracking": lim.get("max_peak_tau_over_limit_tracking"),
                        "chattering_tracking_N": lim.get("chattering_tracking")})
        row.update({"frequency_scale": cal.get("frequency_scale"), "nominal_rms_m": cal.get("nominal_rms"),
                    "target_nominal_rms_m": cal.get("target_nominal_rms"), "calibration_matched": cal.get("matched"),
                    "tuning_cost": cal.get("tuned_cost"), "tuning_feasible": cal.get("feasible")})
        w.writerow(["" if row.get(c) is None else row[c] for c in RUN_COLUMNS + paper + extra])
    return buf.getvalue()


#: Marks a results.json that mmgen wrote (and the folder around it as mmgen's).
RESULTS_FORMAT = "mmgen-results/1"


def check_results_folder(out: Path, force: bool = False) -> dict | None:
    """Refuse a non-empty folder that holds no mmgen results, unless ``force``.

    Parameters
    ----------
    out : Path
    force : bool
        Write into it anyway (nothing there is deleted).

    Returns
    -------
    dict or None
        The earlier results.json of an mmgen results folder, else None.

    Raises
    ------
    OutputError
    """
    from ..errors import OutputError
    out = Path(out)
    if not out.exists():
        return None
    if not out.is_dir():
        raise OutputError(f"{out}: exists and is not a folder")
    try:
        old = json.loads((out / "results.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        old = None
    if isinstance(old, dict) and old.get("format") == RESULTS_FORMAT:
        return old
    if any(out.iterdir()) and not force:
        raise OutputError(f"{out}: refusing to write results into a non-empty folder mmgen did not create (no mmgen "
                          "results.json); choose a new or empty folder, or pass --force (nothing there is deleted)")
    return None


def write_outputs(res: Result, out: Path, *, force: bool = False, figures: bool = True,
                  series: bool = True) -> list[Path]:
    """Write results.json, table.csv, runs.csv, one npz per run and the figures (:mod:`mmgen.study.figures`).

    Only into a new or empty folder, or one holding earlier mmgen results
    (whose files that this run does not write again are removed); every
    file is written to a temporary name and renamed, results.json last.

    Parameters
    ----------
    res : Result
    out : Path
        The folder (created if missing).
    force : bool
        Write into a non-empty folder that holds no mmgen results (nothing there is deleted).
    figures, series : bool
        Write the PNG figures, and the per-run ``.npz`` time series (an earlier run's files of a kind not
        written now are removed with the rest of its stale files).

    Returns
    -------
    list of Path

    Raises
    ------
    OutputError
    """
    from .figures import write_figures
    out = Path(out)
    old = check_results_folder(out, force)
    out.mkdir(parents=True, exist_ok=True)
    written = [atomic_write(out / "table.csv", table_csv(res)), atomic_write(out / "runs.csv", runs_csv(res))]
    if series:
        written += write_rollouts(res, out)
    if figures:
        written += write_figures(res, out)
    names = sorted(p.name for p in written)
    for stale in (old or {}).get("files", []):
        p = out / str(stale)
        if Path(str(stale)).name == str(stale) and stale not in names and p.is_file() and not p.is_symlink():
            p.unlink()
    data = dict(result_dict(res), files=names)
    written.insert(0, atomic_write(out / "results.json", strict_json(data) + "\n"))
    return written


#: Arrays of a run's ``.npz`` file, with their shapes and units.
NPZ_FIELDS = {"t": "(N,) s", "q": "(N, n) m or rad", "qd": "(N, n) m/s or rad/s",
              "tau": "(N, n) N or N m, commanded", "tau_applied": "(N, n) N or N m, after saturation",
              "s": "(N, n) sliding variables of a sliding-mode law (zeros for the others)", "e": "(N, n) q_d - q",
              "ee": "(N, 3) m, end effector", "ee_ref": "(N, 3) m, its reference", "payload": "(N,) kg"}


def run_file_name(label: str) -> str:
    """``run-<label>.npz`` with the label made a plain file name.

    Parameters
    ----------
    label : str
        The run's label, e.g. ``"PID (scaled) [equal-bandwidth]"``.
    """
    import re
    return "run-" + re.sub(r"[^A-Za-z0-9]+", "-", label).strip("-").lower() + ".npz"


def write_rollouts(res: Result, out: Path) -> list[Path]:
    """One ``.npz`` per run that did not diverge, with the time series of :data:`NPZ_FIELDS`.

    ``numpy.load`` reads them back; ``joint_names`` and ``label`` are stored too.

    Parameters
    ----------
    res : Result
    out : Path
        An existing folder.

    Returns
    -------
    list of Path
    """
    written = []
    for r in res.runs:
        if r.rollout is None:
            continue
        buf = io.BytesIO()
        np.savez_compressed(buf, label=np.array(r.label), joint_names=np.array(res.joint_names),
                            **{k: getattr(r.rollout, k) for k in NPZ_FIELDS})
        written.append(atomic_write(out / run_file_name(r.label), buf.getvalue()))
    return written


def markdown_tables(res: Result) -> dict[str, str]:
    """Table 1 of a result as Markdown, one block per convention.

    Parameters
    ----------
    res : Result

    Returns
    -------
    dict of str -> str
        ``"<scenario>:<convention>"`` -> a Markdown table (3 significant
        digits; the row of the eq. 21 design in bold).
    """
    from .conditions import DESIGNED
    out = {}
    for conv in CONVENTIONS:
        head = "| controller | " + " | ".join(f"{a} {k}" for a in AXES for k in KINDS) + " |"
        lines = [head, "|---" * (1 + len(AXES) * len(KINDS)) + "|"]
        for r in res.runs:
            if r.diverged:
                lines.append(f"| {r.label} | " + " | ".join(["diverged"] * 9) + " |")
                continue
            cells = [r.label] + [f"{r.indices[a][conv][k]:.3g}" for a in AXES for k in KINDS]
            if r.label == DESIGNED:
                cells = [f"**{c}**" for c in cells]
            lines.append("| " + " | ".join(cells) + " |")
        out[f"{_key(res)}:{conv}"] = "\n".join(lines)
    out[f"{_key(res)}:limits"] = _limits_markdown(res)
    if tuple(res.rules) != ("paper",):
        out[f"{_key(res)}:gains"] = _gains_markdown(res)
    designed = next((r for r in res.runs if r.label == DESIGNED and not r.diverged), None)
    if designed is not None:
        out[f"{_key(res)}:eq21"] = _eq21_markdown(res, designed)
        out[f"{_key(res)}:summary"] = _summary_markdown(res, designed)
    return out


def region_prefix(scenario: str, rules) -> str:
    """README region prefix of a run: the scenario, plus ``:rules`` unless the rules are the default ones.

    The default is ``paper`` (and ``tuned`` where tuned gains exist).

    Parameters
    ----------
    scenario : str
        The scenario's name.
    rules : sequence of str
    """
    return scenario if tuple(rules) in (("paper",), ("paper", "tuned")) else f"{scenario}:rules"


def _key(res: Result) -> str:
    return region_prefix(res.scenario.name, res.rules)


def _gains_markdown(res: Result) -> str:
    n = len(res.joint_names)
    lines = ["| controller | rule | gains (one value: every joint; else per joint, in joint order) "
             "| calibration (equal-nominal: nominal RMS of the error norm, m, and its target; tuned: tuning cost, "
             "start = 1) |",
             "|---|---|---|---|"]
    def vals(v):
        a = np.atleast_1d(np.asarray(v, dtype=float))
        return f"{a[0]:.3g}" if np.all(a == a[0]) else ", ".join(f"{x:.3g}" for x in a)

    for r in res.runs:
        spec = controller_spec(r.controller)
        c = spec.gains.from_vector(np.asarray(r.gains), n)
        text = "; ".join(f"{label} {vals(getattr(c, f))}" for f, label in spec.shown())
        cal = r.calibration
        if cal is None:
            cal_text = ""
        elif "tuned_cost" in cal:
            cal_text = ("" if cal["tuned_cost"] is None else f"{cal['tuned_cost']:.3g}") \
                + ("" if cal.get("feasible", True) else ", constraints not met")
        else:
            cal_text = (f"{cal['nominal_rms']:.3g} ({cal['target_nominal_rms']:.3g})"
                        + ("" if cal["matched"] else ", not reached"))
        lines.append(f"| {r.label} | {r.rule} | {text} | {cal_text} |")
    return "\n".join(lines)


def _limits_markdown(res: Result) -> str:
    sc = res.scenario
    on = [w for w, f in (("effort limits", sc.saturation), ("end stops", sc.end_stops)) if f]
    lines = [f"Limits in the plant: {', '.join(on) or 'none'}.", "",
             "| controller | peak abs(tau) / effort limit (joint) | the same after "
             f"{TRACKING_FROM:g} s | ticks saturated, % (joint) | longest saturation, s "
             "| end-stop contacts | largest overshoot beyond a limit, m or rad | effort, N^2 s | chattering, N "
             f"| chattering after {TRACKING_FROM:g} s, N |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in res.runs:
        if r.diverged or not r.limits:
            continue
        lim = r.limits
        peaks = [(-1.0 if v is None else v) for v in lim["peak_tau_over_limit"]]
        ip, isat = int(np.argmax(peaks)), int(np.argmax(lim["saturated_percent"]))
        sat = lim["saturated_percent"][isat]
        sat_text = f"{sat:.3g} ({res.joint_names[isat]})" if sat > 0 else "0"
        peak_text = f"{peaks[ip]:.3g} ({res.joint_names[ip]})" if peaks[ip] >= 0 else "no effort limits"
        track, chat = lim.get("max_peak_tau_over_limit_tracking"), lim.get("chattering_tracking")
        lines.append(f"| {r.label} | {peak_text} | {'-' if track is None else f'{track:.3g}'} | {sat_text} "
                     f"| {max(lim['longest_saturation_s']):.3g} | {lim['total_limit_contacts']} "
                     f"| {max(lim['max_overshoot']):.2g} | {r.effort:.3g} | {r.chattering:.3g} "
                     f"| {'-' if chat is None else f'{chat:.3g}'} |")
    return "\n".join(lines)


def _eq21_markdown(res: Result, designed) -> str:
    e = res.eq21
    lines = ["| joint | bound (m/s^2 or rad/s^2) | zeta, paper | bound / zeta paper | zeta by eq. 21 "
             "| observed / zeta by eq. 21 |", "|---|---|---|---|---|---|"]
    for i, name in enumerate(res.joint_names):
        lines.append(f"| {name} | {e['bound'][i]:.3g} | {e['zeta_paper'][i]:.3g} | {e['margin_paper'][i]:.2f} "
                     f"| {e['zeta_designed'][i]:.3g} | {designed.eq21_observed_ratio[i]:.2f} |")
    return "\n".join(lines)


def _times(v: float) -> str:
    """A ratio as "1.04x", "1.9x" or "41x" (three digits below 2: a 4 % difference does not print as "1x")."""
    return f"{v:.3g}x" if v < 2 else f"{v:.2g}x" if v < 10 else f"{v:.0f}x"


def _summary_markdown(res: Result, designed) -> str:
    from .conditions import DESIGNED
    proposed = proposed_spec().name
    lines = []
    for rule in res.rules:
        own = next((r for r in res.runs if r.rule == rule and r.controller == proposed and not r.diverged), None)
        ntsmc = own if rule == "tuned" else designed
        base = [r for r in res.runs if r.rule == rule and r.controller != proposed and not r.diverged]
        if ntsmc is None or not base:
            continue
        ratios = [min(r.indices[a]["continuous"]["RMS"] for r in base) / ntsmc.indices[a]["continuous"]["RMS"]
                  for a in AXES]
        entries = [(a, c, k) for a in AXES for c in CONVENTIONS for k in KINDS]
        wins = sum(ntsmc.indices[a][c][k] * (1 + TIE_RTOL) < min(r.indices[a][c][k] for r in base)
                   for a, c, k in entries)
        # The rule's own rows and the NTSMC it is compared with (the eq. 21 design is listed under "paper").
        rows = [r for r in res.runs if r.rule == rule and not r.diverged]
        rows += [] if any(r is ntsmc for r in rows) else [ntsmc]
        best, ties = [], []
        for a, c, k in entries:
            low = min(r.indices[a][c][k] for r in rows)
            near = [r.label for r in rows if r.indices[a][c][k] <= low * (1 + TIE_RTOL)]
            (best if len(near) == 1 else ties).append(near[0] if len(near) == 1 else (f"{a} {k} ({c})", near))
        counts = ", ".join(f"{lb} {best.count(lb)}" for lb in sorted(set(best), key=lambda lb: -best.count(lb)))
        tied = "" if not ties else (f"; tied within {TIE_RTOL:.0%} in {len(ties)}: "
                                    + "; ".join(f"{what}, {' and '.join(who)}" for what, who in ties))
        lines.append(f"* {rule} rule: {ntsmc.label} has a lower index than every {rule} baseline, by more than "
                     f"{TIE_RTOL:.0%}, in {wins} of {len(entries)} entries (both conventions); its RMS is "
                     + ", ".join(_times(v) + " lower" if v >= 1 else _times(1 / v) + " higher" for v in ratios)
                     + f" than the best baseline's in x, y, z. Lowest index per entry: {counts or 'none'}{tied}.")
        if rule == "tuned" and res.start_indices:
            lines.append(_across_starts(res, rows, entries))
    bl = designed.boundary_layer
    reach = [t for t in bl["reach_time"] if t is not None]
    lines.append(f"* {designed.label}: its sliding variables enter the boundary layer by t = {max(reach):.1f} s"
                 + ("" if len(reach) == len(bl["reach_time"]) else " (some never do)")
                 + f" and stay inside for {100 * bl['fraction_inside_after_reaching_min']:.1f} % of the ticks "
                 f"afterwards on the joint that stays least (mean over joints "
                 f"{100 * bl['fraction_inside_after_reaching']:.1f} %); the largest observed disturbance-to-zeta "
                 f"ratio along the run is {max(designed.eq21_observed_ratio):.2f}.")
    paper = next((r for r in res.runs if r.rule == "paper" and r.controller == proposed and r.label != DESIGNED
                  and not r.diverged), None)
    if paper is not None and paper.eq21_observed_ratio is not None:
        over = [n for n, m in zip(res.joint_names, res.eq21["margin_paper"]) if m > 1]
        lines.append(f"* The paper's zeta violates the eq. 21 bound on {', '.join(over) or 'no joint'}; along the "
                     f"run its largest observed ratio is {max(paper.eq21_observed_ratio):.2f}.")
    lines += _surface_lines(res, designed)
    # Against the first baseline's paper-rule run (CTC in the built-in registry).
    first = next((r for r in res.runs if r.rule == "paper" and r.controller != proposed and not r.diverged), None)
    if first is not None and not designed.diverged:
        lines.append(f"* Chattering (total variation of tau): {proposed_spec().label} with zeta by eq. 21 "
                     f"{designed.chattering / first.chattering:.0f}x {first.label}'s.")
    return "\n".join(lines)


def _across_starts(res: Result, rows: list, entries: list) -> str:
    """Which entries' lowest index holds whichever start each controller's tuning kept (a summary bullet).

    An entry holds when the winner's worst start is lower, by more than :data:`TIE_RTOL`, than every other
    row's best start (a row without starts counts with its one value).
    """
    by = {}
    for r in rows:
        got = [ix for ix in res.start_indices.get(r.controller, []) if ix is not None] if r.rule == "tuned" else []
        by[r.label] = got or [r.indices]
    held, moved = 0, []
    for a, c, k in entries:
        vals = {lb: [ix[a][c][k] for ix in v] for lb, v in by.items()}
        win = min(rows, key=lambda r: r.indices[a][c][k]).label
        others = [lb for lb in vals if lb != win]
        rivals = [lb for lb in others if min(vals[lb]) <= max(vals[win]) * (1 + TIE_RTOL)]
        if rivals:
            moved.append(f"{a} {k} ({c}): {win} against {' and '.join(rivals)}")
        else:
            held += 1
    sizes = ", ".join(f"{controller_spec(c).label} {len(v)}" for c, v in res.start_indices.items())
    diverged = sum(ix is None for v in res.start_indices.values() for ix in v)
    return (f"* Across the feasible starts of each tuned controller's search ({sizes}; the tuned file's "
            f"`[starts.*]` gains on the same run{f', {diverged} diverging' if diverged else ''}): the lowest index "
            f"holds whichever start each search kept in {held} of {len(entries)} entries (the winner's worst start "
            f"lower than every other's best by more than {TIE_RTOL:.0%})"
            + ("; in the others another's start comes within that of it or below: " + "; ".join(moved)
               if moved else "") + ".")


def _reach(run) -> str:
    """When the last joint's sliding variable entered the boundary layer."""
    t = run.boundary_layer["reach_time"]
    return "never on some joint" if None in t else f"{max(t):.2g} s"


def _surface_lines(res: Result, designed) -> list[str]:
    """The proposed law against each sliding-mode baseline (a linear surface: SMC), rule by rule.

    Each pair is like for like where the rule allows: under ``paper`` the printed NTSMC against the baseline's
    paper gains (the same zeta and phi for SMC), under ``equal-bandwidth`` the designed NTSMC against the
    baseline with its zeta and phi, under ``tuned`` the tuned against the tuned.
    """
    from .conditions import DESIGNED
    proposed = proposed_spec().name
    out = []
    for rule in res.rules:
        ok = [r for r in res.runs if r.rule == rule and not r.diverged]
        if rule == "paper":
            own = next((r for r in ok if r.controller == proposed and r.label != DESIGNED), None)
        elif rule == "tuned":
            own = next((r for r in ok if r.controller == proposed), None)
        else:
            own = designed
        rivals = [r for r in ok if r.controller != proposed and controller_spec(r.controller).layer]
        if own is None or own.boundary_layer is None:
            continue
        for r in rivals:
            if r.boundary_layer is None:
                continue
            ratio = rms_norm(r.indices) / rms_norm(own.indices)
            out.append(f"* Terminal against linear surface, {rule} rule: {own.label} against {r.label}: error-norm "
                       f"RMS {rms_norm(own.indices):.3g} m against {rms_norm(r.indices):.3g} m ("
                       + (_times(ratio) + " lower" if ratio >= 1 else _times(1 / ratio) + " higher")
                       + f" with the terminal surface); boundary layer reached by {_reach(own)} against {_reach(r)}; "
                       f"chattering {own.chattering:.3g} N against {r.chattering:.3g} N.")
    return out


#: A region marker: alone on its line (spaces around it allowed), ``<!-- mmgen:KEY -->`` or ``<!-- /mmgen:KEY -->``.
_MARKER = re.compile(r"[ \t]*<!-- (/?)mmgen:(\S+) -->[ \t]*")
_BOM = b"\xef\xbb\xbf"


def _markdown_lines(path: Path) -> tuple[Path, bytes, list[str]]:
    """The file a Markdown path names (through links), its BOM (or ``b""``) and its lines with their endings."""
    from ..errors import OutputError
    try:
        target = output_target(path)
    except OSError as exc:
        raise OutputError(f"{path}: {describe(exc)}") from None
    if target.kind != "file" or not target.exists:
        raise OutputError(f"{path}: no such file, or not a regular file (a region of an existing Markdown file "
                          "is rewritten)")
    try:
        raw = target.path.read_bytes()
        bom = _BOM if raw.startswith(_BOM) else b""
        text = raw[len(bom):].decode("utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise OutputError(f"{path}: cannot be read as UTF-8 text ({exc})") from None
    # Split at "\n" only, keeping every line's own ending ("\r\n" or "\n"): the bytes outside the
    # regions are written back as they were read.
    return target.path, bom, re.findall(r"[^\n]*\n|[^\n]+\Z", text)


def _markdown_regions(path: Path, lines: list[str]) -> dict[str, tuple[int, int]]:
    """KEY -> (line of the opening marker, line of the closing marker), 0-based; OutputError if malformed.

    Every ``mmgen:`` marker of the file counts, whatever its key: a region is
    rewritten only when the markers pair up one by one (open KEY, close KEY),
    so that no text of the user can be taken for a region's.
    """
    from ..errors import OutputError
    regions: dict[str, tuple[int, int]] = {}
    current: tuple[str, int] | None = None

    def bad(closing: bool, key: str, i: int, rule: str) -> OutputError:
        marker = f"<!-- {'/' if closing else ''}mmgen:{key} -->"
        return OutputError(f"{path}: line {i + 1}: {marker}: {rule}; the file is left as it was")

    for i, line in enumerate(lines):
        m = _MARKER.fullmatch(line.rstrip("\r\n"))
        if m is None:
            continue
        closing, key = m.group(1) == "/", m.group(2)
        if not closing:
            if current is not None:
                ck, ci = current
                raise bad(False, key, i, f"a second opening marker before the closing one (the first is at line "
                                         f"{ci + 1})" if ck == key else
                          f"opens inside region {ck} (opened at line {ci + 1}): regions cannot nest or interleave")
            if key in regions:
                a, b = regions[key]
                raise bad(False, key, i, f"the region appears twice (first at lines {a + 1}-{b + 1})")
            current = (key, i)
        elif current is None:
            raise bad(True, key, i, f"a second closing marker (the region closed at line {regions[key][1] + 1})"
                      if key in regions else "a closing marker before its opening marker")
        elif current[0] != key:
            raise bad(True, key, i, f"closes inside region {current[0]} (opened at line {current[1] + 1}): regions "
                                    "cannot nest or interleave")
        else:
            regions[key] = (current[1], i)
            current = None
    if current is not None:
        raise bad(False, current[0], current[1], f"an opening marker without its closing marker "
                                                 f"<!-- /mmgen:{current[0]} -->")
    return regions


def check_markdown(path: Path, keys) -> list[str]:
    """Refuse, before any work, a Markdown file :func:`update_markdown` would refuse after it.

    Parameters
    ----------
    path : Path
    keys : iterable of str
        The regions the run will write.

    Returns
    -------
    list of str
        The keys the file has a region for (at least one).

    Raises
    ------
    OutputError
        The file cannot be read as UTF-8, is not a regular file, has malformed regions, or has no region for
        any of ``keys``.
    """
    from ..errors import OutputError
    path = Path(path)
    _, _, lines = _markdown_lines(path)
    regions = _markdown_regions(path, lines)
    keys = list(keys)
    have = [k for k in keys if k in regions]
    if not have:
        raise OutputError(f"{path}: no region <!-- mmgen:KEY --> ... <!-- /mmgen:KEY --> for any of "
                          f"{', '.join(keys)}")
    return have


def update_markdown(path: Path, blocks: dict[str, str]) -> Path:
    """Replace the lines between ``<!-- mmgen:KEY -->`` and ``<!-- /mmgen:KEY -->`` for each block.

    Only the bytes of those regions change: every other byte of the file
    (line endings, a UTF-8 byte-order mark) is written back as read, and the
    new lines of a region take the line ending of its opening marker. Each
    marker stands alone on its line; the file is refused, untouched, unless
    every ``mmgen:`` marker pairs with its closing one (no duplicated, nested
    or interleaved markers, no closing before its opening, no opening left
    open). A link is written through to its file, by a rename in that file's
    folder (:func:`mmgen.fsutil.atomic_write`), keeping its mode.

    Parameters
    ----------
    path : Path
        A Markdown file (README.md); only marked regions change.
    blocks : dict of str -> str
        KEY -> new content.

    Returns
    -------
    Path

    Raises
    ------
    OutputError
        Malformed regions (naming the file, the line, the marker and the rule), a file that is not UTF-8 text
        or not a regular file, a failed write (the file is unchanged), or none of the blocks has its region in
        the file (blocks whose region the file does not have are skipped: the file chooses what it shows).
    """
    from ..errors import OutputError
    path = Path(path)
    _, bom, lines = _markdown_lines(path)
    regions = _markdown_regions(path, lines)
    done = [k for k in blocks if k in regions]
    if not done:
        raise OutputError(f"{path}: no region <!-- mmgen:KEY --> ... <!-- /mmgen:KEY --> for any of "
                          f"{', '.join(blocks)}")
    out: list[str] = []
    pos = 0
    for key in sorted(done, key=lambda k: regions[k][0]):
        first, last = regions[key]
        opening = lines[first]
        eol = opening[len(opening.rstrip("\r\n")):]  # never empty: the closing marker follows
        body = blocks[key].replace("\r\n", "\n").rstrip("\n")
        out += lines[pos:first + 1]
        out += [ln + eol for ln in body.split("\n")]
        pos = last
    out += lines[pos:]
    log.info("%s: updated %s; not shown there: %s", path, ", ".join(done),
             ", ".join(k for k in blocks if k not in done) or "nothing")
    try:
        return atomic_write(path, bom + "".join(out).encode("utf-8"))
    except OSError as exc:
        raise OutputError(f"{path}: cannot be written ({describe(exc)}); it is left as it was") from None
