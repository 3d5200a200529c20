"""The generated header's promises to embedded users: gain layouts and the paper's
gains, NTSMC's exponent given once, fd_with_friction, and work and stack sizes
in bytes, each checked by compiling C against the Python side."""

from __future__ import annotations

import concurrent.futures
import re
from pathlib import Path

import numpy as np
import pytest
from ctools import run, write_tree
from pinref import random_params

from mmgen import codegen
from mmgen.controllers import NTSMCGains
from mmgen.study.scenario import PAPER

STRICT = ["-std=c99", "-O2", "-Wall", "-Wextra", "-Wpedantic", "-Werror"]
PRECISIONS = ("double", "float")


@pytest.fixture(scope="module")
def registry(mm_robot):
    return mm_robot.registry("inputs", controllers=True)


@pytest.fixture(scope="module")
def trees(mm_robot, registry):
    return {prec: codegen.emit(mm_robot.info, registry, "inputs", prec) for prec in PRECISIONS}


def _macros(header: str) -> dict[str, str]:
    """Object-like #define NAME VALUE lines (continuations joined)."""
    text = header.replace("\\\n", " ")
    out = {}
    for m in re.finditer(r"^#define (\w+) (.*)$", text, re.M):
        value = m.group(2).strip()
        out[m.group(1)] = value if value.startswith("{") else re.sub(r"/\*.*?\*/", "", value).strip()
    return out


def _numbers(initialiser: str) -> np.ndarray:
    body = re.sub(r"/\*.*?\*/", " ", initialiser).strip()
    assert body.startswith("{") and body.endswith("}"), initialiser
    return np.array([float(x.strip().rstrip("f")) for x in body[1:-1].split(",")])


def _c(v, precision) -> str:
    suffix = "f" if precision == "float" else ""
    return ", ".join(f"{float(x)!r}{suffix}" for x in np.ravel(v))


def _build_and_run(tree, folder: Path, main: str, *flags) -> str:
    write_tree(tree, folder)
    (folder / "test_main.c").write_text(main)
    exe = folder / "test_main"
    run(["gcc", *STRICT, *flags, *map(str, sorted(folder.glob("*.c"))), "-lm", "-o", str(exe)])
    return run([str(exe)]).stdout


def _as_real(v, precision):
    """Inputs as the C program holds them (float rounds them)."""
    return np.asarray(v, dtype=np.float32 if precision == "float" else float).astype(float)


def _close(got, want, precision, what):
    scale = max(1.0, float(np.abs(want).max()))
    tol = 1e-12 if precision == "double" else 1e-4
    np.testing.assert_allclose(got, want, rtol=0, atol=tol * scale, err_msg=what)


def test_gain_macros_are_the_python_layout_and_defaults_the_papers_gains(mm_robot, trees):
    n = mm_robot.n
    for precision, tree in trees.items():
        m = _macros(tree.files[f"{mm_robot.name}.h"])
        R = mm_robot.name.upper()
        for ctrl, cls in codegen.capi.GAIN_CLASSES.items():
            C = f"{R}_{ctrl.upper()}"
            parts = cls.unpack(np.arange(cls.size(n)), n)
            offsets = {f: int(np.atleast_1d(v)[0]) for f, v in zip(parts._fields, parts)}
            paper = getattr(PAPER, ctrl).to_vector(n)
            if ctrl == "ntsmc":
                # The exponent is given once, as p/q; q/p is the C function's business.
                assert int(m[f"{C}_NGAIN"]) == 3 * n + 1 and int(m[f"{C}_CASADI_NGAIN"]) == 3 * n + 2
                assert int(m[f"{C}_CASADI_GAIN_INV_RATIO"]) == offsets.pop("inv_ratio") == 3 * n + 1
                assert f"{C}_GAIN_INV_RATIO" not in m
                paper = paper[:-1]
            else:
                assert int(m[f"{C}_NGAIN"]) == cls.size(n) and f"{C}_CASADI_NGAIN" not in m
            for field, off in offsets.items():
                assert int(m[f"{C}_GAIN_{field.upper()}"]) == off, (ctrl, field)
            defaults = _numbers(m[f"{C}_DEFAULT_GAINS"])
            np.testing.assert_array_equal(defaults, paper, err_msg=ctrl)
            if precision == "float":
                assert all(x.strip().endswith("f") for x in
                           re.sub(r"/\*.*?\*/", "", m[f"{C}_DEFAULT_GAINS"]).strip("{} ").split(","))
    # The C prototype takes the C layout; its documentation names the sizes.
    h = trees["double"].files[f"{mm_robot.name}.h"]
    assert "in  gains  22x1 (NTSMC_NGAIN) beta (NQ), zeta (NQ), phi (NQ), p/q (1)" in h
    assert "in  q      7x1 (NQ)" in h and "in  p      85x1 (NP)" in h and "out M      7x7 (NQ x NQ)" in h
    assert "p/q, q/p" not in h


def _controller_main(robot, precision, states, ratio) -> str:
    """A program that calls every controller with its default gains (and NTSMC once more at another p/q)."""
    name, R = robot.name, robot.name.upper()
    lines = [f'#include <stdio.h>\n#include "{name}.h"\n',
             f"static const {name}_real p[{R}_NP] = {R}_DEFAULT_PARAMS;"]
    for ctrl in ("ntsmc", "ctc", "pid", "smc"):
        lines.append(f"static const {name}_real g_{ctrl}[{R}_{ctrl.upper()}_NGAIN] = {R}_{ctrl.upper()}_DEFAULT_GAINS;")
    lines.append("static void show(const char *what, const %s_real *v, int k) {\n  int i;\n  printf(\"%%s\", what);\n"
                 "  for (i = 0; i < k; ++i) printf(\" %%.17g\", (double)v[i]);\n  printf(\"\\n\");\n}" % name)
    lines.append("int main(void) {\n  int status = 0;")
    lines.append(f"  {name}_real g2[{R}_NTSMC_NGAIN];\n  int i;")
    lines.append(f"  for (i = 0; i < {R}_NTSMC_NGAIN; ++i) g2[i] = g_ntsmc[i];")
    lines.append(f"  g2[{R}_NTSMC_GAIN_RATIO] = {ratio!r}{'f' if precision == 'float' else ''};")
    for k, s in enumerate(states):
        lines.append("  {")
        for key, v in s.items():
            lines.append(f"    static const {name}_real {key}[{len(v)}] = {{ {_c(v, precision)} }};")
        lines.append(f"    {name}_real tau[{R}_NQ], sl[{R}_NQ];")
        lines.append("    status |= %s_ntsmc(q, qd, q_d, qd_d, qdd_d, p, g_ntsmc, tau, sl);" % name)
        lines.append(f'    show("{k} ntsmc tau", tau, {R}_NQ); show("{k} ntsmc s", sl, {R}_NQ);')
        lines.append("    status |= %s_ntsmc(q, qd, q_d, qd_d, qdd_d, p, g2, tau, sl);" % name)
        lines.append(f'    show("{k} ntsmc2 tau", tau, {R}_NQ); show("{k} ntsmc2 s", sl, {R}_NQ);')
        lines.append("    status |= %s_ctc(q, qd, q_d, qd_d, qdd_d, p, g_ctc, tau);" % name)
        lines.append(f'    show("{k} ctc tau", tau, {R}_NQ);')
        lines.append("    status |= %s_pid(q, qd, q_d, qd_d, z, p, g_pid, tau);" % name)
        lines.append(f'    show("{k} pid tau", tau, {R}_NQ);')
        lines.append("    status |= %s_smc(q, qd, q_d, qd_d, qdd_d, p, g_smc, tau, sl);" % name)
        lines.append(f'    show("{k} smc tau", tau, {R}_NQ); show("{k} smc s", sl, {R}_NQ);')
        lines.append("  }")
    lines.append('  printf("status %d\\n", status);\n  return status;\n}\n')
    return "\n".join(lines)


@pytest.mark.parametrize("precision", PRECISIONS)
def test_controllers_with_the_default_gain_macros_match_python(mm_robot, registry, trees, precision, tmp_path,
                                                               rng):
    """C with <R>_<CTRL>_DEFAULT_GAINS, warning-free, against the registry's functions with PAPER's gains
    (NTSMC's vector built by NTSMCGains, so q/p comes from Python, not from the C wrapper)."""
    n = mm_robot.n
    states = [{k: rng.uniform(-1, 1, n) for k in ("q", "qd", "q_d", "qd_d", "qdd_d", "z")} for _ in range(5)]
    out = _build_and_run(trees[precision], tmp_path, _controller_main(mm_robot, precision, states, 7 / 5))
    assert "status 0" in out
    got = {" ".join(ln.split()[:3]): np.array([float(x) for x in ln.split()[3:]]) for ln in out.splitlines()
           if not ln.startswith("status")}
    p = _as_real(mm_robot.params, precision)
    gains = {"ntsmc": PAPER.ntsmc.to_vector(n), "ntsmc2": NTSMCGains(p=7, q=5).to_vector(n),
             "ctc": PAPER.ctc.to_vector(n), "pid": PAPER.pid.to_vector(n), "smc": PAPER.smc.to_vector(n)}
    for k, s in enumerate(states):
        s = {key: _as_real(v, precision) for key, v in s.items()}
        for label, ctrl in (("ntsmc", "ntsmc"), ("ntsmc2", "ntsmc"), ("ctc", "ctc"), ("pid", "pid"), ("smc", "smc")):
            f = registry[ctrl].function
            ins = {key: v for key, v in s.items() if key in f.name_in()}
            res = f(**ins, p=p, gains=_as_real(gains[label], precision))
            for out_name, v in res.items():
                _close(got[f"{k} {label} {out_name}"], np.array(v).ravel(), precision, f"{label}.{out_name} state {k}")


@pytest.mark.parametrize("precision", PRECISIONS)
def test_fd_with_friction_is_the_plants_forward_dynamics(mm_robot, registry, trees, precision, tmp_path, rng):
    """qdd = M^-1 (tau - C qd - g - tau_f) (the plant of mmgen.sim.plant), at seeded random states and
    parameter vectors, against numpy's solve with the VM's M, Cqd, g and friction; friction makes a difference."""
    n, name, lay = mm_robot.n, mm_robot.name, mm_robot.layout
    fric = [i for i, nm in enumerate(lay.names) if nm.startswith("joint.")]
    trials = []
    for _ in range(20):
        p = random_params(mm_robot, rng)
        p[fric] *= rng.uniform(0.6, 1.4, len(fric))
        trials.append({"q": rng.uniform(-np.pi, np.pi, n), "qd": rng.uniform(-2, 2, n),
                       "tau": rng.uniform(-20, 20, n), "p": p})
    body = []
    for k, t in enumerate(trials):
        body.append("  {")
        for key, v in t.items():
            body.append(f"    static const {name}_real {key}[{len(v)}] = {{ {_c(v, precision)} }};")
        body.append(f"    {name}_real qdd[{n}], qdd0[{n}];\n    int i;")
        body.append(f"    status |= {name}_fd_with_friction(q, qd, tau, p, qdd);")
        body.append(f"    status |= {name}_fd(q, qd, tau, p, qdd0);")
        body.append(f'    printf("{k}");\n    for (i = 0; i < {n}; ++i) printf(" %.17g", (double)qdd[i]);')
        body.append(f'    for (i = 0; i < {n}; ++i) printf(" %.17g", (double)qdd0[i]);\n    printf("\\n");')
        body.append("  }")
    main = (f'#include <stdio.h>\n#include "{name}.h"\nint main(void) {{\n  int status = 0;\n'
            + "\n".join(body) + '\n  printf("status %d\\n", status);\n  return status;\n}\n')
    out = _build_and_run(trees[precision], tmp_path, main)
    assert "status 0" in out
    rows = [np.array([float(x) for x in ln.split()[1:]]) for ln in out.splitlines() if not ln.startswith("status")]
    F = {k: registry[k].function for k in ("M", "Cqd", "g", "friction")}

    def vec(x):
        return np.array(x).ravel()

    effect = []
    for k, (t, row) in enumerate(zip(trials, rows)):
        t = {key: _as_real(v, precision) for key, v in t.items()}
        M = np.array(F["M"](t["q"], t["p"]))
        rhs = (t["tau"] - vec(F["Cqd"](t["q"], t["qd"], t["p"])) - vec(F["g"](t["q"], t["p"]))
               - vec(F["friction"](t["qd"], t["p"])))
        want = np.linalg.solve(M, rhs)
        scale = max(1.0, float(np.abs(want).max()))
        tol = 1e-9 if precision == "double" else 2e-3
        np.testing.assert_allclose(row[:n], want, rtol=0, atol=tol * scale, err_msg=f"trial {k}")
        effect.append(np.abs(row[:n] - row[n:]).max() / scale)
    assert min(effect) > 1e-3, "fd_with_friction equals fd: friction changed nothing"


def _sizes_main(robot, tree) -> str:
    """Prints every function's byte macros and CasADi's own work and work_bytes answers."""
    name, R = robot.name, robot.name.upper()
    lines = [f'#include <stdio.h>\n#include "{name}.h"']
    for f in tree.context["functions"]:
        lines.append(f"int {f['cname']}_work(int *sz_arg, int *sz_res, int *sz_iw, int *sz_w);")
        lines.append(f"int {f['cname']}_work_bytes(int *sz_arg, int *sz_res, int *sz_iw, int *sz_w);")
    lines.append("int main(void) {\n  int a, r, i, w;")
    for f in tree.context["functions"]:
        F = f"{R}_{f['name'].upper()}"
        lines.append(f"  {f['cname']}_work(&a, &r, &i, &w);")
        lines.append(f'  printf("{f["name"]} counts %d %d %d %d %d %d %d %d\\n", a, r, i, w, {F}_SZ_ARG, {F}_SZ_RES, '
                     f"{F}_SZ_IW, {F}_SZ_W);")
        lines.append(f"  {f['cname']}_work_bytes(&a, &r, &i, &w);")
        lines.append(f'  printf("{f["name"]} bytes %d %d %d\\n", a + r + i + w, (int){F}_WORK_BYTES, '
                     f"(int){F}_STACK_BYTES);")
    lines.append(f'  printf("fd_with_friction bytes 0 0 %d\\n", (int){R}_FD_WITH_FRICTION_STACK_BYTES);')
    lines.append("  return 0;\n}\n")
    return "\n".join(lines)


def test_work_sizes_are_what_the_generated_code_asks_for(mm_robot, trees, tmp_path):
    """_SZ_* equal the generated code's own _work() answers (no w: SX code keeps its intermediates local),
    _WORK_BYTES its _work_bytes() sum."""
    for precision, tree in trees.items():
        out = _build_and_run(tree, tmp_path / precision, _sizes_main(mm_robot, tree))
        rows = [ln.split() for ln in out.splitlines()]
        counts = {r[0]: [int(x) for x in r[2:]] for r in rows if r[1] == "counts"}
        assert set(counts) == {f["name"] for f in tree.context["functions"]}
        for fn, c in counts.items():
            assert c[:4] == c[4:], fn
            assert c[3] == 0, f"{fn}: the generated code asks for w"
        for r in rows:
            if r[1] == "bytes" and r[0] != "fd_with_friction":
                assert int(r[2]) == int(r[3]), r


def _stack_usage(folder: Path, flags: list[str]) -> dict[str, int]:
    """Function name -> bytes, from gcc -fstack-usage of every library file (no dynamic frames)."""
    def compile_one(c: Path):
        obj = folder / f"{c.stem}.o"
        run(["gcc", "-std=c99", *flags, "-fstack-usage", "-c", str(c), "-o", str(obj)])
        return (folder / f"{c.stem}.su").read_text()

    sources = [c for c in sorted(folder.glob("*.c")) if c.name != "test_main.c"]
    with concurrent.futures.ThreadPoolExecutor(max_workers=2) as ex:
        texts = list(ex.map(compile_one, sources))
    out = {}
    for text, c in zip(texts, sources):
        for line in text.splitlines():
            where, nbytes, kind = line.split("\t")
            assert kind.strip() == "static", line  # no variable-length arrays, no alloca
            out[(c.stem, where.rsplit(":", 1)[-1])] = int(nbytes)
    return out


@pytest.mark.parametrize("precision", PRECISIONS)
def test_stack_bound_holds_at_every_optimisation_level(mm_robot, trees, precision, tmp_path):
    """Each C function's frame plus its callees' (gcc -fstack-usage) stays within <R>_<NAME>_STACK_BYTES."""
    tree, name = trees[precision], mm_robot.name
    out = _build_and_run(tree, tmp_path, _sizes_main(mm_robot, tree))
    bound = {r[0]: int(r[4]) for r in (ln.split() for ln in out.splitlines()) if r[1] == "bytes"}
    levels = ["-O0", "-O1", "-O2", "-Os"] if precision == "double" else ["-O0", "-O2"]
    for level in levels:
        su = _stack_usage(tmp_path, [level])
        chain = {}
        for f in tree.context["functions"]:
            stem = f"{name}_{f['name']}"
            own = {fn: b for (file, fn), b in su.items() if file == stem}
            # entry point, then CasADi's body (inlined at -O1 and above), then at most one helper
            body = own.get(f"{f['cname']}_f0", own.get("casadi_f0", 0))
            helpers = [b for fn, b in own.items() if fn not in (f["cname"], f"{f['cname']}_f0", "casadi_f0")]
            chain[f["name"]] = su[(f"{name}_api", f["wrapper"])] + own[f["cname"]] + body + max(helpers, default=0)
            assert chain[f["name"]] <= bound[f["name"]], (level, f["name"], chain[f["name"]], bound[f["name"]])
        fwf = su[(f"{name}_api", f"{name}_fd_with_friction")] + max(chain["fd"], chain["friction"])
        assert fwf <= bound["fd_with_friction"], (level, fwf, bound["fd_with_friction"])
