"""Batched rollouts in SIMD lanes (mmgen.bench.lanes): the bitwise check before timing, and the section.

Nothing here asserts a time against a goal: the goals are read off the report
(``python -m mmgen.bench.report --section lanes``).
"""

from __future__ import annotations

import pytest

from mmgen.bench import lanes as A


def test_the_section_checks_the_bits_and_renders_every_row_and_goal():
    sec = A.lanes_section(quick=True)
    c = sec["controllers"]["ctc"]
    from mmgen.codegen.lanes import vector_math
    assert set(c["times"]) == ({"scalar", "lanes", "scalar_vector", "lanes_vector"} if vector_math()
                               else {"scalar", "lanes"})
    assert all(len(v) == sec["rounds"] == 2 for v in c["times"].values())
    rep = {"date": "today", "commit": "abc", "cpu": "cpu", "cores": 2, "lanes": sec}
    lines = A.lanes_markdown(rep)
    assert f"## {A.SECTION_TITLE}" in lines
    assert sum(x.startswith("| CTC |") for x in lines) == 1
    assert sum(x.startswith("| batched closed-loop throughput") for x in lines) == 1
    assert not any(x.startswith("| a single 20 s rollout") for x in lines)  # quick: 2 s runs


def test_a_batch_that_is_not_bitwise_its_single_runs_stops_the_section(monkeypatch):
    """The timing is of equal computations only: a lane rollout that differs is an error, not a row."""
    from mmgen.sim.rollout import Simulator
    real = Simulator.run_batch

    def off_by_one_bit(self, controller, runs, **kw):
        out = real(self, controller, runs, **kw)
        out[0].q.view("u8")[5, 0] ^= 1
        return out
    monkeypatch.setattr(Simulator, "run_batch", off_by_one_bit)
    with pytest.raises(AssertionError, match="not bitwise its single run"):
        A.lanes_section(quick=True)
