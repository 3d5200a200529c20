"""The controller registry as a seam: a controller defined here, outside mmgen, registered once, goes through the
robot's registry, the generated C and its header, the compiled closed loop and its gradients, and the study
(compare under every rule, tune, sweep, the tuned-gains file), with no change to mmgen; and no module below or in
the study branches on a controller's name.

Its law is PD with gravity compensation on each joint's own inertia, tau = diag(M(q)) (Kp e + Kd edot) + g(q):
on the exact model a set point is reached with zero steady error (the PD term alone holds the joints once g is
cancelled), which the closed loop must show; the law itself is checked against the formula evaluated on
Pinocchio's mass matrix and gravity vector. Its start rule is a double pole at the eq. 21 design's layer
stiffness w^2 = zeta / phi (Kp = w^2, Kd = 2 w), checked against that formula.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

import casadi as ca
import numpy as np
import pytest

import mmgen
from mmgen.controllers import per_joint
from mmgen.controllers.registry import CONTROLLERS, ControllerSpec, controller_spec, register, unregister
from mmgen.model.environment import Environment


class PDParts(NamedTuple):
    kp: object
    kd: object


@dataclass(frozen=True)
class PDGains:
    """Kp (1/s^2) and Kd (1/s), acceleration gains per joint or one for all."""

    kp: object = 400    # an integer default: still a gain key (a number or one per joint) in scenario files
    kd: object = 36.0

    @staticmethod
    def size(n: int) -> int:
        return 2 * n

    def to_vector(self, n: int) -> np.ndarray:
        return np.concatenate([per_joint(self.kp, n, "kp"), per_joint(self.kd, n, "kd")])

    @staticmethod
    def unpack(v, n: int) -> PDParts:
        return PDParts(v[:n], v[n:2 * n])

    @classmethod
    def from_vector(cls, v, n: int) -> "PDGains":
        v = np.asarray(v, float)
        return cls(tuple(v[:n]), tuple(v[n:2 * n]))


def pd_gravity(T, gains, n):
    g = PDGains.unpack(gains, n)
    M = T.M
    inertia = np.diag(M) if isinstance(M, np.ndarray) else ca.diag(M)
    return inertia * (g.kp * T.e + g.kd * T.ed) + T.grav


def pd_start(D):
    w = np.sqrt(D.stiffness)
    return PDGains(kp=tuple(w ** 2), kd=tuple(2 * w))


SPEC = ControllerSpec(name="pd_gravity", label="PD+g", gains=PDGains, inputs=("q", "qd", "q_d", "qd_d", "p"),
                      law=pd_gravity, doc="PD with gravity compensation (a test's plug-in).",
                      gains_unit="1/s^2, 1/s", gains_doc="Kp (n), Kd (n)",
                      part_docs={"kp": ("1/s^2", "proportional gain Kp"), "kd": ("1/s", "derivative gain Kd")},
                      free=("kp", "kd"), start=pd_start, orders={"kp": 2, "kd": 1})


@pytest.fixture()
def plugged():
    register(SPEC)
    try:
        yield SPEC
    finally:
        unregister(SPEC.name)
    assert "pd_gravity" not in CONTROLLERS


def test_a_registered_controller_is_in_the_registry_the_c_code_and_the_closed_loop(plugged, tmp_path):
    from mmgen.codegen.emit import emit
    pytest.importorskip("pinocchio", reason="Pinocchio's gravity vector is the reference of the law")
    robot = mmgen.load_robot("mobile_manipulator")
    assert tuple(CONTROLLERS)[-1] == "pd_gravity" and controller_spec("pd_gravity") is plugged
    reg = robot.registry("inputs", controllers=True)
    f = reg["pd_gravity"].function
    assert f.name_in() == ["q", "qd", "q_d", "qd_d", "p", "gains"] and f.name_out() == ["tau"]

    # The law against the formula on Pinocchio's gravity vector (the robot's own URDF in Pinocchio).
    from mmgen.bench.pinocchio import PinRef
    ref = PinRef(robot, p=robot.params)
    rng = np.random.default_rng(11)
    n = robot.n
    q, qd, q_d, qd_d = (rng.uniform(-0.5, 0.5, n) for _ in range(4))
    gains = PDGains(kp=tuple(rng.uniform(100, 500, n)), kd=tuple(rng.uniform(10, 80, n))).to_vector(n)
    got = np.asarray(f(q, qd, q_d, qd_d, robot.params, gains)).ravel()
    want = np.diag(ref.M(q)) * (gains[:n] * (q_d - q) + gains[n:] * (qd_d - qd)) + ref.g(q)
    np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-9)

    # Generated C: the function and its documented gain layout in the header.
    tree = emit(robot.info, reg, "inputs", "double")
    header = next(v for k, v in tree.files.items() if k.endswith(".h"))
    assert f"{robot.name}_pd_gravity.c" in tree.files
    assert re.search(rf"{robot.name.upper()}_PD_GRAVITY_NGAIN\s+{2 * n}\b", header)
    assert "proportional gain Kp" in header and "PD with gravity compensation" in header

    # The compiled closed loop: from an offset, the exact-model PD+g loop settles on the set point. The gains
    # place each joint's poles near 20 rad/s, damping 0.9, on its own inertia.
    N = 1500
    sim = robot.simulator(dt=1e-3, substeps=1, steps=N, backend="c")
    q0 = rng.uniform(-0.2, 0.2, n)
    target = q0 + rng.uniform(-0.1, 0.1, n)
    g0 = PDGains(kp=400.0, kd=2 * 0.9 * 20.0).to_vector(n)
    kw = dict(x0=np.concatenate([q0, np.zeros(n)]), ref=np.tile(np.concatenate([target, np.zeros(2 * n)]), (N, 1)),
              noise=np.zeros((N, 2 * n)), payload=np.full(N, robot.params[robot.layout.index("payload.mass")]),
              p_true=robot.params, p_nom=robot.params, env=Environment(False, 0.0, 0.0), limits=None)
    roll = sim.run("pd_gravity", gains=g0, **kw)
    assert np.abs(roll.e[0]).max() > 0.02
    assert np.abs(roll.e[-1]).max() < 1e-3 * np.abs(roll.e[0]).max()

    # Its gradients: the adjoint equals the forward sensitivities on the plug-in too.
    w = {"tau": rng.normal(size=(N, n)) / N, "ee": rng.normal(size=(N, 3))}
    adj = sim.adjoint("pd_gravity", w, gains=g0, **kw).gains[:, 0]
    sens = sim.sensitivities("pd_gravity", tuple(range(2 * n)), gains=g0, **kw)
    fwd = np.einsum("ka,kaj->j", w["tau"], sens.dtau) + np.einsum("ka,kaj->j", w["ee"], sens.dee)
    np.testing.assert_allclose(adj * g0, fwd, rtol=1e-9, atol=1e-12 * np.abs(fwd).max())


SCENARIO = """name = "plug"
duration = 6.0
[path]
amplitude = [0.2, 0.1, 0.05]
[pd_gravity]
kp = 100.0
kd = 20.0
"""

SWEEP = """name = "plugsweep"
scenario = "plug.toml"
rules = ["paper", "equal-bandwidth"]
[axes.payload_mass]
values = [0.0, 2.0]
"""


def test_a_registered_controller_goes_through_compare_tune_and_sweep(plugged, tmp_path):
    """compare (every rule), tune, the tuned-gains file and sweep take the plug-in from the registry alone."""
    from mmgen.study import compare
    from mmgen.study.conditions import UNTUNED
    from mmgen.study.report import markdown_tables
    from mmgen.study.scenario import load_scenario, scenario_gains
    from mmgen.study.sweep import load_sweep, read_rows, run_sweep
    from mmgen.study.sweep_report import rule_rows, summary
    from mmgen.study.tune import TuneOptions, tune, write_tuned
    from mmgen.study.tuned_file import load_tuned
    (tmp_path / "plug.toml").write_text(SCENARIO)
    (tmp_path / "plugsweep.toml").write_text(SWEEP)
    sc = load_scenario(tmp_path / "plug.toml")
    assert scenario_gains(sc, "pd_gravity") == PDGains(kp=100.0, kd=20.0)  # its own table of the scenario file
    robot = mmgen.load_robot(sc.robot)
    n = robot.n

    res = compare(sc, robot, rules=("paper", "equal-bandwidth", "equal-nominal"))
    mine = {r.rule: r for r in res.runs if r.controller == "pd_gravity"}
    assert set(mine) == {"paper", "equal-bandwidth", "equal-nominal"}
    assert not any(r.diverged for r in mine.values())
    assert mine["paper"].gains == [100.0] * n + [20.0] * n
    # equal-bandwidth: the start rule at the eq. 21 design's stiffness zeta_i / phi_i (phi of the scenario's NTSMC).
    w2 = np.asarray(res.eq21["zeta_designed"]) / sc.ntsmc.phi
    np.testing.assert_allclose(mine["equal-bandwidth"].gains, np.concatenate([w2, 2 * np.sqrt(w2)]), rtol=1e-12)
    # equal-nominal: the root finder matched the designed NTSMC's nominal RMS with the plug-in's frequency orders.
    cal = mine["equal-nominal"].calibration
    assert cal["matched"] and abs(cal["nominal_rms"] / cal["target_nominal_rms"] - 1) <= 0.05
    c = cal["frequency_scale"]
    np.testing.assert_allclose(mine["equal-nominal"].gains, [100.0 * c ** 2] * n + [20.0 * c] * n, rtol=1e-12)
    tables = markdown_tables(res)
    gains_table = next(v for k, v in tables.items() if k.endswith(":gains"))
    assert "| PD+g [equal-bandwidth] | equal-bandwidth | kp " in gains_table
    table1 = next(v for k, v in tables.items() if k.endswith(":continuous"))
    assert "| PD+g | " in table1 and "| PD+g [equal-nominal] | " in table1

    # tune: the plug-in's start rule, a short budget; the tuned-gains file round-trips and feeds the tuned rule.
    rep = tune(sc, robot, controllers=("pd_gravity",), options=TuneOptions(budget=6, conditions=1))
    got = rep.results["pd_gravity"]
    assert got.evaluations <= 6 and np.isfinite(got.cost)
    path = write_tuned(rep, tmp_path / "tuned.toml")
    tuned = load_tuned(path, sc)
    np.testing.assert_allclose(tuned["pd_gravity"].to_vector(n), got.gains.to_vector(n), rtol=1e-15)
    runs = compare(sc, robot, rules=("tuned",), tuned=tuned).runs
    labels = {r.controller: r.label for r in runs if r.rule == "tuned"}
    assert labels["pd_gravity"] == "PD+g [tuned]" and labels["ctc"] == f"CTC {UNTUNED}"

    # sweep: both rules hold the plug-in as a baseline of NTSMC, at every point.
    spec = load_sweep(tmp_path / "plugsweep.toml")
    out = run_sweep(spec, tmp_path / "sweep", workers=1)
    rows = read_rows(tmp_path / "sweep" / "runs.csv")
    for rule in ("paper", "equal-bandwidth"):
        labels, proposed, base = rule_rows(out["plan"], rule)
        assert proposed.startswith("NTSMC") and any(b.startswith("PD+g") for b in base)
        mine = [r for r in rows if r["controller"] == "pd_gravity" and r["rule"] == rule]
        assert len(mine) == 2 and all(str(r["diverged"]) in ("0", "False") for r in mine)
    assert summary(out["plan"], rows)["equal-bandwidth"]["points"] == 2


def test_bad_controller_specs_are_refused_naming_the_field():
    good = dict(label="x", gains=PDGains, inputs=("q",), law=pd_gravity, doc="x")
    with pytest.raises(ValueError, match="ControllerSpec.name: must be lower-case"):
        ControllerSpec(name="PD-g", **good)
    with pytest.raises(ValueError, match="ControllerSpec.name: 'fd' is a dynamics function"):
        ControllerSpec(name="fd", **good)
    with pytest.raises(ValueError, match="ControllerSpec.inputs"):
        ControllerSpec(name="pdx", **dict(good, inputs=("q", "tau")))
    with pytest.raises(ValueError, match="ControllerSpec.free"):
        ControllerSpec(name="pdx", **dict(good, free=("kp", "ki")))
    with pytest.raises(ValueError, match="registered already"):
        register(controller_spec("ctc"))
    with pytest.raises(ValueError, match="unknown controller 'nope'"):
        controller_spec("nope")
    # A name that is a table or key of scenario files is refused when the study reads one, naming it.
    from mmgen.errors import SpecError
    from mmgen.study.scenario import scenario_from_dict
    register(ControllerSpec(name="payload", **good))
    try:
        with pytest.raises(SpecError, match="controller 'payload': its name is a key or table of scenario"):
            scenario_from_dict({})
    finally:
        unregister("payload")
    assert scenario_from_dict({}).name == "paper"


def test_no_module_below_or_in_the_study_branches_on_a_controller_name():
    """The registry is the one place a controller's facts live for the layers below the study and the study.

    A built-in name may appear as data only: the scenario file's built-in tables (scenario.py checks NTSMC's
    p and q there) and the sweep summary's ``"ntsmc"`` key (the proposed law's label, a field of sweep.json).
    """
    root = Path(mmgen.__file__).parent
    names = "ntsmc|ctc|pid|smc"
    pattern = re.compile(rf"""==\s*["']({names})["']|["']({names})["']\s*==|\bin\s*\(\s*["']({names})["']|"""
                         rf"""\w\.({names})\b|\[\s*["']({names})["']\s*\]""")
    allowed = {("study/scenario.py", 'groups["ntsmc"].get("p", d.ntsmc.p)'), ("study/sweep_report.py", "r['ntsmc']")}
    offenders = []
    for sub in ("sim", "codegen", "functions", "symbolic", "model", "study"):
        for path in sorted((root / sub).rglob("*.py")):
            rel = path.relative_to(root).as_posix()
            for i, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
                if pattern.search(line) and not any(f == rel and text in line for f, text in allowed):
                    offenders.append(f"{rel}:{i}: {line.strip()}")
    assert not offenders, "\n".join(offenders)


def test_a_plug_in_unknown_to_the_dask_workers_is_refused_before_any_tuning_work(plugged, tmp_path, monkeypatch):
    """Workers started without the plug-in (no ``--preload``) cannot tune it: said before the start-up work."""
    import importlib

    from dasktools import local_cluster

    from mmgen.study.cluster import SchedulerError
    T = importlib.import_module("mmgen.study.tune")
    (tmp_path / "plug.toml").write_text(SCENARIO)
    from mmgen.study.scenario import load_scenario
    sc = load_scenario(tmp_path / "plug.toml")
    robot = mmgen.load_robot(sc.robot)
    monkeypatch.setattr(T, "prepare", lambda *a, **k: pytest.fail("prepared before the workers were asked"))
    with local_cluster(tmp_path / "dask", workers=1) as (addr, _):
        with pytest.raises(SchedulerError, match=r"has no controller pd_gravity registered.*--preload MODULE"):
            T.tune(sc, robot, controllers=("pd_gravity",), options=T.TuneOptions(budget=4), scheduler=addr)
