"""Benchmarks (pytest-benchmark): run with `pytest benchmarks/`.

Each benchmark checks its result before it is timed; speed goals are read
off the report as ratios within one run, never asserted as times.
"""
