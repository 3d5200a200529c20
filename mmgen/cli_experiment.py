"""``mmgen compare`` (the main job) and ``mmgen analyze``."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

__all__ = ["add_commands"]


def cmd_compare(args) -> int:
    from .experiment import compare, format_table, result_dict, write_outputs
    from .scenario import load_scenario
    sc = load_scenario(args.scenario)
    res = compare(sc, backend=args.backend, design_zeta=True if args.design_zeta else None)
    out = Path(args.out or Path("results") / sc.name)
    written = write_outputs(res, out)
    if args.json:
        print(json.dumps(result_dict(res), indent=2, sort_keys=True))
        return 0
    n = len(res.eq21["bound"])
    print(f"\nscenario '{sc.name}': {sc.duration:g} s at {sc.control_rate:g} Hz, payload {sc.payload_mass:g} kg "
          f"released at t = {res.t_release:.2f} s, uncertainty factor {res.uncertainty_factor}, "
          f"disturbance {sc.disturbance_amplitude:g} N at w_d = {sc.disturbance_frequency:g} rad/s, "
          f"friction {'on' if sc.friction else 'off'}, noise {sc.noise_q_std:g} / {sc.noise_qd_std:g}")
    print(f"reference: fk(q_d) on the path to {res.reference_fk_error:.1e} m")
    print("\neq. 21 sliding condition, per joint (bound = max |(M^-1 f_dis)_i| over the envelope):")
    print(f"  {'joint':<8}{'bound':>10}{'zeta paper':>12}{'ratio':>8}{'zeta eq.21':>12}", end="")
    obs = [r for r in res.runs if r.eq21_observed_ratio is not None]
    for r in obs:
        print(f"{'obs/' + r.label[:12]:>18}", end="")
    print()
    from .robot import load_robot
    names = load_robot(sc.robot).joint_names
    for i in range(n):
        print(f"  {names[i]:<8}{res.eq21['bound'][i]:>10.3g}{res.eq21['zeta_paper'][i]:>12.3g}"
              f"{res.eq21['margin_paper'][i]:>8.2f}{res.eq21['zeta_designed'][i]:>12.3g}", end="")
        for r in obs:
            print(f"{r.eq21_observed_ratio[i]:>18.2f}", end="")
        print()
    print("  (ratio > 1: the paper's zeta violates its own sliding condition on that joint;"
          f" zeta eq.21 = {res.eq21['design_margin']:g} x bound)")
    for conv, what in (("continuous", "integrals over time: IAE = int |e| dt [m s], ITAE = int t |e| dt [m s^2]"),
                       ("paper", "the paper's sums over 1000 samples, ITAE weighted by sample index")):
        print(f"\nTask-space error indices, {conv} convention ({what}); RMS in m:")
        print(format_table(res, conv))
    print(f"\n{'controller':<24}{'effort [N^2 s]':>16}{'chattering [N]':>16}{'rollout [s]':>13}")
    for r in res.runs:
        if r.rollout is not None:
            print(f"{r.label:<24}{r.effort:>16.4g}{r.chattering:>16.4g}{r.rollout.wall_seconds:>13.3f}")
    for r in res.runs:
        if r.boundary_layer:
            bl = r.boundary_layer
            reach = [f"{x:.2f}" if x is not None else "never" for x in bl["reach_time"]]
            print(f"\n{r.label}: boundary layer reached at t = [{', '.join(reach)}] s; "
                  f"{100 * bl['fraction_inside_after_reaching']:.1f} % of ticks inside afterwards")
            print("  max |e_i| after reaching:      " + ", ".join(f"{x:.2e}" for x in bl["max_abs_e_after"]))
            print(f"  max |e_i| for t >= {bl['settled_from'][0]:.0f} s:        "
                  + ", ".join(f"{x:.2e}" for x in bl["max_abs_e_settled"]))
            print("  bound phi_i x observed ratio:  " + ", ".join(f"{x:.2e}" for x in bl["bound"]))
    print(f"\nwrote {', '.join(str(p) for p in written)}  ({res.seconds:.1f} s in all)")
    return 0


def cmd_analyze(args) -> int:
    from .analysis import analyze
    from .scenario import load_scenario
    sc = load_scenario(args.scenario)
    rep = analyze(sc, q=None if args.q is None else np.array(args.q))
    print(rep.text())
    return 0


def cmd_bench(args) -> int:
    from .bench import format_report, plot_steps, run_suite
    from .fsutil import atomic_write
    rep = run_suite(args.robot, quick=args.quick)
    print(format_report(rep))
    if args.json:
        atomic_write(args.json, json.dumps(rep, indent=2, sort_keys=True))
        print(f"wrote {args.json}")
    if args.plot:
        print(f"wrote {plot_steps(rep, Path(args.plot))}")
    if args.markdown:
        from .bench import write_markdown
        cmd = "mmgen bench --json bench.json --plot docs/figures/bench_steps.png --markdown BENCHMARKS.md"
        print(f"wrote {write_markdown(rep, Path(args.markdown), cmd)}")
    return 0


def add_commands(sub) -> None:
    p = sub.add_parser("compare", help="the paper's study: NTSMC vs CTC vs PID on one scenario")
    p.add_argument("--scenario", default="paper", help="paper | nominal | FILE.toml (default: paper)")
    p.add_argument("--out", help="output folder (default: results/SCENARIO)")
    p.add_argument("--json", action="store_true", help="print the results as JSON instead of tables")
    p.add_argument("--design-zeta", action="store_true",
                   help="add the row 'NTSMC, zeta by eq. 21' (on by default in the paper scenario)")
    p.add_argument("--backend", choices=("c", "casadi"), default="c",
                   help="compiled rollouts (default) or CasADi's virtual machine")
    p.set_defaults(func=cmd_compare)

    p = sub.add_parser("bench", help="mmgen beside Pinocchio, CasADi, sympy, numpy and python-control")
    p.add_argument("robot", nargs="?", default="mobile_manipulator")
    p.add_argument("--quick", action="store_true", help="fewer repeats and shorter horizons (a CI smoke run)")
    p.add_argument("--json", help="write the full report as JSON")
    p.add_argument("--plot", help="write the per-step bar chart (PNG)")
    p.add_argument("--markdown", help="write the report (BENCHMARKS.md) from this run's measurements")
    p.set_defaults(func=cmd_bench)

    p = sub.add_parser("analyze", help="closed-loop poles of CTC and PID on the linearised plant (python-control)")
    p.add_argument("--scenario", default="nominal")
    p.add_argument("--q", type=float, nargs="+", help="configuration to linearise at (default: the path start)")
    p.set_defaults(func=cmd_analyze)
