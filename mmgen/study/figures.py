"""Figures of a comparison (PNG): path, error norm, torques, sliding variables.

Panels are labelled with the robot's joint names and units. Figures are
7 in wide (a paper's text width) with 8 pt type and up, the legend below the
axes; each controller family has one colour and the tuned runs are dashed.
Time series are drawn binned (:data:`DRAW_BINS` bins): the mean as a line,
the min-max range of each bin as a band, so chattering shows as a band. The
torque figure's axes are set by the 1st-99th percentile band of each
joint's command after the first 0.5 s, so the start-up spike of the initial
offset does not flatten the rest (the caption says so; the spike is clipped).
"""

from __future__ import annotations

import io
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .._version import __version__
from ..controllers import per_joint
from ..controllers.registry import controller_spec
from ..fsutil import atomic_write

if TYPE_CHECKING:  # annotations only: the figures of a sweep need no comparison
    from .compare import Result

__all__ = ["write_figures", "written_by_mmgen", "save_figure", "PNG_METADATA"]

#: Seconds at the start excluded when scaling the torque axes.
TORQUE_SCALE_SKIP_S = 0.5
#: The figures a comparison may write.
FIGURE_NAMES = ("path3d.png", "error_norm.png", "torques.png", "limits.png", "sliding.png")
#: Written into every figure, so that mmgen knows its own PNGs before overwriting one.
PNG_METADATA = {"Software": f"mmgen {__version__}"}


def _pyplot():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def save_figure(fig, path: Path) -> Path:
    """Write a matplotlib figure as PNG the way every mmgen output is written (:func:`mmgen.fsutil.atomic_write`).

    The PNG is rendered in memory, then written by a temporary file and a
    rename (a link is written through to its file), with the umask's mode and
    the ``Software`` tag of :data:`PNG_METADATA`; the figure is closed.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    path : Path
        Where, in an existing folder.

    Raises
    ------
    OSError
        The write failed (no partial file is left).
    """
    plt = _pyplot()
    buf = io.BytesIO()
    try:
        fig.savefig(buf, format="png", dpi=120, bbox_inches="tight", metadata=PNG_METADATA)
    finally:
        plt.close(fig)
    return atomic_write(Path(path), buf.getvalue())


def _save(fig, out: Path, name: str) -> Path:
    return save_figure(fig, out / name)


def written_by_mmgen(path: Path) -> bool:
    """Whether a PNG carries the ``Software`` tag mmgen writes into its figures.

    Parameters
    ----------
    path : Path
    """
    try:
        from PIL import Image
        with Image.open(path) as im:
            return str(im.info.get("Software", "")).startswith("mmgen")
    except (OSError, ValueError):
        return False


#: Bins a time series is reduced to for drawing: a 20 s run at 1 kHz has 20 000 samples, more than a figure's
#: pixels; each bin is drawn as its mean (a line) and its min-max range (a band), so chattering stays visible as
#: a band instead of a scribble, and drawing costs a fraction of the full series.
DRAW_BINS = 800
#: Width of every figure, inches: a paper's text width (two columns); fonts are 8 pt and up at that size.
FIG_WIDTH = 7.0


def _envelope(t: np.ndarray, y: np.ndarray, bins: int = DRAW_BINS):
    """Bin a series for drawing: (t of each bin, mean, min, max), each (B,) with B <= bins.

    Parameters
    ----------
    t : (N,) array, s
    y : (N,) array
    bins : int
    """
    N = len(t)
    if N <= 2 * bins:
        return t, y, y, y
    edges = np.linspace(0, N, bins + 1).astype(int)
    idx = edges[:-1]
    mean = np.add.reduceat(y, idx) / np.diff(edges)
    return t[idx + np.diff(edges) // 2], mean, np.minimum.reduceat(y, idx), np.maximum.reduceat(y, idx)


def _run_colors(ok) -> dict:
    """One colour per controller family and a line style per rule, the same in every figure."""
    plt = _pyplot()
    palette = plt.get_cmap("tab10").colors
    families = list(dict.fromkeys(r.label.split(" [")[0] for r in ok))
    out = {}
    for r in ok:
        fam = r.label.split(" [")[0]
        out[r.label] = (palette[families.index(fam) % len(palette)], "--" if " [" in r.label else "-")
    return out


def _legend_below(fig, handles, labels, ncol: int) -> None:
    fig.legend(handles, labels, loc="outside lower center", ncol=ncol, fontsize=8, frameon=False)


def _path3d(res: Result, ok, out: Path) -> Path:
    plt = _pyplot()
    ref = ok[0].rollout.ee_ref
    colors = _run_colors(ok)
    fig = plt.figure(figsize=(FIG_WIDTH * 0.8, FIG_WIDTH * 0.75), layout="constrained")
    ax = fig.add_subplot(projection="3d")
    for r in ok:
        c, ls = colors[r.label]
        ax.plot(r.rollout.ee[:, 0], r.rollout.ee[:, 1], r.rollout.ee[:, 2], lw=1.4, color=c, ls=ls, label=r.label)
    # The reference last, thin and on top: thick underneath, it hid every run that tracks it well.
    ax.plot(ref[:, 0], ref[:, 1], ref[:, 2], color="k", lw=0.7, ls=":", label="reference", zorder=10)
    ax.set_xlabel("x [m]", fontsize=9)
    ax.set_ylabel("y [m]", fontsize=9)
    ax.set_zlabel("z [m]", fontsize=9)
    ax.tick_params(labelsize=8)
    ax.set_title(f"End-effector path, scenario '{res.scenario.name}' (dashed: tuned gains)", fontsize=9)
    _legend_below(fig, *ax.get_legend_handles_labels(), ncol=3)
    return _save(fig, out, "path3d.png")


def _error_norm(res: Result, ok, out: Path) -> Path:
    plt = _pyplot()
    colors = _run_colors(ok)
    fig, ax = plt.subplots(figsize=(FIG_WIDTH, 3.4), layout="constrained")
    for r in ok:
        c, ls = colors[r.label]
        t, mean, _, _ = _envelope(r.rollout.t, np.linalg.norm(r.rollout.ee_ref - r.rollout.ee, axis=1))
        ax.semilogy(t, np.maximum(mean, 1e-12), lw=1, color=c, ls=ls, label=r.label)
    if res.scenario.payload_mass > 0:
        ax.axvline(res.t_release, color="gray", ls="-.", lw=1, label=f"payload released ({res.t_release:.1f} s)")
    ax.set_xlabel("t [s]", fontsize=9)
    ax.set_ylabel("|p_ref - p| [m]", fontsize=9)
    ax.tick_params(labelsize=8)
    ax.set_title(f"Task-space tracking error (mean over {res.scenario.duration / DRAW_BINS * 1e3:.0f} ms bins; "
                 "dashed: tuned gains)", fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    _legend_below(fig, *ax.get_legend_handles_labels(), ncol=3)
    return _save(fig, out, "error_norm.png")


def _torques(res: Result, ok, out: Path, force_units: list[str]) -> Path:
    plt = _pyplot()
    n = ok[0].rollout.tau.shape[1]
    colors = _run_colors(ok)
    fig, axes = plt.subplots(n, 1, figsize=(FIG_WIDTH, 1.15 * n + 1.3), sharex=True, squeeze=False,
                             layout="constrained")
    for i, ax in enumerate(axes[:, 0]):
        band = []
        for r in ok:
            c, ls = colors[r.label]
            t, mean, lo, hi = _envelope(r.rollout.t, r.rollout.tau[:, i])
            ax.fill_between(t, lo, hi, color=c, alpha=0.18, lw=0)
            ax.plot(t, mean, lw=0.9, color=c, ls=ls, label=r.label)
            late = r.rollout.tau[r.rollout.t >= TORQUE_SCALE_SKIP_S, i]
            if late.size:
                band += [np.percentile(late, 1), np.percentile(late, 99)]
        if band:
            lo_b, hi_b = min(band), max(band)
            pad = 0.15 * max(hi_b - lo_b, 1e-9)
            ax.set_ylim(lo_b - pad, hi_b + pad)
        ax.set_ylabel(f"{res.joint_names[i]} [{force_units[i]}]", fontsize=8)
        ax.tick_params(labelsize=8)
    axes[-1, 0].set_xlabel("t [s]", fontsize=9)
    fig.suptitle(f"Commanded forces and torques: line = mean, band = min-max over "
                 f"{res.scenario.duration / DRAW_BINS * 1e3:.0f} ms (chattering); dashed: tuned gains; axes: 1-99 % "
                 f"after {TORQUE_SCALE_SKIP_S:g} s (the start-up spike is clipped)", fontsize=8)
    _legend_below(fig, *axes[0, 0].get_legend_handles_labels(), ncol=4)
    return _save(fig, out, "torques.png")


def _sliding(res: Result, sm, out: Path, pos_units: list[str]) -> Path:
    plt = _pyplot()
    n = sm[0].rollout.s.shape[1]
    colors = _run_colors(sm)
    fig, axes = plt.subplots(n, 1, figsize=(FIG_WIDTH, 1.15 * n + 1.1), sharex=True, squeeze=False,
                             layout="constrained")
    for i, ax in enumerate(axes[:, 0]):
        for r in sm:
            c, ls = colors[r.label]
            t, mean, lo, hi = _envelope(r.rollout.t, r.rollout.s[:, i])
            ax.fill_between(t, lo, hi, color=c, alpha=0.18, lw=0)
            ax.plot(t, mean, lw=0.9, color=c, ls=ls, label=r.label)
            spec = controller_spec(r.controller)
            phi = float(per_joint(getattr(spec.gains.from_vector(np.asarray(r.gains), n), spec.layer[1]), n,
                                  spec.layer[1])[i])
            # Each run's own boundary layer, in its colour (the runs' phi differ).
            for sgn in (-1, 1):
                ax.axhline(sgn * phi, color=c, lw=0.7, ls=":")
        ax.set_ylabel(f"s {res.joint_names[i]}\n[{pos_units[i]}]", fontsize=8)
        ax.set_yscale("symlog", linthresh=1e-3)
        ax.tick_params(labelsize=8)
    axes[-1, 0].set_xlabel("t [s]", fontsize=9)
    who = " and ".join(dict.fromkeys(controller_spec(r.controller).label for r in sm))
    fig.suptitle(f"{who} sliding variables: line = mean, band = min-max per bin; dotted: each run's boundary layer "
                 "|s| = phi", fontsize=8)
    _legend_below(fig, *axes[0, 0].get_legend_handles_labels(), ncol=3)
    return _save(fig, out, "sliding.png")


def _limits(res: Result, ok, out: Path) -> Path:
    """Per joint: peak |tau| over its effort limit, and the share of ticks saturated, per controller."""
    plt = _pyplot()
    names = res.joint_names
    x = np.arange(len(names))
    width = 0.8 / len(ok)
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(FIG_WIDTH, 5.0), sharex=True)
    colors = _run_colors(ok)
    for k, r in enumerate(ok):
        lim = r.limits
        peak = [np.nan if v is None else v for v in lim["peak_tau_over_limit"]]
        c, ls = colors[r.label]
        style = dict(color=c, hatch="////" if ls == "--" else None, edgecolor="white", linewidth=0)
        a1.bar(x + (k - (len(ok) - 1) / 2) * width, peak, width, label=r.label, **style)
        a2.bar(x + (k - (len(ok) - 1) / 2) * width, lim["saturated_percent"], width, label=r.label, **style)
    a1.axhline(1.0, color="k", lw=1, ls="--")
    a1.set_ylabel("peak |tau| / effort limit")
    a1.set_title("Commanded force against the effort limit (above 1: the actuator saturates; hatched: tuned)",
                 fontsize=9)
    # Below the axes: with seven runs a legend inside covers the bars.
    fig.legend(*a1.get_legend_handles_labels(), loc="lower center", ncol=min(3, len(ok)), fontsize=8,
               frameon=False)
    fig.subplots_adjust(bottom=0.22)
    a2.set_ylabel("ticks saturated [%]")
    a2.set_xticks(x, names)
    a2.set_xlabel("joint")
    return _save(fig, out, "limits.png")


def write_figures(res: Result, out: Path) -> list[Path]:
    """Write path3d.png, error_norm.png, torques.png, limits.png and (with sliding-mode runs) sliding.png.

    Parameters
    ----------
    res : Result
    out : Path
        An existing folder.

    Returns
    -------
    list of Path
    """
    ok = [r for r in res.runs if r.rollout is not None]
    if not ok:
        return []
    pos_units = list(res.joint_units)
    force_units = ["N" if u == "m" else "N m" for u in pos_units]
    paths = [_path3d(res, ok, out), _error_norm(res, ok, out), _torques(res, ok, out, force_units)]
    if all(r.limits for r in ok):
        paths.append(_limits(res, ok, out))
    sm = [r for r in ok if controller_spec(r.controller).sliding and controller_spec(r.controller).layer]
    if sm:
        paths.append(_sliding(res, sm, out, pos_units))
    return paths
