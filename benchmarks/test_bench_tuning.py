"""The tuning section (mmgen.bench.tuning): it runs, and it says what it measured.

Nothing here asserts a time against a goal: the goal (every controller tuned
within 3 minutes on 2 cores) is read off the report
(``python -m mmgen.bench.report --section tuning``).
"""

from __future__ import annotations

from mmgen.bench import tuning as T
from mmgen.controllers.registry import controller_specs


def test_the_section_runs_and_reports_every_search_and_the_shipped_spread():
    sec = T.tuning_section(quick=True)
    tuned = [s.name for s in controller_specs() if s.start is not None]
    assert list(sec["searches"]) == tuned
    gains = {"ntsmc": 21, "ctc": 14, "pid": 21, "smc": 21}  # 7 joints: three gains per joint, CTC's two
    for c, s in sec["searches"].items():
        # quick: 2 evaluations per free gain, 1 condition; a search never spends more than its budget
        assert s["gains"] == gains.get(c, s["gains"]) and s["budget"] == 2 * s["gains"]
        assert 1 <= s["evaluations"] <= s["budget"]
        assert s["seconds"] <= sec["seconds"] and s["per_evaluation"] > 0
    shipped = sec["shipped"]["controllers"]
    for s in shipped.values():
        ok = [x for x, f in zip(s["costs"], s["feasible"]) if f]
        assert s["best"] == min(ok) and s["worst"] == max(ok) and s["best"] <= s["median"] <= s["worst"]
    rep = {"date": "today", "commit": "abc", "cpu": "cpu", "cores": 2, "tuning": sec}
    lines = T.tuning_markdown(rep)
    assert f"## {T.SECTION_TITLE}" in lines and any("**quick**" in x for x in lines)
    assert sum(x.startswith(f"| {c.upper()} | ") for c in tuned for x in lines) == len(tuned) + len(shipped)
    assert any(x.startswith(f"| tuning every controller at the defaults, one start each, within {T.GOAL_SECONDS:g} s")
               for x in lines)
