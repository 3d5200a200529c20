"""Floating base (solo12 under a free-flyer): agreement and operation counts against cpin and adam, the
section's markdown, and the per-call rows against Pinocchio.

The counts and the section are those of :mod:`mmgen.bench.floating` (which ``mmgen bench`` and
``python -m mmgen.bench.report`` run); nothing here asserts a count or a time against a goal: the
goals are read off the report.
"""

from __future__ import annotations

import pytest
from conftest import run_case

from mmgen.bench import floating as F
from mmgen.bench.cases import AGREE_RTOL

pytest.importorskip("pinocchio", reason="Pinocchio (pip install pin, or '.[test]') is the reference here")

IMPLS = ("mmgen C (Python)", "mmgen C baked (Python)", "Pinocchio (Python)")


@pytest.fixture(scope="module")
def solo12():
    if F.robots_dir() is None:
        pytest.skip("example-robot-data (a test dependency) is not installed")
    (s,) = F.subjects(quick=True, names=["solo12"])
    return s


@pytest.fixture(scope="module")
def measured(solo12):
    # Agreement first: measure_robot raises AssertionError before counting when anything disagrees.
    return F.measure_robot(solo12)


def test_solo12_agrees_and_is_counted(measured):
    row, msgs = measured
    assert row["robot"] == "solo12" and (row["nq"], row["nv"]) == (19, 18)
    assert row["agreement"]["mmgen inputs (payload 0.7 kg)"] <= AGREE_RTOL
    assert row["agreement"]["mmgen baked"] <= AGREE_RTOL
    for mode in ("inputs", "baked"):
        assert all(row["ops"][mode]["mmgen"][k] > 0 for k in F.FUNCTIONS)
    assert all(v > 0 for v in row["mmgen_vs_adam"].values())
    assert row["payload_joint"] == "root_joint"  # the end effector of a free-flyer URDF without ee=: the base


def test_solo12_cpin_agrees_and_is_counted(measured):
    row, msgs = measured
    if "cpin" in msgs:
        pytest.skip(f"the cpin anchor is unavailable: {msgs['cpin']}")
    assert max(row["agreement"][k] for k in ("cpin inputs (payload 0.7 kg)", "cpin baked")) <= AGREE_RTOL
    for mode in ("inputs", "baked"):
        assert all(row["ops"][mode]["cpin"][k] > 0 for k in F.FUNCTIONS)


def test_solo12_adam_agrees_and_is_counted(measured):
    row, msgs = measured
    if "adam" in msgs:
        pytest.skip(f"adam is unavailable: {msgs['adam']}")
    assert max(row["agreement"][f"adam {r}"] for r in F.ADAM_REPRESENTATIONS) <= AGREE_RTOL
    assert set(row["adam_ops"]) == set(F.ADAM_REPRESENTATIONS)
    assert all(min(ops.values()) > 0 for ops in row["adam_ops"].values())


def test_section_replaces_only_its_region(measured, tmp_path):
    from mmgen.bench.report import floating_markdown, update_markdown_section
    row, msgs = measured
    rep = {"date": "today", "commit": "abc", "cpu": "cpu", "cores": 2,
           "floating": {"quick": True, "rows": [row], "messages": msgs, "cold_builds": {}, "per_call": []}}
    lines = floating_markdown(rep)
    assert f"## {F.SECTION_TITLE}" in lines
    assert any(x.startswith("| solo12 | 19 / 18 |") and "| inputs |" in x for x in lines)
    md = tmp_path / "BENCHMARKS.md"
    md.write_text("# t\n\n## Scaling\n\nkept\n\n## Tuning and sweeps\n\nkept too\n")
    update_markdown_section(md, lines)
    first = md.read_text()
    assert first.index("## Scaling") < first.index(F.SECTION_TITLE) < first.index("## Tuning and sweeps")
    update_markdown_section(md, lines)  # again: replaced in place, the rest as it was
    assert md.read_text() == first and first.count(F.SECTION_TITLE) == 1 and "kept too" in first


@pytest.fixture(scope="module")
def cases(solo12):
    return F.floating_call_cases(solo12)


@pytest.mark.parametrize("impl", IMPLS)
@pytest.mark.parametrize("fn", F.CALLS)
def test_floating_per_call(benchmark, cases, fn, impl):
    run_case(benchmark, cases, f"solo12 per call: {fn}", impl)
