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
* with ``vector_math=True`` (what the rollouts use when asked:
  :func:`resolve_vector_math`), the transcendental functions (:data:`VECTOR_MATH`:
  ``sin``, ``cos``, ``tanh``, ``exp``, ``pow``, ...) are glibc's vector
  functions (libmvec), four lanes per call on a CPU with AVX2 and two
  otherwise, and the scalar code they are compared with calls the same
  functions for one value (:func:`with_vector_math`), so that both compute
  with one implementation; otherwise every ``math.h`` call is made per lane
  through libm's scalar function, ``sin`` and ``cos`` of one value side by
  side in one lane loop, which the compiler turns into one ``sincos`` per
  lane, as it does for the scalar code. The CasADi helpers with a branch
  are made per lane through the same scalar function;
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
the closed-loop steps of NTSMC and CTC in the AVX2 and baseline builds,
with libm and with glibc's vector math in both its widths, at four ticks
of a real run, on fmin/fmax and sin/cos special values, on every vector
function within 4 ulp of the exact result, and on whole batched rollouts
of NTSMC, PID and SMC). glibc's four-lane and two-lane functions differ
in the last bit for some arguments (sin: about 9 % of them), as libm's
FMA and non-FMA builds do: a rollout's numbers are those of its CPU's
class (AVX2 or not), scalar and lanes alike. Where the compiler lacks vector
extensions for W the code still compiles, lowered to narrower registers
or scalars: slower, never wrong, and never an instruction the CPU lacks
unless the build asks for one (``-mavx2``).

A statement outside the grammar raises :class:`LanesError` naming it:
nothing is silently left scalar.
"""

from __future__ import annotations

import functools
import logging
import platform
import re

from ..errors import MmgenError
from .build import CFLAGS

__all__ = ["lanes_source", "LanesError", "MATH_CALLS", "LANE_FLAGS", "LANES", "LANE_CLONES", "VECTOR_MATH",
           "VECTOR_MATH_LIBS", "VECTOR_MATH_ENV", "vector_math", "with_vector_math", "rollout_math",
           "resolve_vector_math", "math_libs"]

log = logging.getLogger(__name__)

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

#: The ``math.h`` functions that glibc's vector math library (libmvec, glibc 2.35 or later on x86-64) has in
#: its four-lane AVX2 and two-lane SSE forms (``_ZGVdN4v_tanh``, ``_ZGVbN2v_tanh``, ``_ZGVbN2vv_pow``, ...):
#: with vector math, the lanes call them four (or, without AVX2, two) lanes at a time and the scalar rollout
#: code calls the same form for one value (:func:`with_vector_math`), so that each lane stays bitwise its
#: scalar run. The others (``sqrt``, ``fabs``, ``floor``, ``ceil``,
#: ``fmod``, ``copysign``) are exact IEEE operations or cheap, and stay libm's.
VECTOR_MATH = ("sin", "cos", "tan", "asin", "acos", "atan", "sinh", "cosh", "tanh", "asinh", "acosh", "atanh",
               "exp", "log", "erf", "expm1", "log1p")
#: Of two arguments.
VECTOR_MATH2 = ("pow", "atan2", "hypot")
#: What code calling them links with.
VECTOR_MATH_LIBS = ("-lmvec",)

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
    (re.compile(rf"casadi_(fmin|fmax|fabs|sign|expm1|log1p|hypot)\(({_LOCAL})(?:,({_LOCAL}))?\)"),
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


#: The C of :func:`with_vector_math` and of the lanes' vector math: glibc's vector functions declared by
#: their vector-ABI names (two doubles in an SSE register, four in an AVX2 one), and whether the CPU has
#: AVX2 (read once, when the library loads): with it every call goes to the four-lane functions, else to
#: the two-lane ones, in the scalar code and the lanes alike, since the two may differ in the last bit.
_VECTOR_DECLS = """#if !defined(__x86_64__) || !defined(__GLIBC__)
#error "mmgen: this code calls glibc's vector math (libmvec), which needs glibc on x86-64"
#elif !__GLIBC_PREREQ(2, 35)
#error "mmgen: this code calls glibc's vector math (libmvec), which needs glibc 2.35 or later"
#endif
#define MM_AVX2 __attribute__((target("avx2")))
typedef double mm_v2 __attribute__((vector_size(16)));
typedef double mm_v4 __attribute__((vector_size(32)));
static int mm_has_avx2;
/* MMGEN_NO_AVX2 takes the two-lane functions on every CPU (the same numbers with and without AVX2). */
__attribute__((constructor)) static void mm_read_cpu(void) {
#ifdef MMGEN_NO_AVX2
  mm_has_avx2 = 0;
#else
  __builtin_cpu_init();
  mm_has_avx2 = __builtin_cpu_supports("avx2") != 0;
#endif
}
""" + "".join(f"mm_v2 _ZGVbN2v_{f}(mm_v2);\nMM_AVX2 mm_v4 _ZGVdN4v_{f}(mm_v4);\n" for f in VECTOR_MATH) + "".join(
    f"mm_v2 _ZGVbN2vv_{f}(mm_v2, mm_v2);\nMM_AVX2 mm_v4 _ZGVdN4vv_{f}(mm_v4, mm_v4);\n" for f in VECTOR_MATH2)


@functools.cache
def vector_math() -> bool:
    """Whether this machine has glibc's vector math (glibc 2.35 or later on x86-64), which rollouts may use.

    The rollouts use it only when asked (:func:`resolve_vector_math`); otherwise, and always where it is
    missing, the lanes call libm lane by lane (each lane bitwise its scalar run either way).

    Returns
    -------
    bool
    """
    libc, version = platform.libc_ver()
    try:
        recent = tuple(int(v) for v in version.split(".")[:2]) >= (2, 35)
    except ValueError:
        recent = False
    ok = platform.machine().lower() in ("x86_64", "amd64") and libc == "glibc" and recent
    if not ok:
        log.info("glibc's vector math (libmvec: glibc 2.35 or later on x86-64) is not available here (%s %s on %s)",
                 libc or "unknown C library", version, platform.machine())
    return ok


def with_vector_math(source: str) -> str:
    """Scalar CasADi C whose :data:`VECTOR_MATH` calls go to lane 0 of glibc's vector functions.

    The four-lane AVX2 form where the CPU has AVX2 (read once, when the library loads; the C macro
    ``MMGEN_NO_AVX2``, e.g. ``CC="cc -DMMGEN_NO_AVX2"``, takes the two-lane form on every CPU), the
    two-lane SSE form otherwise: the choice :func:`lanes_source` makes too.

    The scalar rollout code and the lanes (:func:`lanes_source` with ``vector_math=True``) then compute
    every transcendental function by one implementation, so each lane is bitwise its scalar run; glibc's
    vector functions are within 4 ulp of libm's (glibc's manual), so results move at round-off against
    a build that calls libm. Link with :data:`VECTOR_MATH_LIBS`.

    Parameters
    ----------
    source : str
        CasADi's generated C (:func:`mmgen.codegen.function_source`), in double precision.

    Returns
    -------
    str

    Raises
    ------
    LanesError
        The source has no CasADi function body.
    """
    body = source.find("static int casadi_f0(")
    if body < 0:
        raise LanesError("the source has no CasADi function body (static int casadi_f0)")
    # After CasADi's includes, before its helpers (its casadi_expm1 calls expm1, ...) and its body: only the
    # includes before the body count, so that code appended after it cannot move the macros past it.
    includes = list(re.finditer(r"^#include .*\n", source[:body], re.M))
    at = includes[-1].end() if includes else 0
    wrap = "".join(
        f"MM_AVX2 __attribute__((noinline)) static double mmd1_{f}(double x) {{ mm_v4 a = {{x, x, x, x}}; "
        f"a = _ZGVdN4v_{f}(a); return a[0]; }}\n"
        f"static inline double mm1_{f}(double x) {{ mm_v2 a = {{x, x}}; if (mm_has_avx2) return mmd1_{f}(x); "
        f"a = _ZGVbN2v_{f}(a); return a[0]; }}\n#define {f} mm1_{f}\n" for f in VECTOR_MATH)
    wrap += "".join(
        f"MM_AVX2 __attribute__((noinline)) static double mmd1_{f}(double x, double y) {{ "
        f"mm_v4 a = {{x, x, x, x}}, b = {{y, y, y, y}}; a = _ZGVdN4vv_{f}(a, b); return a[0]; }}\n"
        f"static inline double mm1_{f}(double x, double y) {{ mm_v2 a = {{x, x}}, b = {{y, y}}; "
        f"if (mm_has_avx2) return mmd1_{f}(x, y); a = _ZGVbN2vv_{f}(a, b); return a[0]; }}\n#define {f} mm1_{f}\n"
        for f in VECTOR_MATH2)
    return (source[:at] + "/* glibc's vector math, one value at a time (mmgen.codegen.lanes.with_vector_math) */\n"
            + _VECTOR_DECLS + wrap + source[at:])


#: The environment variable that turns glibc's vector math on for every rollout whose ``vector_math`` is not
#: given (``1``; ``0`` or unset: libm). Sweeps and tunings pass the client's choice to their workers, forked
#: or on a Dask cluster.
VECTOR_MATH_ENV = "MMGEN_VECTOR_MATH"


def resolve_vector_math(wanted: bool | None) -> bool:
    """A rollout's choice of math: ``None`` reads :data:`VECTOR_MATH_ENV` (default: libm).

    libm stays the default because glibc's vector functions cost more than libm's for one value (single
    closed-loop rollouts 1.1 to 1.6 times as long, the plant step 1.8 times, measured on an Intel Xeon:
    BENCHMARKS.md, "SIMD lanes for batched rollouts"), while they make the batches 2.7 to 3.9 times faster
    than the libm single rollout: campaigns of many runs gain, single runs lose. The choice covers the compiled C loops
    (single and batched rollouts, the adjoint's backward pass, the plant's torque-array runs); the paths
    CasADi compiles itself (``Simulator.rollout_function``, the forward sensitivities, the plant's
    callback and ``track`` runs) call libm.

    Parameters
    ----------
    wanted : bool or None

    Returns
    -------
    bool

    Raises
    ------
    ValueError
        Vector math asked for (``wanted`` True, or the variable ``1``) where this machine has none, or the
        variable holds something else than ``0`` or ``1``.
    """
    import os
    source = "vector_math=True"
    if wanted is None:
        env = os.environ.get(VECTOR_MATH_ENV, "0").strip()
        if env not in ("0", "1", ""):
            raise ValueError(f"{VECTOR_MATH_ENV} must be 0 or 1, got {env!r}")
        wanted, source = env == "1", f"{VECTOR_MATH_ENV}=1"
    if wanted and not vector_math():
        raise ValueError(f"{source} needs glibc's vector math (libmvec: glibc 2.35 or later on x86-64), which "
                         "this machine lacks")
    return bool(wanted)


def rollout_math(source: str, enabled: bool) -> tuple[str, tuple[str, ...]]:
    """Scalar rollout C and the libraries it links with: :func:`with_vector_math` if ``enabled``.

    Every compiled rollout (closed loop, plant alone, the adjoint's backward pass) passes its scalar code
    through this, and its lanes use ``lanes_source(..., vector_math=enabled)`` with the libraries of
    :func:`math_libs`, so that they all compute with one implementation of each function.

    Parameters
    ----------
    source : str
        CasADi's generated C, in double precision.
    enabled : bool
        Glibc's vector math (:func:`resolve_vector_math`), else libm as CasADi's code calls it.

    Returns
    -------
    code : str
    libs : tuple of str
        For :func:`mmgen.codegen.build.compiled_library`.
    """
    return (with_vector_math(source) if enabled else source), math_libs(enabled)


def math_libs(enabled: bool) -> tuple[str, ...]:
    """The libraries rollout code links with besides libm: :data:`VECTOR_MATH_LIBS` if ``enabled``.

    Parameters
    ----------
    enabled : bool
        Whether the code calls glibc's vector math.

    Returns
    -------
    tuple of str
    """
    return VECTOR_MATH_LIBS if enabled else ()


def _vector_helpers(W: int) -> str:
    """The lanes' vector-math helpers: ``mmb_F`` and, for AVX2 code only, ``mmd_F``, for every function.

    ``mmb_F`` makes two lanes per call of glibc's two-lane function, ``mmd_F`` four per call of the
    four-lane one; a last group the lanes do not fill repeats the last lane.
    """
    out = [_VECTOR_DECLS]
    for p, k, attr in (("b", 2, ""), ("d", 4, "MM_AVX2 ")):
        pick = f"l + i < {W} ? l + i : {W - 1}"
        out.append(f"""#define MM_V{p}UNARY(F) {attr}MM_INLINE mm_vd mm{p}_##F(mm_vd x) {{ \\
  mm_vd r; mm_v{k} a; int l, i; for (l = 0; l < {W}; l += {k}) {{ \\
  for (i = 0; i < {k}; ++i) a[i] = x[{pick}]; a = _ZGV{p}N{k}v_##F(a); \\
  for (i = 0; i < {k} && l + i < {W}; ++i) r[l + i] = a[i]; }} return r; }}
#define MM_V{p}BINARY(F) {attr}MM_INLINE mm_vd mm{p}_##F(mm_vd x, mm_vd y) {{ \\
  mm_vd r; mm_v{k} a, b; int l, i; for (l = 0; l < {W}; l += {k}) {{ \\
  for (i = 0; i < {k}; ++i) {{ a[i] = x[{pick}]; b[i] = y[{pick}]; }} a = _ZGV{p}N{k}vv_##F(a, b); \\
  for (i = 0; i < {k} && l + i < {W}; ++i) r[l + i] = a[i]; }} return r; }}
{" ".join(f"MM_V{p}UNARY({f})" for f in VECTOR_MATH)}
{" ".join(f"MM_V{p}BINARY({f})" for f in VECTOR_MATH2)}
""" + (f"{attr}MM_INLINE void mm{p}_sincos(mm_vd x, mm_vd* s, mm_vd* c) {{ *s = mm{p}_sin(x); *c = mm{p}_cos(x); }}\n"
       if "sin" in VECTOR_MATH else ""))
    return "".join(out)


def _prelude(W: int, vector: bool = False) -> str:
    one = _splat("1.0", W)
    unary = " ".join(f"MM_UNARY({f})" for f in MATH_CALLS if not (vector and f in VECTOR_MATH))
    binary = " ".join(f"MM_BINARY({f})" for f in MATH_CALLS2
                      if f not in ("fmin", "fmax") and not (vector and f in VECTOR_MATH2))
    vdefs = _vector_helpers(W) if vector else ""
    sincos = "" if vector and "sin" in VECTOR_MATH else (f"""/* sin and cos of one value in one lane loop: GCC makes it
   one sincos per lane, as in the scalar code. */
MM_INLINE void mm_sincos(mm_vd x, mm_vd* s, mm_vd* c) {{ int l;
  for (l = 0; l < {W}; ++l) {{ (*s)[l] = sin(x[l]); (*c)[l] = cos(x[l]); }} }}""")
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
{vdefs}{unary}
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
{sincos}
MM_INLINE mm_vd mm_sign(mm_vd x) {{ mm_vd r; int l;
  for (l = 0; l < {W}; ++l) r[l] = x[l] < 0 ? -1 : x[l] > 0 ? 1 : x[l]; return r; }}
"""


def lanes_source(source: str, name: str, lanes: int, clones: tuple[str, ...] = (), vector_math: bool = False) -> str:
    """C of ``int name(const double** arg, double** res)``: CasADi's function evaluated for ``lanes`` inputs.

    Parameters
    ----------
    source : str
        CasADi's generated C of one SX function in double precision (:func:`mmgen.codegen.function_source`).
    name : str
        The C symbol of the lane function (a C identifier).
    lanes : int
        W, the lanes: 1, 2, 4, 8 or 16.
    clones : tuple of str
        x86-64 targets to compile the function for besides the baseline (e.g. ``("avx2",)``), chosen
        when the library loads by what the CPU has (GCC's ``target_clones``, glibc's ifunc): a CPU
        without them runs the baseline build, never an instruction it lacks. Ignored where the compiler
        or C library cannot dispatch (not x86-64, not glibc, Clang before 14). None of these targets
        brings fused multiply-adds unless named (``fma``): the lanes stay bitwise.
    vector_math : bool
        Compute the :data:`VECTOR_MATH` functions by glibc's vector functions, four lanes per call where
        the CPU has AVX2 and two otherwise (the body built for both, whatever ``clones`` says); each lane
        is then bitwise the scalar code passed through :func:`with_vector_math` (not libm's). Link with
        :data:`VECTOR_MATH_LIBS`. Otherwise lane by lane through libm.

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
    if not isinstance(lanes, int) or lanes not in (1, 2, 4, 8, 16):
        # GCC's vector types have a power of two of components.
        raise LanesError(f"lanes must be 1, 2, 4, 8 or 16, got {lanes!r}")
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
    head = f"/* {name}: {W} lanes of a CasADi function (mmgen/codegen/lanes.py). */\n" + _prelude(W, vector_math)
    text = "\n".join(out)
    if not vector_math:
        return head + _clones(clones) + f"MM_CLONES int {name}(const double** arg, double** res) {{\n{text}\n}}\n"
    # The body twice, for baseline x86-64 and for AVX2, each calling its width of glibc's functions, and the
    # choice by the CPU flag the scalar code reads.
    calls = "|".join((*VECTOR_MATH, *VECTOR_MATH2, *(("sincos",) if "sin" in VECTOR_MATH else ())))
    text = re.sub(rf"\bmm_({calls})\(", r"MMV(\1)(", text)
    return (head + f"#define MMV(f) mmb_##f\nstatic int {name}_b(const double** arg, double** res) {{\n{text}\n}}\n"
            f"#undef MMV\n#define MMV(f) mmd_##f\nMM_AVX2 static int {name}_d(const double** arg, double** res) "
            f"{{\n{text}\n}}\n#undef MMV\nint {name}(const double** arg, double** res) {{\n"
            f"  return mm_has_avx2 ? {name}_d(arg, res) : {name}_b(arg, res);\n}}\n")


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
