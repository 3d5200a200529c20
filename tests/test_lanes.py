"""W-lane C (mmgen.codegen.lanes): each lane is bitwise CasADi's own scalar C of the closed-loop step.

The reference is the scalar C that CasADi generates for the same step (the
code the compiled rollouts call), compiled beside the lane rewrite into one
library; the lanes are the states of W different ticks of a real 20 s
closed-loop run of the paper scenario (saturation, end stops and NTSMC's
sig(edot)^(1/3) all exercised), so the comparison covers the branches the
tuner and the sweeps take.
"""

from __future__ import annotations

import ctypes

import numpy as np
import pytest

from mmgen.codegen import function_source
from mmgen.codegen.build import build_shared_library, find_compiler
from mmgen.codegen.lanes import (
    LANE_FLAGS,
    VECTOR_MATH,
    VECTOR_MATH2,
    VECTOR_MATH_LIBS,
    LanesError,
    lanes_source,
    vector_math,
    with_vector_math,
)

W = 4

needs_vector_math = pytest.mark.skipif(not vector_math(), reason="no glibc vector math here (glibc 2.35+, x86-64)")


def _inputs(mm_robot, controller: str):
    """The step's inputs at W ticks of a real closed-loop run, one row per lane."""
    from mmgen.model import PlantLimits
    from mmgen.study.conditions import prepare
    from mmgen.study.scenario import PAPER
    from mmgen.study.tune import start_gains
    P = prepare(PAPER, mm_robot, "c")
    g = start_gains(PAPER, mm_robot, P)[controller].to_vector(mm_robot.n)
    kw = dict(x0=P.x0, ref=P.R, noise=P.noise, payload=P.payload, p_true=P.p_true, p_nom=mm_robot.params, gains=g,
              env=P.env, limits=P.limits)
    roll = P.sim.run(controller, keep_states=True, **kw)
    n, N = mm_robot.n, P.sim.steps
    lim = (P.limits or PlantLimits.none(n)).to_vector()
    consts = np.concatenate([P.p_true, mm_robot.params, g, P.env.to_vector(), lim]).astype(float)
    ticks = [0, 1, 400, N - 1]  # the first tick (the offset's saturated start), just after it, mid-run, the last
    x0 = np.concatenate([P.x0, np.zeros(3 * n - len(P.x0))])
    ref, noise = np.asarray(P.R, float).reshape(N, -1), np.asarray(P.noise, float).reshape(N, -1)
    payload = np.asarray(P.payload, float).reshape(N, -1)
    lanes = [[x0 if k == 0 else roll.states[k - 1], consts, ref[k], noise[k], payload[k], np.array([k * P.sim.dt])]
             for k in ticks]
    return P.sim.loop_step(controller), lanes


@pytest.fixture(scope="module")
def compiler():
    try:
        return find_compiler()
    except Exception as exc:  # no C compiler: nothing to compile the lanes with
        pytest.skip(f"no C compiler ({exc})")


def _scalar_and_lanes(f, lanes, tmp_path, clones=("avx2",), vector=False, no_avx2=False, W=W):
    """Outputs of CasADi's scalar C of ``f`` called lane by lane, and of its lane rewrite: ``(want, got)``.

    ``want[l][i]`` and ``got[l][i]`` are output ``i`` of lane ``l`` (the inputs ``lanes[l]``); ``clones``
    as :func:`lanes_source` (the AVX2 build where the CPU has it; none: the baseline build). ``vector``:
    both through glibc's vector math (the scalar code by :func:`with_vector_math`), as the rollouts where
    it exists; ``no_avx2``: its two-lane functions even where the CPU has AVX2 (``-DMMGEN_NO_AVX2``).
    """
    scalar, g = function_source("step_scalar", f, "double")
    lib = tmp_path / "lanes.so"
    flags = LANE_FLAGS + (("-DMMGEN_NO_AVX2",) if no_avx2 else ())
    build_shared_library({"scalar.c": with_vector_math(scalar) if vector else scalar,
                          "lanes.c": lanes_source(scalar, "step_lanes", W, clones, vector_math=vector)}, lib,
                         flags=flags, large_flags=flags, libs=VECTOR_MATH_LIBS if vector else ())
    so = ctypes.CDLL(str(lib))
    D = ctypes.POINTER(ctypes.c_double)
    n_in, n_out = g.n_in(), g.n_out()
    outs = [g.nnz_out(i) for i in range(n_out)]
    # The scalar entry point, lane by lane.
    work = np.zeros(max(g.sz_w(), 1))
    iw = np.zeros(max(g.sz_iw(), 1), dtype=np.int64)
    want = []
    for lane in lanes:
        ins = [np.ascontiguousarray(a, float) for a in lane]
        res = [np.zeros(k) for k in outs]
        arg = (D * max(g.sz_arg(), n_in))(*[a.ctypes.data_as(D) for a in ins])
        rs = (D * max(g.sz_res(), n_out))(*[r.ctypes.data_as(D) for r in res])
        assert so.step_scalar(arg, rs, iw.ctypes.data_as(ctypes.POINTER(ctypes.c_longlong)),
                              work.ctypes.data_as(D), 0) == 0
        want.append(res)
    # All lanes at once, lane-minor.
    ins = [np.ascontiguousarray(np.stack([np.asarray(lane[i], float) for lane in lanes], axis=1).ravel())
           for i in range(n_in)]
    res = [np.zeros(k * W) for k in outs]
    arg = (D * n_in)(*[a.ctypes.data_as(D) for a in ins])
    rs = (D * n_out)(*[r.ctypes.data_as(D) for r in res])
    assert so.step_lanes(arg, rs) == 0
    got = [[res[i].reshape(outs[i], W).T[lane] for i in range(n_out)] for lane in range(W)]
    return want, got


@pytest.mark.parametrize("controller, clones, vector, no_avx2", [
    ("ntsmc", ("avx2",), False, False), ("ctc", (), False, False),
    pytest.param("ctc", ("avx2",), True, False, marks=needs_vector_math),
    pytest.param("ntsmc", ("avx2",), True, True, marks=needs_vector_math)],
    ids=["ntsmc-avx2", "ctc-baseline", "ctc-vector-math", "ntsmc-vector-math-without-avx2"])
def test_each_lane_is_bitwise_the_scalar_step(mm_robot, controller, clones, vector, no_avx2, compiler, tmp_path):
    """Every build a CPU may get: libm lane by lane in the AVX2 clone (where the CPU has it) and in the
    baseline x86-64 build, and glibc's vector math in its four-lane (AVX2) and two-lane forms."""
    f, lanes = _inputs(mm_robot, controller)
    want, got = _scalar_and_lanes(f, lanes, tmp_path, clones, vector, no_avx2)
    for lane in range(W):
        for i, (a, b) in enumerate(zip(got[lane], want[lane])):
            # Bitwise: the same bits, NaN or not.
            assert a.tobytes() == b.tobytes(), (controller, i, lane, a - b)
    # The lanes differ from each other (four ticks of a run, not one input four times).
    assert len({want[lane][1].tobytes() for lane in range(W)}) == W


def test_clamps_and_shared_trigonometry_keep_the_scalar_bits_on_special_values(compiler, tmp_path):
    """fmin/fmax on signed zeros, ties, infinities and NaNs, and sin/cos pairs across a reused local.

    The vector fmin/fmax must pick what the C library's does (a tie's second argument, the number beside
    a NaN); the sin/cos sharing must pair only a sine and a cosine of the same value of a local.
    """
    import casadi as ca
    x, y = ca.SX.sym("x", 6), ca.SX.sym("y", 6)
    x1 = x + 1
    u = ca.sin(x) * 2
    v = ca.cos(x1)  # cos of another value: must not pair with sin(x)
    w = ca.sin(x1) + ca.cos(x)  # pairs with v, and cos(x) with sin(x) above
    f = ca.Function("f", [x, y], [ca.fmin(x, y), ca.fmax(x, y), ca.fmin(y, x), ca.fmax(y, x), u, v, w])
    nan, inf = np.nan, np.inf
    xs = [[-0.0, 0.0, 1.0, nan, 2.0, -inf], [0.0, -0.0, nan, nan, inf, 3.0], [1.5, -2.5, 0.3, -0.0, 7.0, 1e300],
          [nan, 1.0, -1.0, 0.0, -0.0, 2.0]]
    ys = [[0.0, -0.0, nan, 1.0, 2.0, inf], [-0.0, 0.0, 2.0, nan, -inf, 3.0], [1.5, -3.0, 0.4, 0.0, -7.0, -1e300],
          [2.0, nan, -1.0, -0.0, 0.0, nan]]
    want, got = _scalar_and_lanes(f, [[np.array(a), np.array(b)] for a, b in zip(xs, ys)], tmp_path)
    for lane in range(W):
        for i, (a, b) in enumerate(zip(got[lane], want[lane])):
            assert a.tobytes() == b.tobytes(), (i, lane, a, b)
    # The sharing happened: one sincos per pair in the lane C, sin(x)/cos(x) and sin(x+1)/cos(x+1).
    src = lanes_source(function_source("f", f, "double")[0], "f_lanes", W)
    assert src.count("mm_sincos(a") == 2 * 6 and "mm_sin(" not in src.split("MM_CLONES int")[1]


def _ulps(got: float, exact) -> float:
    """|got - exact| in units in the last place of ``exact`` (an mpmath number)."""
    import mpmath
    e = float(exact)
    return float(abs(mpmath.mpf(got) - exact)) / (np.spacing(abs(e)) if e else np.spacing(0.0))


@needs_vector_math
@pytest.mark.parametrize("no_avx2, W", [(False, 2), (True, 2), (False, 8)],
                         ids=["four-lane-W2", "two-lane-W2", "four-lane-W8"])
def test_vector_math_is_within_four_ulps_and_the_lanes_keep_its_bits(compiler, tmp_path, no_avx2, W):
    """Every function the rollouts route to glibc's vector math, in W lanes (W = 2: one call of the two-lane
    functions, one of the four-lane ones with its last two lanes repeating the second; W = 8: two calls).

    The lanes must be bitwise the scalar code through :func:`with_vector_math`, special values
    included, and within the 4 ulp that glibc's manual states for libmvec of the exact result
    (mpmath at 60 digits); NaN in gives NaN, and a lane's value does not depend on its neighbours.
    """
    import casadi as ca
    import mpmath
    mpmath.mp.dps = 60
    names = (*VECTOR_MATH, *VECTOR_MATH2)
    x, y = ca.SX.sym("x", len(names)), ca.SX.sym("y", len(names))
    op = {f: getattr(ca, "power" if f == "pow" else f) for f in names}
    outs = [op[f](x[i], y[i]) if f in VECTOR_MATH2 else op[f](x[i]) for i, f in enumerate(names)]
    fn = ca.Function("f", [x, y], [ca.vertcat(*outs)])
    # Each function inside its domain: acosh from 1, log and pow of a positive base, asin/acos/atanh within 1.
    rng = np.random.default_rng(11)
    dom = {"acosh": (1.0, 40.0), "log": (1e-3, 1e3), "log1p": (-0.9, 50.0), "asin": (-1, 1), "acos": (-1, 1),
           "atanh": (-0.999, 0.999), "pow": (0.05, 20.0), "exp": (-700.0, 700.0), "expm1": (-40.0, 40.0),
           "sinh": (-300.0, 300.0), "cosh": (-300.0, 300.0), "tan": (-1.5, 1.5), "sin": (-50.0, 50.0),
           "cos": (-50.0, 50.0)}
    lanes = [[np.array([rng.uniform(*dom.get(f, (-8.0, 8.0))) for f in names]), rng.uniform(-3, 3, len(names))]
             for _ in range(W)]
    lanes[1][0][:4] = [3e5, 1e22, 1e-310, -0.0]  # large sin and cos arguments (libmvec's slow path), a subnormal
    exact = {"sin": mpmath.sin, "cos": mpmath.cos, "tan": mpmath.tan, "asin": mpmath.asin, "acos": mpmath.acos,
             "atan": mpmath.atan, "sinh": mpmath.sinh, "cosh": mpmath.cosh, "tanh": mpmath.tanh,
             "asinh": mpmath.asinh, "acosh": mpmath.acosh, "atanh": mpmath.atanh, "exp": mpmath.exp,
             "log": mpmath.log, "erf": mpmath.erf, "expm1": mpmath.expm1, "log1p": mpmath.log1p,
             "pow": mpmath.power, "atan2": mpmath.atan2, "hypot": mpmath.hypot}
    want, got = _scalar_and_lanes(fn, lanes, tmp_path, vector=True, no_avx2=no_avx2, W=W)
    # Neither the scalar code nor the lanes call libm's functions: every call goes to glibc's vector ones.
    import subprocess
    syms = set(subprocess.run(["nm", "-D", "--undefined-only", str(tmp_path / "lanes.so")], capture_output=True,
                              text=True, check=True).stdout.split())
    syms = {x.split("@")[0] for x in syms}
    for f in names:
        v = "vv" if f in VECTOR_MATH2 else "v"
        assert {f"_ZGVbN2{v}_{f}", f"_ZGVdN4{v}_{f}"} <= syms and f not in syms, f
    worst = {}
    for lane in range(W):
        assert got[lane][0].tobytes() == want[lane][0].tobytes(), lane
        for i, f in enumerate(names):
            a = (mpmath.mpf(lanes[lane][0][i]),) + ((mpmath.mpf(lanes[lane][1][i]),) if f in VECTOR_MATH2 else ())
            worst[f] = max(worst.get(f, 0.0), _ulps(got[lane][0][i], exact[f](*a)))
    assert max(worst.values()) <= 4.0, worst
    # NaN in, NaN out, in one lane only; the other lanes keep their values (no lane reads its neighbour).
    lanes[1][0] = np.full(len(names), np.nan)
    w2, g2 = _scalar_and_lanes(fn, lanes, tmp_path / "nan", vector=True, no_avx2=no_avx2, W=W)
    assert np.isnan(g2[1][0]).all() and g2[0][0].tobytes() == got[0][0].tobytes()
    assert all(g2[lane][0].tobytes() == w2[lane][0].tobytes() for lane in range(W))


def test_vector_math_is_asked_for_and_refused_by_name_where_missing(monkeypatch):
    """libm by default; glibc's vector math when asked, by argument or MMGEN_VECTOR_MATH=1, and a clear
    error (naming what asked) where the C library has none, never a silent fallback."""
    import platform

    from mmgen.codegen import lanes as mod
    monkeypatch.delenv(mod.VECTOR_MATH_ENV, raising=False)
    assert mod.resolve_vector_math(None) is False and mod.resolve_vector_math(False) is False
    code, libs = mod.rollout_math("static int casadi_f0(const double** arg) { return 0; }", False)
    assert libs == () and "_ZGV" not in code
    if mod.vector_math():  # the variable turns it on for every rollout not told otherwise
        monkeypatch.setenv(mod.VECTOR_MATH_ENV, "1")
        assert mod.resolve_vector_math(None) is True and mod.resolve_vector_math(False) is False
    monkeypatch.setenv(mod.VECTOR_MATH_ENV, "yes")
    with pytest.raises(ValueError, match="MMGEN_VECTOR_MATH must be 0 or 1, got 'yes'"):
        mod.resolve_vector_math(None)
    monkeypatch.setattr(platform, "libc_ver", lambda: ("", ""))
    mod.vector_math.cache_clear()
    try:
        assert not mod.vector_math()
        with pytest.raises(ValueError, match="vector_math=True needs glibc's vector math"):
            mod.resolve_vector_math(True)
        monkeypatch.setenv(mod.VECTOR_MATH_ENV, "1")
        with pytest.raises(ValueError, match="MMGEN_VECTOR_MATH=1 needs glibc's vector math"):
            mod.resolve_vector_math(None)
    finally:
        mod.vector_math.cache_clear()


def test_a_statement_outside_the_grammar_is_named():
    src = "static int casadi_f0(const casadi_real** arg, casadi_real** res) {\n  a0=foo(a1);\n  return 0;\n}\n"
    with pytest.raises(LanesError, match=r"no lane form for the statement `a0=foo\(a1\);`"):
        lanes_source(src, "f", 4)
    for bad in (0, 3, 32):
        with pytest.raises(LanesError, match="lanes must be 1, 2, 4, 8 or 16"):
            lanes_source(src, "f", bad)
    with pytest.raises(LanesError, match="C identifier"):
        lanes_source(src, "f; system()", 4)


# -- Lane rollouts: Simulator.run_batch ------------------------------------------------------------------------

FIELDS = ("q", "qd", "tau", "s", "e", "ee", "tau_applied")


@pytest.mark.parametrize("controller", ["ntsmc", "pid", "smc"])
def test_batched_lane_rollouts_are_bitwise_the_scalar_runs(mm_robot, controller, compiler):
    """Six runs (a group of four lanes and one of two), one of them unstable: each lane is its scalar run.

    The runs differ in gains, true parameters, initial state and noise, so that no two lanes carry the
    same numbers; in one run the measurement turns NaN at tick 5000 (a sensor failure): it must diverge
    at the tick its scalar run does, with the same message, while the other runs of its group go on to
    the end.
    """
    from mmgen.errors import SimulationDiverged
    from mmgen.sim.rollout import LANES
    from mmgen.study.conditions import prepare
    from mmgen.study.scenario import PAPER
    from mmgen.study.tune import start_gains
    P = prepare(PAPER, mm_robot, "c")
    g = start_gains(PAPER, mm_robot, P)[controller].to_vector(mm_robot.n)
    rng = np.random.default_rng(7)
    runs = []
    for b in range(6):
        gains = g * np.exp(rng.uniform(-0.2, 0.2, g.size))
        x0 = np.asarray(P.x0, float) + rng.normal(0, 0.01, len(P.x0))
        noise = np.array(P.noise, float) * rng.uniform(0.5, 1.5)
        if b == 1:
            noise[5000:, 0] = np.nan
        runs.append(dict(x0=x0, ref=P.R, noise=noise, payload=P.payload,
                         p_true=P.p_true * rng.uniform(0.9, 1.1, P.p_true.size), p_nom=mm_robot.params,
                         gains=gains, env=P.env, limits=P.limits, label=f"run {b}"))
    assert len(runs) % LANES and len(runs) > LANES  # a full group and a partial one
    got = P.sim.run_batch(controller, runs)
    assert len(got) == len(runs)
    for b, r in enumerate(runs):
        try:
            want = P.sim.run(controller, **r)
        except SimulationDiverged as exc:
            assert isinstance(got[b], SimulationDiverged), (b, got[b])
            assert str(got[b]) == str(exc) and "at step 5001 " in str(exc), (str(got[b]), str(exc))
            continue
        assert not isinstance(got[b], Exception), (b, got[b])
        for f in FIELDS:
            assert getattr(got[b], f).tobytes() == getattr(want, f).tobytes(), (b, f)
    # The failed run did diverge, and only it.
    assert [isinstance(x, SimulationDiverged) for x in got] == [b == 1 for b in range(6)]
    # The scalar batch (no lanes) gives the same numbers.
    plain = P.sim.run_batch(controller, runs[:3], lanes=False)
    for b in (0, 2):
        for f in FIELDS:
            assert getattr(plain[b], f).tobytes() == getattr(got[b], f).tobytes(), (b, f)


def test_a_step_the_rewrite_cannot_express_is_batched_one_run_after_the_other(mm_robot, compiler, monkeypatch,
                                                                               caplog):
    """No silent fallback: the batch still gives the scalar runs, and says once that it has no lanes."""
    import logging

    from mmgen.sim import rollout
    from mmgen.study.conditions import prepare
    from mmgen.study.scenario import PAPER
    from mmgen.study.tune import start_gains

    def refuse(*a, **k):
        raise LanesError("no lane form for the statement `a0=foo(a1);`")

    monkeypatch.setattr(rollout, "lanes_source", refuse)
    P = prepare(PAPER, mm_robot, "c")
    g = start_gains(PAPER, mm_robot, P)["ctc"].to_vector(mm_robot.n)
    runs = [dict(x0=P.x0, ref=P.R, noise=P.noise, payload=P.payload, p_true=P.p_true, p_nom=mm_robot.params,
                 gains=g * f, env=P.env, limits=P.limits) for f in (0.9, 1.1)]
    with caplog.at_level(logging.WARNING, logger="mmgen.sim.rollout"):
        got = [P.sim.run_batch("ctc", runs) for _ in range(2)]
    warned = [r for r in caplog.records if "not in SIMD lanes" in r.getMessage()]
    assert len(warned) == 1 and "a0=foo(a1)" in warned[0].getMessage()
    for b, r in enumerate(runs):
        want = P.sim.run("ctc", **r)
        assert got[1][b].q.tobytes() == want.q.tobytes() and got[0][b].tau.tobytes() == want.tau.tobytes()


@needs_vector_math
def test_libm_rollouts_batch_bitwise_too_and_differ_from_vector_math_only_at_round_off(mm_robot, compiler):
    """Both maths batch bitwise: libm (the default) lane by lane, and glibc's vector math (``vector_math=True``,
    four lanes per call); a CTC run (no chattering to amplify round-off) is the same in both to 1e-12 over 20 s."""
    from mmgen.sim.rollout import Simulator
    from mmgen.study.conditions import prepare
    from mmgen.study.scenario import PAPER
    from mmgen.study.tune import start_gains
    P = prepare(PAPER, mm_robot, "c")
    libm = P.sim
    s = Simulator(libm.reg, name=libm.name, payload_index=libm.payload_index, dt=libm.dt, substeps=libm.substeps,
                  steps=libm.steps, vector_math=True)
    assert s.vector_math and not libm.vector_math
    g = start_gains(PAPER, mm_robot, P)["ctc"].to_vector(mm_robot.n)
    runs = [dict(x0=P.x0, ref=P.R, noise=P.noise, payload=P.payload, p_true=P.p_true, p_nom=mm_robot.params,
                 gains=g * f, env=P.env, limits=P.limits) for f in (0.9, 1.2)]
    batch, vbatch = libm.run_batch("ctc", runs), s.run_batch("ctc", runs)
    for b, r in enumerate(runs):
        one, vec = libm.run("ctc", **r), s.run("ctc", **r)
        for f in FIELDS:
            assert getattr(batch[b], f).tobytes() == getattr(one, f).tobytes(), (b, f)
            assert getattr(vbatch[b], f).tobytes() == getattr(vec, f).tobytes(), (b, f)
        assert vec.q.tobytes() != one.q.tobytes()  # another implementation of sin, tanh, ...
        np.testing.assert_allclose(vec.q, one.q, rtol=0, atol=1e-12)
        np.testing.assert_allclose(vec.tau, one.tau, rtol=1e-9, atol=1e-9)
