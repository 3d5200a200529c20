"""The paper's comparison: NTSMC vs CTC vs PID on one scenario.

:func:`compare` runs the controllers on identical conditions (same
reference, true plant, payload schedule, disturbance and noise sequence),
computes the indices of Table 1 in both conventions, the eq. 21 margins,
and writes JSON, CSV and PNG figures. :func:`format_table` prints the
table in Table 1's shape.
"""

from __future__ import annotations

import csv
import io
import json
import sys
import time
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import numpy as np

from .controllers import ctc_gain_vector, ntsmc_gain_vector, pid_gain_vector
from .design import bound, observed_ratio, scaled_params
from .fsutil import atomic_write
from .metrics import chattering, effort, task_indices
from .scenario import Scenario, check_against_robot
from .simulate import Rollout, SimulationDiverged, Simulator
from .trajectory import resolve

__all__ = ["compare", "Result", "format_table", "write_outputs", "prepare"]

DESIGNED = "NTSMC, zeta by eq. 21"


def _log(msg: str) -> None:
    print(f"mmgen: {msg}", file=sys.stderr, flush=True)


@dataclass
class Run:
    label: str
    controller: str
    gains: list
    rollout: Rollout | None = None
    diverged: str | None = None
    indices: dict = field(default_factory=dict)
    effort: float = float("nan")
    chattering: float = float("nan")
    eq21_observed_ratio: list | None = None
    boundary_layer: dict | None = None


@dataclass
class Result:
    scenario: Scenario
    runs: list
    uncertainty_factor: object
    eq21: dict
    reference_fk_error: float
    t_release: float
    seconds: float


@dataclass
class Prepared:
    """Everything the runs share."""

    robot: object
    reg: object
    sim: Simulator
    ref: object
    R: np.ndarray
    noise: np.ndarray
    payload: np.ndarray
    p_true: np.ndarray
    factor: object
    env: list
    x0: np.ndarray
    t_release: float
    eq21: dict


def prepare(sc: Scenario, backend: str = "c", robot=None) -> Prepared:
    """Reference, true parameters, schedules and eq. 21 analysis of a scenario."""
    from .robot import load_robot
    robot = robot or load_robot(sc.robot)
    n = robot.n
    check_against_robot(sc, n)
    reg = robot.registry("inputs")
    N, dt = sc.steps, sc.dt
    _log(f"reference: {sc.duration:g} s figure-eight, redundancy resolved at {sc.control_rate:g} Hz")
    ref = resolve(reg, robot.params, sc.path, dt)
    R = np.hstack([ref.q[:N], ref.qd[:N], ref.qdd[:N]])
    rng = np.random.default_rng(sc.seed)
    noise = np.hstack([rng.normal(0, sc.noise_q_std, (N, n)), rng.normal(0, sc.noise_qd_std, (N, n))])
    t = np.arange(N) * dt
    t_release = ref.s_time(sc.payload_release_s, sc.duration)
    payload = np.where(t < t_release, sc.payload_mass, 0.0)

    r = sc.uncertainty_range
    zeta_paper = ntsmc_gain_vector(sc.ntsmc, n)[n:2 * n]
    envelope_factors = {"none": [1.0], "factor": [sc.uncertainty_factor], "random": [1 - r, 1 + r],
                        "worst": [1 - r, 1 + r]}[sc.uncertainty_mode]
    masses = sorted({0.0, sc.payload_mass, sc.payload_design_mass})
    _log("eq. 21: bounding the lumped disturbance over the envelope")
    b = bound(robot, reg, ref, envelope_factors, masses, sc.disturbance_amplitude, sc.friction)
    if sc.uncertainty_mode == "none":
        factor = 1.0
    elif sc.uncertainty_mode == "factor":
        factor = sc.uncertainty_factor
    elif sc.uncertainty_mode == "random":
        factor = f"random:{r}"
    else:
        # The worse end of the range: the one with the larger worst-case ratio
        # to zeta, with the payload the run carries.
        ratios = {f_: float(np.max(b.cases[(f_, sc.payload_mass)] / zeta_paper)) for f_ in (1 - r, 1 + r)}
        factor = max(ratios, key=ratios.get)
    p_true = scaled_params(robot, factor, np.random.default_rng(sc.seed + 1))
    eq21 = {
        "bound": b.per_joint.tolist(),
        "bound_factor": b.factor_of_max.tolist(),
        "bound_payload": b.payload_of_max.tolist(),
        "zeta_paper": zeta_paper.tolist(),
        "margin_paper": (b.per_joint / zeta_paper).tolist(),
        "design_margin": sc.design_margin,
        "zeta_designed": (sc.design_margin * b.per_joint).tolist(),
        "envelope": {"factors": envelope_factors, "payload_masses": masses,
                     "disturbance_amplitude": sc.disturbance_amplitude,
                     "frequency_range": list(sc.disturbance_frequency_range), "friction": sc.friction},
    }
    sim = Simulator(robot, dt, sc.substeps, N, backend=backend)
    x0 = np.concatenate([ref.q[0] + np.asarray(sc.initial_offset), np.zeros(n)])
    env = [1.0 if sc.friction else 0.0, sc.disturbance_amplitude, sc.disturbance_frequency]
    return Prepared(robot, reg, sim, ref, R, noise, payload, p_true, factor, env, x0, t_release, eq21)


def _boundary_layer(roll: Rollout, phi: np.ndarray, ratio: np.ndarray) -> dict:
    """Reaching time of |s_i| <= phi_i, and the error inside the layer.

    NOTES.md: inside the layer the error settles to about phi_i times the
    disturbance-to-zeta ratio. Right after entry e is still about phi (the
    layer is entered at its edge), so the error is compared with that bound
    on the settled window, the second half of the run (and after reaching).
    """
    inside = np.abs(roll.s) <= phi[None, :]
    half = roll.t[-1] / 2
    out = {"reach_time": [], "max_abs_s_after": [], "max_abs_e_after": [], "bound": [],
           "max_abs_e_settled": [], "settled_from": []}
    for i in range(roll.s.shape[1]):
        k = int(np.argmax(inside[:, i])) if inside[:, i].any() else None
        out["reach_time"].append(None if k is None else float(roll.t[k]))
        after = slice(k, None) if k is not None else slice(0, 0)
        out["max_abs_s_after"].append(float(np.max(np.abs(roll.s[after, i]), initial=0.0)))
        out["max_abs_e_after"].append(float(np.max(np.abs(roll.e[after, i]), initial=0.0)))
        out["bound"].append(float(phi[i] * ratio[i]))
        t_set = max(half, roll.t[k]) if k is not None else float("inf")
        sel = roll.t >= t_set
        out["settled_from"].append(float(t_set))
        out["max_abs_e_settled"].append(float(np.max(np.abs(roll.e[sel, i]), initial=0.0)))
    out["fraction_inside_after_reaching"] = float(np.mean([
        inside[int(np.argmax(inside[:, i])):, i].mean() if inside[:, i].any() else 0.0
        for i in range(roll.s.shape[1])]))
    return out


def compare(sc: Scenario, backend: str = "c", design_zeta: bool | None = None,
            controllers: tuple = ("ntsmc", "ctc", "pid")) -> Result:
    """Run the controllers of a scenario (see the module docstring)."""
    t0 = time.perf_counter()
    P = prepare(sc, backend)
    n = P.robot.n
    runs = []
    if "ntsmc" in controllers:
        runs.append(Run("NTSMC", "ntsmc", ntsmc_gain_vector(sc.ntsmc, n).tolist()))
    if "ctc" in controllers:
        runs.append(Run("CTC", "ctc", ctc_gain_vector(sc.ctc, n).tolist()))
    if "pid" in controllers:
        runs.append(Run(f"PID ({sc.pid.form})", "pid", pid_gain_vector(sc.pid, n).tolist()))
    if design_zeta if design_zeta is not None else sc.design_zeta:
        g = replace(sc.ntsmc, zeta=tuple(P.eq21["zeta_designed"]))
        runs.append(Run(DESIGNED, "ntsmc", ntsmc_gain_vector(g, n).tolist()))
    ee_ref = P.ref.p[:sc.steps]
    for run in runs:
        _log(f"running {run.label} ({sc.steps} steps, compiled rollout)")
        try:
            roll = P.sim.run(run.controller, P.x0, P.R, P.noise, P.payload, P.p_true, P.robot.params,
                             np.array(run.gains), P.env, label=run.label)
        except SimulationDiverged as exc:
            run.diverged = str(exc)
            _log(str(exc))
            continue
        roll.ee_ref = ee_ref
        run.rollout = roll
        err = ee_ref - roll.ee
        run.indices = task_indices(roll.t, err)
        run.effort = effort(roll.t, roll.tau)
        run.chattering = chattering(roll.tau)
        if run.controller == "ntsmc":
            zeta = np.array(run.gains[n:2 * n])
            phi = np.array(run.gains[2 * n:3 * n])
            ratio = observed_ratio(P.robot, P.reg, roll, P.R[:, 2 * n:], P.p_true, sc.disturbance_amplitude,
                                   sc.disturbance_frequency, sc.friction, zeta)
            run.eq21_observed_ratio = ratio.tolist()
            run.boundary_layer = _boundary_layer(roll, phi, ratio)
    return Result(scenario=sc, runs=runs, uncertainty_factor=P.factor, eq21=P.eq21,
                  reference_fk_error=P.ref.fk_error, t_release=P.t_release, seconds=time.perf_counter() - t0)


def format_table(res: Result, convention: str) -> str:
    """Table 1's shape: rows controllers, columns x, y, z x RMS, IAE, ITAE."""
    head = f"{'controller':<24}" + "".join(f"{a + ' ' + k:>12}" for a in "xyz" for k in ("RMS", "IAE", "ITAE"))
    lines = [head, "-" * len(head)]
    for run in res.runs:
        if run.diverged:
            lines.append(f"{run.label:<24} diverged: {run.diverged}")
            continue
        vals = [run.indices[a][convention][k] for a in "xyz" for k in ("RMS", "IAE", "ITAE")]
        lines.append(f"{run.label:<24}" + "".join(f"{v:>12.4g}" for v in vals))
    return "\n".join(lines)


def result_dict(res: Result) -> dict:
    sc = res.scenario
    return {
        "scenario": json.loads(json.dumps(asdict(sc), default=str)),
        "uncertainty_factor": res.uncertainty_factor,
        "payload_release_time": res.t_release,
        "reference_fk_error": res.reference_fk_error,
        "eq21": res.eq21,
        "seconds": res.seconds,
        "runs": [{
            "label": r.label, "controller": r.controller, "gains": r.gains, "diverged": r.diverged,
            "indices": r.indices, "effort": r.effort, "chattering": r.chattering,
            "eq21_observed_ratio": r.eq21_observed_ratio, "boundary_layer": r.boundary_layer,
            "rollout_wall_seconds": r.rollout.wall_seconds if r.rollout else None,
        } for r in res.runs],
    }


def write_outputs(res: Result, out: Path) -> list[Path]:
    """results.json, table.csv and the figures; returns the written paths."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    written = [atomic_write(out / "results.json", json.dumps(result_dict(res), indent=2, sort_keys=True))]
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(["controller", "convention"] + [f"{a}_{k}" for a in "xyz" for k in ("RMS", "IAE", "ITAE")]
               + ["effort_N2s", "chattering_N", "diverged"])
    for r in res.runs:
        for conv in ("continuous", "paper"):
            vals = [r.indices[a][conv][k] for a in "xyz" for k in ("RMS", "IAE", "ITAE")] if r.indices else [""] * 9
            w.writerow([r.label, conv] + vals + [r.effort, r.chattering, r.diverged or ""])
    written.append(atomic_write(out / "table.csv", buf.getvalue()))
    written += _figures(res, out)
    return written


def _figures(res: Result, out: Path) -> list[Path]:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ok = [r for r in res.runs if r.rollout is not None]
    paths = []

    def save(fig, name):
        p = out / name
        tmp = out / f".{name}.tmp.png"
        fig.savefig(tmp, dpi=120, bbox_inches="tight")
        plt.close(fig)
        tmp.replace(p)
        paths.append(p)

    if not ok:
        return paths
    ref = ok[0].rollout.ee_ref
    fig = plt.figure(figsize=(7, 6))
    ax = fig.add_subplot(projection="3d")
    ax.plot(ref[:, 0], ref[:, 1], ref[:, 2], "k--", lw=2, label="reference")
    for r in ok:
        ax.plot(r.rollout.ee[:, 0], r.rollout.ee[:, 1], r.rollout.ee[:, 2], lw=1, label=r.label)
    ax.set_xlabel("x [m]"); ax.set_ylabel("y [m]"); ax.set_zlabel("z [m]")
    ax.set_title(f"End-effector path, scenario '{res.scenario.name}'")
    ax.legend(fontsize=8)
    save(fig, "path3d.png")

    fig, ax = plt.subplots(figsize=(9, 4))
    for r in ok:
        e = np.linalg.norm(r.rollout.ee_ref - r.rollout.ee, axis=1)
        ax.semilogy(r.rollout.t, np.maximum(e, 1e-12), lw=1, label=r.label)
    if res.scenario.payload_mass > 0:
        ax.axvline(0.0, color="gray", ls=":", lw=1)
        ax.axvline(res.t_release, color="gray", ls="--", lw=1, label=f"payload released ({res.t_release:.1f} s)")
    ax.set_xlabel("t [s]"); ax.set_ylabel("|p_ref - p| [m]")
    ax.set_title("Task-space tracking error"); ax.grid(True, which="both", alpha=0.3); ax.legend(fontsize=8)
    save(fig, "error_norm.png")

    n = ok[0].rollout.tau.shape[1]
    fig, axes = plt.subplots(n, 1, figsize=(9, 1.6 * n), sharex=True)
    for i, ax in enumerate(axes):
        for r in ok:
            ax.plot(r.rollout.t, r.rollout.tau[:, i], lw=0.8, label=r.label)
        ax.set_ylabel(f"tau {i}", fontsize=8)
    axes[0].legend(fontsize=7, ncol=len(ok)); axes[-1].set_xlabel("t [s]")
    fig.suptitle("Joint torques / forces [N m | N]")
    save(fig, "torques.png")

    sm = [r for r in ok if r.controller == "ntsmc"]
    if sm:
        fig, axes = plt.subplots(n, 1, figsize=(9, 1.6 * n), sharex=True)
        for i, ax in enumerate(axes):
            for r in sm:
                ax.plot(r.rollout.t, r.rollout.s[:, i], lw=0.8, label=r.label)
                phi = r.gains[2 * n + i]
                ax.axhspan(-phi, phi, color="gray", alpha=0.15)
            ax.set_ylabel(f"s {i}", fontsize=8); ax.set_yscale("symlog", linthresh=1e-3)
        axes[0].legend(fontsize=7); axes[-1].set_xlabel("t [s]")
        fig.suptitle("NTSMC sliding variables (shaded: boundary layer |s| <= phi)")
        save(fig, "sliding.png")
    return paths
