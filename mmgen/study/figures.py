"""Figures of a comparison (PNG): path, error norm, torques, sliding variables.

Panels are labelled with the robot's joint names and units. The torque
figure's axes are set by the 1st-99th percentile band of each joint's
command after the first 0.5 s, so the start-up spike of the initial offset
does not flatten the rest (the caption says so; the spike is clipped).
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numpy as np

from .._version import __version__
from ..controllers import NTSMCGains
from ..fsutil import umask_mode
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
    """Write a matplotlib figure as PNG through a temporary file and a rename.

    The file gets the umask's mode and the ``Software`` tag of
    :data:`PNG_METADATA`; the figure is closed.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    path : Path
        Where, in an existing folder.
    """
    plt = _pyplot()
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp.png")
    os.close(fd)
    try:
        fig.savefig(tmp, dpi=120, bbox_inches="tight", metadata=PNG_METADATA)
        os.chmod(tmp, umask_mode())
        os.replace(tmp, path)
    finally:
        plt.close(fig)
        if os.path.exists(tmp):
            os.unlink(tmp)
    return path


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


def _path3d(res: Result, ok, out: Path) -> Path:
    plt = _pyplot()
    ref = ok[0].rollout.ee_ref
    fig = plt.figure(figsize=(7, 6))
    ax = fig.add_subplot(projection="3d")
    ax.plot(ref[:, 0], ref[:, 1], ref[:, 2], "k--", lw=2, label="reference")
    for r in ok:
        ax.plot(r.rollout.ee[:, 0], r.rollout.ee[:, 1], r.rollout.ee[:, 2], lw=1, label=r.label)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.set_title(f"End-effector path, scenario '{res.scenario.name}'")
    ax.legend(fontsize=8)
    return _save(fig, out, "path3d.png")


def _error_norm(res: Result, ok, out: Path) -> Path:
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(9, 4))
    for r in ok:
        e = np.linalg.norm(r.rollout.ee_ref - r.rollout.ee, axis=1)
        ax.semilogy(r.rollout.t, np.maximum(e, 1e-12), lw=1, label=r.label)
    if res.scenario.payload_mass > 0:
        ax.axvline(0.0, color="gray", ls=":", lw=1)
        ax.axvline(res.t_release, color="gray", ls="--", lw=1, label=f"payload released ({res.t_release:.1f} s)")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("|p_ref - p| [m]")
    ax.set_title("Task-space tracking error")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    return _save(fig, out, "error_norm.png")


def _torques(res: Result, ok, out: Path, force_units: list[str]) -> Path:
    plt = _pyplot()
    n = ok[0].rollout.tau.shape[1]
    fig, axes = plt.subplots(n, 1, figsize=(9, 1.6 * n), sharex=True, squeeze=False)
    for i, ax in enumerate(axes[:, 0]):
        band = []
        for r in ok:
            ax.plot(r.rollout.t, r.rollout.tau[:, i], lw=0.8, label=r.label)
            late = r.rollout.tau[r.rollout.t >= TORQUE_SCALE_SKIP_S, i]
            if late.size:
                band += [np.percentile(late, 1), np.percentile(late, 99)]
        if band:
            lo, hi = min(band), max(band)
            pad = 0.15 * max(hi - lo, 1e-9)
            ax.set_ylim(lo - pad, hi + pad)
        ax.set_ylabel(f"{res.joint_names[i]}\n[{force_units[i]}]", fontsize=8)
    axes[0, 0].legend(fontsize=7, ncol=min(4, len(ok)))
    axes[-1, 0].set_xlabel("t [s]")
    fig.suptitle(f"Commanded joint forces and torques (axes: 1-99 % of each command after "
                 f"{TORQUE_SCALE_SKIP_S:g} s; the start-up spike is clipped)", fontsize=9)
    return _save(fig, out, "torques.png")


def _sliding(res: Result, sm, out: Path, pos_units: list[str]) -> Path:
    plt = _pyplot()
    n = sm[0].rollout.s.shape[1]
    fig, axes = plt.subplots(n, 1, figsize=(9, 1.6 * n), sharex=True, squeeze=False)
    for i, ax in enumerate(axes[:, 0]):
        for r in sm:
            ax.plot(r.rollout.t, r.rollout.s[:, i], lw=0.8, label=r.label)
            phi = float(NTSMCGains.unpack(np.asarray(r.gains), n).phi[i])
            ax.axhspan(-phi, phi, color="gray", alpha=0.15)
        ax.set_ylabel(f"s {res.joint_names[i]}\n[{pos_units[i]}]", fontsize=8)
        ax.set_yscale("symlog", linthresh=1e-3)
    axes[0, 0].legend(fontsize=7)
    axes[-1, 0].set_xlabel("t [s]")
    fig.suptitle("NTSMC sliding variables (shaded: boundary layer |s| <= phi)", fontsize=9)
    return _save(fig, out, "sliding.png")


def _limits(res: Result, ok, out: Path) -> Path:
    """Per joint: peak |tau| over its effort limit, and the share of ticks saturated, per controller."""
    plt = _pyplot()
    names = res.joint_names
    x = np.arange(len(names))
    width = 0.8 / len(ok)
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(9, 5.5), sharex=True)
    for k, r in enumerate(ok):
        lim = r.limits
        peak = [np.nan if v is None else v for v in lim["peak_tau_over_limit"]]
        a1.bar(x + (k - (len(ok) - 1) / 2) * width, peak, width, label=r.label)
        a2.bar(x + (k - (len(ok) - 1) / 2) * width, lim["saturated_percent"], width, label=r.label)
    a1.axhline(1.0, color="k", lw=1, ls="--")
    a1.set_ylabel("peak |tau| / effort limit")
    a1.set_title("Commanded force against the effort limit (above 1: the actuator saturates)")
    # Below the axes: with seven runs a legend inside covers the bars.
    fig.legend(*a1.get_legend_handles_labels(), loc="lower center", ncol=min(4, len(ok)), fontsize=7,
               frameon=False)
    fig.subplots_adjust(bottom=0.19)
    a2.set_ylabel("ticks saturated [%]")
    a2.set_xticks(x, names)
    a2.set_xlabel("joint")
    return _save(fig, out, "limits.png")


def write_figures(res: Result, out: Path) -> list[Path]:
    """Write path3d.png, error_norm.png, torques.png, limits.png and (with NTSMC runs) sliding.png.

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
    sm = [r for r in ok if r.controller == "ntsmc"]
    if sm:
        paths.append(_sliding(res, sm, out, pos_units))
    return paths
