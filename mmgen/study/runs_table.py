"""One schema for every ``runs.csv`` mmgen writes: ``mmgen compare``'s and ``mmgen sweep``'s.

A row is one rollout (a controller under a tuning rule, at one condition).
Both tables share these columns, with the same names, units and values, so
that ``pandas.concat`` of a comparison and a sweep lines up:

``label, controller, rule``
    The run (``"PID (scaled) [tuned]"``, ``"pid"``, ``"tuned"``).
``payload_mass`` (kg), ``uncertainty_factor``, ``random_seed``, ``disturbance_frequency`` (rad/s), ...
    The condition (also ``disturbance_amplitude`` (N), ``noise_scale``, ``offset_scale``): in a sweep the
    point's axis values (empty off the sweep's axes), in a comparison the scenario's own
    (``uncertainty_factor`` empty for random per-link factors, the scales 1).
``diverged``
    ``1`` if the rollout diverged (every index is then empty), else ``0``.
``rms_norm`` (m), ``x_RMS`` (m), ``x_IAE`` (m s), ``x_ITAE`` (m s^2), ... for x, y, z
    Task-space error indices, continuous convention (:mod:`mmgen.study.metrics`).
``effort_N2s, chattering_N, peak_tau_over_limit, saturated_percent_max, limit_contacts``
    Control effort (N^2 s), total variation of tau (N), the largest peak |tau| / effort limit (empty
    without limits), the largest share of ticks saturated (%), end-stop contacts.
``peak_tau_over_limit_tracking, chattering_tracking_N``
    The same two over the tracking window ``t >= 0.5 s``
    (:data:`mmgen.study.metrics.TRACKING_FROM`), the start-up transient left out (a peak above 1
    saturates while tracking; the tuner's chattering budget is over this window).

A sweep's table adds ``key`` and ``point`` first and ``wall_seconds`` last; a comparison's adds the paper
convention's indices (``x_RMS_paper``, ...) and the calibration of its rule (``frequency_scale``,
``nominal_rms_m``, ``target_nominal_rms_m``, ``calibration_matched``, ``tuning_cost``, ``tuning_feasible``).
The version of this schema is :data:`RUNS_FORMAT`; ``results.json`` and ``sweep.json`` record it.
"""

from __future__ import annotations

__all__ = ["RUNS_FORMAT", "CONDITION_COLUMNS", "INDEX_COLUMNS", "LIMIT_COLUMNS", "RUN_COLUMNS"]

#: Version of the runs.csv schema (``mmgen-runs/2``: this module's columns; ``/1`` had no tracking-window columns).
RUNS_FORMAT = "mmgen-runs/2"
#: The conditions of a run: a sweep's axes (:data:`mmgen.study.sweep.AXES` has the same names, in this order).
CONDITION_COLUMNS = ["payload_mass", "uncertainty_factor", "random_seed", "disturbance_frequency",
                     "disturbance_amplitude", "noise_scale", "offset_scale"]
#: Task-space indices, continuous convention.
INDEX_COLUMNS = ["rms_norm"] + [f"{a}_{k}" for a in "xyz" for k in ("RMS", "IAE", "ITAE")]
#: Effort, chattering and limits.
LIMIT_COLUMNS = ["effort_N2s", "chattering_N", "peak_tau_over_limit", "saturated_percent_max", "limit_contacts",
                 "peak_tau_over_limit_tracking", "chattering_tracking_N"]
#: Every table's shared columns, in order.
RUN_COLUMNS = ["label", "controller", "rule", *CONDITION_COLUMNS, "diverged", *INDEX_COLUMNS, *LIMIT_COLUMNS]
