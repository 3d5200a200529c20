"""Analytic derivatives against cpin (Pinocchio's on CasADi SX) and CasADi's AD: agreement, counts, the
section's markdown.

The counts and the section are those of :mod:`mmgen.bench.derivatives` (which ``mmgen bench`` and
``python -m mmgen.bench.report --section derivatives`` run); nothing here asserts a count or a time
against a goal: the goals are read off the report.
"""

from __future__ import annotations

import pytest

from mmgen.bench import derivatives as D

pytest.importorskip("pinocchio", reason="Pinocchio (pip install pin, or '.[test]') is the reference here")


@pytest.fixture(scope="module")
def measured():
    subs = [s for s in D._subjects(quick=True) if s["name"] in ("mobile_manipulator", "ftree12")]
    # Agreement first: measure raises AssertionError before counting when anything disagrees.
    return [D.measure(s) for s in subs]


def test_derivatives_agree_and_are_counted(measured):
    for row, why in measured:
        assert row["agreement"]["mmgen rnea"] <= 1e-9 and row["agreement"]["mmgen fd"] <= 1e-9
        assert all(v > 0 for v in row["mmgen"].values()) and all(v > 0 for v in row["ad"].values())
        if why is None:
            assert row["agreement"]["cpin rnea"] <= 1e-9 and row["agreement"]["cpin fd"] <= 1e-9
            assert all(v > 0 for v in row["cpin"].values())


def test_section_markdown_has_every_robot_and_the_goals(measured):
    rep = {"date": "today", "commit": "abc", "cpu": "cpu", "cores": 2,
           "derivatives": {"quick": True, "rows": [r for r, _ in measured],
                           "messages": {r["robot"]: w for r, w in measured if w}, "per_call": []}}
    lines = D.derivatives_markdown(rep)
    assert f"## {D.SECTION_TITLE}" in lines
    for row, _ in measured:
        assert any(x.startswith(f"| {row['robot']} | {row['nq']} / {row['nv']} |") for x in lines)
    assert sum(x.startswith("| operations of rnea_derivatives") or x.startswith("| fd_derivatives at most")
               for x in lines) == 2


def test_ipopt_rows_and_the_mpc_loop_render():
    """The ipopt comparison (both backends converge, same iterates) and a short receding-horizon loop."""
    from mmgen.bench.mpc import ipopt_timing, receding_horizon
    rows = ipopt_timing(repeats=1)
    for r in rows:
        assert r["c"]["status"] == r["casadi"]["status"] == "Solve_Succeeded"
        assert r["iterate_diff"] <= 1e-6 and r["solution_diff"] <= 1e-6
    loop = receding_horizon(0.5)
    assert loop["distance"][-1] < loop["distance"][0]
    rep = {"date": "today", "commit": "abc", "cpu": "cpu", "cores": 2,
           "derivatives": {"quick": True, "rows": [], "messages": {}, "per_call": [], "ipopt": rows, "mpc": loop}}
    lines = D.derivatives_markdown(rep)
    assert sum(x.startswith("| exact |") or x.startswith("| limited-memory |") for x in lines) == 2
    assert any(x.startswith("| ipopt per iteration") for x in lines)
