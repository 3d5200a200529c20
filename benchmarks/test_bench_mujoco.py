"""The plant against MuJoCo (mmgen.bench.mujoco_anchor): agreement before timing, and the section.

Nothing here asserts a time against a goal: the goals are read off the report
(``python -m mmgen.bench.report --section mujoco``).
"""

from __future__ import annotations

import pytest

from mmgen.bench import mujoco_anchor as A


def test_the_section_checks_agreement_and_renders_every_row_and_goal():
    pytest.importorskip("mujoco", reason="MuJoCo (PyPI mujoco, a test dependency) is not installed")
    sec = A.mujoco_section(quick=True, rounds=1, batch=5)
    assert sec["available"] and sec["batch_size"] == 5
    assert max(sec["agreement"]["diff"].values()) <= 1e-2 * sec["agreement"]["integrator"]
    rep = {"date": "today", "commit": "abc", "cpu": "cpu", "cores": 2, "mujoco": sec}
    lines = A.mujoco_markdown(rep)
    assert f"## {A.SECTION_TITLE}" in lines
    assert sum(x.startswith("| one 5000-step rollout, one thread |") for x in lines) == 3
    assert sum(x.startswith("| 5 rollouts |") for x in lines) == 3
    assert sum(x.startswith(("| plant step at most", "| a batch's throughput")) for x in lines) == 2


def test_without_mujoco_the_section_says_so(monkeypatch):
    import builtins
    real = builtins.__import__

    def no_mujoco(name, *args, **kwargs):
        if name == "mujoco":
            raise ImportError(name)
        return real(name, *args, **kwargs)
    monkeypatch.setattr(builtins, "__import__", no_mujoco)
    sec = A.mujoco_section(quick=True)
    assert not sec["available"]
    lines = A.mujoco_markdown({"date": "today", "commit": "abc", "cpu": "cpu", "cores": 2, "mujoco": sec})
    assert any("not installed" in x for x in lines)
