"""The cpin anchor evaluates Pinocchio's own algorithms: it agrees with Pinocchio from Python.

The benchmark's strongest baseline is only worth its numbers if it computes
the same dynamics; this builds the anchor (once, cached; skipped with the
reason where the C++ toolchain or headers are missing) and compares its
functions with ``pin`` and with mmgen on a random tree and the built-in robot.
"""

from __future__ import annotations

import numpy as np
import pytest
from pinref import PinRef

import mmgen
from mmgen.bench.chains import random_chain


@pytest.fixture(scope="module")
def cpin():
    pytest.importorskip("pinocchio")
    from mmgen.bench import cpin as mod
    try:
        mod.anchor_binary()
    except mod.AnchorUnavailable as exc:
        pytest.skip(f"cpin anchor unavailable: {exc}")
    return mod


@pytest.mark.parametrize("which", ["mobile_manipulator", "tree9"])
def test_anchor_agrees_with_pinocchio_and_mmgen(cpin, which):
    robot = mmgen.load_robot(which) if which == "mobile_manipulator" else mmgen.Robot(random_chain(9, 5, tree=True))
    p = robot.params
    p[robot.layout.payload_index] = 1.7  # the payload is an input of both
    robot = robot.with_params(p)
    cm = cpin.cpin_functions(robot)
    ref = PinRef(robot)
    ref.set_params(robot.params)
    dyn = robot.dynamics(backend="casadi")
    rng = np.random.default_rng(2)
    n, iv = robot.n, cm.order
    f = cm.functions
    for _ in range(5):
        q, qd, tau = rng.uniform(-2, 2, n), rng.uniform(-2, 2, n), rng.uniform(-9, 9, n)
        qp, vp, tp = (np.empty(n) for _ in range(3))
        qp[iv], vp[iv], tp[iv] = q, qd, tau
        P = cm.params
        got = {"M": np.array(f["M"](qp, P))[np.ix_(iv, iv)], "C": np.array(f["C"](qp, vp, P))[np.ix_(iv, iv)],
               "g": np.array(f["g"](qp, P)).ravel()[iv], "Cqd": np.array(f["Cqd"](qp, vp, P)).ravel()[iv],
               "fd": np.array(f["fd"](qp, vp, tp, P)).ravel()[iv],
               "rnea": np.array(f["rnea"](qp, vp, tp, P)).ravel()[iv]}
        want = {"M": ref.M(q), "C": ref.C(q, qd), "g": ref.g(q), "Cqd": ref.Cqd(q, qd), "fd": ref.fd(q, qd, tau),
                "rnea": ref.rnea(q, qd, tau)}
        mine = {"M": dyn.M(q), "C": dyn.C(q, qd), "g": dyn.g(q), "Cqd": dyn.Cqd(q, qd), "fd": dyn.fd(q, qd, tau),
                "rnea": dyn.rnea(q, qd, tau)}
        for k in got:
            scale = max(np.abs(want[k]).max(), 1.0)
            assert np.abs(got[k] - want[k]).max() <= 1e-9 * scale, f"cpin {k} vs pin"
            assert np.abs(mine[k] - got[k]).max() <= 1e-9 * scale, f"mmgen {k} vs cpin"
    assert set(cm.conventions.values()) <= {"LOCAL", "WORLD"}
