"""W-lane C from CasADi's scalar C: one function evaluated for W inputs at once, in SIMD registers.

CasADi's C for an SX function is straight-line code over scalar locals
(``a000``, ``a001``, ...) in a small statement grammar: input loads
(``a=arg[i]? arg[i][j] : 0;``), output stores, ``+ - * /``, negation,
comparisons, ``!``, ``(c?x:0)``, ``casadi_sq``/``fmin``/``fmax``/``sign``/
``fabs`` and ``math.h`` calls. :func:`lanes_source` rewrites it over a
GCC/Clang vector type of W doubles:

* inputs and outputs are lane-minor: entry ``j`` of lane ``l`` of input
  ``i`` is ``arg[i][j * W + l]`` (structure of arrays, one load or store
  of W values per entry);
* every arithmetic operation is one vector operation; a comparison is a
  mask turned into 1.0 or 0.0 per lane, a selection ``(c?x:0)`` a mask
  applied to ``x``'s bits (``+0.0`` where the condition is false, as the
  scalar code gives);
* every ``math.h`` call (``sin``, ``cos``, ``exp``, ...) and the CasADi
  helpers with a branch are made per lane through the same scalar
  function, so that each lane computes exactly what the scalar code does;
  ``sin`` and ``cos`` of one value are computed side by side in one lane
  loop, which the compiler turns into one ``sincos`` per lane, as it does
  for the scalar code;
* ``fmin`` and ``fmax`` (the saturation clamps: about 130 per closed-loop
  step) are vector selections with glibc's x86-64 rules (a tie gives the
  second argument, a quiet NaN the other argument, two NaNs the first;
  a signalling NaN, which only an input can carry, is not treated as
  glibc does), where glibc on x86-64 is the C library; elsewhere per lane
  through libm.

Compiled without contraction of ``a*b+c`` into fused multiply-adds
(``-ffp-contract=off``, which the scalar build's flags give on x86-64
without ``-mfma``), lane ``l`` of the result is bitwise the scalar
function of lane ``l``'s inputs (``tests/test_lanes.py`` checks it on
the closed-loop steps of NTSMC in the AVX2 build and CTC in the baseline
build at four ticks of a real run, on fmin/fmax and sin/cos special
values, and on whole batched rollouts of NTSMC, PID and SMC). Where the compiler lacks vector
extensions for W the code still compiles, lowered to narrower registers
or scalars: slower, never wrong, and never an instruction the CPU lacks
unless the build asks for one (``-mavx2``).

A statement outside the grammar raises :class:`LanesError` naming it:
nothing is silently left scalar.
"""

from __future__ import annotations

import re

from ..errors import MmgenError
from .build import CFLAGS

__all__ = ["lanes_source", "LanesError", "MATH_CALLS", "LANE_FLAGS", "LANES", "LANE_CLONES"]

#: Rollouts a batched call advances together (closed loop: :meth:`mmgen.sim.Simulator.run_batch`; plant
#: alone: :meth:`mmgen.sim.PlantRollout.run_batch`): four doubles fill an AVX2 register. The lane step is
#: built for AVX2 and for baseline x86-64, chosen when it loads.
LANES = 4
LANE_CLONES = ("avx2",)

#: The flags lane code compiles with: GNU C (vector extensions) and no contraction of ``a*b+c`` into a fused
#: multiply-add, which keeps every lane bitwise the scalar build (:data:`mmgen.codegen.build.CFLAGS`).
LANE_FLAGS = tuple("-std=gnu99" if f == "-std=c99" else f for f in CFLAGS) + ("-ffp-contract=off",)

#: ``math.h`` functions of one argument the rewrite makes per lane (CasADi's names for its unary operations).
MATH_CALLS = ("sin", "cos", "tan", "asin", "acos", "atan", "sinh", "cosh", "tanh", "asinh", "acosh", "atanh", "exp",
              "log", "sqrt", "floor", "ceil", "erf", "expm1", "log1p", "fabs")
#: Of two arguments.
MATH_CALLS2 = ("pow", "atan2", "fmod", "fmin", "fmax", "copysign", "hypot")

_LOCAL = r"a\d+"
_NUMBER = r"-?(?:\d+\.?\d*|\.\d+)(?:e[-+]?\d+)?"
_DECL = re.compile(r"casadi_real (a\d+(?:, a\d+)*);")
_LOAD = re.compile(rf"({_LOCAL})=arg\[(\d+)\]\? arg\[\2\]\[(\d+)\] : 0;")
_STORE = re.compile(rf"if \(res\[(\d+)\]!=0\) res\[\1\]\[(\d+)\]=({_LOCAL});")
_ASSIGN = re.compile(rf"({_LOCAL})=(.*);")
_TRIG = re.compile(rf"(sin|cos)\(({_LOCAL})\)")
_RULES = [
    (re.compile(rf"{_NUMBER}"), lambda m, W: _splat(m[0], W)),
    (re.compile(rf"\(({_LOCAL})\?({_LOCAL}):0\)"), lambda m, W: f"mm_sel0({m[1]}, {m[2]})"),
    (re.compile(rf"\(({_LOCAL})(<|<=|==|!=)({_LOCAL})\)"), lambda m, W: f"mm_bool({m[1]}{m[2]}{m[3]})"),
    (re.compile(rf"\(!({_LOCAL})\)"), lambda m, W: f"mm_bool({m[1]}==0)"),
    (re.compile(rf"casadi_sq\(({_LOCAL})\)"), lambda m, W: f"({m[1]}*{m[1]})"),
    (re.compile(rf"casadi_(fmin|fmax|fabs|sign)\(({_LOCAL})(?:,({_LOCAL}))?\)"),
     lambda m, W: f"mm_{m[1]}({m[2]}{', ' + m[3] if m[3] else ''})"),
    (re.compile(rf"({'|'.join(MATH_CALLS)})\(({_LOCAL})\)"), lambda m, W: f"mm_{m[1]}({m[2]})"),
    (re.compile(rf"({'|'.join(MATH_CALLS2)})\(({_LOCAL}),({_LOCAL})\)"), lambda m, W: f"mm_{m[1]}({m[2]}, {m[3]})"),
    # Vector with vector or scalar constant: GCC and Clang broadcast the constant.
    (re.compile(rf"\((?:{_LOCAL}|{_NUMBER})[-+*/](?:{_LOCAL}|{_NUMBER})\)|\(-{_LOCAL}\)"), lambda m, W: m[0]),
]


class LanesError(MmgenError, ValueError):
    """A statement of the scalar C that the lane rewrite does not know (it names the statement)."""


def _splat(number: str, W: int) -> str:
    # A compound literal, not 0 + x: adding would turn -0.0 into +0.0.
    return "((mm_vd){" + ", ".join([number] * W) + "})"


def _body(source: str) -> list[str]:
    """The statements of CasADi's internal function ``casadi_f0`` (the one the entry point calls)."""
    start = source.find("static int casadi_f0(")
    if start < 0:
        raise LanesError("the source has no CasADi function body (static int casadi_f0)")
    open_ = source.index("{", start) + 1
    close = source.index("\n}\n", open_)
    return [ln.strip() for ln in source[open_:close].splitlines() if ln.strip()]


def _prelude(W: int) -> str:
    one = _splat("1.0", W)
    unary = " ".join(f"MM_UNARY({f})" for f in MATH_CALLS)
    binary = " ".join(f"MM_BINARY({f})" for f in MATH_CALLS2 if f not in ("fmin", "fmax"))
    return f"""#include <math.h>
/* Always inlined: a helper called out of line from an AVX2 clone would pass its vectors differently. */
#define MM_INLINE static inline __attribute__((always_inline))
typedef double mm_vd __attribute__((vector_size({8 * W})));
typedef long long mm_vi __attribute__((vector_size({8 * W})));
/* (c ? x : 0) per lane: x's bits where c != 0, +0.0 elsewhere. */
MM_INLINE mm_vd mm_sel0(mm_vd c, mm_vd x) {{ return (mm_vd)((mm_vi)(c != 0) & (mm_vi)x); }}
/* A comparison's mask (-1 or 0 per lane) as 1.0 or 0.0, the scalar code's value of a comparison. */
MM_INLINE mm_vd mm_bool(mm_vi m) {{ return (mm_vd)(m & (mm_vi){one}); }}
#define MM_UNARY(F) MM_INLINE mm_vd mm_##F(mm_vd x) {{ mm_vd r; int l; \\
  for (l = 0; l < {W}; ++l) r[l] = F(x[l]); return r; }}
#define MM_BINARY(F) MM_INLINE mm_vd mm_##F(mm_vd x, mm_vd y) {{ mm_vd r; int l; \\
  for (l = 0; l < {W}; ++l) r[l] = F(x[l], y[l]); return r; }}
{unary}
{binary}
#if defined(__x86_64__) && defined(__GLIBC__)
/* glibc's x86-64 fmin and fmax, lane by lane in one selection: y where not (x < y) (fmax: x > y) and y is a
   number, else x. */
MM_INLINE mm_vd mm_pick(mm_vi m, mm_vd y, mm_vd x) {{ return (mm_vd)((m & (mm_vi)y) | (~m & (mm_vi)x)); }}
MM_INLINE mm_vd mm_fmin(mm_vd x, mm_vd y) {{ return mm_pick(~(x < y) & (y == y), y, x); }}
MM_INLINE mm_vd mm_fmax(mm_vd x, mm_vd y) {{ return mm_pick(~(x > y) & (y == y), y, x); }}
#else
MM_BINARY(fmin) MM_BINARY(fmax)
#endif
/* sin and cos of one value in one lane loop: GCC makes it one sincos per lane, as in the scalar code. */
MM_INLINE void mm_sincos(mm_vd x, mm_vd* s, mm_vd* c) {{ int l;
  for (l = 0; l < {W}; ++l) {{ (*s)[l] = sin(x[l]); (*c)[l] = cos(x[l]); }} }}
MM_INLINE mm_vd mm_sign(mm_vd x) {{ mm_vd r; int l;
  for (l = 0; l < {W}; ++l) r[l] = x[l] < 0 ? -1 : x[l] > 0 ? 1 : x[l]; return r; }}
"""


def lanes_source(source: str, name: str, lanes: int, clones: tuple[str, ...] = ()) -> str:
    """C of ``int name(const double** arg, double** res)``: CasADi's function evaluated for ``lanes`` inputs.

    Parameters
    ----------
    source : str
        CasADi's generated C of one SX function in double precision (:func:`mmgen.codegen.function_source`).
    name : str
        The C symbol of the lane function (a C identifier).
    lanes : int
        W, the lanes: 1 to 16.
    clones : tuple of str
        x86-64 targets to compile the function for besides the baseline (e.g. ``("avx2",)``), chosen
        when the library loads by what the CPU has (GCC's ``target_clones``, glibc's ifunc): a CPU
        without them runs the baseline build, never an instruction it lacks. Ignored where the compiler
        or C library cannot dispatch (not x86-64, not glibc, Clang before 14). None of these targets
        brings fused multiply-adds unless named (``fma``): the lanes stay bitwise.

    Returns
    -------
    str
        A self-contained C file (GNU C: vector extensions). ``arg[i]`` holds input ``i`` lane-minor
        (``nnz_i * W`` doubles, entry ``j`` of lane ``l`` at ``j * W + l``) and ``res[i]`` receives output
        ``i`` alike (a null ``res[i]`` is skipped, as CasADi's convention); every ``arg[i]`` must be given.
        Returns 0.

    Raises
    ------
    LanesError
        A statement outside the grammar the rewrite knows, or a bad ``name`` or ``lanes``.
    """
    if not isinstance(lanes, int) or not 1 <= lanes <= 16:
        raise LanesError(f"lanes must be an integer in [1, 16], got {lanes!r}")
    if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", name or ""):
        raise LanesError(f"the lane function's name must be a C identifier, got {name!r}")
    for t in clones:
        if not re.fullmatch(r"[a-z0-9.]+", t) or t in ("fma", "default"):
            raise LanesError(f"a clone target must be an x86-64 ISA name other than fma and default, got {t!r}")
    W, out = lanes, []
    body = [ln for ln in _body(source) if not ln.startswith("(void)")]
    shared = _sincos_pairs(body)
    for i, ln in enumerate(body):
        if i in shared:
            out.append(shared[i])
        elif (m := _DECL.fullmatch(ln)):
            out.append(f"  mm_vd {m[1]};")
        elif (m := _LOAD.fullmatch(ln)):
            out.append(f"  __builtin_memcpy(&{m[1]}, arg[{m[2]}] + {m[3]} * {W}, sizeof(mm_vd));")
        elif (m := _STORE.fullmatch(ln)):
            out.append(f"  if (res[{m[1]}]) __builtin_memcpy(res[{m[1]}] + {m[2]} * {W}, &{m[3]}, sizeof(mm_vd));")
        elif ln == "return 0;":
            out.append("  return 0;")
        elif (m := _ASSIGN.fullmatch(ln)):
            target, expr = m[1], m[2]
            for pattern, make in _RULES:
                if (e := pattern.fullmatch(expr)):
                    out.append(f"  {target}={make(e, W)};")
                    break
            else:
                raise LanesError(f"no lane form for the statement `{ln}`")
        else:
            raise LanesError(f"no lane form for the statement `{ln}`")
    return (f"/* {name}: {W} lanes of a CasADi function (mmgen/codegen/lanes.py). */\n" + _prelude(W)
            + _clones(clones) + f"MM_CLONES int {name}(const double** arg, double** res) {{\n" + "\n".join(out)
            + "\n}\n")


def _sincos_pairs(body: list[str]) -> dict[int, str]:
    """Lane statements for the ``sin`` and ``cos`` of one value, by statement index.

    CasADi reuses its locals, so "one value" is a local between two assignments to it: each local carries
    a version, bumped by every assignment, and a sine and a cosine share their computation when their
    argument has the same version. The first of them computes both (:c:func:`mm_sincos`) into fresh
    locals; each keeps its own target.
    """
    version: dict[str, int] = {}
    seen: dict[tuple, dict[str, list[int]]] = {}
    for i, ln in enumerate(body):
        if not (m := _ASSIGN.fullmatch(ln)):
            continue
        if (e := _TRIG.fullmatch(m[2])):
            seen.setdefault((e[2], version.get(e[2], 0)), {"sin": [], "cos": []})[e[1]].append(i)
        version[m[1]] = version.get(m[1], 0) + 1
    out: dict[int, str] = {}
    for k, ((arg, _), uses) in enumerate((key, u) for key, u in seen.items() if u["sin"] and u["cos"]):
        for f, tmp in (("sin", f"mmS{k}"), ("cos", f"mmC{k}")):
            for i in uses[f]:
                out[i] = f"  {_ASSIGN.fullmatch(body[i])[1]}={tmp};"
        first = min(uses["sin"] + uses["cos"])
        out[first] = f"  mm_vd mmS{k}, mmC{k};\n  mm_sincos({arg}, &mmS{k}, &mmC{k});\n" + out[first]
    return out


def _clones(targets: tuple[str, ...]) -> str:
    if not targets:
        return "#define MM_CLONES\n"
    names = ", ".join(f'"{t}"' for t in (*targets, "default"))
    # ifunc dispatch needs glibc (math.h, included above, defines __GLIBC__) and x86-64.
    return f"""#if defined(__x86_64__) && defined(__GLIBC__) && (!defined(__clang__) || __clang_major__ >= 14)
#define MM_CLONES __attribute__((target_clones({names})))
#else
#define MM_CLONES
#endif
"""
