"""Tuning rules: equal bandwidth by the formula, equal nominal tracking by root finding."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from mmgen.controllers import CONTROLLERS, CTCGains, NTSMCGains, PIDGains, analyze
from mmgen.study import PAPER, compare, prepare
from mmgen.study.conditions import designed_gains
from mmgen.study.metrics import task_indices
from mmgen.study.rules import (
    EQUAL_NOMINAL_RTOL,
    RULES,
    equal_bandwidth_gains,
    match_nominal,
    nominal_version,
    rms_norm,
    scaled_baseline,
)


def test_equal_bandwidth_gives_the_baselines_the_layer_stiffness():
    n = 3
    sc = dataclasses.replace(PAPER, ntsmc=NTSMCGains(phi=0.01))
    gains = equal_bandwidth_gains(sc, n, {"zeta_designed": [1.0, 10.0, 100.0]})
    ctc, pid = gains["ctc"], gains["pid"]
    k2 = np.array([100.0, 1000.0, 10000.0])
    np.testing.assert_allclose(ctc.k2, k2)
    np.testing.assert_allclose(ctc.k1, 2 * np.sqrt(k2))  # critically damped: s^2 + 2 w s + w^2
    w = np.sqrt(k2)
    # PID's three poles at -w: (s + w)^3 = s^3 + 3 w s^2 + 3 w^2 s + w^3
    for i in range(n):
        np.testing.assert_allclose(np.roots([1, pid.kd[i], pid.kp[i], pid.ki[i]]), -w[i], rtol=1e-4)


def test_frequency_scaling_scales_every_closed_loop_pole(mm_robot):
    """python-control on the linearised loop: poles of the scaled gains are c times the printed ones."""
    reg = mm_robot.registry(controllers=True)
    q = np.asarray(PAPER.path.q_rest)
    c = 3.0
    base = analyze(reg, q, mm_robot.params, CTCGains(), PIDGains())
    scaled = analyze(reg, q, mm_robot.params, scaled_baseline(CTCGains(), c), scaled_baseline(PIDGains(), c))
    def ordered(p):  # conjugate pairs in a fixed order despite round-off
        return p[np.lexsort((np.round(p.imag, 6), np.round(p.real, 6)))]

    for label in ("CTC", "PID (scaled)"):
        np.testing.assert_allclose(ordered(scaled.rows[label][0]), ordered(c * base.rows[label][0]),
                                   rtol=1e-6, atol=1e-9)


def test_match_nominal_finds_a_known_scale_and_flags_an_unreachable_target():
    c, rms, ok = match_nominal(lambda c: 0.1 / c, 0.01)
    assert ok and c == pytest.approx(10.0, rel=1e-3) and rms == pytest.approx(0.01, rel=1e-3)
    c, rms, ok = match_nominal(lambda c: 1.0 + 0.0 * c, 0.01)  # no scale helps
    assert not ok


@pytest.fixture(scope="module")
def all_rules(mm_robot):
    return compare(PAPER, mm_robot, rules=tuple(r for r in RULES if r != "tuned"))  # README's rules table


def test_equal_nominal_matches_the_designed_ntsmc_within_tolerance(mm_robot, all_rules):
    sc = PAPER
    P = prepare(sc, mm_robot)
    runs = [r for r in all_rules.runs if r.rule == "equal-nominal"]
    assert len(runs) == len(CONTROLLERS) - 1  # every baseline
    nom = nominal_version(sc)
    PN = prepare(nom, mm_robot)

    def nominal_rms(ctrl, gains):
        roll = PN.sim.run(ctrl, x0=PN.x0, ref=PN.R, noise=PN.noise, payload=PN.payload, p_true=PN.p_true,
                          p_nom=mm_robot.params, gains=np.asarray(gains), env=PN.env, limits=PN.limits)
        return rms_norm(task_indices(roll.t, PN.ref.p[:nom.steps] - roll.ee))

    target = nominal_rms("ntsmc", designed_gains(sc, P.eq21).to_vector(mm_robot.n))
    matched = [r for r in runs if r.calibration["matched"]]
    assert matched, [r.calibration for r in runs]
    for r in matched:  # an independent rollout with the calibrated gains
        assert abs(nominal_rms(r.controller, r.gains) / target - 1) <= EQUAL_NOMINAL_RTOL, r.label
    for r in runs:
        assert r.calibration["target_nominal_rms"] == pytest.approx(target, rel=1e-9)


def test_every_table_names_its_rule_and_the_readme_tables_are_this_run(all_rules):
    from test_experiment import _readme_block

    from mmgen.study.report import markdown_tables, result_dict
    assert {r.rule for r in all_rules.runs} == set(RULES) - {"tuned"}
    assert all(r.label.endswith(f"[{r.rule}]") for r in all_rules.runs if r.rule != "paper")
    assert all(run["rule"] for run in result_dict(all_rules)["runs"])
    shown = 0
    for key, body in markdown_tables(all_rules).items():
        got = _readme_block(key)
        if got is not None:
            shown += 1
            assert got == body, f"README block {key} is stale: run `mmgen compare --rule ... --markdown README.md`"
    if not shown:
        pytest.skip("no README.md with result regions (tests run outside the repository)")


def test_match_nominal_survives_diverging_calibration_runs():
    from mmgen.sim import SimulationDiverged

    def run_rms(c):
        if c > 30:
            raise SimulationDiverged("too stiff")
        return 0.1 / c

    c, rms, ok = match_nominal(run_rms, 0.01)
    assert ok and c == pytest.approx(10.0, rel=1e-3)
    c, rms, ok = match_nominal(run_rms, 1e-4)  # needs c = 1000: beyond where runs survive
    assert not ok
