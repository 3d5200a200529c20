"""How mmgen scales with the number of joints, against the cpin anchor.

For each seeded random chain (:func:`mmgen.bench.chains.random_chain`: tilted
axes, offsets on every axis, full inertias) and a random tree, in ``inputs``
mode:

* operation counts of ``M``, ``rnea``, ``fd`` and ``C`` by mmgen and by
  Pinocchio's own algorithms on CasADi SX (:mod:`mmgen.bench.cpin`);
* a cold build in a fresh process with an empty cache: derivation, CasADi
  graphs, C generation and compilation of every dynamics function, its wall
  time and peak memory (``ru_maxrss``);
* time per call of the compiled functions of both, through a bound
  ``casadi.FunctionBuffer`` (the same call path for both, about 0.1 us of
  it is the call).
"""

from __future__ import annotations

import json
import logging
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import casadi as ca
import numpy as np

from ..codegen.build import build_shared_library
from ..codegen.emit import function_source
from ..functions.registry import op_count
from ..robot import Robot
from .chains import random_chain

log = logging.getLogger(__name__)

__all__ = ["SCALING_NS", "scaling", "plot_scaling", "cold_build", "FUNCTIONS"]

#: Chain lengths of the scaling section.
SCALING_NS = (2, 4, 7, 10, 14, 20, 30)
#: mmgen function -> its cpin counterpart (same name in :class:`mmgen.bench.cpin.CpinModel`).
FUNCTIONS = ("M", "rnea", "fd", "C")

_COLD = """
import json, sys, time
t0 = time.perf_counter()
import mmgen
from mmgen.bench.chains import random_chain
robot = {load}
sym = robot.symbolic()
t1 = time.perf_counter()
robot.registry()
t2 = time.perf_counter()
robot.dynamics(backend="c")
t3 = time.perf_counter()
# Peak memory: this process's high-water mark (VmHWM; ru_maxrss would carry the parent's over
# fork and exec). The compiler processes are not counted.
hwm = next(int(line.split()[1]) for line in open("/proc/self/status") if line.startswith("VmHWM:"))
print(json.dumps({{"derive_s": t1 - t0, "graphs_s": t2 - t1, "compile_s": t3 - t2, "total_s": t3 - t0,
                  "intermediates": len(sym.assignments), "maxrss_mib": hwm / 1024}}))
"""


def cold_build(load: str) -> dict:
    """Import, derive, generate and compile in a fresh interpreter with an empty cache.

    Parameters
    ----------
    load : str
        A Python expression giving the robot, e.g. ``mmgen.load_robot('mobile_manipulator')``.

    Returns
    -------
    dict
        ``derive_s`` (import and derivation), ``graphs_s`` (CasADi), ``compile_s`` (C
        generation and compilation of every dynamics function), ``total_s``,
        ``intermediates`` and ``maxrss_mib`` (peak resident memory of the Python process,
        from Linux's ``/proc``; the compiler processes are not counted).
    """
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, MMGEN_CACHE_DIR=cache)
        r = subprocess.run([sys.executable, "-c", _COLD.format(load=load)], env=env,
                           capture_output=True, text=True, check=True)
    return json.loads(r.stdout.strip().splitlines()[-1])


def _per_call(functions: dict, inputs: dict, repeats: int = 7) -> dict:
    """Seconds per evaluation of compiled functions (min over repeats of a bound buffer's eval).

    ``inputs`` maps an input name to a vector; each function takes its leading entries.
    """
    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        srcs, names = {}, {}
        for i, (k, f) in enumerate(functions.items()):
            cname = f"bench_{i}_{k}"
            code, _ = function_source(cname, f, "double")
            srcs[f"{cname}.c"] = code
            names[k] = cname
        lib = Path(tmp) / "lib.so"
        build_shared_library(srcs, lib)
        for k in functions:
            g = ca.external(names[k], str(lib))
            buf, ev = g.buffer()
            keep = []
            for i in range(g.n_in()):
                a = np.ascontiguousarray(inputs[g.name_in(i)][:g.numel_in(i)], dtype=float)
                keep.append(a)
                buf.set_arg(i, memoryview(a))
            for i in range(g.n_out()):
                r = np.zeros(g.numel_out(i))
                keep.append(r)
                buf.set_res(i, memoryview(r))
            reps = max(200, int(2e-3 / max(1e-9, _once(ev))))
            best = float("inf")
            for _ in range(repeats):
                t = time.perf_counter()
                for _ in range(reps):
                    ev()
                best = min(best, (time.perf_counter() - t) / reps)
            out[k] = best
            del keep
    return out


def _once(ev) -> float:
    t = time.perf_counter()
    ev()
    return time.perf_counter() - t


def scaling(ns=SCALING_NS, seed: int = 1, tree_n: int | None = 12, cold: bool = True) -> list[dict]:
    """Measure the scaling section (see the module docstring).

    Parameters
    ----------
    ns : sequence of int
        Chain lengths.
    seed : int
        Seed of the random robots.
    tree_n : int or None
        Size of the random tree measured after the chains (None: none).
    cold : bool
        Also time cold builds in fresh processes.

    Returns
    -------
    list of dict
        One per robot: ``robot``, ``n``, ``ops`` and ``cpin_ops`` (dicts over
        :data:`FUNCTIONS`, ``cpin_ops`` None when the anchor is unavailable),
        ``baked_ops`` and ``cpin_baked_ops`` (the same in ``baked`` mode),
        ``call_s`` and ``cpin_call_s``, and the cold-build fields of :func:`cold_build`.
    """
    from .cpin import AnchorUnavailable, cpin_functions
    robots = [(n, False) for n in ns] + ([(tree_n, True)] if tree_n else [])
    rows = []
    rng = np.random.default_rng(seed)
    for n, tree in robots:
        log.info("scaling: %s%d", "tree" if tree else "chain", n)
        robot = Robot(random_chain(n, seed, tree=tree))
        reg = robot.registry()
        mine = {k: reg[k].function for k in FUNCTIONS}
        q, v = rng.uniform(-1, 1, n), rng.uniform(-1, 1, n)
        inputs = {"q": q, "qd": v, "qdd": v, "tau": v}
        row = {"robot": robot.name, "n": n, "tree": tree, "ops": {k: op_count(f) for k, f in mine.items()},
               "call_s": _per_call(mine, {**inputs, "p": robot.params})}
        baked = robot.registry("baked")
        row["baked_ops"] = {k: op_count(baked[k].function) for k in FUNCTIONS}
        try:
            cm = cpin_functions(robot)
            theirs = {k: cm.functions[k] for k in FUNCTIONS}
            row["cpin_ops"] = {k: op_count(f) for k, f in theirs.items()}
            row["cpin_conventions"] = cm.conventions
            row["cpin_call_s"] = _per_call(theirs, {**inputs, "p": cm.params})
            cb = cpin_functions(robot, "baked")
            row["cpin_baked_ops"] = {k: op_count(cb.functions[k]) for k in FUNCTIONS}
        except AnchorUnavailable as exc:
            log.warning("scaling without the cpin anchor: %s", exc)
            row["cpin_ops"] = row["cpin_call_s"] = row["cpin_baked_ops"] = None
        if cold:
            row.update(cold_build(f"mmgen.Robot(random_chain({n}, {seed}, tree={tree}))"))
        rows.append(row)
    return rows


def plot_scaling(rows: list[dict], path: Path) -> Path:
    """Log-log plot of operations and time per call against n, mmgen and cpin.

    Parameters
    ----------
    rows : list of dict
        From :func:`scaling`.
    path : Path
        PNG to write.

    Returns
    -------
    Path
    """
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..fsutil import atomic_write
    chains = [r for r in rows if not r["tree"]]
    ns = [r["n"] for r in chains]
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for k, c in zip(FUNCTIONS, ("C0", "C1", "C2", "C3")):
        axes[0].loglog(ns, [r["ops"][k] for r in chains], "o-", color=c, label=f"mmgen {k}")
        axes[1].loglog(ns, [1e9 * r["call_s"][k] for r in chains], "o-", color=c, label=f"mmgen {k}")
        if all(r["cpin_ops"] for r in chains):
            axes[0].loglog(ns, [r["cpin_ops"][k] for r in chains], "s--", color=c, alpha=0.6, label=f"cpin {k}")
            axes[1].loglog(ns, [1e9 * r["cpin_call_s"][k] for r in chains], "s--", color=c, alpha=0.6,
                           label=f"cpin {k}")
    axes[0].set(xlabel="joints n", ylabel="operations per call", title="operation count (after cse)")
    axes[1].set(xlabel="joints n", ylabel="ns per call", title="compiled C, per call")
    from matplotlib.ticker import NullFormatter, ScalarFormatter
    for ax in axes:
        ax.grid(True, which="both", alpha=0.3)
        ax.set_xticks(ns)
        ax.xaxis.set_major_formatter(ScalarFormatter())
        ax.xaxis.set_minor_formatter(NullFormatter())
    axes[0].legend(fontsize=7, ncol=2)
    fig.tight_layout()
    import io
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110)
    plt.close(fig)
    return atomic_write(path, buf.getvalue())
