"""What a sweep found: a robustness summary per controller and heatmaps over pairs of axes.

Per tuning rule, the rows compared are that rule's (the ``paper`` rule:
the printed gains and NTSMC with zeta by eq. 21; ``tuned``: every tuned
controller; ``equal-bandwidth``: its baselines against NTSMC with zeta by
eq. 21); the baselines are every registered controller but NTSMC. "NTSMC"
of a rule is NTSMC with zeta by eq. 21, or the tuned NTSMC under ``tuned``. A diverged run counts as an infinite index.

Heatmaps (grid sweeps): for a pair of axes, each cell takes, per
controller, the worst value of the index over the other axes (the
robustness reading), then shows the controller with the lowest worst value
and the ratio NTSMC / best baseline (below 1: NTSMC ahead).
"""

from __future__ import annotations

import itertools
import math
from pathlib import Path

import numpy as np

from ..controllers.registry import proposed_spec
from .compare import DESIGNED
from .figures import _pyplot, save_figure
from .metrics import TIE_RTOL, TRACKING_FROM
from .sweep import AXES, SweepPlan

__all__ = ["INDICES", "rule_rows", "summary", "summary_markdown", "summary_text", "write_heatmaps", "cells"]

#: Index name -> (column or sum of columns, label).
INDICES = {"rms_norm": (("rms_norm",), "RMS of the error norm [m]"),
           "itae": (("x_ITAE", "y_ITAE", "z_ITAE"), "ITAE, x + y + z [m s^2]"),
           "chattering": (("chattering_N",), "chattering [N]")}


def _value(row: dict, index: str) -> float:
    if str(row.get("diverged")) in ("1", "True"):
        return math.inf
    return float(sum(float(row[c]) for c in INDICES[index][0]))


def rule_rows(plan: SweepPlan, rule: str) -> tuple[list[str], str, list[str]]:
    """The labels a rule compares, its NTSMC's label and its baselines' labels.

    Parameters
    ----------
    plan : SweepPlan
    rule : str
    """
    own = [r for r in plan.runs if r.rule == rule]
    proposed = proposed_spec().name
    if rule == "tuned":
        ntsmc = next(r.label for r in own if r.controller == proposed)
    else:
        ntsmc = DESIGNED
    labels = list(dict.fromkeys([r.label for r in own] + [ntsmc]))
    base = [r.label for r in own if r.controller != proposed]
    return labels, ntsmc, base


def _lowest(tab: dict, i: int, labels: list, index: str) -> str | None:
    """The label lowest at point i by more than :data:`TIE_RTOL` below every other; None on a near-tie."""
    vals = sorted((_value(tab[(i, lb)], index), k, lb) for k, lb in enumerate(labels))
    if len(vals) == 1:
        return vals[0][2]
    (v0, _, lb0), (v1, _, _) = vals[0], vals[1]
    return lb0 if v0 * (1 + TIE_RTOL) < v1 or (math.isfinite(v0) and not math.isfinite(v1)) else None


def _number(row: dict, column: str) -> float | None:
    """A numeric cell of a row (None where empty or diverged)."""
    v = row.get(column)
    return None if v in (None, "") or str(row.get("diverged")) in ("1", "True") else float(v)


def _table(rows: list[dict]) -> dict:
    """(point, label) -> row."""
    return {(int(r["point"]), r["label"]): r for r in rows}


def summary(plan: SweepPlan, rows: list[dict], index: str = "rms_norm") -> dict:
    """Worst, median and best value of an index per controller, and NTSMC's wins, per rule.

    Parameters
    ----------
    plan : SweepPlan
    rows : list of dict
        Rows of the sweep table.
    index : str
        A key of :data:`INDICES`.

    Returns
    -------
    dict
        ``rule -> {"labels": {label: {"worst", "median", "best", "diverged", "finite", "lowest", "saturated",
        "over_budget"}}, "ntsmc", "ntsmc_wins", "ties", "points"}``: ``ntsmc_wins`` counts the points where
        the rule's NTSMC is lower than every baseline by more than :data:`TIE_RTOL`, ``lowest`` those where
        the label is lowest of all the rule's labels by that margin and ``ties`` those where no label is;
        ``saturated`` the points where the commanded force exceeds a limit in the tracking window (t >=
        :data:`TRACKING_FROM`), ``over_budget`` those whose chattering there exceeds the tuned file's
        budget (None without one).
    """
    tab = _table(rows)
    budget = plan.chattering_budget
    out = {}
    for rule in plan.spec.rules:
        labels, ntsmc, base = rule_rows(plan, rule)
        per = {}
        for lb in labels:
            mine = [tab[(i, lb)] for i in range(len(plan.points)) if (i, lb) in tab]
            v = np.array([_value(r, index) for r in mine])
            fin = v[np.isfinite(v)]
            peaks = [_number(r, "peak_tau_over_limit_tracking") for r in mine]
            chats = [_number(r, "chattering_tracking_N") for r in mine]
            per[lb] = {"worst": float(v.max()) if v.size else None,
                       "median": float(np.median(v)) if v.size else None,
                       "best": float(v.min()) if v.size else None,
                       "diverged": int(np.sum(~np.isfinite(v))), "finite": int(fin.size), "lowest": 0,
                       "saturated": sum(p is not None and p > 1 for p in peaks),
                       "over_budget": None if budget is None else sum(c is not None and c > budget for c in chats)}
        wins = ties = points = 0
        for i in range(len(plan.points)):
            if all((i, lb) in tab for lb in [ntsmc, *base]):
                points += 1
                wins += _value(tab[(i, ntsmc)], index) * (1 + TIE_RTOL) < min(_value(tab[(i, lb)], index)
                                                                             for lb in base)
            if all((i, lb) in tab for lb in labels):
                low = _lowest(tab, i, labels, index)
                if low is None:
                    ties += 1
                else:
                    per[low]["lowest"] += 1
        out[rule] = {"labels": per, "ntsmc": ntsmc, "ntsmc_wins": int(wins), "ties": ties, "points": points}
    return out


def summary_text(plan: SweepPlan, rows: list[dict]) -> str:
    """The robustness summary as printed text (RMS of the error norm).

    Parameters
    ----------
    plan : SweepPlan
    rows : list of dict
    """
    s = summary(plan, rows)
    w = max(len(lb) for r in s.values() for lb in r["labels"]) + 2
    lines = ["robustness summary: RMS of the task-space error norm over the points [m]"]
    for rule, r in s.items():
        lines.append(f"\n{rule} rule: {r['ntsmc']} beats every baseline by more than {TIE_RTOL:.0%} at "
                     f"{r['ntsmc_wins']} of {r['points']} points")
        lines.append(f"  {'controller':<{w}}{'worst':>12}{'median':>12}{'best':>12}{'diverged':>10}")
        for lb, v in r["labels"].items():
            lines.append(f"  {lb:<{w}}{v['worst']:>12.4g}{v['median']:>12.4g}{v['best']:>12.4g}{v['diverged']:>10d}")
    return "\n".join(lines)


def summary_markdown(plan: SweepPlan, rows: list[dict]) -> str:
    """The robustness summary as a Markdown table, with NTSMC's wins per rule and index.

    Parameters
    ----------
    plan : SweepPlan
    rows : list of dict
    """
    s = summary(plan, rows)
    chat = plan.chattering_budget is not None
    lines = ["| rule | controller | worst RMS, m | median RMS, m | best RMS, m | lowest RMS at | "
             f"saturates after {TRACKING_FROM:g} s at |" + (" over the chattering budget at |" if chat else "")
             + " diverged |", "|---|---|---|---|---|---|---|" + ("---|" if chat else "") + "---|"]
    for rule, r in s.items():
        for lb, v in r["labels"].items():
            lines.append(f"| {rule} | {lb} | {v['worst']:.3g} | {v['median']:.3g} | {v['best']:.3g} | "
                         f"{v['lowest']} | {v['saturated']} |" + (f" {v['over_budget']} |" if chat else "")
                         + f" {v['diverged']} |")
    lines.append("")
    lines.append(f"Counts are points of {len(plan.points)}; \"lowest\" means lower than every other row of the rule "
                 f"by more than {TIE_RTOL:.0%} (a near-tie counts for none); \"saturates\" that some commanded "
                 f"force exceeds its limit after the {TRACKING_FROM:g} s start-up transient"
                 + (f"; the chattering budget is the tuned file's, {plan.chattering_budget:.4g} N over the same "
                    "window" if chat else "") + ".")
    lines.append("")
    for index in INDICES:
        si = summary(plan, rows, index)
        lines.append("* " + index + ": " + "; ".join(
            f"{rule} rule, {r['ntsmc']} lowest by more than {TIE_RTOL:.0%} at {r['ntsmc_wins']} of {r['points']} "
            f"points against its baselines; lowest of all: {_lowest_counts(r)}, near-ties {r['ties']}"
            for rule, r in si.items()) + ".")
    return "\n".join(lines)


def _lowest_counts(r: dict) -> str:
    """"CTC 12, SMC 3" from a rule's summary (most first), "none" when every point is a near-tie."""
    got = sorted(((v["lowest"], lb) for lb, v in r["labels"].items() if v["lowest"]), key=lambda x: -x[0])
    return ", ".join(f"{lb} {k}" for k, lb in got) or "none"


def cells(plan: SweepPlan, rows: list[dict], rule: str, index: str, ax_a: str, ax_b: str) -> dict:
    """Per cell of a pair of axes: each label's worst value over the other axes.

    Parameters
    ----------
    plan : SweepPlan
    rows : list of dict
    rule, index : str
    ax_a, ax_b : str
        Axis names of the sweep.

    Returns
    -------
    dict
        ``{"a": values, "b": values, "worst": {label: (len(a), len(b)) array}, "wins": {label: (len(a),
        len(b)) int array}, "points": (len(a), len(b)) int array}``: ``wins`` counts the points of the
        cell (over the other axes) where the label is lower than all the rule's other labels by more than
        :data:`TIE_RTOL`, ``ties`` (``(len(a), len(b))`` int array) those where none is, ``points`` those
        where every label ran.
    """
    tab = _table(rows)
    labels, _, _ = rule_rows(plan, rule)
    va = sorted({p[ax_a] for p in plan.points})
    vb = sorted({p[ax_b] for p in plan.points})
    worst = {lb: np.full((len(va), len(vb)), np.nan) for lb in labels}
    wins = {lb: np.zeros((len(va), len(vb)), dtype=int) for lb in labels}
    points = np.zeros((len(va), len(vb)), dtype=int)
    ties = np.zeros((len(va), len(vb)), dtype=int)
    for i, p in enumerate(plan.points):
        ia, ib = va.index(p[ax_a]), vb.index(p[ax_b])
        for lb in labels:
            if (i, lb) in tab:
                v = _value(tab[(i, lb)], index)
                cur = worst[lb][ia, ib]
                worst[lb][ia, ib] = v if np.isnan(cur) else max(cur, v)
        if all((i, lb) in tab for lb in labels):
            points[ia, ib] += 1
            low = _lowest(tab, i, labels, index)
            if low is None:
                ties[ia, ib] += 1
            else:
                wins[low][ia, ib] += 1
    return {"a": va, "b": vb, "worst": worst, "wins": wins, "points": points, "ties": ties}


def _axis_label(name: str) -> str:
    unit = AXES[name][0]
    return name.replace("_", " ") + (f" [{unit}]" if unit else "")


def _ratio_ticks(lo: float, hi: float) -> list[float]:
    """Ticks of a log-scaled ratio bar from lo to hi (lo = 1 / hi): plain numbers, 1 always, none crowded.

    Decades when the bar spans a decade or more each way; else the plain ratios, none closer than a
    sixth of each half. A bar spanning 300x each way had crowded 0.67-1.5 into one label and had no tick
    at 100.
    """
    decades = math.floor(math.log10(hi) + 1e-9)
    if decades >= 1:  # a decade or more each way: the decades
        return [10.0 ** k for k in range(-decades, decades + 1) if lo <= 10.0 ** k <= hi]
    cand = (0.1, 0.2, 0.5, 0.67, 0.8, 0.9, 1.0, 1.1, 1.25, 1.5, 2.0, 5.0, 10.0)
    gap = math.log10(hi / lo) / 12  # a sixth of each half
    kept = [1.0]
    for side in ([v for v in cand if v > 1 and v <= hi], [v for v in reversed(cand) if v < 1 and v >= lo]):
        last = 1.0
        for v in side:
            if abs(math.log10(v / last)) >= gap:
                kept.append(v)
                last = v
    return sorted(kept)


def write_heatmaps(plan: SweepPlan, rows: list[dict], out: Path) -> list[Path]:
    """``heatmap-<rule>-<index>.png`` per rule and index: best controller and NTSMC / best baseline per pair of axes.

    The left panel paints each cell with the controller whose worst case over the other axes is lowest
    and writes in it how many of the cell's points that controller is lowest at; the colour bar gives
    each controller's count over the whole sweep.

    Parameters
    ----------
    plan : SweepPlan
    rows : list of dict
    out : Path
        The sweep folder.

    Returns
    -------
    list of Path
        Empty for an lhs sweep or a single axis.
    """
    if plan.spec.sampling != "grid":
        return []
    names = [a.name for a in plan.spec.axes if len(a.values) > 1]
    pairs = list(itertools.combinations(names, 2))
    if not pairs:
        return []
    plt = _pyplot()
    from matplotlib.colors import BoundaryNorm, ListedColormap, LogNorm
    written = []
    for rule in plan.spec.rules:
        labels, ntsmc, base = rule_rows(plan, rule)
        colors = plt.get_cmap("tab10").colors[:len(labels)]
        for index, (_, what) in INDICES.items():
            fig, axes = plt.subplots(len(pairs), 2, figsize=(11, 3.6 * len(pairs)), squeeze=False)
            for k, (a, b) in enumerate(pairs):
                c = cells(plan, rows, rule, index, a, b)
                W = np.stack([c["worst"][lb] for lb in labels])
                best = np.where(np.all(np.isnan(W), axis=0), np.nan, np.nanargmin(np.where(np.isnan(W), np.inf, W),
                                                                                   axis=0))
                ax = axes[k, 0]
                im = ax.imshow(best.T, origin="lower", aspect="auto", cmap=ListedColormap(colors),
                               norm=BoundaryNorm(np.arange(len(labels) + 1) - 0.5, len(labels)))
                cb = fig.colorbar(im, ax=ax, ticks=range(len(labels)))
                total = int(c["points"].sum())
                cb.ax.set_yticklabels([f"{lb}\nlowest at {int(c['wins'][lb].sum())} of {total}" for lb in labels],
                                      fontsize=7)
                # Each cell: how many of its points the painted controller is lowest at, so that a cell painted
                # by its worst case does not read as won everywhere.
                for (i, j), v in np.ndenumerate(best):
                    if np.isfinite(v):
                        ax.text(i, j, f"{c['wins'][labels[int(v)]][i, j]}/{c['points'][i, j]}", ha="center",
                                va="center", fontsize=7, color="white")
                ax.set_title(f"lowest worst-case {index} ({rule} rule); cells: points where it is lowest\n"
                             f"by more than {TIE_RTOL:.0%} ({int(c['ties'].sum())} near-ties count for none)",
                             fontsize=9)
                ratio = c["worst"][ntsmc] / np.min(np.stack([c["worst"][lb] for lb in base]), axis=0)
                ax2 = axes[k, 1]
                finite = ratio[np.isfinite(ratio) & (ratio > 0)]
                span = max(float(np.max(np.abs(np.log10(finite)))) if finite.size else 1.0, 0.1)
                im2 = ax2.imshow(ratio.T, origin="lower", aspect="auto", cmap="RdBu_r",
                                 norm=LogNorm(10 ** -span, 10 ** span))
                # Plain ratios on the bar (0.8, 1, 1.25), not log-axis powers like 9x10^-1.
                lo_r, hi_r = 10 ** -span, 10 ** span
                nice = _ratio_ticks(lo_r, hi_r)
                cb2 = fig.colorbar(im2, ax=ax2, ticks=nice)
                cb2.ax.minorticks_off()
                cb2.ax.set_yticklabels([f"{v:g}" for v in nice], fontsize=8)
                cb2.set_label(f"{ntsmc} / best baseline (below 1: NTSMC better)", fontsize=8)
                for (i, j), v in np.ndenumerate(ratio):
                    dark = np.isfinite(v) and v > 0 and abs(np.log10(v)) > span / 2
                    ax2.text(i, j, "div" if not np.isfinite(v) else f"{v:.2g}", ha="center", va="center",
                             fontsize=8, color="white" if dark else "black")
                ax2.set_title("NTSMC / best baseline (worst case over the other axes)", fontsize=9)
                for axx in (ax, ax2):
                    axx.set_xticks(range(len(c["a"])), [f"{v:g}" for v in c["a"]], fontsize=8)
                    axx.set_yticks(range(len(c["b"])), [f"{v:g}" for v in c["b"]], fontsize=8)
                    axx.set_xlabel(_axis_label(a))
                    axx.set_ylabel(_axis_label(b))
            fig.suptitle(f"sweep '{plan.spec.name}', {rule} rule: {what}")
            fig.tight_layout()
            written.append(save_figure(fig, Path(out) / f"heatmap-{rule}-{index}.png"))
    return written
