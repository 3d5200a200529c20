"""The study on the user's own robot: ROBOT for compare, analyze and tune, and scenarios sized for it.

The paper's numbers (2 kg payload, 2.5 kg design payload, 5 N disturbance,
a 0.8 m figure-eight) were made for the built-in mobile manipulator; on
another robot every one the scenario file does not set is sized for the
robot (mmgen/study/adapt.py). The checks are physical and use Pinocchio as
the independent model: the adapted loads are holdable within the effort
limits, the adapted reference stays within the joint limits and away from
singularities, the constants give the paper's numbers back on the paper's
robot, and the paper's scenario on the paper's robot is untouched.
"""

from __future__ import annotations

import dataclasses
import json
import re
import shlex
import subprocess
import sys
import sysconfig
from pathlib import Path

import numpy as np
import pytest
from pinref import PinRef

import mmgen
from mmgen import SpecError
from mmgen.controllers import CONTROLLERS
from mmgen.sim import resolve
from mmgen.study import adapt
from mmgen.study.adapt import adapt_scenario
from mmgen.study.scenario import NOMINAL, PAPER, load_scenario, load_scenario_fields

DATA = Path(__file__).parent / "data"
ROBOTS = Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix" / "share" / "example-robot-data" / "robots"
UR5 = ROBOTS / "ur_description" / "urdf" / "ur5_robot.urdf"
SEED = 20261218
SHORT = "duration = 1.0\n"


def cli(*args, cwd=None, timeout=900) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "mmgen", *map(str, args)], capture_output=True, text=True,
                          cwd=cwd, timeout=timeout)


def _robot(which: str):
    """The robot, how the CLI names it, and Pinocchio reading the same file (its end-effector frame)."""
    if which == "arm3":
        robot = mmgen.load_robot(DATA / "arm3.toml")
        return robot, [DATA / "arm3.toml"], PinRef(robot)
    if which == "rpr_arm":
        robot = mmgen.load_robot(DATA / "rpr_arm.urdf")
        return robot, [DATA / "rpr_arm.urdf"], PinRef(robot, (DATA / "rpr_arm.urdf").read_text(), frame="tool")
    if not UR5.is_file():
        pytest.skip("example-robot-data (a test dependency) is not installed")
    robot = mmgen.load_robot(UR5, ee="tool0")
    return robot, [UR5, "--ee", "tool0"], PinRef(robot, UR5.read_text(), frame="tool0")


@pytest.fixture(scope="module", params=["arm3", "rpr_arm", "ur5"])
def adapted(request):
    """Each robot with the paper scenario adapted to it (and the notes)."""
    robot, argv, pin = _robot(request.param)
    sc, notes = adapt_scenario(PAPER, robot)
    return request.param, robot, pin, sc, notes


def _efforts(robot) -> np.ndarray:
    return np.array([np.inf if j.limits.effort is None else j.limits.effort for j in robot.spec.joints])


# -- the constants: the paper's numbers on the paper's robot ---------------------------------------------------

def test_the_hold_constants_are_what_the_mobile_manipulators_limits_leave_by_pinocchio(mm_robot):
    """PAPER_HOLD_MASS and PAPER_HOLD_FORCE recomputed from Pinocchio's gravity and Jacobian of the built-in robot
    at the paper's q_rest: min over the joints of (effort - |g|) / (payload torque per kg), and / |J_i|."""
    pin = PinRef(mm_robot)
    q = np.array(PAPER.path.q_rest)
    g = pin.g(q)
    pin.set_params(mm_robot.layout.with_payload(mm_robot.params, 1.0))
    per_kg = pin.g(q) - g
    pin.set_params(mm_robot.params)
    col = np.linalg.norm(pin.jacobian(q), axis=0)
    left = _efforts(mm_robot) - np.abs(g)
    loaded = np.abs(per_kg) > 1e-9
    assert np.min(left[loaded] / np.abs(per_kg[loaded])) == pytest.approx(adapt.PAPER_HOLD_MASS, rel=1e-9)
    assert np.min(left / col) == pytest.approx(adapt.PAPER_HOLD_FORCE, rel=1e-9)
    assert adapt.load_scales(mm_robot, q) == pytest.approx((1.0, 1.0), rel=1e-9)
    # The moving mass of the fallback rule: the links' masses of the description.
    assert sum(j.link.mass for j in mm_robot.spec.joints) == pytest.approx(adapt.PAPER_MOVING_MASS)


def test_the_rules_give_the_paper_numbers_back_on_the_paper_robot(mm_robot):
    """The same robot under another name is not recognised as the paper's, so the rules run on it: from the
    paper's q_rest they give 2 kg, 2.5 kg and 5 N."""
    twin = mmgen.Robot(dataclasses.replace(mm_robot.spec, name="twin"))
    assert not adapt.is_paper_robot(twin)
    keep = {"path.q_rest", "path.amplitude", "initial.offset"}
    sc, notes = adapt_scenario(PAPER, twin, keep)
    assert sc.payload_mass == pytest.approx(2.0, rel=1e-12)
    assert sc.payload_design_mass == pytest.approx(2.5, rel=1e-12)
    assert sc.disturbance_amplitude == pytest.approx(5.0, rel=1e-12)
    assert sc.name == "paper-twin" and sc.path == PAPER.path and sc.initial_offset == PAPER.initial_offset
    assert any("kept as the scenario file sets them" in n for n in notes)


def test_the_paper_scenario_on_the_paper_robot_is_unchanged(mm_robot, tmp_path):
    """No adaptation on the built-in robot, from its name or its file; a file naming no robot stays as it was."""
    sc, notes = adapt_scenario(PAPER, mm_robot)
    assert sc is PAPER and notes == []
    by_path = mmgen.load_robot(Path(mmgen.__file__).parent / "model" / "robots" / "mobile_manipulator.toml")
    assert adapt_scenario(NOMINAL, by_path) == (NOMINAL, [])
    f = tmp_path / "s.toml"
    f.write_text(SHORT + "[payload]\nmass = 1.0\n")
    file_sc, fields = load_scenario_fields(f)
    assert fields == {"duration", "payload.mass"}
    assert adapt_scenario(file_sc, mm_robot, fields) == (load_scenario(f), [])
    from mmgen.cli.main import build_parser
    from mmgen.cli.study import study_inputs
    for argv in (["compare"], ["tune"], ["analyze", "--scenario", "paper"]):
        sc, robot, notes = study_inputs(build_parser().parse_args(argv))
        assert sc == PAPER and notes == [] and robot.name == "mobile_manipulator"


# -- adapted scenarios are physical -----------------------------------------------------------------------------

def test_the_adapted_loads_are_holdable_at_q_rest_by_pinocchio(adapted):
    """Gravity of the arm with the design payload, plus the eq. 23 force at its largest (sqrt(2) x amplitude) in
    the worst direction for each joint, stays within every effort limit at q_rest; and the loads are not zero."""
    name, robot, pin, sc, _ = adapted
    q = np.array(sc.path.q_rest)
    pin.set_params(robot.layout.with_payload(robot.params, sc.payload_design_mass))
    g = pin.g(q)
    pin.set_params(robot.params)
    col = np.linalg.norm(pin.jacobian(q), axis=0)
    worst = np.abs(g) + col * np.sqrt(2) * sc.disturbance_amplitude
    effort = _efforts(robot)
    assert np.all(worst <= effort), (name, worst, effort)
    assert 0 < sc.payload_mass < sc.payload_design_mass and sc.disturbance_amplitude > 0
    assert sc.payload_design_mass == pytest.approx(1.25 * sc.payload_mass)
    # The payload is the paper's share (2 kg of 15.86 kg) of the heaviest payload held by the bound
    # |g_i| + m |dg_i/dm| <= effort_i, which the limiting joint meets with equality.
    pin.set_params(robot.layout.with_payload(robot.params, 1.0))
    per_kg = pin.g(q) - pin_g0(pin, robot, q)
    pin.set_params(robot.params)
    m = sc.payload_mass * adapt.PAPER_HOLD_MASS / 2.0
    slack = np.abs(pin.g(q)) + m * np.abs(per_kg) - effort
    assert np.max(slack[np.isfinite(slack)]) == pytest.approx(0.0, abs=1e-9 * np.max(effort[np.isfinite(effort)]))


def pin_g0(pin, robot, q):
    pin.set_params(robot.params)
    return pin.g(q)


def test_the_adapted_reference_stays_in_the_limits_and_away_from_singularities(adapted):
    """Resolved again here: every sample within each joint's position limits, fk on the path, and the position
    Jacobian by Pinocchio keeps full rank along the whole reference."""
    name, robot, pin, sc, notes = adapted
    ref = resolve(robot.registry("inputs"), robot.params, sc.path, sc.dt)
    assert ref.breakdown is None and ref.fk_error < 1e-6, (name, ref.breakdown, ref.fk_error)
    for i, j in enumerate(robot.spec.joints):
        if j.limits.lower is not None:
            assert ref.q[:, i].min() >= j.limits.lower, (name, j.name)
        if j.limits.upper is not None:
            assert ref.q[:, i].max() <= j.limits.upper, (name, j.name)
    sigma = [np.linalg.svd(pin.jacobian(q), compute_uv=False)[-1] for q in ref.q[::200]]
    assert min(sigma) > 1e-3, (name, min(sigma))  # m per rad or m: far from losing rank
    assert np.max(np.abs(ref.p - ref.p[0]), axis=0) == pytest.approx(sc.path.amplitude, rel=1e-3)
    assert sc.name == f"paper-{robot.name}" and sc.robot == str(robot.spec.source)
    assert notes[0].startswith(f"scenario 'paper' adapted to robot '{robot.name}' ({robot.n} joints)")


def test_the_adapted_posture_is_more_manipulable_than_fresh_postures(adapted):
    """sqrt(det(J J^T)) by Pinocchio at q_rest beats 95 % of 200 fresh postures drawn from the same central
    region with another seed."""
    name, robot, pin, sc, _ = adapted
    lo = np.array([-1.0 if j.limits.lower is None else j.limits.lower for j in robot.spec.joints])
    hi = np.array([1.0 if j.limits.upper is None else j.limits.upper for j in robot.spec.joints])
    rng = np.random.default_rng(SEED)
    fresh = (lo + hi) / 2 + adapt.CENTRAL * (hi - lo) / 2 * rng.uniform(-1, 1, (200, robot.n))

    def w(q):
        J = pin.jacobian(q)
        return np.sqrt(np.linalg.det(J @ J.T))

    assert w(np.array(sc.path.q_rest)) >= np.quantile([w(q) for q in fresh], 0.95), name


def test_the_initial_offset_has_the_papers_magnitudes_and_starts_within_the_limits(adapted):
    name, robot, _, sc, _ = adapted
    off, q0 = np.abs(sc.initial_offset), np.array(sc.path.q_rest) + np.array(sc.initial_offset)
    assert len(off) == robot.n and np.all((off == 0.01) | (off == 0.02)), (name, off)
    for i, j in enumerate(robot.spec.joints):
        assert (j.limits.lower is None or q0[i] >= j.limits.lower) and (j.limits.upper is None or
                                                                         q0[i] <= j.limits.upper), (name, j.name)


def test_the_nominal_scenario_stays_free_of_payload_and_disturbance():
    robot = mmgen.load_robot(DATA / "arm3.toml")
    sc, _ = adapt_scenario(dataclasses.replace(NOMINAL, duration=1.0,
                                               path=dataclasses.replace(NOMINAL.path, duration=1.0)), robot)
    assert (sc.payload_mass, sc.payload_design_mass, sc.disturbance_amplitude) == (0.0, 0.0, 0.0)
    assert sc.name == "nominal-arm3" and len(sc.path.q_rest) == 3


# -- scenario files: what they set is kept -----------------------------------------------------------------------

def test_the_fields_a_file_sets_are_kept_and_the_rest_sized(tmp_path):
    robot = mmgen.load_robot(DATA / "arm3.toml")
    f = tmp_path / "mine.toml"
    f.write_text(f'robot = "{DATA / "arm3.toml"}"\n' + SHORT + "[payload]\nmass = 0.05\n"
                 "[path]\namplitude = [0.02, 0.01, 0.005]\n")
    sc, fields = load_scenario_fields(f)
    assert fields == {"robot", "duration", "payload.mass", "path.amplitude"}
    out, notes = adapt_scenario(sc, robot, fields)
    assert out.payload_mass == 0.05 and out.path.amplitude == (0.02, 0.01, 0.005)
    auto, _ = adapt_scenario(PAPER, robot)
    # Design payload: max(scaled 2.5 kg, the file's mass), as max(2.5 kg, mass) on the paper's robot.
    assert out.payload_design_mass == pytest.approx(auto.payload_design_mass)
    assert out.disturbance_amplitude == pytest.approx(auto.disturbance_amplitude)
    assert out.path.q_rest == auto.path.q_rest and out.name == "paper-arm3" and out.duration == 1.0
    assert "kept as the scenario file sets them: path.amplitude, payload.mass" in notes[-1]
    # A deprecated key counts as its new name.
    f.write_text(SHORT + "[payload]\nrelease_s = 0.4\n")
    with pytest.warns(DeprecationWarning):
        assert load_scenario_fields(f)[1] == {"duration", "payload.release_fraction"}


def test_a_path_too_large_for_the_arm_is_halved_until_it_fits():
    """From a nearly straight elbow the first try leaves arm3's 0.4 m reach; the halved path stays inside the
    sphere of 0.4 m about the shoulder (geometry, not the checks' word)."""
    robot = mmgen.load_robot(DATA / "arm3.toml")
    sc = dataclasses.replace(PAPER, path=dataclasses.replace(PAPER.path, q_rest=(0.0, 0.3, 0.5)))
    out, notes = adapt_scenario(sc, robot, {"path.q_rest"})
    assert any("halved" in n for n in notes) and any(n.strip().startswith("refused:") for n in notes), notes
    ref = resolve(robot.registry("inputs"), robot.params, out.path, out.dt)
    assert np.max(np.linalg.norm(ref.p - [0.0, 0.0, 0.1], axis=1)) < 0.4
    assert ref.breakdown is None


def test_a_start_posture_beyond_the_limits_is_refused_naming_the_robot():
    robot = mmgen.load_robot(DATA / "arm3.toml")
    sc = dataclasses.replace(PAPER, path=dataclasses.replace(PAPER.path, q_rest=(0.0, 0.5, 2.7)))
    with pytest.raises(SpecError, match=r"path.q_rest: scenario 'paper' adapted to robot 'arm3': .*elbow"):
        adapt_scenario(sc, robot, {"path.q_rest"})


# -- the command line ----------------------------------------------------------------------------------------------

def test_compare_on_arm3_runs_end_to_end_and_prints_the_adaptation_first(tmp_path):
    (tmp_path / "short.toml").write_text(SHORT)
    r = cli("compare", DATA / "arm3.toml", "--scenario", "short.toml", "--no-figures", "--no-series", "--backend",
            "casadi", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("scenario 'paper' adapted to robot 'arm3' (3 joints), as 'paper-arm3'"), r.stdout
    assert "payload.mass" in r.stdout and "path.q_rest" in r.stdout
    assert "mmgen: note: no tuned gains for scenario 'paper-arm3'" in r.stderr
    res = json.loads((tmp_path / "results" / "paper-arm3" / "results.json").read_text())
    sc, _ = adapt_scenario(load_scenario(tmp_path / "short.toml"), mmgen.load_robot(DATA / "arm3.toml"),
                           {"duration"})
    assert res["scenario"]["payload_mass"] == pytest.approx(sc.payload_mass, rel=1e-12)
    assert res["scenario"]["robot"].endswith("arm3.toml") and len(res["joint_names"]) == 3
    assert {run["rule"] for run in res["runs"]} == {"paper"}
    assert not any(run.get("diverged") for run in res["runs"])


def test_the_paper_scenario_on_arm3_drops_the_shipped_tuned_gains_saying_why(tmp_path, capsys):
    from mmgen.cli import main
    (tmp_path / "short.toml").write_text(SHORT)
    code = main(["analyze", str(DATA / "arm3.toml")])
    out = capsys.readouterr().out
    assert code == 0 and out.startswith("scenario 'nominal' adapted to robot 'arm3'"), out
    assert "shoulder" in out  # the analysis of the arm's own joints
    # The shipped tuned file has 7 gains per joint: refused before any run, naming the gain and both robots.
    tuned = Path(mmgen.__file__).parent / "study" / "tuned" / "paper.toml"
    code = main(["compare", str(DATA / "arm3.toml"), "--scenario", str(tmp_path / "short.toml"), "--tuned",
                 str(tuned), "--out", str(tmp_path / "o"), "--backend", "casadi"])
    err = capsys.readouterr().err
    assert code == 3 and re.search(r"paper.toml: ntsmc.beta: has 7 entries, .*robot 'arm3' has 3 joints", err), err


def test_urdf_options_reach_the_robot(capsys):
    """--ee wrist makes the end effector the link 'wrist': fk is Pinocchio's position of that frame. --ee fore, a
    frame on the elbow's axis, leaves 2 directions of motion: refused before any run, naming the end effector."""
    from mmgen.cli import main
    from mmgen.cli.main import build_parser
    from mmgen.cli.study import robot_arguments, study_inputs
    args = build_parser().parse_args(["compare", str(DATA / "rpr_arm.urdf"), "--ee", "wrist", "--scenario",
                                      "nominal"])
    sc, robot, notes = study_inputs(args)
    pin = PinRef(robot, (DATA / "rpr_arm.urdf").read_text(), frame="wrist")
    q = np.random.default_rng(SEED).uniform(-0.5, 0.5, robot.n)
    fk = np.asarray(robot.dynamics(backend="casadi").fk(q)).ravel()
    assert np.allclose(fk, pin.fk(q), atol=1e-9)
    assert robot_arguments(args) == [str(DATA / "rpr_arm.urdf"), "--ee", "wrist"]
    assert sc.name == "nominal-rpr_arm" and notes
    code = main(["compare", str(DATA / "rpr_arm.urdf"), "--ee", "fore", "--scenario", "nominal", "--backend", "casadi"])
    err = capsys.readouterr().err
    assert code == 3 and re.search(r"rpr_arm.urdf: end_effector: .*fewer than 3 directions .*rank 2", err), err


def test_tune_on_arm3_then_compare_as_it_suggests(tmp_path):
    """A tiny tuning of CTC on arm3; the compare command it prints names the robot and runs with the tuned rule."""
    (tmp_path / "short.toml").write_text(SHORT)
    r = cli("-q", "tune", DATA / "arm3.toml", "--scenario", "short.toml", "--controller", "ctc", "--budget", "2",
            "--conditions", "1", "--backend", "casadi", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("scenario 'paper' adapted to robot 'arm3'") and (tmp_path / "tuned-paper-arm3.toml")\
        .is_file(), r.stdout
    others = ", ".join(c for c in CONTROLLERS if c != "ctc")
    m = re.search(rf"compare with: (mmgen compare [^\n(]*?)\s+\(({others}): not in the file", r.stdout)
    assert m and str(DATA / "arm3.toml") in m.group(1), r.stdout
    r = subprocess.run([sys.executable, "-m", *shlex.split(m.group(1)), "--out", "out", "--backend", "casadi",
                        "--no-figures", "--no-series"], capture_output=True, text=True, cwd=tmp_path, timeout=900)
    assert r.returncode == 0, r.stderr
    runs = json.loads((tmp_path / "out" / "results.json").read_text())["runs"]
    assert "CTC [tuned]" in {run["label"] for run in runs}


# -- sweeps on the user's robot -----------------------------------------------------------------------------------

def test_the_builtin_sweep_on_another_robot_scales_its_payload_axis_and_leaves_out_the_tuned_rule():
    """paper-ranges on arm3: the payload axis (0-2.5 kg on the mobile manipulator) scaled by the same factor as the
    scenario's payload, so that the adapted payload (2 kg's share) is the axis value that 2 kg was; the tuned rule
    (the shipped gains are the mobile manipulator's) left out, and the plan says so."""
    from mmgen.study.sweep import BUILTIN_SWEEPS, plan
    robot = mmgen.load_robot(DATA / "arm3.toml")
    spec = BUILTIN_SWEEPS["paper-ranges"]
    pl = plan(spec, robot)
    mass_scale, _ = adapt.load_scales(robot, np.asarray(pl.base.path.q_rest, float))
    (payload,) = [a for a in pl.spec.axes if a.name == "payload_mass"]
    (orig,) = [a for a in spec.axes if a.name == "payload_mass"]
    np.testing.assert_allclose(payload.values, np.asarray(orig.values) * mass_scale, rtol=1e-12)
    assert pl.base.payload_mass == pytest.approx(2.0 * mass_scale, rel=1e-9)  # the same rule as the scenario's
    assert payload.values[-1] < 0.5  # a 0.4 m arm with 3-5 N m joints: well under the 2.5 kg of the original
    assert pl.spec.rules == ("paper",) and {r.rule for r in pl.runs} == {"paper"}
    assert any("tuned rule is left out" in n for n in pl.notes) and any("payload_mass" in n for n in pl.notes)
    assert pl.base.name == "paper-arm3"


def test_mmgen_sweep_on_a_robot_keeps_a_sweep_files_own_values_and_names_its_folder(tmp_path):
    (tmp_path / "short.toml").write_text('name = "short"\nduration = 0.3\n')
    (tmp_path / "tiny.toml").write_text('name = "tiny"\nscenario = "short.toml"\nrules = ["paper"]\n'
                                        '[axes.payload_mass]\nvalues = [0.0, 0.05]\n')
    r = cli("sweep", tmp_path / "tiny.toml", DATA / "arm3.toml", "--workers", "1", cwd=tmp_path)
    assert r.returncode == 0, r.stderr[-3000:]
    assert "adapted to robot 'arm3'" in r.stderr
    import csv
    with open(tmp_path / "results" / "sweep-tiny-arm3" / "runs.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert {row["payload_mass"] for row in rows} == {"0.0", "0.05"}  # a sweep file's own axis values stay
    assert {row["diverged"] for row in rows} == {"0"}
