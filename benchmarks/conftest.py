"""Benchmarks (pytest-benchmark): run with `pytest benchmarks/`.

The cases are mmgen's own (:mod:`mmgen.bench.cases`, which `mmgen bench`
runs too). Each checks its result before it is timed; speed goals are read
off the report as ratios within one run, never asserted as times.
"""

from __future__ import annotations

import pytest

import mmgen


@pytest.fixture(scope="session")
def robot():
    return mmgen.load_robot("mobile_manipulator")


def run_case(benchmark, cases, group: str, name: str):
    """Check, then time, the case ``(group, name)``; skip if this machine lacks its tool."""
    found = [c for c in cases if c.group == group and c.name == name]
    if not found:
        pytest.skip(f"no case {name!r} in {group!r} here (Pinocchio missing? pip install '.[test]')")
    (case,) = found
    benchmark.group = group
    case.check()
    if case.once:
        benchmark.pedantic(case.call, rounds=1, iterations=1)
    else:
        benchmark(case.call)
