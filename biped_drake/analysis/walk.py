"""A walk and its metrics in one call: `sim.walking.simulate_walking`, then `metrics.walking_metrics`."""

from __future__ import annotations

import dataclasses as dc
import inspect

from biped_drake.analysis.metrics import WalkMetrics, walking_metrics
from biped_drake.config import GaitTiming
from biped_drake.sim.diagram import BipedDiagram
from biped_drake.sim.logs import WalkingLog
from biped_drake.sim.walking import WalkRun, gait_timing, simulate_walking


@dc.dataclass(frozen=True)
class Walk:
    """One simulated walk (`run_walking`): what it measured (`metrics`), its facts (`run`: the
    fall if it fell, the steps completed, the real-time factor), its WalkingLog and its diagram;
    a walk read back from its JSON (`from_json`) has neither log nor diagram (None). to_json() is
    the walk as `simulate --json` prints it and metrics.json holds each mode's."""

    metrics: WalkMetrics
    run: WalkRun
    log: WalkingLog | None
    diagram: BipedDiagram | None

    def to_json(self) -> dict:
        """The metrics' to_json() updated with the facts' (mode, dim and steps, in both, keep the
        metrics' place)."""
        out = self.metrics.to_json()
        out.update(self.run.to_json())
        return out

    @classmethod
    def from_json(cls, data: dict, timing: GaitTiming) -> Walk:
        """The metrics and the facts from the walk's to_json() (or metrics.json's, non-finite
        numbers as strings), with the `timing` (s) it leaves out."""
        return cls(WalkMetrics.from_json(data), WalkRun.from_json(data, timing), log=None, diagram=None)


def run_walking(gait, config, **options) -> Walk:
    """Simulate `gait` (options of `simulate_walking`) and measure the walk (`walking_metrics`)."""
    log, run, bd = simulate_walking(gait, config, **options)
    metrics = walking_metrics(log, config, gait, timing=run.timing, steps=run.steps, mode=run.mode, dim=run.dim)
    return Walk(metrics, run, log, bd)


def walk_duration_s(gait, config, steps: int) -> float:
    """The simulated seconds of a walk of `steps` steps (`simulate_walking` at its default rest
    after the last step): the span of its progress bar (`progress.simulated_time_bar`)."""
    rest_s = inspect.signature(simulate_walking).parameters["rest_s"].default
    return steps * gait_timing(gait, config.timing.step_length_m).step_duration_s + rest_s
