"""``mmgen bench``: mmgen beside the tools users would pick instead.

Every row first checks that the implementations agree (the cases of
:mod:`mmgen.bench.cases`, which ``benchmarks/`` runs under
pytest-benchmark too), then times them in the same run. Times are medians
with min-max over repeats; ratios are against mmgen's compiled C in the
same group. Pinocchio is optional (the ``test`` extra installs it).
"""

from __future__ import annotations

import logging
import os
import platform
import subprocess
import tempfile
import time
from dataclasses import asdict
from pathlib import Path

import numpy as np

from ..codegen import build_shared_library, emit, find_compiler, function_context, function_source, render
from ..controllers import CONTROLLERS
from ..controllers.registry import controller_specs
from ..functions import op_count
from ..model.environment import PlantLimits
from ..robot import load_robot
from ..sim import build_step
from .cases import (
    BENCH_ENV,
    Case,
    Row,
    build_cases,
    call_path_cases,
    closed_loop_cases,
    edit_cases,
    per_call_cases,
    rollout_cases,
    sweep_cases,
    temporary_folder,
    tuning_cases,
)
from .derivatives import derivatives_section
from .floating import floating_section
from .gradients import gradients_section
from .lanes import lanes_section
from .mujoco_anchor import mujoco_section
from .scaling import SCALING_NS, cold_build, scaling
from .tuning import tuning_section

__all__ = ["Row", "run_suite", "time_case"]

log = logging.getLogger(__name__)


def _time(fn, repeats: int, min_time: float = 0.02) -> tuple[float, float, float]:
    """Median, min, max seconds per call (calls batched to at least min_time per repeat)."""
    fn()
    t0 = time.perf_counter()
    fn()
    one = time.perf_counter() - t0
    k = max(1, int(min_time / max(one, 1e-9)))
    samples = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(k):
            fn()
        samples.append((time.perf_counter() - t0) / k)
    return float(np.median(samples)), float(np.min(samples)), float(np.max(samples))


def _c_literal(v: float) -> str:
    """A double as a C literal; no limit (inf) becomes +-1e300, which C can spell."""
    v = float(v)
    return repr(v) if np.isfinite(v) else ("1e300" if v > 0 else "-1e300")


def time_case(case: Case, repeats: int) -> Row:
    """Check a case, then time it; a disagreement raises AssertionError before any timing.

    Parameters
    ----------
    case : Case
        The call, its check, and how to time it (``once``, ``per``).
    repeats : int
        Number of timed repeats, each of enough calls to last at least 0.02 s (ignored when ``case.once``).

    Returns
    -------
    Row
        Median, min and max seconds, divided by ``case.per``.
    """
    case.check()
    if case.once:
        t0 = time.perf_counter()
        case.call()
        t = time.perf_counter() - t0
        med = lo = hi = t
    else:
        med, lo, hi = _time(case.call, repeats)
    return Row(case.group, case.name, med / case.per, lo / case.per, hi / case.per, case.note)


def _c_harness(robot, rows, repeats, flags=("-O2",)):
    """Time the generated functions and closed-loop steps from C; returns the measured scalar peak, FLOP/s."""
    cc = find_compiler()
    reg = robot.registry("inputs", controllers=True)
    tree = emit(robot.info, reg, "inputs", "double")
    n, P = robot.n, robot.params
    q = np.linspace(-1, 1, n)
    ex = {"q": q, "qd": q[::-1].copy(), "qdd": 0.5 * q, "tau": q + 1, "p": P}
    benches, files = [], dict(tree.files)
    notes: dict = {}  # (group, implementation) -> note of its row
    for name in ("M", "Cqd", "C", "g", "rnea", "fd"):
        f = reg[name].function
        notes[(f"per call: {name}", "mmgen C (C harness)")] = f"{op_count(f)} ops"
        benches.append(function_context(robot.name, reg[name], name=name,
                                        in_values=[[repr(float(v)) for v in ex[k]] for k in f.name_in()],
                                        out_sizes=[f.nnz_out(i) for i in range(f.n_out())]))
    gains = {spec.name: spec.gains().to_vector(n) for spec in controller_specs()}
    for ctrl in CONTROLLERS:
        step = build_step(reg, n=n, payload_index=robot.layout.payload_index, controller=ctrl, dt=1e-3, substeps=1)
        cname = f"{robot.name}_step_{ctrl}"
        code, g = function_source(cname, step, "double")
        files[f"{cname}.c"] = code
        xc = np.concatenate([q, np.zeros(2 * n), P, P, gains[ctrl], BENCH_ENV.to_vector(),
                             PlantLimits.none(n).to_vector()])
        ins = [xc, np.concatenate([q, np.zeros(2 * n)]), np.zeros(2 * n), [1.0], [0.5]]
        benches.append({"name": f"step_{ctrl}", "cname": cname, "in_values": [[_c_literal(v) for v in a] for a in ins],
                        "out_sizes": [g.nnz_out(i) for i in range(g.n_out())],
                        "sz_arg": g.sz_arg(), "sz_res": g.sz_res(), "sz_iw": g.sz_iw(), "sz_w": g.sz_w()})
    _cpin_benches(robot, benches, files, notes, gains, q, P)
    with tempfile.TemporaryDirectory() as tmp:
        for k, v in files.items():
            Path(tmp, k).write_text(v)
        Path(tmp, "bench.c").write_text(render("c/bench.in.c", {"robot": robot.name, "benches": benches,
                                                                "repeats": repeats, "banner": tree.context["banner"]}))
        objs = []
        for k in files:
            if k.endswith(".c"):
                o = str(Path(tmp, k[:-2] + ".o"))
                subprocess.run([*cc, "-std=c99", *flags, "-c", str(Path(tmp, k)), "-o", o], check=True)
                objs.append(o)
        for o in objs:  # code size next to time: past ~90 KB a step is front-end bound
            stem = Path(o).stem
            if "step_" not in stem:
                continue
            ctrl = stem.rsplit("step_", 1)[1]
            impl = "cpin C (C harness)" if stem.startswith("cpin_") else "mmgen C (C harness)"
            out_ = subprocess.run(["size", o], capture_output=True, text=True).stdout.split("\n")
            text = int(out_[1].split()[0]) if len(out_) > 1 and out_[1].split() else 0
            key = (f"closed-loop step: {ctrl}", impl)
            notes[key] = ", ".join(x for x in (notes.get(key, ""), f".text {text / 1024:.0f} KiB") if x)
        exe = str(Path(tmp, "bench"))
        subprocess.run([*cc, "-std=c99", "-O2", "-fno-tree-vectorize", str(Path(tmp, "bench.c")), *objs, "-lm",
                        "-o", exe], check=True, cwd=tmp)
        out = subprocess.run([exe], capture_output=True, text=True, check=True).stdout
    peak = None
    for line in out.splitlines():
        parts = line.split()
        if parts[0] == "peak_flops":
            peak = float(parts[1])
            continue
        if parts[0] == "peak_flops_first":
            continue
        name, med, lo, hi = parts[0], *map(float, parts[1:4])
        impl = "mmgen C (C harness)"
        if name.startswith("cpin_"):
            name, impl = name[5:], "cpin C (C harness)"
        group = f"per call: {name}" if not name.startswith("step_") else f"closed-loop step: {name[5:]}"
        rows.append(Row(group, impl, med * 1e-9, lo * 1e-9, hi * 1e-9, notes.get((group, impl), "")))
    return peak


def _cpin_benches(robot, benches, files, notes, gains, q, P) -> None:
    """Add cpin's functions and the cpin-built closed-loop steps to the C harness, when the anchor builds."""
    from .cpin import AnchorUnavailable, cpin_functions, cpin_registry
    try:
        cm = cpin_functions(robot)
    except AnchorUnavailable as exc:
        log.warning("C harness without the cpin anchor: %s", exc)
        return
    n = robot.n
    qp = np.empty(n)
    qp[cm.order] = q
    ex = {"q": qp, "qd": qp[::-1].copy(), "qdd": 0.5 * qp, "tau": qp + 1, "p": cm.params}
    for name in ("M", "Cqd", "C", "g", "rnea", "fd"):
        f = cm.functions[name]
        cname = f"cpin_{name}"
        code, g = function_source(cname, f, "double")
        files[f"{cname}.c"] = code
        benches.append({"name": cname, "cname": cname,
                        "in_values": [[_c_literal(v) for v in ex[k]] for k in f.name_in()],
                        "out_sizes": [g.nnz_out(i) for i in range(g.n_out())],
                        "sz_arg": g.sz_arg(), "sz_res": g.sz_res(), "sz_iw": g.sz_iw(), "sz_w": g.sz_w()})
        notes[(f"per call: {name}", "cpin C (C harness)")] = (
            f"Pinocchio on CasADi SX, {op_count(f)} ops" + (f" ({cm.conventions[name]})" if name in cm.conventions
                                                            else ""))
    reg_c = cpin_registry(robot, cm)
    for ctrl in ("ctc", "ntsmc"):
        step = build_step(reg_c, n=n, payload_index=robot.layout.payload_index, controller=ctrl, dt=1e-3, substeps=1)
        cname = f"cpin_step_{ctrl}"
        code, g = function_source(cname, step, "double")
        files[f"{cname}.c"] = code
        xc = np.concatenate([q, np.zeros(2 * n), P, P, gains[ctrl], BENCH_ENV.to_vector(),
                             PlantLimits.none(n).to_vector()])
        ins = [xc, np.concatenate([q, np.zeros(2 * n)]), np.zeros(2 * n), [1.0], [0.5]]
        benches.append({"name": cname, "cname": cname, "in_values": [[_c_literal(v) for v in a] for a in ins],
                        "out_sizes": [g.nnz_out(i) for i in range(g.n_out())],
                        "sz_arg": g.sz_arg(), "sz_res": g.sz_res(), "sz_iw": g.sz_iw(), "sz_w": g.sz_w()})
        notes[(f"closed-loop step: {ctrl}", "cpin C (C harness)")] = (
            f"same plant and laws on cpin's crba/nle/aba, {op_count(step)} ops")


def _codegen_rows(robot_name: str, rows: list, quick: bool, repeats: int) -> None:
    """Phases of code generation, compile time per optimisation level, cold and warm builds."""
    t0 = time.perf_counter()
    r = load_robot(robot_name)
    r.symbolic()
    t1 = time.perf_counter()
    reg = r.registry("inputs", controllers=True)
    t2 = time.perf_counter()
    tree = emit(r.info, reg, "inputs", "double")
    t3 = time.perf_counter()
    for name, t in (("derivation (sympy, recursive algorithms)", t1 - t0), ("CasADi graph build", t2 - t1),
                    ("C emission", t3 - t2)):
        rows.append(Row("code generation", name, t, t, t))
    srcs = {k: v for k, v in tree.files.items() if k.endswith(".c") and not k.endswith("_api.c")}
    nbytes = sum(len(v) for v in srcs.values())
    levels = ("-O2",) if quick else ("-O1", "-O2", "-O3")
    with temporary_folder() as tmp:
        from .cases import _CacheDir
        for lvl in levels:
            with _CacheDir(Path(tmp, lvl)):  # cold objects for each level
                t4 = time.perf_counter()
                lib = Path(tmp, f"lib{lvl}.so")
                build_shared_library(srcs, lib, flags=("-std=c99", lvl, "-fPIC", "-Dcasadi_int=long long"))
                dt_ = time.perf_counter() - t4
            size = subprocess.run(["size", str(lib)], capture_output=True, text=True).stdout.split("\n")[1].split()[0]
            rows.append(Row("code generation", f"compile {lvl}", dt_, dt_, dt_,
                            f"{len(srcs)} files, {nbytes / 1024:.0f} KiB of C, .text {int(size) / 1024:.0f} KiB"))
        for case in build_cases(robot_name, Path(tmp)) + edit_cases(robot_name, Path(tmp)):
            if not case.name.startswith("derivation"):  # timed by phase above
                rows.append(time_case(case, repeats))


def _machine() -> dict:
    try:
        with open("/proc/cpuinfo") as fh:
            cpu = next(line.split(":", 1)[1].strip() for line in fh if line.startswith("model name"))
    except (OSError, StopIteration):
        cpu = platform.processor() or "unknown"
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                            cwd=Path(__file__).parent).stdout.strip() or "unknown"
    return {"date": time.strftime("%Y-%m-%d"), "commit": commit, "cpu": cpu, "cores": os.cpu_count(),
            "python": platform.python_version()}


def run_suite(robot_name: str = "mobile_manipulator", quick: bool = False, seed: int = 5) -> dict:
    """Run every benchmark; returns a JSON-able report.

    Parameters
    ----------
    robot_name : str
    quick : bool
        Fewer repeats and shorter Python loops (a CI smoke run).
    seed : int
        Seed of the per-call states.
    """
    robot = load_robot(robot_name)
    repeats = 5 if quick else 15
    rows: list[Row] = []
    for title, make in (("per-call rows (agreement checked first)", lambda: per_call_cases(robot, seed)),
                        ("call paths of M", lambda: call_path_cases(robot)),
                        ("closed-loop rows", lambda: closed_loop_cases(robot, quick)),
                        ("20 s rollouts of the paper scenario", lambda: rollout_cases(robot, quick)),
                        ("gain tuning: gradient cost", lambda: tuning_cases(robot)),
                        ("sweep throughput", lambda: sweep_cases(quick))):
        log.info("%s", title)
        rows += [time_case(c, max(3, repeats // 3) if c.per > 1 else repeats) for c in make()]
    log.info("C harness")
    peak = _c_harness(robot, rows, repeats)
    log.info("code-generation rows")
    _codegen_rows(robot_name, rows, quick, repeats)
    for grp in {r.group for r in rows}:
        members = [r for r in rows if r.group == grp]
        for r in members:
            r.ratios = {o.name: o.median_s / r.median_s for o in members if o is not r}
    reg = robot.registry("inputs", controllers=True)
    ops = {c: op_count(build_step(reg, n=robot.n, payload_index=robot.layout.payload_index, controller=c,
                                  dt=1e-3, substeps=1)) for c in CONTROLLERS}
    c_step = {r.group.split(": ")[1]: r.median_s for r in rows
              if r.group.startswith("closed-loop step") and r.name == "mmgen C (C harness)"}
    frac = {c: ops[c] / c_step[c] / peak for c in ops if c in c_step and peak}
    log.info("scaling against cpin")
    scal = scaling(ns=(2, 7) if quick else SCALING_NS, tree_n=None if quick else 12)
    cold = {robot_name: cold_build(f"mmgen.load_robot({robot_name!r})")}
    arm = _xarm7()
    if arm:
        cold["xArm7 (example-robot-data)"] = cold_build(f"mmgen.load_robot({str(arm)!r})")
    log.info("floating base against cpin and adam")
    floating = floating_section(quick)
    log.info("analytic derivatives against Pinocchio's")
    derivs = derivatives_section(quick)
    log.info("gradients of a rollout")
    grads = gradients_section(quick)
    log.info("the plant against MuJoCo")
    extra = {"mujoco": mujoco_section(quick)}
    log.info("batched rollouts in SIMD lanes")
    extra["lanes"] = lanes_section(quick)
    if not quick:  # the tuning of every controller (several minutes); the sweep is a row of the main table
        log.info("tuning time")
        extra["tuning"] = tuning_section(sweep=False)
    return {**_machine(), "quick": quick, "rows": [asdict(r) for r in rows], "step_ops": ops, "peak_flops": peak,
            "peak_fraction": frac, "scaling": scal, "cold_builds": cold, "floating": floating,
            "derivatives": derivs, "gradients": grads, **extra}


def _xarm7() -> Path | None:
    """The xArm7 URDF of example-robot-data, where that package is installed."""
    import sysconfig
    p = (Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix" / "share" / "example-robot-data" / "robots"
         / "xarm_description" / "urdf" / "xarm7.urdf")
    return p if p.is_file() else None
