"""The hybrid contact schedule of one semi-active step after another (Fig. 2, section II).

Step k occupies [t_start + k T, t_start + (k+1) T), T = t5 - t1. Inside a step, with
tau = time in step: SSP for tau < t3 - t1, DSP1 for tau < t4 - t1, DSP2 until T.
The leg powered in SSP and DSP1 of step k is L_k (L_0 = controller.first_active_leg,
alternating); at t4 control passes to the front leg, which is L_{k+1}.
Before t_start and after the last step the schedule reads STAND (both legs powered).
"""

from __future__ import annotations

import enum
import math

import numpy as np
from pydrake.trajectories import PiecewisePolynomial

from biped_drake.config import LEGS, GaitTiming
from biped_drake.model.leaf import PyLeafSystem


class Phase(enum.IntEnum):
    """The integer `fsm` output."""

    SSP = 0
    DSP1 = 1
    DSP2 = 2
    STAND = 3


LEFT, RIGHT, BOTH = 0, 1, -1


def schedule_at(
    t: float, timing: GaitTiming, *, num_steps: int, first_leg: int = LEFT, t_start: float = 0.0
) -> tuple[Phase, int, int, float]:
    """(phase, active leg, step index, time in step s) at time t (s); the rule of the module."""
    T = timing.step_duration_s
    if num_steps <= 0 or t < t_start:
        return Phase.STAND, BOTH, -1, 0.0
    k = int(math.floor((t - t_start) / T + 1e-12))
    if k >= num_steps:
        return Phase.STAND, BOTH, num_steps, t - t_start - num_steps * T
    tau = t - t_start - k * T
    leg_k = first_leg if k % 2 == 0 else 1 - first_leg
    if tau < timing.t3_s - timing.t1_s:
        return Phase.SSP, leg_k, k, tau
    if tau < timing.t4_s - timing.t1_s:
        return Phase.DSP1, leg_k, k, tau
    return Phase.DSP2, 1 - leg_k, k, tau


def held_at_steps(rows: np.ndarray, time_step_s: float) -> PiecewisePolynomial:
    """A zero-order hold of rows[j] (one per plant step j) from half a step before j h to half a step
    after it, so the plant's step times, however rounded, read row j itself; the last row holds on."""
    rows = np.asarray(rows, float)
    breaks = (np.arange(len(rows) + 1) - 0.5) * time_step_s
    return PiecewisePolynomial.ZeroOrderHold(breaks, np.hstack([rows.T, rows[-1:].T]))


class GaitSchedule(PyLeafSystem):
    """time -> `fsm` (Phase), `active_leg` (0 left, 1 right, -1 both), `step_index`,
    `time_in_step` (s). Stateless: every output is a function of the context time."""

    def __init__(self, timing: GaitTiming, *, num_steps: int, first_leg: str = "left", t_start: float = 0.0):
        super().__init__()
        self._timing = timing
        self._num_steps = int(num_steps)
        self._first = LEGS.index(first_leg)
        self._t_start = float(t_start)
        self.DeclareVectorOutputPort("fsm", 1, lambda c, o: o.SetAtIndex(0, float(self._at(c)[0])))
        self.DeclareVectorOutputPort("active_leg", 1, lambda c, o: o.SetAtIndex(0, float(self._at(c)[1])))
        self.DeclareVectorOutputPort("step_index", 1, lambda c, o: o.SetAtIndex(0, float(self._at(c)[2])))
        self.DeclareVectorOutputPort("time_in_step", 1, lambda c, o: o.SetAtIndex(0, self._at(c)[3]))

    @property
    def num_steps(self) -> int:
        return self._num_steps

    def trajectory(self, time_step_s: float) -> PiecewisePolynomial:
        """[fsm, active_leg] at every plant step of the walk, then STAND, as `held_at_steps`: the
        schedule's own rule, tabulated for a `TrajectorySource`."""
        end = self._t_start + self._num_steps * self._timing.step_duration_s
        times = np.arange(round(end / time_step_s) + 2) * time_step_s
        rule = (
            schedule_at(t, self._timing, num_steps=self._num_steps, first_leg=self._first, t_start=self._t_start)
            for t in times
        )
        return held_at_steps([(float(phase), float(leg)) for phase, leg, _, _ in rule], time_step_s)

    def _at(self, context):
        return schedule_at(
            context.get_time(), self._timing, num_steps=self._num_steps, first_leg=self._first, t_start=self._t_start
        )
