"""The controller registry as a seam: a controller defined here, outside mmgen, registered once, goes through the
robot's registry, the generated C and its header, the compiled closed loop and its gradients, with no change to
mmgen; and no module below the study branches on a controller's name.

Its law is PD with gravity compensation, tau = Kp e + Kd edot + g(q): on the exact model a set point is
reached with zero steady error (the PD term alone holds the joints once g is cancelled), which the closed loop
must show; the law itself is checked against the formula evaluated on Pinocchio's gravity vector.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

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
    """Kp (N m/rad or N/m) and Kd (N m s/rad or N s/m), per joint or one for all."""

    kp: object = 400.0
    kd: object = 60.0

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
    return g.kp * T.e + g.kd * T.ed + T.grav


SPEC = ControllerSpec(name="pd_gravity", label="PD+g", gains=PDGains, inputs=("q", "qd", "q_d", "qd_d", "p"),
                      law=pd_gravity, doc="PD with gravity compensation (a test's plug-in).",
                      gains_unit="N m/rad, N m s/rad", gains_doc="Kp (n), Kd (n)",
                      part_docs={"kp": ("N/m or N m/rad", "proportional gain Kp"),
                                 "kd": ("N s/m or N m s/rad", "derivative gain Kd")},
                      free=("kp", "kd"))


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
    want = gains[:n] * (q_d - q) + gains[n:] * (qd_d - qd) + ref.g(q)
    np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-9)

    # Generated C: the function and its documented gain layout in the header.
    tree = emit(robot.info, reg, "inputs", "double")
    header = next(v for k, v in tree.files.items() if k.endswith(".h"))
    assert f"{robot.name}_pd_gravity.c" in tree.files
    assert re.search(rf"{robot.name.upper()}_PD_GRAVITY_NGAIN\s+{2 * n}\b", header)
    assert "proportional gain Kp" in header and "PD with gravity compensation" in header

    # The compiled closed loop: from an offset, the exact-model PD+g loop settles on the set point. The gains
    # place each joint's poles at 20 rad/s, damping 0.9, on its own inertia (Pinocchio's M at the start).
    N = 1500
    sim = robot.simulator(dt=1e-3, substeps=1, steps=N, backend="c")
    q0 = rng.uniform(-0.2, 0.2, n)
    target = q0 + rng.uniform(-0.1, 0.1, n)
    inertia = np.diag(ref.M(q0))
    g0 = PDGains(kp=tuple(400.0 * inertia), kd=tuple(2 * 0.9 * 20.0 * inertia)).to_vector(n)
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


def test_no_module_below_the_study_branches_on_a_controller_name():
    """The registry is the one place a controller's facts live for the layers below the study."""
    root = Path(mmgen.__file__).parent
    pattern = re.compile(r"""==\s*["'](ntsmc|ctc|pid)["']|["'](ntsmc|ctc|pid)["']\s*==""")
    offenders = []
    for sub in ("sim", "codegen", "functions", "symbolic", "model"):
        for path in sorted((root / sub).rglob("*.py")):
            for i, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
                if pattern.search(line):
                    offenders.append(f"{path.relative_to(root)}:{i}: {line.strip()}")
    assert not offenders, "\n".join(offenders)
