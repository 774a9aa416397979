"""The fall detector: a System that ends the simulation when the robot falls (section VI's walk
is over when it does), looking every `simulation.fall_check_period_s`."""

from __future__ import annotations

import math

from pydrake.systems.framework import EventStatus

from biped_drake.config import LEGS, BipedConfig
from biped_drake.model.leaf import PyLeafSystem
from biped_drake.sim.schedule import Phase, schedule_at

DSP_CONTACT_GRACE_S = 0.1  # s after landing before a foot without contact counts as a fall
# how near a limit the pelvis's height (m) and tilt (deg) read from the state must come before the
# check reads the plant's own pose of it: far above the two's rounding difference, so the
# decision is always the pose's
_NEAR_M, _NEAR_DEG = 1e-9, 1e-6
_GOING = EventStatus.Succeeded()  # made once: the check returns it at every period but the last


class FallDetector(PyLeafSystem):
    """A fall, checked every `simulation.fall_check_period_s` s, is any of: the pelvis below
    `fall_pelvis_height_m`; its lateral axis tilted more than `fall_pelvis_roll_deg`; a contact on
    a body other than the feet; a foot off the floor for more than `dsp_contact_loss_s` in double
    support (after `DSP_CONTACT_GRACE_S` from landing). It ends the simulation with the reason as
    the termination message (`SimulatorStatus.message()`).

    Inputs `plant_state`, `body_poses` (the plant's), `feet` (13, `FootContacts`),
    `last_contact` (2, s, `FootContacts`': the time each foot last touched the floor). The pelvis's height and tilt come from the state (the root
    joint's coordinates: a planar joint's, or a free body's quaternion and position); only near a
    limit does the check read `body_poses`, whose conversion to Python costs several times more."""

    def __init__(self, plant, model, timing, *, num_steps: int, config: BipedConfig):
        super().__init__()
        pelvis = plant.GetBodyByName("pelvis", model)
        self._pelvis = int(pelvis.index())
        self._quaternion, self._z = None, None  # the pelvis's coordinates in the state, if it has them
        if pelvis.is_floating_base_body():  # q: quaternion (w, x, y, z), then position
            self._quaternion, self._z = pelvis.floating_positions_start(), pelvis.floating_positions_start() + 6
        elif plant.HasJointNamed("pelvis_sagittal", model):  # the planar joint's (y, z, pitch about x)
            self._z = plant.GetJointByName("pelvis_sagittal", model).position_start() + 1
        self._timing, self._num_steps = timing, num_steps
        sim = config.simulation
        self._height, self._roll, self._loss = (
            sim.fall_pelvis_height_m,
            sim.fall_pelvis_roll_deg,
            sim.dsp_contact_loss_s,
        )
        # the ports kept: the check runs every period, and each lookup is a pybind call
        self._state = self.DeclareVectorInputPort("plant_state", plant.num_positions() + plant.num_velocities())
        self._poses = self.DeclareAbstractInputPort("body_poses", plant.get_body_poses_output_port().Allocate())
        self._feet = self.DeclareVectorInputPort("feet", 13)
        self._last_contact = self.DeclareVectorInputPort("last_contact", 2)
        self.DeclarePeriodicPublishEvent(sim.fall_check_period_s, 0.0, self._check)

    def _check(self, context):
        reason = self.fall_reason(context)
        return EventStatus.ReachedTermination(self, reason) if reason else _GOING

    def fall_reason(self, context) -> str | None:
        """Why the robot has fallen at this context, or None."""
        z, roll = self.pelvis_from_state(self._state.Eval(context))
        if z < self._height + _NEAR_M or abs(roll) > self._roll - _NEAR_DEG:  # the pose decides
            X = self._poses.Eval(context)[self._pelvis]
            z = X.translation()[2]
            if z < self._height:
                return f"pelvis at {z:.3f} m < {self._height} m"
            rise = X.rotation().matrix()[2, 0]  # the lateral axis's rise; math, not numpy, on one float
            roll = math.degrees(math.asin(min(1.0, max(-1.0, rise))))
            if abs(roll) > self._roll:
                return f"pelvis tilted {roll:.1f} deg sideways (limit {self._roll:g} deg)"
        other = self._feet.Eval(context)[12]
        if other > 0:
            return f"{int(other)} contact(s) on a body other than the feet"
        t = context.get_time()
        phase, _, _, tau = schedule_at(t, self._timing, num_steps=self._num_steps)
        if phase in (Phase.DSP1, Phase.DSP2) and tau - (self._timing.t3_s - self._timing.t1_s) > DSP_CONTACT_GRACE_S:
            last = self._last_contact.Eval(context).tolist()
            lost = [name for i, name in enumerate(LEGS) if t - last[i] > self._loss]
            if lost:
                return f"the {lost[0]} foot off the floor for more than {self._loss} s in double support"
        return None

    def pelvis_from_state(self, x) -> tuple[float, float]:
        """The pelvis's height (m) and sideways tilt (deg, as in `fall_reason`) from plant state x,
        equal to its pose's to rounding; a welded pelvis has no coordinates, and a height of -inf
        sends the check to its pose."""
        if self._z is None:
            return -math.inf, 0.0
        z = float(x[self._z])
        if self._quaternion is None:  # planar: level sideways
            return z, 0.0
        w, qx, qy, qz = x[self._quaternion : self._quaternion + 4].tolist()
        rise = 2.0 * (qx * qz - w * qy) / (w * w + qx * qx + qy * qy + qz * qz)  # R[2, 0]
        return z, math.degrees(math.asin(min(1.0, max(-1.0, rise))))
