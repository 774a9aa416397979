"""A push on the walking robot: a horizontal force on the pelvis for a short time, given by its
impulse (N*s), its direction and the phase of the step it lands in."""

from __future__ import annotations

import dataclasses as dc
import re

import numpy as np
from pydrake.multibody.tree import JacobianWrtVariable
from pydrake.trajectories import PiecewisePolynomial

from biped_drake.choices import PUSH_DIRECTIONS, STEP_PHASES
from biped_drake.sim.schedule import Phase

# world (x, y) of each of PUSH_DIRECTIONS: the robot walks along +y, with +x on its right (the plant's frame)
DIRECTIONS = dict(zip(PUSH_DIRECTIONS, ((0.0, 1.0), (0.0, -1.0), (-1.0, 0.0), (1.0, 0.0))))
PUSH_DURATION_S = 0.1  # s; assumption: a hand's shove lasts about a tenth of a second
_SPEC = re.compile(r"^\s*([0-9.eE+-]+)\s*@\s*(ssp|dsp1|dsp2)\s*$", re.IGNORECASE)


class PushError(ValueError):
    """A push that cannot be applied (bad spec, a direction the model cannot take, past the walk)."""


@dc.dataclass(frozen=True)
class Push:
    """`impulse_Ns` (N*s) spread evenly over `duration_s`, at the pelvis frame's origin, centred
    on the middle of `phase` of step `step` (0-based)."""

    impulse_Ns: float
    direction: str = "forward"
    phase: str = "ssp"
    step: int = 2
    duration_s: float = PUSH_DURATION_S

    def __post_init__(self):
        if self.direction not in DIRECTIONS:
            raise PushError(f"push direction {self.direction!r}: must be one of {', '.join(DIRECTIONS)}")
        if self.phase.upper() not in STEP_PHASES:
            raise PushError(f"push phase {self.phase!r}: must be ssp, dsp1 or dsp2")
        if not np.isfinite(self.impulse_Ns) or self.impulse_Ns < 0:
            raise PushError(f"push impulse {self.impulse_Ns}: must be a number >= 0 N*s")
        if self.step < 0 or not self.duration_s > 0:
            raise PushError(f"push step {self.step} and duration {self.duration_s} s: must be >= 0 and > 0")

    @classmethod
    def parse(cls, spec: str, **options) -> "Push":
        """'IMPULSE@PHASE', e.g. '0.4@ssp': IMPULSE in N*s, PHASE ssp, dsp1 or dsp2."""
        match = _SPEC.match(spec)
        if not match:
            raise PushError(f"--push {spec!r}: expected IMPULSE@PHASE, e.g. 0.4@ssp (N*s, phase ssp, dsp1 or dsp2)")
        try:
            impulse = float(match.group(1))
        except ValueError:
            raise PushError(f"--push {spec!r}: {match.group(1)!r} is not a number of N*s") from None
        return cls(impulse, phase=match.group(2).lower(), **options)

    @property
    def force_N(self) -> float:
        return self.impulse_Ns / self.duration_s

    def start_s(self, timing) -> float:
        """When the force starts (s): the phase's middle less half the push."""
        bounds = {
            "SSP": (0.0, timing.t3_s - timing.t1_s),
            "DSP1": (timing.t3_s - timing.t1_s, timing.t4_s - timing.t1_s),
            "DSP2": (timing.t4_s - timing.t1_s, timing.step_duration_s),
        }[Phase[self.phase.upper()].name]
        return self.step * timing.step_duration_s + 0.5 * sum(bounds) - 0.5 * self.duration_s

    def generalized_force(self, handles, timing, *, end_s: float) -> PiecewisePolynomial:
        """The push as the plant's applied generalized force (nv), a zero-order hold: J^T F, J the
        pelvis origin's translational Jacobian, constant because the pelvis is the root body (a
        planar or floating joint's velocities are its origin's velocity in the world)."""
        plant = handles.plant
        fx, fy = DIRECTIONS[self.direction]
        if handles.dim != "3d" and fx:
            raise PushError("a sideways push needs the 3D model (--dim 3d)")
        t0 = self.start_s(timing)
        if t0 + self.duration_s > end_s:
            raise PushError(f"push at step {self.step} ({t0:.2f} s) is past the walk's end ({end_s:.2f} s)")
        context = plant.CreateDefaultContext()
        pelvis = plant.GetBodyByName("pelvis", handles.model).body_frame()
        J = plant.CalcJacobianTranslationalVelocity(
            context, JacobianWrtVariable.kV, pelvis, np.zeros(3), plant.world_frame(), plant.world_frame()
        )
        tau = J.T @ (self.force_N * np.array([fx, fy, 0.0]))
        zero = np.zeros_like(tau)
        breaks = [0.0, t0, t0 + self.duration_s, max(end_s, t0 + self.duration_s) + 1.0]
        return PiecewisePolynomial.ZeroOrderHold(breaks, np.column_stack([zero, tau, zero, zero]))
