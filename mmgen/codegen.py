"""C code generation: registry of CasADi functions -> a deterministic C tree.

:func:`emit` returns the files as strings (no disk access); :func:`write`
and :func:`check` are the thin edge that touches the disk. The tree for a
robot ``R``:

``R.h``
    The C API: every function's inputs, outputs, shapes and units, the
    parameter layout, work-array sizes as compile-time constants, and
    convenience wrappers (``R_mass_matrix(q, p, M)``) that hide CasADi's
    arg/res/iw/w convention.
``R_api.c``
    The wrappers: work arrays on the caller's stack, no malloc, no stdio,
    no global mutable state, so every function is reentrant.
``R_<fn>.c``
    One CasADi-generated file per registered function, so that an edit in
    ``baked`` mode recompiles only the functions whose code changed.
``manifest.json``
    Sorted-key hash of the robot description and options, tool versions
    and the SHA-256 of every file (no timestamps: regeneration is
    byte-identical).

``precision="float"`` generates code that really computes in single
precision: ``casadi_real`` is ``float``, floating literals carry an ``f``
suffix and libm calls are their ``*f`` versions (``sinf``, ``cosf``, ...).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import casadi as ca
import sympy

from . import __version__
from .fsutil import atomic_write
from .functions import Registry
from .templates import render

__all__ = ["Tree", "emit", "write", "check", "spec_dict", "structure_hash", "CheckResult", "function_source"]

Precision = Literal["double", "float"]

#: CasADi codegen options shared by every file (casadi_int is C's int: the
#: wrappers and embedded users need a fixed, known type).
_CG_OPTS = {"with_header": False, "casadi_int": "int", "indent": 2}

_MATH = ("sin", "cos", "tan", "asin", "acos", "atan", "atan2", "sinh", "cosh", "tanh",
         "exp", "log", "sqrt", "fabs", "fmax", "fmin", "pow", "floor", "ceil", "fmod",
         "copysign", "erf", "log1p", "expm1", "hypot", "round", "trunc")
_MATH_RE = re.compile(r"(?<![\w.])(" + "|".join(_MATH) + r")\(")
# Floating literals as CasADi prints them: 1.2344999999999999e+00, 2., 0.5, 1e-09
_FLOAT_RE = re.compile(r"(?<![\w.])(\d+\.\d*(?:[eE][+-]?\d+)?|\d+[eE][+-]?\d+)(?![\w.])")


def to_single_precision(code: str) -> str:
    """Rewrite CasADi-generated C so that it computes in float throughout.

    Literals get an ``f`` suffix (a double literal would promote the whole
    expression to double) and libm calls become their float versions.
    Lines that are preprocessor directives or comments are left alone.
    """
    out = []
    for line in code.splitlines(keepends=True):
        s = line.lstrip()
        if s.startswith("#") or s.startswith("/*") or s.startswith("*"):
            out.append(line)
            continue
        line = _FLOAT_RE.sub(lambda m: m.group(1) + "f", line)
        line = _MATH_RE.sub(lambda m: m.group(1) + "f(", line)
        out.append(line)
    return "".join(out)


def spec_dict(spec) -> dict:
    """The robot description as plain JSON-able data (source path excluded)."""
    d = dataclasses.asdict(spec)
    d.pop("source", None)
    return json.loads(json.dumps(d))  # tuples -> lists, as read back from manifest.json


def _hash(obj) -> str:
    return hashlib.sha256(json.dumps(obj, sort_keys=True, separators=(",", ":")).encode()).hexdigest()


def structure_hash(spec, params: str) -> str:
    """Hash of what the generated code depends on.

    In ``inputs`` mode the code depends on the geometry, joint types and
    which links have mass, not on parameter values: editing a mass,
    inertia, friction coefficient or the payload keeps the hash, so the
    compiled artifact is reused. In ``baked`` mode every number counts.
    """
    d = spec_dict(spec)
    if params == "inputs":
        for j in d["joints"]:
            j["friction"] = None
            j["limits"] = None
            lk = j["link"]
            lk["massless"] = lk["mass"] == 0.0
            lk["mass"] = lk["com"] = lk["inertia"] = None
        d["payload"] = d["gravity"] = None
    return _hash(d)


def tool_versions() -> dict:
    return {"mmgen": __version__, "casadi": ca.__version__, "sympy": sympy.__version__}


@dataclass(frozen=True)
class Tree:
    """Generated files, by relative path, as text."""

    robot: str
    files: dict
    manifest: dict

    def all_files(self) -> dict:
        """Every file including ``manifest.json``."""
        out = dict(self.files)
        out["manifest.json"] = json.dumps(self.manifest, indent=2, sort_keys=True) + "\n"
        return out


def function_source(prefix: str, name: str, f: ca.Function, precision: Precision) -> tuple[str, ca.Function]:
    """C source of one function, exported as ``<prefix>_<name>``.

    SX functions are rebuilt under the prefixed name. Anything else (a
    ``mapaccum`` rollout, say) must already carry that name: calling it on
    symbols would inline every iteration.
    """
    cname = f"{prefix}_{name}"
    if f.name() == cname:
        g = f
    elif f.is_a("SXFunction"):
        sx_in = f.sx_in()
        g = ca.Function(cname, sx_in, f.call(sx_in), f.name_in(), f.name_out())
    else:
        raise ValueError(f"{f.name()!r} must be named {cname!r} before code generation")
    opts = dict(_CG_OPTS, casadi_real="float" if precision == "float" else "double")
    cg = ca.CodeGenerator(f"{cname}.c", opts)
    cg.add(g)
    code = cg.dump()
    # CasADi leaves the work arrays and memory index unused in plain SX
    # functions; mark them so that -Wextra -Werror builds stay clean.
    code = _silence_unused(code)
    if precision == "float":
        code = to_single_precision(code)
    return code, g


_SIG_RE = re.compile(r"^(static int casadi_f\d+\(const casadi_real\*\* arg, casadi_real\*\* res, "
                     r"casadi_int\* iw, casadi_real\* w, int mem\) \{)$", re.M)


_RELEASE_RE = re.compile(r"^(CASADI_SYMBOL_EXPORT void \w+_release\(int mem\) \{)$", re.M)


def _silence_unused(code: str) -> str:
    code = _SIG_RE.sub(lambda m: m.group(1) + "\n  (void)arg; (void)res; (void)iw; (void)w; (void)mem;", code)
    return _RELEASE_RE.sub(lambda m: m.group(1) + "\n  (void)mem;", code)


def _c_ident(s: str) -> str:
    return re.sub(r"\W", "_", s).upper()


def emit(robot, registry: Registry, params: str = "inputs", precision: Precision = "double") -> Tree:
    """Generate the C tree of every function in ``registry``.

    Parameters
    ----------
    robot : mmgen.Robot
    registry : Registry
        The functions to emit (dynamics, and whatever later stages added).
    params : {"inputs", "baked"}
    precision : {"double", "float"}

    Returns
    -------
    Tree
    """
    if precision not in ("double", "float"):
        raise ValueError(f"precision must be 'double' or 'float', got {precision!r}")
    prefix = robot.name
    files: dict[str, str] = {}
    funcs = []
    for name, entry in registry.items():
        code, g = function_source(prefix, name, entry.function, precision)
        fname = f"{prefix}_{name}.c"
        files[fname] = code
        funcs.append({
            "name": name, "cname": f"{prefix}_{name}", "wrapper": f"{prefix}_{entry.wrapper}",
            "doc": entry.doc, "inputs": entry.inputs, "outputs": entry.outputs,
            "sz_arg": g.sz_arg(), "sz_res": g.sz_res(), "sz_iw": g.sz_iw(), "sz_w": g.sz_w(),
            "file": fname,
        })
    lay = robot.layout
    pnames = list(lay.names) if params == "inputs" else []
    ctx = {
        "robot": prefix, "ROBOT": _c_ident(prefix), "n": robot.n, "params_mode": params,
        "precision": precision, "real": "float" if precision == "float" else "double",
        "functions": funcs, "joints": list(zip(robot.joint_names, robot.joint_units)),
        "param_rows": [{"index": i, "name": nm, "macro": _c_ident(nm), "unit": lay.unit(nm),
                        "default": repr(float(v))} for i, (nm, v) in enumerate(zip(lay.names, lay.values))
                       if params == "inputs"],
        "np": len(pnames), "versions": tool_versions(),
        "spec_hash": _hash(spec_dict(robot.spec)),
    }
    files[f"{prefix}.h"] = render("c/robot.in.h", ctx)
    files[f"{prefix}_api.c"] = render("c/robot_api.in.c", ctx)
    manifest = {
        "robot": prefix,
        "spec_hash": ctx["spec_hash"],
        "structure_hash": structure_hash(robot.spec, params),
        "spec": spec_dict(robot.spec),
        "options": {"params": params, "precision": precision},
        "versions": tool_versions(),
        "files": {k: hashlib.sha256(v.encode()).hexdigest() for k, v in sorted(files.items())},
    }
    return Tree(robot=prefix, files=files, manifest=manifest)


def write(tree: Tree, out: str | Path) -> dict:
    """Write a tree, touching only files whose content changed.

    Returns
    -------
    dict of str -> str
        Relative path -> ``"new"``, ``"changed"`` or ``"unchanged"``.
        Files of an earlier generation that the tree no longer has are removed
        (``"removed"``).
    """
    out = Path(out)
    status = {}
    files = tree.all_files()
    old_manifest = read_manifest(out)
    for rel, text in sorted(files.items()):
        path = out / rel
        if path.exists() and path.read_text(encoding="utf-8") == text:
            status[rel] = "unchanged"
            continue
        status[rel] = "changed" if path.exists() else "new"
        atomic_write(path, text)
    if old_manifest:
        for rel in old_manifest.get("files", {}):
            if rel not in files and (out / rel).exists():
                (out / rel).unlink()
                status[rel] = "removed"
    return status


def read_manifest(out: Path) -> dict | None:
    try:
        return json.loads((out / "manifest.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None


@dataclass
class CheckResult:
    """Outcome of comparing a tree with a folder."""

    stale: bool
    problems: list

    def report(self) -> str:
        return "\n".join(self.problems) if self.problems else "up to date"


def _diff_fields(a, b, path="") -> list[str]:
    """Paths where two JSON-like structures differ (for saying why a tree is stale)."""
    if isinstance(a, dict) and isinstance(b, dict):
        out = []
        for k in sorted(set(a) | set(b)):
            out += _diff_fields(a.get(k), b.get(k), f"{path}.{k}" if path else str(k))
        return out
    if isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        out = []
        for i, (x, y) in enumerate(zip(a, b)):
            out += _diff_fields(x, y, f"{path}[{i}]")
        return out
    return [] if a == b else [f"{path}: {a!r} -> {b!r}"]


def explain(old_manifest: dict | None, new_manifest: dict) -> list[str]:
    """Why a regenerated tree differs from the one described by ``old_manifest``."""
    if not old_manifest:
        return ["no manifest.json: the folder was never generated"]
    why = []
    for key in ("options", "versions"):
        if old_manifest.get(key) != new_manifest.get(key):
            why += [f"{key}: {d}" for d in _diff_fields(old_manifest.get(key), new_manifest.get(key))]
    d = _diff_fields(old_manifest.get("spec"), new_manifest.get("spec"))
    if d:
        why += [f"robot description changed: {x}" for x in d[:12]]
        if len(d) > 12:
            why.append(f"... and {len(d) - 12} more fields")
    return why


def check(tree: Tree, out: str | Path) -> CheckResult:
    """Compare a freshly generated tree with the files in ``out`` (no writes)."""
    out = Path(out)
    files = tree.all_files()
    old = read_manifest(out)
    problems = []
    for rel, text in sorted(files.items()):
        path = out / rel
        if not path.exists():
            problems.append(f"{path}: missing")
        elif path.read_text(encoding="utf-8") != text:
            problems.append(f"{path}: content differs from a fresh generation")
    if old:
        for rel in old.get("files", {}):
            if rel not in files:
                problems.append(f"{out / rel}: no longer generated")
    if problems:
        why = explain(old, tree.manifest)
        if not why:
            why = ["the generator's output changed for the same inputs (or files were edited by hand)"]
        problems += [f"  why: {w}" for w in why]
    return CheckResult(stale=bool(problems), problems=problems)
