"""Gradients of a rollout (mmgen.bench.gradients): the checks that precede the timings, and the section.

Nothing here asserts a time against a goal: the goals are read off the report
(``python -m mmgen.bench.report --section gradients``).
"""

from __future__ import annotations

from mmgen.bench import gradients as G


def test_the_adjoint_agrees_before_it_is_timed_and_the_section_renders(robot):
    from mmgen.bench.floating import time_interleaved
    from mmgen.study.conditions import prepare
    from mmgen.study.scenario import PAPER
    from mmgen.study.tune import tuning_conditions
    P = prepare(PAPER, robot, "c")
    (cond,) = tuning_conditions(PAPER, robot, P, 1, 0)
    cases, measured = G._cases(robot, "ctc", P, cond, quick=True)
    # time_interleaved runs every check first: the adjoint against forward sensitivities and central differences.
    rows = [dict(r.__dict__) for r in time_interleaved(cases, 1, min_time=0.0)]
    assert measured["sens_rel_err"] <= 1e-9 and measured["fd_rel_err"] <= 1e-4
    rep = {"date": "today", "commit": "abc", "cpu": "cpu", "cores": 2,
           "gradients": {"quick": True, "rows": rows, "checks": [measured]}}
    lines = G.gradients_markdown(rep)
    assert f"## {G.SECTION_TITLE}" in lines
    assert sum(x.startswith("| CTC | 14 |") for x in lines) == 3
    assert any(x.startswith("| one adjoint gradient of a 20 s rollout at most 4") for x in lines)
