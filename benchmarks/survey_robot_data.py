"""Every URDF of example-robot-data loaded with a free-flyer root, against Pinocchio's free-flyer model.

The survey behind README's "Joint types and floating bases" (64 of 69 files load; the refusals and
why). For each file: ``mmgen.load_robot(path, snap=None, root_joint="free-flyer", mimic="lock")``,
the CasADi functions, and Pinocchio's ``buildModelFromUrdf(path, JointModelFreeFlyer())`` (the joints
mmgen locked locked there too, at the neutral configuration); M, rnea, fd and C compared at three
seeded random states, relative to each quantity's largest entry.

Run ``python benchmarks/survey_robot_data.py [FILE ...] > survey.jsonl`` (about 15 minutes for all
69 files on 2 cores); one JSON line per file: its sizes, seconds, largest relative error per
function, or the error message of a refusal.
"""

from __future__ import annotations

import json
import sys
import sysconfig
import time
from pathlib import Path

import numpy as np
import pinocchio as pin

import mmgen

ROBOTS = Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix" / "share" / "example-robot-data" / "robots"


def pin_q(robot, model, q):
    """Pinocchio's q from mmgen's: a continuous joint's angle becomes (cos, sin)."""
    qo = robot.spec.q_offsets
    index = {j.name: k for k, j in enumerate(robot.spec.joints)}
    out = pin.neutral(model)
    for jid in range(1, model.njoints):
        jm = model.joints[jid]
        mine = q[qo[index[model.names[jid]]]:qo[index[model.names[jid]] + 1]]
        out[jm.idx_q:jm.idx_q + jm.nq] = [np.cos(mine[0]), np.sin(mine[0])] if jm.nq == 2 and len(mine) == 1 \
            else mine
    return out


def survey(rel: str) -> dict:
    rec = {"file": rel}
    t0 = time.perf_counter()
    try:
        robot = mmgen.load_robot(ROBOTS / rel, snap=None, root_joint="free-flyer", mimic="lock")
        rec.update(n=robot.n, nq=robot.nq, nv=robot.nv)
        dyn = robot.dynamics(backend="casadi")
        full = pin.buildModelFromUrdf(str(ROBOTS / rel), pin.JointModelFreeFlyer())
        keep = set(robot.joint_names)
        lock = [j for j in range(1, full.njoints) if full.names[j] not in keep]
        model = pin.buildReducedModel(full, lock, pin.neutral(full)) if lock else full
        data = model.createData()
        rng = np.random.default_rng(0)
        err = {}
        for _ in range(3):
            q = robot.random_configuration(rng)
            v, a = rng.standard_normal(robot.nv), rng.standard_normal(robot.nv)
            qp = pin_q(robot, model, q)
            M = pin.crba(model, data, qp)
            pairs = {"M": (dyn.M(q), np.triu(M) + np.triu(M, 1).T),
                     "rnea": (dyn.rnea(q, v, a), pin.rnea(model, data, qp, v, a)),
                     "fd": (dyn.fd(q, v, a), pin.aba(model, data, qp, v, a)),
                     "C": (dyn.C(q, v), pin.computeCoriolisMatrix(model, data, qp, v))}
            for k, (x, y) in pairs.items():
                e = float(np.max(np.abs(np.asarray(x) - y)) / max(1.0, np.max(np.abs(y))))
                err[k] = max(err.get(k, 0.0), e)
        rec.update(ok=True, err=err)
    except Exception as exc:  # a refusal is a result here: its message says why
        rec.update(ok=False, error=f"{type(exc).__name__}: {exc}"[:400])
    rec["seconds"] = time.perf_counter() - t0
    return rec


def main(argv: list[str]) -> int:
    files = argv or sorted(str(p.relative_to(ROBOTS)) for p in ROBOTS.rglob("*.urdf"))
    for rel in files:
        print(json.dumps(survey(rel)), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
