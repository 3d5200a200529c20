"""``mmgen tune``: gains by one optimiser, budget and cost for every controller.

The tuner (scipy, the compiled rollouts) is imported when the command runs;
the parser's choices and defaults repeat those of :mod:`mmgen.study.tune`
here (:data:`COSTS`, :data:`AGGREGATES`, :data:`METHODS`, :data:`FREE`,
:data:`DEFAULTS`; a test keeps them equal), so that registering the
command stays light.
"""

from __future__ import annotations

import shlex
import sys
from pathlib import Path
from types import SimpleNamespace

from .common import (
    add_json,
    add_scheduler,
    add_study_robot,
    check_output_file,
    emit_json,
    print_notes,
    robot_arguments,
    study_inputs,
)
from .shared import COMMANDS, Interrupted, UsageError

__all__ = ["add_commands", "COSTS", "AGGREGATES", "METHODS", "FREE", "DEFAULTS"]

#: :data:`mmgen.study.tune.COSTS`, :data:`~mmgen.study.tune.AGGREGATES` and :data:`~mmgen.study.tune.METHODS`.
COSTS = ("itae", "rms")
AGGREGATES = ("mean", "worst")
METHODS = ("derivative-free", "gradient", "auto")
#: The gains tuned per controller (:data:`mmgen.study.tuned_file.FREE`).
FREE = {"ntsmc": ("beta", "zeta", "phi"), "ctc": ("k1", "k2"), "pid": ("kp", "ki", "kd"),
        "smc": ("lam", "zeta", "phi")}
#: The defaults of :class:`mmgen.study.tune.TuneOptions` that the options show.
DEFAULTS = {"cost": "itae", "weights": (1.0, 1.0, 1.0), "aggregate": "mean", "conditions": 3, "budget": None,
            "budget_per_gain": 25, "settle": 0.5, "torque_window": "run", "method": "derivative-free", "seed": 0,
            "span": 100.0, "starts": 1}
#: :data:`mmgen.study.tune.TORQUE_WINDOWS`.
TORQUE_WINDOWS = ("run", "tracking")
#: The options the JSON summary records.
_RECORDED = ("cost", "weights", "aggregate", "conditions", "budget", "budget_per_gain", "settle", "torque_window",
             "method", "seed", "span", "starts")


def _gain_text(gains, ctrl: str) -> str:
    import numpy as np
    return "; ".join(f"{name} " + ", ".join(f"{v:.4g}" for v in np.atleast_1d(getattr(gains, name)))
                     for name in FREE[ctrl])


def cmd_tune(args) -> int:
    import numpy as np

    from .._system import usable_cores
    from ..codegen import check_toolchain
    from ..study.cluster import SchedulerError
    from ..study.scenario import check_against_robot
    from ..study.tune import TuneOptions, check_tuned_target, near_text, tune, write_tuned
    sc, robot, notes = study_inputs(args)
    print_notes(notes, args)
    out = Path(args.out or f"tuned-{sc.name}.toml")
    check_output_file(out, "--out")
    check_tuned_target(out, args.force)
    if args.json and args.json != "-":
        check_output_file(args.json, "--json")
    opts = TuneOptions(cost=args.cost, weights=tuple(args.weights), aggregate=args.aggregate,
                       conditions=args.conditions, budget=args.budget, budget_per_gain=args.budget_per_gain,
                       settle=args.settle, torque_window=args.torque_window, method=args.method, seed=args.seed,
                       chattering_budget=args.chattering_budget, span=args.span, starts=args.starts)
    try:
        opts.check(sc)
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    check_against_robot(sc, robot.n, len(robot.params))
    if args.workers is not None and args.scheduler:
        raise UsageError("--workers and --scheduler exclude each other (the cluster's workers do the work)")
    if args.workers is not None and args.workers < 1:
        raise UsageError(f"--workers must be at least 1, got {args.workers}")
    if args.backend == "c":
        check_toolchain()
    controllers = tuple(dict.fromkeys(args.controller or FREE))
    quiet = args.quiet or args.json == "-"

    def progress(e):
        if not quiet:
            print(f"{e['controller']:>5} it {e['iteration']:>4}  evals {e['evaluations']:>4}  cost {e['cost']:.4g}  "
                  f"violation {e['violation']:.3g}  gains " + " ".join(f"{g:.3g}" for g in e["gains"]),
                  file=sys.stderr, flush=True)

    try:
        rep = tune(sc, robot, controllers=controllers, options=opts, backend=args.backend, progress=progress,
                   workers=args.workers or usable_cores(), scheduler=args.scheduler)
    except SchedulerError as exc:  # a bad argument value: nothing Dask answers at that address
        raise UsageError(str(exc)) from None
    except KeyboardInterrupt as exc:
        raise _interrupted_tune(exc, out, args) from None
    path = write_tuned(rep, out, force=args.force)
    data = {"scenario": sc.name, "file": str(path), "chattering_budget": rep.chattering_budget,
            "conditions": rep.conditions, "seconds": rep.seconds,
            "options": {k: getattr(opts, k) for k in _RECORDED},
            "controllers": {c: {"method": r.method, "cost": r.cost, "start_cost": r.start_cost_raw,
                                "condition_costs": r.condition_costs, "transient": r.transient,
                                "feasible": r.feasible, "constraints": r.constraints, "evaluations": r.evaluations,
                                "budget": r.budget, "converged": r.converged,
                                "gradient_evaluations": r.gradient_evaluations, "iterations": r.iterations,
                                "wall_seconds": r.wall_seconds, "rollout_seconds": r.rollout_seconds,
                                "gradient_seconds": r.gradient_seconds, "message": r.message,
                                "gains": {k: np.atleast_1d(getattr(r.gains, k)).tolist() for k in FREE[c]},
                                "starts": r.starts}
                            for c, r in rep.results.items()}}
    if args.json:
        emit_json(args.json, data)
    if args.json != "-":
        unit = "m s^2" if opts.cost == "itae" else "m"
        print(f"\ntuned on {len(rep.conditions)} conditions of the '{sc.name}' envelope ({opts.cost} from "
              f"t = {opts.settle:g} s, {opts.aggregate}); chattering budget {rep.chattering_budget:.4g} N")
        print(f"{'controller':<12}{'method':<17}{'start cost':>12}{'tuned/start':>13}{'mean':>8}{'worst':>8}"
              f"{'feasible':>10}{'evals':>11}{'converged':>11}{'wall [s]':>10}{'eval [s]':>10}{'grad [s]':>10}")
        for c, r in rep.results.items():
            grad = "-" if r.gradient_seconds is None else f"{r.gradient_seconds:.3g}"
            cc = r.condition_costs or [np.nan]
            print(f"{c:<12}{r.method:<17}{r.start_cost_raw:>12.4g}{r.cost:>13.4g}{np.mean(cc):>8.3g}"
                  f"{np.max(cc):>8.3g}{'yes' if r.feasible else 'NO':>10}{f'{r.evaluations}/{r.budget}':>11}"
                  f"{'yes' if r.converged else 'no':>11}{r.wall_seconds:>10.1f}{r.rollout_seconds or np.nan:>10.3g}"
                  f"{grad:>10}")
        where = "from t = settle" if opts.torque_window == "tracking" else "whole run"
        print(f"(start cost in {unit}; tuned/start, mean and worst over the conditions normalised by the start's; "
              f"constraints: peak |tau| <= effort ({where}), chattering <= budget from t = settle, no end-stop "
              "contact)")
        for c, r in rep.results.items():
            tr = r.transient
            if tr.get("iae") is not None:
                peak = "" if tr["peak_torque"] is None else (f", peak |tau|/effort {tr['peak_torque']:.3g}, "
                                                             f"saturated {1e3 * tr['saturated_seconds']:.3g} ms")
                print(f"  {c} transient (t < {opts.settle:g} s, not in the cost): IAE {tr['iae']:.3g} m s{peak}")
        for c, r in rep.results.items():
            print(f"  {c}: {_gain_text(r.gains, c)}")
        for c, r in rep.results.items():
            st = r.starts
            if st:
                fmt = lambda v: "-" if v is None else f"{v:.4g}"  # noqa: E731
                print(f"  {c}: {len(st['costs'])} starts, tuned/start best {fmt(st['best'])} (start "
                      f"{st['best_start']}), median {fmt(st['median'])}, worst {fmt(st['worst'])}; {near_text(st)}")
        untuned = [c for c in FREE if c not in rep.results]
        again = shlex.join(["mmgen", "compare", *robot_arguments(args), "--scenario", args.scenario, "--tuned",
                            str(path)])
        print(f"\nwrote {path}  ({rep.seconds:.1f} s in all); compare with: {again}"
              + (f"  ({', '.join(untuned)}: not in the file, so the tuned rule runs "
                 f"{'it' if len(untuned) == 1 else 'them'} with the paper gains)" if untuned else ""))
    return 0


def _interrupted_tune(exc: KeyboardInterrupt, out: Path, args) -> Interrupted:
    """Write the controllers tuned before the signal as a partial tuned file, and say which are missing."""
    from ..study.tune import write_tuned
    partial = getattr(exc, "partial", None)
    name = getattr(exc, "signal_name", "SIGINT")
    if partial is None:
        return Interrupted(f"no controller had finished tuning, so {out} was not written; run the same command "
                           "again", name)
    done = list(partial.results)
    try:
        write_tuned(partial, out, force=args.force)
    except (OSError, KeyboardInterrupt) as why:
        return Interrupted(f"the tuned gains of {', '.join(done)} could not be written to {out} ({why})", name)
    return Interrupted(f"the tuned gains of {', '.join(done)} are in {out} (a partial tuned file: compare runs the "
                       f"others with their paper gains); tune the rest with --controller", name)


def add_commands(sub, epilog: str) -> None:
    """Register ``tune``.

    Parameters
    ----------
    sub : argparse subparsers action
        Where the subcommand is added.
    epilog : str
        Text shown after the subcommand's help (the exit codes).
    """
    d = SimpleNamespace(**DEFAULTS)
    p = sub.add_parser("tune", help=COMMANDS["tune"][1],
                       epilog=epilog,
                       description="Choose each controller's gains by minimising a task-space cost over conditions "
                                   "sampled from the scenario's envelope, under the same constraints for all "
                                   "(peak |tau| <= effort limits, chattering <= a budget, no end-stop contact), "
                                   "and write them as a scenario-style TOML that `mmgen compare --tuned` reads "
                                   "(mmgen/study/tune.py documents the method).")
    add_study_robot(p)
    p.add_argument("--scenario", default="paper", metavar="S", help="paper | nominal | FILE.toml (default: paper)")
    p.add_argument("--out", metavar="FILE",
                   help="tuned-gains file to write (default: tuned-SCENARIO.toml, SCENARIO being the adapted "
                        "scenario's name on another ROBOT, e.g. paper-arm3)")
    p.add_argument("--controller", action="append", choices=tuple(FREE), metavar="C",
                   help=f"controller to tune, repeatable: {', '.join(FREE)} (default: all of them; a controller "
                        "registered from Python is tuned from Python, mmgen.study.tune.tune)")
    p.add_argument("--cost", choices=COSTS, default=d.cost, help=f"task-space ITAE or RMS (default: {d.cost})")
    p.add_argument("--weights", type=float, nargs=3, default=list(d.weights), metavar=("WX", "WY", "WZ"),
                   help="weights of the x, y, z errors (default: 1 1 1)")
    p.add_argument("--aggregate", choices=AGGREGATES, default=d.aggregate,
                   help=f"over the conditions: mean or worst case (default: {d.aggregate})")
    p.add_argument("--conditions", type=int, default=d.conditions, metavar="N",
                   help=f"conditions sampled from the envelope (default: {d.conditions})")
    p.add_argument("--budget", type=int, default=d.budget, metavar="N",
                   help="cost evaluations per search, the same for every controller (default: --budget-per-gain "
                        "times the controller's free gains)")
    p.add_argument("--budget-per-gain", type=int, default=d.budget_per_gain, metavar="N",
                   help=f"cost evaluations per free gain and search (default: {d.budget_per_gain}); a search stops "
                        "earlier where the optimiser's own convergence test says so")
    p.add_argument("--settle", type=float, default=d.settle, metavar="S",
                   help=f"s: the cost and the chattering constraint start here; the start-up transient before it "
                        f"is reported apart (default: {d.settle:g})")
    p.add_argument("--torque-window", choices=TORQUE_WINDOWS, default=d.torque_window,
                   help="where peak |tau| <= effort holds: the whole run (default) or from --settle on (the "
                        "start-up transient may then saturate)")
    p.add_argument("--method", choices=METHODS, default=d.method,
                   help="derivative-free (COBYQA, every law; default), gradient (SLSQP with adjoint gradients "
                        "of the compiled rollouts), auto (gradient for CTC, PID and SMC, derivative-free for NTSMC)")
    p.add_argument("--starts", type=int, default=d.starts, metavar="K",
                   help="searches per controller: from the eq. 21 start and K - 1 seeded perturbations of it; "
                        "the best is kept and the spread printed (default: 1)")
    p.add_argument("--workers", type=int, metavar="N",
                   help="local processes for the searches, one per controller and start (default: the cores this "
                        "process may use; the result does not depend on it)")
    add_scheduler(p, "searches")
    p.add_argument("--seed", type=int, default=d.seed, metavar="N", help=f"seed of the conditions (default: {d.seed})")
    p.add_argument("--chattering-budget", type=float, metavar="N",
                   help="chattering budget, N (default: that of NTSMC with zeta by eq. 21 on the conditions)")
    p.add_argument("--span", type=float, default=d.span, metavar="X",
                   help=f"each gain stays within [g0/X, g0*X] of its start (default: {d.span:g})")
    p.add_argument("--backend", choices=("c", "casadi"), default="c", help="compiled rollouts (default) or CasADi")
    add_json(p, "the tuning summary")
    p.add_argument("--force", action="store_true", help="replace an --out file that mmgen tune did not write")
    p.set_defaults(func=cmd_tune)
