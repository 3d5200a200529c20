"""The main job: the paper scenario end to end, scenario files, the analysis."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from mmgen import SpecError, load_robot
from mmgen.controllers import CONTROLLERS, CTCGains, NTSMCGains, PIDGains
from mmgen.study import DESIGNED, compare, write_outputs
from mmgen.study.scenario import NOMINAL, PAPER, load_scenario

AXES, KINDS, CONVENTIONS = "xyz", ("RMS", "IAE", "ITAE"), ("continuous", "paper")


@pytest.fixture(scope="module")
def paper():
    """The run `mmgen compare` makes by default: the paper rule and the shipped tuned gains."""
    from mmgen.study.rules import builtin_tuned
    from mmgen.study.tune import load_tuned
    return compare(PAPER, load_robot(PAPER.robot), rules=("paper", "tuned"),
                   tuned=load_tuned(builtin_tuned("paper"), PAPER))


def _run(res, label):
    (r,) = [r for r in res.runs if r.label == label]
    return r


def test_designed_ntsmc_beats_both_baselines_everywhere(paper):
    d = _run(paper, DESIGNED)
    ctc, pid = _run(paper, "CTC"), _run(paper, "PID (scaled)")
    assert d.diverged is None
    for conv in CONVENTIONS:
        for a in AXES:
            for k in KINDS:
                mine = d.indices[a][conv][k]
                for other in (ctc, pid):
                    if other.diverged is None:
                        assert mine < other.indices[a][conv][k], (conv, a, k, other.label)
            best = min(o.indices[a][conv]["RMS"] for o in (ctc, pid) if o.diverged is None)
            assert d.indices[a][conv]["RMS"] * 10 <= best, (conv, a)


def test_designed_zeta_meets_the_sliding_condition_along_the_run(paper):
    """The envelope bound is evaluated on reference samples; the run's own states,
    payload and force (a separate evaluation) must stay inside it."""
    d = _run(paper, DESIGNED)
    assert max(d.eq21_observed_ratio) < 1.0


def test_sliding_variables_reach_the_layer_and_the_error_stays_within_the_notes_bound(paper):
    d = _run(paper, DESIGNED)
    bl = d.boundary_layer
    assert all(t is not None and t < PAPER.duration / 2 for t in bl["reach_time"])
    assert bl["fraction_inside_after_reaching"] > 0.99
    for e, b in zip(bl["max_abs_e_settled"], bl["bound"]):
        assert e <= b, (bl["max_abs_e_settled"], bl["bound"])


def test_outputs_are_written(paper, tmp_path):
    paths = write_outputs(paper, tmp_path)
    names = {p.name for p in paths}
    assert {"results.json", "table.csv", "runs.csv", "path3d.png", "error_norm.png", "torques.png", "sliding.png",
            "limits.png"} <= names
    import csv
    with open(tmp_path / "runs.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert [r["label"] for r in rows] == [r.label for r in paper.runs]
    assert float(rows[0]["x_RMS"]) == pytest.approx(paper.runs[0].indices["x"]["continuous"]["RMS"])
    assert float(rows[0]["x_RMS_paper"]) == pytest.approx(paper.runs[0].indices["x"]["paper"]["RMS"])
    # The shared schema (a sweep's table has the same columns, in the same order, between key/point and wall time).
    from mmgen.study.runs_table import RUN_COLUMNS
    from mmgen.study.sweep import COLUMNS
    assert list(rows[0])[:len(RUN_COLUMNS)] == RUN_COLUMNS == COLUMNS[2:-1]
    assert {r["diverged"] for r in rows} == {"0"}
    assert float(rows[0]["payload_mass"]) == paper.scenario.payload_mass
    rms = [paper.runs[0].indices[a]["continuous"]["RMS"] for a in "xyz"]
    assert float(rows[0]["rms_norm"]) == pytest.approx(float(np.sqrt(np.sum(np.square(rms)))))
    assert (tmp_path / "error_norm.png").stat().st_size > 10_000


def test_nominal_scenario_runs_every_controller(tmp_path):
    res = compare(NOMINAL, load_robot(NOMINAL.robot))
    assert [r.label for r in res.runs] == ["NTSMC", "CTC", "PID (scaled)", "SMC"]
    assert all(r.diverged is None for r in res.runs)
    # Exact model, no disturbance: the 2 cm initial offset decays (poles at
    # -2.28 +- 1.06j) down to what the 1 ms zero-order hold leaves (torque held
    # while the path moves at up to ~0.5 m/s: of order 1e-4 m).
    roll = _run(res, "CTC").rollout
    err = np.linalg.norm(roll.ee_ref - roll.ee, axis=1)
    assert err[0] > 0.01
    assert err[roll.t > 15.0].max() < 1e-3
    assert err[-1] < 1e-4  # at rest again


BAD_SCENARIOS = [
    ("duration = -1.0", "duration", "positive"),
    ("[uncertainty]\nmode = \"sometimes\"", "uncertainty.mode", "unknown mode"),
    ("[uncertainty]\nrange = 1.5", "uncertainty.range", "[0, 1)"),
    ("[ntsmc]\np = 4", "ntsmc.p", "odd"),
    ("[ntsmc]\np = 7\nq = 3", "ntsmc.p", "p/q < 2"),
    ("[payload]\nrelease_fraction = 2.0", "payload.release_fraction", "[0, 1]"),
    ("[pid]\nform = \"fancy\"", "pid.form", "scaled"),
    ("[noise]\nq_std = -1.0", "noise.q_std", ">= 0"),
    ("substeps = 0", "substeps", "integer in [1, 64]"),
    ("[disturbance]\nfrequency_range = [2.0, 1.0]", "disturbance.frequency_range", "low <= high"),
    ("colour = \"red\"", "colour", "unknown key"),
    ("[design]\nmargin = 0.5", "design.margin", ">= 1"),
    # Gains: the signs of mmgen.controllers.gains.GAIN_RULES, finite, one number or one per joint.
    ("[ctc]\nk1 = -4.56", "ctc.k1", "must be > 0"),
    ("[ctc]\nk2 = 0.0", "ctc.k2", "must be > 0"),
    ("[pid]\nkp = -6.5", "pid.kp", "must be > 0"),
    ("[pid]\nki = -3.5", "pid.ki", "must be >= 0"),
    ("[pid]\nkd = [1.25, -1.25]", "pid.kd", "at index 1"),
    ("[pid]\nkp = inf", "pid.kp", "finite"),
    ("[ntsmc]\nbeta = 0.0", "ntsmc.beta", "must be > 0"),
    ("[ntsmc]\nzeta = [15.0, -1.0, 15.0]", "ntsmc.zeta", "must be >= 0"),
    ("[ntsmc]\nphi = -0.009", "ntsmc.phi", "must be > 0"),
    ("[ctc]\nk1 = []", "ctc.k1", "empty"),
]


@pytest.mark.parametrize("text,field,rule", BAD_SCENARIOS, ids=[b[1] for b in BAD_SCENARIOS])
def test_bad_scenario_files(tmp_path, text, field, rule):
    path = tmp_path / "bad.toml"
    path.write_text(text + "\n")
    with pytest.raises(SpecError) as exc:
        load_scenario(path)
    msg = str(exc.value)
    assert msg.startswith(str(path)) and field in msg and rule in msg, msg


def test_zero_gains_are_accepted_where_the_law_keeps_its_meaning(tmp_path):
    """ki = 0 is a PD controller, kd = 0 drops the derivative term, zeta = 0 leaves NTSMC's equivalent control."""
    path = tmp_path / "zeros.toml"
    path.write_text("[pid]\nki = 0.0\nkd = [0.0, 1, 1, 1, 1, 1, 1]\n[ntsmc]\nzeta = 0.0\n")
    sc = load_scenario(path)
    assert sc.pid.ki == 0.0 and sc.pid.kd[0] == 0.0 and sc.ntsmc.zeta == 0.0
    assert sc.pid.to_vector(7)[7:14].tolist() == [0.0] * 7


@pytest.mark.parametrize("make,match", [
    (lambda: CTCGains(k1=-4.56), r"CTCGains\.k1: must be > 0 .*got -4\.56"),
    (lambda: CTCGains(k2=(1.0, 2.0, float("nan"))), r"CTCGains\.k2: must be finite, got nan at index 2"),
    (lambda: PIDGains(kp=0.0), r"PIDGains\.kp: must be > 0"),
    (lambda: PIDGains(kd=np.array([1.0, -1.25])), r"PIDGains\.kd: must be >= 0 .*at index 1"),
    (lambda: PIDGains(ki="fast"), r"PIDGains\.ki: must be a number"),
    (lambda: NTSMCGains(phi=0.0), r"NTSMCGains\.phi: must be > 0"),
    (lambda: NTSMCGains(beta=np.ones((2, 7))), r"NTSMCGains\.beta: .*flat sequence"),
    (lambda: replace(PIDGains(), ki=-1.0), r"PIDGains\.ki: must be >= 0"),
    (lambda: replace(CTCGains(), k1=()), r"CTCGains\.k1: .*empty"),
], ids=["ctc-k1-negative", "ctc-k2-nan", "pid-kp-zero", "pid-kd-entry", "pid-ki-text", "ntsmc-phi-zero",
        "ntsmc-beta-2d", "replace-pid-ki", "replace-ctc-empty"])
def test_gain_sets_refuse_bad_values_in_the_python_api(make, match):
    with pytest.raises(ValueError, match=match):
        make()


def test_gain_sets_accept_their_limits_and_lengths_are_checked_against_n():
    assert PIDGains(ki=0.0, kd=0.0).to_vector(2).tolist() == [6.5, 6.5, 0.0, 0.0, 0.0, 0.0, 1.0]
    assert NTSMCGains(zeta=0.0).to_vector(1)[1] == 0.0
    with pytest.raises(ValueError, match="k1 must be a scalar or have 7 entries"):
        CTCGains(k1=(1.0, 2.0)).to_vector(7)


@pytest.mark.parametrize("table,field,rule", [
    ("[ctc]\nk1 = -4.56\nk2 = 6.32\n", "ctc.k1", "must be > 0"),
    ("[ntsmc]\nbeta = 8.0\nzeta = 15.0\nphi = 0.0\n", "ntsmc.phi", "must be > 0"),
    ("[pid]\nkp = [6.5, 6.5, -6.5, 6.5, 6.5, 6.5, 6.5]\nki = 3.5\nkd = 1.25\n", "pid.kp", "at index 2"),
], ids=["ctc-k1", "ntsmc-phi", "pid-kp-entry"])
def test_a_tuned_file_with_a_bad_gain_is_refused_naming_file_and_field(tmp_path, table, field, rule):
    from mmgen.study.tune import load_tuned
    path = tmp_path / "tuned.toml"
    path.write_text('format = "mmgen-tuned/1"\nscenario = "paper"\n' + table)
    with pytest.raises(SpecError) as exc:
        load_tuned(path, PAPER)
    msg = str(exc.value)
    assert msg.startswith(f"{path}: {field}: ") and rule in msg, msg


def test_scenario_vector_lengths_checked_against_the_robot(tmp_path):
    from mmgen.study.scenario import check_against_robot
    path = tmp_path / "short.toml"
    path.write_text("[initial]\noffset = [0.1, 0.2]\n")
    with pytest.raises(SpecError, match=r"initial.offset: must have 7 entries"):
        check_against_robot(load_scenario(path), 7)


def test_analysis_gives_the_ctc_poles():
    from mmgen.controllers import analyze
    robot = load_robot(NOMINAL.robot)
    rep = analyze(robot.registry(controllers=True), NOMINAL.path.q_rest, robot.params, NOMINAL.ctc, NOMINAL.pid)
    poles, wn, zeta = rep.rows["CTC"]
    # s^2 + K1 s + K2 on every joint, K1 = 4.56, K2 = 6.32.
    np.testing.assert_allclose(np.sort(wn), np.full(14, np.sqrt(6.32)), rtol=1e-6)
    np.testing.assert_allclose(zeta, 4.56 / (2 * np.sqrt(6.32)), rtol=1e-6)
    assert np.all(rep.rows["PID (scaled)"][0].real < 0)


def _readme_block(key: str) -> str | None:
    from pathlib import Path
    readme = Path(__file__).resolve().parents[1] / "README.md"
    if not readme.exists():
        return None
    text = readme.read_text()
    start, end = f"<!-- mmgen:{key} -->\n", f"\n<!-- /mmgen:{key} -->"
    if start not in text:
        return None
    return text.split(start, 1)[1].split(end, 1)[0]


def test_readme_result_tables_are_this_run(paper):
    """README's tables are written by `mmgen compare --markdown README.md`, never typed: they match a fresh run."""
    from mmgen.study.report import markdown_tables
    blocks = markdown_tables(paper)
    assert {"paper:continuous", "paper:paper", "paper:eq21", "paper:limits", "paper:summary"} <= set(blocks)
    for key, body in blocks.items():
        got = _readme_block(key)
        if got is None:
            pytest.skip("no README.md with result regions (tests run outside the repository)")
        assert got == body, f"README block {key} is stale: run `mmgen compare --markdown README.md`"


def test_limits_are_on_in_the_paper_scenario_and_reported(paper):
    for r in paper.runs:
        assert r.limits is not None and len(r.limits["saturated_percent"]) == 7
    ntsmc = _run(paper, "NTSMC")
    # The paper's gains command more than the base's 400 N: the plant gets at most that.
    assert ntsmc.limits["max_peak_tau_over_limit"] > 1
    assert np.all(np.abs(ntsmc.rollout.tau_applied) <= ntsmc.rollout.effort[None, :] + 1e-9)


def test_each_run_is_written_as_an_npz_numpy_reads(paper, tmp_path):
    from mmgen.study.report import NPZ_FIELDS, run_file_name
    write_outputs(paper, tmp_path)
    for r in paper.runs:
        with np.load(tmp_path / run_file_name(r.label)) as z:
            assert set(NPZ_FIELDS) <= set(z.files) and str(z["label"]) == r.label
            np.testing.assert_array_equal(z["tau"], r.rollout.tau)
            assert z["q"].shape == (PAPER.steps, 7)


def test_the_default_comparison_runs_paper_and_tuned_gains_with_limits_on(paper):
    from mmgen.study.rules import builtin_tuned
    from mmgen.study.tune import load_tuned
    shipped = load_tuned(builtin_tuned("paper"), PAPER)
    tuned = [r for r in paper.runs if r.rule == "tuned"]
    assert [r.controller for r in tuned] == list(CONTROLLERS)
    for r in tuned:
        np.testing.assert_array_equal(r.gains, shipped[r.controller].to_vector(7))
        assert r.limits is not None and not r.diverged
    assert PAPER.saturation and PAPER.end_stops
