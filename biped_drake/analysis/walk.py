"""A walk and its metrics in one call: `sim.walking.simulate_walking`, then `metrics.walking_metrics`."""

from __future__ import annotations

import inspect

from biped_drake.analysis.metrics import walking_metrics
from biped_drake.sim.walking import gait_timing, simulate_walking


def run_walking(gait, config, **options):
    """Simulate `gait` (options of `simulate_walking`); returns (metrics, WalkingLog, diagram), the
    metrics a dict: the `WalkMetrics`' `to_json()`, then the run's facts (`WalkRun.to_json()`:
    fell and `fall`, steps_completed, real_time_factor, wall_time_s, simulated_s)."""
    log, run, bd = simulate_walking(gait, config, **options)
    measured = walking_metrics(log, config, gait, timing=run.timing, steps=run.steps, mode=run.mode, dim=run.dim)
    metrics = measured.to_json()
    metrics.update(run.to_json())
    return metrics, log, bd


def walk_duration_s(gait, config, steps: int) -> float:
    """The simulated seconds of a walk of `steps` steps (`simulate_walking` at its default rest
    after the last step): the span of its progress bar (`progress.simulated_time_bar`)."""
    rest_s = inspect.signature(simulate_walking).parameters["rest_s"].default
    return steps * gait_timing(gait, config.timing.step_length_m).step_duration_s + rest_s
