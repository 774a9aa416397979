"""A walk and its metrics in one call: `sim.walking.simulate_walking`, then `metrics.walking_metrics`."""

from __future__ import annotations

from biped_drake.analysis.metrics import walking_metrics
from biped_drake.sim.walking import simulate_walking


def run_walking(gait, config, **options):
    """Simulate `gait` (options of `simulate_walking`); returns (metrics, WalkingLog, diagram). The
    metrics hold the run's facts too: fell (and `fall`), steps_completed, real_time_factor,
    wall_time_s, simulated_s."""
    log, run, bd = simulate_walking(gait, config, **options)
    metrics = walking_metrics(
        log, config, gait, timing=run["timing"], steps=run["steps"], mode=run["mode"], dim=run["dim"]
    )
    metrics.update({k: v for k, v in run.items() if k != "timing"})
    return metrics, log, bd
