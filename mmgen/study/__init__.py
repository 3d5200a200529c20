"""Stage 8, study: the paper's robust-tracking experiment.

Enters: a :class:`Scenario` (built-in or a TOML file) and the robot it runs on;
on another robot than the built-in mobile manipulator, :func:`adapt_scenario`
sizes the paper's numbers the scenario does not set for it (:mod:`.adapt`).
Leaves: a :class:`~mmgen.study.compare.Result` with every run's indices in
both conventions and the eq. 21 analysis, printed tables, results.json,
table.csv and PNG figures (:mod:`.report`, :mod:`.figures`); gains tuned by
one optimiser for every controller (:mod:`.tune`), written as a
scenario-style TOML that the ``tuned`` rule reads.
"""

from .adapt import adapt_scenario
from .compare import Result, compare
from .conditions import DESIGNED, Run, prepare
from .report import format_table, result_dict, strict_json, write_outputs
from .scenario import BUILTIN_SCENARIOS, NOMINAL, PAPER, Scenario, load_scenario, load_scenario_fields
from .tune import TuneOptions, tune, write_tuned
from .tuned_file import load_tuned

__all__ = ["Scenario", "load_scenario", "load_scenario_fields", "adapt_scenario", "BUILTIN_SCENARIOS", "PAPER",
           "NOMINAL", "compare", "prepare", "Result", "Run", "DESIGNED", "format_table", "result_dict", "strict_json",
           "write_outputs", "tune", "TuneOptions", "load_tuned", "write_tuned"]
