"""The benchmark cases: one definition, two runners.

``mmgen bench`` (:mod:`mmgen.bench.suite`) and the pytest-benchmark files
in ``benchmarks/`` both take their cases from here. A :class:`Case` is a
timed call plus a check that its result agrees with mmgen's before
anything is timed ("only count this as a benchmark if it is right").

Baselines are used as their own users call them: Pinocchio's algorithms
(``pin.crba``, ``pin.aba``, ...) on a Pinocchio configuration converted
once per state outside the timed call; python-control's ``nlsys`` and
``input_output_response``; sympy's ``lambdify`` with ``cse=True``.
"""

from __future__ import annotations

import dataclasses
import logging
import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

from .._system import usable_cores
from ..controllers import CONTROLLERS, CTCGains, NTSMCGains, PIDGains
from ..model.environment import Environment, disturbance_force
from ..sim import PathSpec, rk4_step

__all__ = ["Case", "per_call_cases", "call_path_cases", "closed_loop_cases", "rollout_cases", "build_cases",
           "edit_cases", "tuning_cases", "sweep_cases", "AGREE_RTOL", "STATE_ATOL", "BENCH_ENV", "DYNAMICS_CALLS",
           "PER_CALL_IMPLS", "LOOP_IMPLS"]

log = logging.getLogger(__name__)

#: Per-call results must agree to this, relative to the values' scale.
AGREE_RTOL = 1e-9
#: Closed loops: states after the same steps must agree to this (m, rad, m/s, rad/s).
STATE_ATOL = 1e-8
#: The closed-loop benchmark's environment: friction on, 5 N at 1 rad/s.
BENCH_ENV = Environment(friction=True, disturbance_amplitude=5.0, disturbance_frequency=1.0)
#: The per-call functions compared with every implementation.
DYNAMICS_CALLS = ("M", "Cqd", "g", "rnea", "fd")
#: Implementations of the per-call cases (Pinocchio's only when it is installed).
PER_CALL_IMPLS = ("mmgen C (Python)", "CasADi VM", "sympy lambdify", "numpy Newton-Euler", "Pinocchio (Python)")
#: Implementations of the closed-loop step cases.
LOOP_IMPLS = ("mmgen compiled rollout", "Python loop + Pinocchio", "python-control nlsys")


@dataclass
class Case:
    """One timed call and the check that must pass before it is timed.

    Attributes
    ----------
    group : str
        What is measured ("per call: M", "closed-loop step: ctc", ...).
    name : str
        The implementation.
    call : callable () -> object
        The timed work.
    check : callable () -> None
        Raises AssertionError when the implementation disagrees with mmgen.
    per : float
        The time of one call is divided by this (steps in a rollout).
    note : str
    once : bool
        Time a single call (slow or stateful work: builds, long loops).
    """

    group: str
    name: str
    call: Callable[[], object]
    check: Callable[[], None]
    per: float = 1
    note: str = ""
    once: bool = False



@dataclass
class Row:
    """One measured implementation in one group.

    Attributes
    ----------
    group, name, note : str
    median_s, min_s, max_s : float
        Seconds per call (per step for closed loops).
    ratios : dict
        Name of another row of the group -> its median / this median.
    """

    group: str
    name: str
    median_s: float
    min_s: float
    max_s: float
    note: str = ""
    ratios: dict = field(default_factory=dict)


def agree(what: str, got, want, rtol: float = AGREE_RTOL, atol: float | None = None) -> None:
    """AssertionError naming ``what`` unless ``got`` matches ``want``."""
    got, want = np.asarray(got, float), np.asarray(want, float)
    scale = max(1.0, float(np.max(np.abs(want))))
    err = float(np.max(np.abs(got - want)))
    tol = atol if atol is not None else rtol * scale
    if not err <= tol:
        raise AssertionError(f"{what}: results disagree by {err:.3e} (tolerance {tol:.3e}); not timing it")


def _pinref(robot, p=None):
    try:
        from .pinocchio import PinRef
    except ImportError:
        return None
    return PinRef(robot, p=p)


def per_call_cases(robot, seed: int = 5) -> list[Case]:
    """M, Cqd, g, rnea, fd by mmgen (compiled, VM), sympy, numpy and Pinocchio.

    Parameters
    ----------
    robot : mmgen.Robot
        The robot measured.
    seed : int
        Seed of the random state ``q``, ``qd``, ``qdd`` (uniform in [-1, 1]) every call is evaluated at.

    Returns
    -------
    list of Case
        One per function and implementation; Pinocchio's only when it is installed.
    """
    from .baselines import NumpyNE
    rng = np.random.default_rng(seed)
    n = robot.n
    q, qd, qdd = rng.uniform(-1, 1, n), rng.uniform(-1, 1, n), rng.uniform(-1, 1, n)
    c = robot.dynamics(backend="c")
    vm = robot.dynamics(backend="casadi")
    npne = NumpyNE(robot)
    sym = robot.symbolic()
    args = (*q, *qd, *qdd, *np.zeros(n), *robot.params)
    lam = {k: sym.lambdify(getattr(sym, a)) for k, a in (("M", "M"), ("Cqd", "Cqd"), ("g", "g"), ("rnea", "tau"))}

    def lam_fd():
        return np.linalg.solve(np.array(lam["M"](*args)), qdd - np.array(lam["Cqd"](*args)).ravel()
                               - np.array(lam["g"](*args)).ravel())

    impls: dict[str, dict[str, Callable]] = {
        "mmgen C (Python)": {"M": lambda: c.M(q), "Cqd": lambda: c.Cqd(q, qd), "g": lambda: c.g(q),
                             "rnea": lambda: c.rnea(q, qd, qdd), "fd": lambda: c.fd(q, qd, qdd)},
        "CasADi VM": {"M": lambda: vm.M(q), "Cqd": lambda: vm.Cqd(q, qd), "g": lambda: vm.g(q),
                      "rnea": lambda: vm.rnea(q, qd, qdd), "fd": lambda: vm.fd(q, qd, qdd)},
        "sympy lambdify": {"M": lambda: np.array(lam["M"](*args)),
                           "Cqd": lambda: np.array(lam["Cqd"](*args)).ravel(),
                           "g": lambda: np.array(lam["g"](*args)).ravel(),
                           "rnea": lambda: np.array(lam["rnea"](*args)).ravel(), "fd": lam_fd},
        "numpy Newton-Euler": {"M": lambda: npne.M(q), "Cqd": lambda: npne.Cqd(q, qd), "g": lambda: npne.g(q),
                               "rnea": lambda: npne.rnea(q, qd, qdd), "fd": lambda: npne.fd(q, qd, qdd)},
    }
    results: dict[str, dict[str, Callable]] = {}
    pm = _pinref(robot)
    if pm is None:
        log.warning("Pinocchio (pin) is not installed: its rows are skipped (pip install '.[test]')")
    else:
        from .pinocchio import pin
        pm0 = _pinref(robot)  # gravity off: nonLinearEffects is then exactly C(q, qd) qd
        pm0.model.gravity.linear = np.zeros(3)
        pq = pm.config(q)  # converted once per state, as a Pinocchio user would
        md, dd, md0, dd0 = pm.model, pm.data, pm0.model, pm0.data
        impls["Pinocchio (Python)"] = {
            "M": lambda: pin.crba(md, dd, pq), "Cqd": lambda: pin.nonLinearEffects(md0, dd0, pq, qd),
            "g": lambda: pin.computeGeneralizedGravity(md, dd, pq), "rnea": lambda: pin.rnea(md, dd, pq, qd, qdd),
            "fd": lambda: pin.aba(md, dd, pq, qd, qdd)}
        # crba fills the upper triangle only; the check mirrors it (outside the timing).
        results["Pinocchio (Python)"] = {"M": lambda: pm.M_config(pq)}
    cases = []
    for fname in DYNAMICS_CALLS:
        want = impls["mmgen C (Python)"][fname]
        for impl, fns in impls.items():
            res = results.get(impl, {}).get(fname, fns[fname])
            note = "pin config converted once, outside the timing" if impl.startswith("Pinocchio") else ""
            cases.append(Case(f"per call: {fname}", impl, fns[fname],
                              lambda res=res, want=want, w=f"{fname} {impl}": agree(w, res(), want()), note=note))
    return cases


def call_path_cases(robot) -> list[Case]:
    """Cost of one M evaluation from Python, by call path (the floor is the bare FunctionBuffer).

    Parameters
    ----------
    robot : mmgen.Robot
        The robot measured.

    Returns
    -------
    list of Case
    """
    n = robot.n
    q, p = np.linspace(-1.0, 1.0, n), robot.params
    c = robot.dynamics(backend="c")
    vm = robot.dynamics(backend="casadi")
    f = c.functions["M"]
    want = np.array(robot.registry()["M"].function(q, p))
    buf, ev = f.buffer()
    qb, pb, out = q.copy(), p.copy(), np.zeros(n * n)
    buf.set_arg(0, memoryview(qb))
    buf.set_arg(1, memoryview(pb))
    buf.set_res(0, memoryview(out))
    group = "M call path"

    def floor(_keep=(buf, qb, pb, out)):
        # The buffer object must outlive its evaluator: ev alone does not keep it.
        ev()

    def check_buffer():
        ev()
        agree("FunctionBuffer", out.reshape(n, n).T, want)

    return [Case(group, "Dynamics.M, compiled C", lambda: c.M(q), lambda: agree("dyn.M C", c.M(q), want)),
            Case(group, "Dynamics.M, CasADi VM", lambda: vm.M(q), lambda: agree("dyn.M VM", vm.M(q), want)),
            Case(group, "FunctionBuffer (floor)", floor, check_buffer),
            Case(group, "casadi.Function call with numpy", lambda: f(q, p),
                 lambda: agree("casadi call", np.array(f(q, p)), want))]


def _start(robot):
    """The paper path's start posture (rest), a 1 cm offset, and the reference held there."""
    n = robot.n
    rest = np.asarray(PathSpec().q_rest, dtype=float)
    q0 = rest if rest.shape == (n,) else np.zeros(n)
    return np.concatenate([q0, np.zeros(2 * n)]), np.concatenate([q0 + 0.01, np.zeros(2 * n)])


def _gains(n: int) -> dict[str, np.ndarray]:
    return {"ntsmc": NTSMCGains().to_vector(n), "ctc": CTCGains().to_vector(n), "pid": PIDGains().to_vector(n)}


def _python_control_system(robot, ctrl: str, gains, ref, dt: float, env: Environment):
    """The same sampled loop as a discrete-time python-control ``nlsys`` (dt = 1 ms).

    The law is held over the period and one RK4 step of the plant, in Python on
    mmgen's compiled functions.
    """
    import control

    from .baselines import numpy_law
    n = robot.n
    c = robot.dynamics(backend="c")
    fon = 1.0 if env.friction else 0.0

    def updfcn(t, x, u, params):
        q, v, z = x[:n], x[n:2 * n], x[2 * n:]
        tau = numpy_law(ctrl, lambda: c.M(q), lambda: c.Cqd(q, v) + c.g(q), lambda: c.g(q), q, v, ref, z, gains)

        def f(tt, xs):
            qq, vv = xs[:n], xs[n:]
            d = disturbance_force(tt, env.disturbance_amplitude, env.disturbance_frequency)
            return np.concatenate([vv, c.fd(qq, vv, tau - fon * c.friction(vv) + c.jacobian(qq).T @ d)])
        return np.concatenate([rk4_step(f, t, x[:2 * n], dt), z + dt * (ref[:n] - q)])

    return control.nlsys(updfcn, None, states=3 * n, inputs=0, outputs=3 * n, dt=dt)


def closed_loop_cases(robot, quick: bool = False) -> list[Case]:
    """One closed-loop step per controller, three ways.

    mmgen's compiled rollout (per step), a Python loop over Pinocchio, and
    python-control's nlsys of the same loop.

    Parameters
    ----------
    robot : mmgen.Robot
        The robot measured.
    quick : bool
        Shorter runs: 20 instead of 200 Pinocchio steps, and 0.02 s instead of 0.1 s of python-control.

    Returns
    -------
    list of Case
        Pinocchio's only when it is installed.
    """
    import control

    from .baselines import NumpyNE, pinocchio_step
    n, P, dt, env = robot.n, robot.params, 1e-3, BENCH_ENV
    ref, x0 = _start(robot)
    N = 20000
    sim = robot.simulator(dt=dt, substeps=1, steps=N)
    R, zeros, pay = np.tile(ref, (N, 1)), np.zeros((N, 2 * n)), np.zeros(N)
    pm = _pinref(robot)
    fr = NumpyNE(robot).friction
    T = 0.02 if quick else 0.1
    steps = int(round(T / dt))
    tt = np.linspace(0, T, steps + 1)
    cases = []
    for ctrl, g in _gains(n).items():
        kw = dict(x0=x0, ref=R, noise=zeros, payload=pay, p_true=P, p_nom=P, gains=g, env=env)
        roll = sim.run(ctrl, **kw)
        group = f"closed-loop step: {ctrl}"
        cases.append(Case(group, "mmgen compiled rollout", lambda ctrl=ctrl, kw=kw: sim.raw(ctrl, **kw),
                          lambda: None, per=N, note=f"{N * dt:g} s rollout / {N}"))
        if pm is not None:
            k = 20 if quick else 200

            def loop(g=g, ctrl=ctrl, k=k):
                x = x0.copy()
                for i in range(k):
                    x, _ = pinocchio_step(pm, pm, fr, x, ref, g, dt, env, i * dt, controller=ctrl)
                return x

            cases.append(Case(group, "Python loop + Pinocchio", loop,
                              lambda loop=loop, roll=roll, k=k, ctrl=ctrl: agree(
                                  f"{ctrl}: Python + Pinocchio vs mmgen after {k} steps", loop()[:2 * n],
                                  np.concatenate([roll.q[k], roll.qd[k]]), atol=STATE_ATOL),
                              per=k, note=f"{k} steps per repeat"))
        sys_nl = _python_control_system(robot, ctrl, g, ref, dt, env)
        cases.append(Case(group, "python-control nlsys",
                          lambda sys_nl=sys_nl: control.input_output_response(sys_nl, tt, 0, x0),
                          lambda sys_nl=sys_nl, roll=roll, ctrl=ctrl: agree(
                              f"{ctrl}: python-control vs mmgen after {steps} steps",
                              control.input_output_response(sys_nl, tt, 0, x0).states[:2 * n, -1],
                              np.concatenate([roll.q[steps], roll.qd[steps]]), atol=STATE_ATOL),
                          per=steps, note=f"input_output_response over {T:g} s, per 1 ms step"))
    return cases


def rollout_cases(robot, quick: bool = False) -> list[Case]:
    """20 s rollouts of the paper scenario, mmgen's and Pinocchio's.

    mmgen per controller, and each as a Python loop over Pinocchio (nominal
    model in the controller, the true plant with its payload schedule),
    checked against each other first.

    Parameters
    ----------
    robot : mmgen.Robot
        The robot measured.
    quick : bool
        Run the Pinocchio loop for 500 steps only (the timing is per step).

    Returns
    -------
    list of Case
        Pinocchio's only when it is installed.
    """
    from ..study.compare import prepare
    from ..study.scenario import PAPER
    from .baselines import NumpyNE, pinocchio_step
    P = prepare(PAPER, robot, "c")
    n, N, dt = robot.n, PAPER.steps, PAPER.dt
    gv = {"ntsmc": PAPER.ntsmc.to_vector(n), "ctc": PAPER.ctc.to_vector(n), "pid": PAPER.pid.to_vector(n)}
    nominal = _pinref(robot)
    if nominal is None:
        log.warning("Pinocchio not installed: the Python + Pinocchio rollout is skipped")
    plants = {}
    if nominal is not None:
        for m in np.unique(P.payload):
            pt = robot.layout.with_payload(P.p_true, m)
            plants[m] = (_pinref(robot, pt), NumpyNE(robot, pt).friction)
    steps = 500 if quick else N
    cases = []
    for ctrl, g in gv.items():
        kw = dict(x0=P.x0, ref=P.R, noise=P.noise, payload=P.payload, p_true=P.p_true, p_nom=robot.params,
                  gains=g, env=P.env)
        roll = P.sim.run(ctrl, **kw)
        group = f"20 s rollout (paper scenario): {ctrl}"
        cases.append(Case(group, "mmgen compiled rollout", lambda ctrl=ctrl, kw=kw: P.sim.raw(ctrl, **kw),
                          lambda: None, note=f"{N} steps from Python (plant limits off, as in the Pinocchio loop)"))
        if nominal is None:
            continue

        def loop(k_end, g=g, ctrl=ctrl):
            x = np.concatenate([P.x0, np.zeros(3 * n - len(P.x0))])  # [q, qd, z]
            for k in range(k_end):
                model, fr = plants[P.payload[k]]
                x, _ = pinocchio_step(nominal, model, fr, x, P.R[k], g, dt, P.env, k * dt, P.noise[k],
                                      controller=ctrl)
            return x

        cases.append(Case(group, "Python loop + Pinocchio", lambda loop=loop: loop(steps),
                          lambda loop=loop, roll=roll, ctrl=ctrl: agree(
                              f"paper rollout {ctrl}, Pinocchio loop vs mmgen after 200 steps", loop(200)[:2 * n],
                              np.concatenate([roll.q[200], roll.qd[200]]), atol=STATE_ATOL),
                          per=steps / N, note=f"{steps} steps, scaled to {N}" if steps != N else f"{N} steps",
                          once=True))
    return cases


def tuning_cases(robot) -> list[Case]:
    """The price of gain tuning: short CTC tuning runs by both methods, and one gradient against one rollout.

    CTC on the paper scenario with the tuner's start gains (equal-bandwidth
    rule), plant limits on; the sensitivities to its 2n log-gains are
    checked against central finite differences of the compiled rollout
    before they are timed, and a finite-difference gradient (2n + 1 rollouts, one-sided) is
    timed beside them.

    Parameters
    ----------
    robot : mmgen.Robot

    Returns
    -------
    list of Case
    """
    from ..study.compare import prepare
    from ..study.scenario import PAPER
    from ..study.tune import start_gains
    P = prepare(PAPER, robot, "c")
    n = robot.n
    g = start_gains(PAPER, robot, P)["ctc"].to_vector(n)
    free = tuple(range(2 * n))
    kw = dict(x0=P.x0, ref=P.R, noise=P.noise, payload=P.payload, p_true=P.p_true, p_nom=robot.params, env=P.env,
              limits=P.limits)

    def check():
        sens = P.sim.sensitivities("ctc", free, gains=g, **kw)
        j, h = n + 3, 1e-6
        up, dn = g.copy(), g.copy()
        up[j] *= np.exp(h)
        dn[j] *= np.exp(-h)
        fd = (P.sim.run("ctc", gains=up, **kw).ee - P.sim.run("ctc", gains=dn, **kw).ee) / (2 * h)
        agree("d ee / d log K2 (theta2 of the arm): forward sensitivities vs central differences", sens.dee[:, :, j],
              fd, rtol=1e-4, atol=1e-6 * float(np.abs(fd).max()))

    def finite_differences():
        P.sim.raw("ctc", gains=g, **kw)
        for j in free:
            gj = g.copy()
            gj[j] *= np.exp(1e-6)
            P.sim.raw("ctc", gains=gj, **kw)

    from ..study.tune import TuneOptions, start_gains, tune_controller, tuning_conditions
    conds = tuning_conditions(PAPER, robot, P, 3, 0)
    budgets = {"derivative-free": 30, "gradient": 8}

    def tuning_run(method: str):
        opts = TuneOptions(method=method, budget=budgets[method])
        return tune_controller(robot, P.sim, "ctc", start_gains(PAPER, robot, P)["ctc"], conds, opts, 1e7)

    runs = [Case("gain tuning: a CTC tuning run (3 conditions)", f"{m}, {b} evaluations",
                 lambda m=m: tuning_run(m), lambda: None, once=True,
                 note=("COBYQA" if m == "derivative-free" else "SLSQP, each gradient by the discrete adjoint")
                 + "; chattering budget 1e7 N")
            for m, b in budgets.items()]
    batch = [dict(kw, gains=g * f, label=f"CTC x{f}") for f in (0.8, 0.9, 1.0, 1.1, 1.2, 1.3, 1.4, 1.5)]

    def batch_check():
        ones = [P.sim.run("ctc", **r) for r in batch]
        for lanes in (False, True):
            for one, b in zip(ones, P.sim.run_batch("ctc", batch, lanes=lanes)):
                agree(f"batched rollout ({'lanes' if lanes else 'one after the other'}) vs one call", b.q, one.q,
                      atol=0.0)

    from ..sim.rollout import LANES
    bgroup = f"batched rollouts: {len(batch)} x 20 s CTC"
    runs += [Case(bgroup, "one call per rollout", lambda: [P.sim.run("ctc", **r) for r in batch], batch_check,
                  per=len(batch), note="per rollout, Simulator.run each"),
             Case(bgroup, "all in one compiled call", lambda: P.sim.run_batch("ctc", batch, lanes=False),
                  lambda: None, per=len(batch),
                  note="per rollout, Simulator.run_batch(lanes=False): one after the other"),
             Case(bgroup, f"in SIMD lanes, {LANES} at a time", lambda: P.sim.run_batch("ctc", batch), lambda: None,
                  per=len(batch), note="per rollout, Simulator.run_batch: each lane bitwise its scalar run")]
    group = "gain tuning: one gradient of a 20 s CTC rollout"
    return runs + [Case(group, "one rollout (no gradient)", lambda: P.sim.raw("ctc", gains=g, **kw), lambda: None,
                 note="the unit of the tuner's cost"),
            Case(group, "forward sensitivities (CasADi)", lambda: P.sim.sensitivities("ctc", free, gains=g, **kw),
                 check, note=f"exact gradient w.r.t. {len(free)} log-gains, one compiled call", once=True),
            Case(group, "finite differences", finite_differences, lambda: None,
                 note=f"{len(free) + 1} rollouts, one-sided", once=True)]


def sweep_cases(quick: bool = False) -> list[Case]:
    """Throughput of ``mmgen sweep``: one worker against two on the same points, and the ``paper-ranges`` sweep.

    Planning (the eq. 21 design) is done once, outside the timing; the
    two-worker table is checked equal to the one-worker table (wall times
    aside) before anything is timed.

    Parameters
    ----------
    quick : bool
        8 points and no ``paper-ranges`` row.

    Returns
    -------
    list of Case
    """
    from ..study.sweep import BUILTIN_SWEEPS, Axis, plan, read_rows, run_sweep
    full = BUILTIN_SWEEPS["paper-ranges"]
    factors = (0.6, 1.4) if quick else (0.6, 1.0, 1.4)
    freqs = (0.0, 2.0) if quick else (0.0, 1.0, 2.0)
    spec = dataclasses.replace(full, name="bench", rules=("paper",),
                               axes=(Axis("payload_mass", (0.0, 2.5)), Axis("uncertainty_factor", factors),
                                     Axis("disturbance_frequency", freqs)))
    per_point = len(CONTROLLERS) + 1  # the paper rule: every controller's paper gains and the eq. 21 design
    rollouts = 2 * len(factors) * len(freqs) * per_point
    tmp = temporary_folder()
    _KEEP.append(tmp)  # removed with the process
    plans: dict = {}
    count = iter(range(10**6))

    def run(sp, workers: int) -> Path:
        pl = plans.setdefault(sp.name, None) or plans.setdefault(sp.name, plan(sp))
        out = Path(tmp.name) / f"{sp.name}-{workers}-{next(count)}"
        run_sweep(sp, out, workers=workers, plan_=pl)
        return out

    def table(out: Path) -> list:
        return [{k: v for k, v in r.items() if k != "wall_seconds"} for r in read_rows(out / "runs.csv")]

    def check():
        plans.setdefault(spec.name, plan(spec))
        if table(run(spec, 1)) != table(run(spec, 2)):
            raise AssertionError("sweep: two workers gave a different table than one")

    group = f"sweep throughput: {rollouts // per_point} points x {per_point} runs (paper rule, 20 s rollouts)"
    cases = [Case(group, f"{w} local worker{'s' if w > 1 else ''}", lambda w=w: run(spec, w),
                  check if w == 1 else (lambda: None), per=rollouts, once=True,
                  note="per rollout: the sweep's wall time over its rollouts") for w in (1, 2)]
    if not quick:
        points = int(np.prod([len(a.values) for a in full.axes]))
        runs = per_point + len(CONTROLLERS)  # paper and tuned rules
        n_full = points * runs
        cores = usable_cores()
        cases.append(Case("sweep: paper-ranges", f"{cores} local workers", lambda: run(full, cores),
                          lambda: plans.setdefault(full.name, plan(full)), once=True,
                          note=f"{n_full} rollouts ({points} points x {runs} runs), whole sweep without planning"))
    return cases


_KEEP: list = []


class _CacheDir:
    """MMGEN_CACHE_DIR pointed at a fresh folder for a block, then restored."""

    def __init__(self, path: Path):
        self.path = path

    def __enter__(self):
        self.old = os.environ.get("MMGEN_CACHE_DIR")
        os.environ["MMGEN_CACHE_DIR"] = str(self.path)
        return self.path

    def __exit__(self, *exc):
        if self.old is None:
            os.environ.pop("MMGEN_CACHE_DIR", None)
        else:
            os.environ["MMGEN_CACHE_DIR"] = self.old


def build_cases(robot_name: str, tmp: Path) -> list[Case]:
    """Derivation, cold derive + generate + compile, and the warm cache hit (timed once each).

    Parameters
    ----------
    robot_name : str
        A built-in robot, or a ``.toml`` or ``.urdf`` file.
    tmp : Path
        Folder for the cold and warm caches (e.g. from :func:`temporary_folder`).

    Returns
    -------
    list of Case
    """
    import mmgen
    robot = mmgen.load_robot(robot_name)
    q0, p = np.zeros(robot.n), robot.params
    M00 = float(robot.registry()["M"].function(q0, p)[0, 0])
    counter = iter(range(10**6))
    warm_dir = tmp / "warm"

    def derive():
        return mmgen.load_robot(robot_name).registry("inputs")

    def cold():
        with _CacheDir(tmp / f"cold{next(counter)}"):
            return mmgen.load_robot(robot_name).dynamics(backend="c")

    def warm():
        with _CacheDir(warm_dir):
            return mmgen.load_robot(robot_name).dynamics(backend="c")

    group = "code generation"
    return [Case(group, "derivation + CasADi graph", derive,
                 lambda: agree("derived M[0, 0]", float(derive()["M"].function(q0, p)[0, 0]), M00), once=True),
            Case(group, "cold: derive + generate + compile", cold,
                 lambda: agree("cold-built M[0, 0]", cold().M(q0)[0, 0], M00), once=True),
            Case(group, "warm cache hit", warm, lambda: agree("cached M[0, 0]", warm().M(q0)[0, 0], M00))]


def edit_cases(robot_name: str, tmp: Path) -> list[Case]:
    """Edit the description, load, evaluate: inputs mode reuses the library, baked mode recompiles what changed.

    Parameters
    ----------
    robot_name : str
        A built-in robot (its TOML text is edited).
    tmp : Path
        Folder for the edited files and the cache.
    """
    import importlib.resources

    from ..robot import load_robot
    text = (importlib.resources.files("mmgen.model") / "robots" / f"{robot_name}.toml").read_text()
    base = load_robot(robot_name)
    q = np.linspace(-1.0, 1.0, base.n)
    last_link = base.spec.joints[-1].link
    last_joint = base.spec.joints[-1]
    mass_line, visc_line = f"mass = {last_link.mass!r}", f"viscous = {last_joint.friction.viscous!r}"
    if mass_line not in text or visc_line not in text:
        raise ValueError(f"{robot_name}.toml does not spell {mass_line!r} and {visc_line!r} as the edits expect")
    counter = iter(range(1, 10**6))
    values = iter(range(1, 10**6))
    cache = tmp / "edit-cache"

    def edited(old: str, new: str):
        path = tmp / f"edited{next(counter)}.toml"
        path.write_text(text.replace(old, new, 1))
        return load_robot(path)

    # Every call edits to a new value: a repeated value would be a warm cache hit.
    def edit_mass():
        with _CacheDir(cache):
            r = edited(mass_line, f"mass = {last_link.mass + 0.001 * next(values)}")
            return r, r.dynamics(backend="c").M(q)

    def edit_friction():
        with _CacheDir(cache):
            r = edited(visc_line, f"viscous = {last_joint.friction.viscous + 0.001 * next(values)}")
            return r, r.dynamics("baked", backend="c").friction(np.ones(base.n))

    def check_mass():
        r, M = edit_mass()
        agree("edited M", M, r.dynamics(backend="casadi").M(q))

    def check_friction():
        r, f = edit_friction()
        agree("edited friction", f, r.dynamics("baked", backend="casadi").friction(np.ones(base.n)))

    with _CacheDir(cache):  # the unedited robot's libraries, as a user would have them
        base.dynamics(backend="c")
        base.dynamics("baked", backend="c")
    group = "code generation"
    return [Case(group, "edit a mass, evaluate (inputs mode)", edit_mass, check_mass),
            Case(group, "edit friction, evaluate (baked mode)", edit_friction, check_friction, once=True)]


def temporary_folder() -> tempfile.TemporaryDirectory:
    """A temporary folder for :func:`build_cases` (the caller removes it)."""
    return tempfile.TemporaryDirectory(prefix="mmgen-bench-")


