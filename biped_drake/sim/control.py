"""PD + feedforward control (section VI) and the semi-active actuation selector.

All torques are joint torques in N*m, in the plant's actuator order (`BipedHandles.joint_names`).
"""

from __future__ import annotations

import dataclasses as dc
import itertools

import numpy as np
from pydrake.systems.framework import BasicVector, Diagram, DiagramBuilder
from pydrake.systems.primitives import Adder, MatrixGain, Saturation
from pydrake.trajectories import PiecewisePolynomial

from biped_drake.choices import MODES, joint_kind
from biped_drake.config import LEG_JOINTS, LEGS, BipedConfig, GaitTiming
from biped_drake.model.leaf import PyLeafSystem
from biped_drake.model.motor import enabled_command
from biped_drake.sim.schedule import BOTH, Phase, held_at_steps, schedule_at


def smoothstep5(s: np.ndarray | float):
    """0 for s <= 0, 1 for s >= 1, 6 s^5 - 15 s^4 + 10 s^3 between (C2-smooth)."""
    s = np.clip(s, 0.0, 1.0)
    return np.clip(s * s * s * (s * (6.0 * s - 15.0) + 10.0), 0.0, 1.0)  # rounding can pass 1


def handover_gains(
    time_in_step: float, active_leg: int, fsm: int, *, timing: GaitTiming, window_s: float
) -> np.ndarray:
    """[gain_left, gain_right] of the semi-active hand-over (section VI).

    Outside the window the powered leg has gain 1, the other 0; the window of width window_s
    is centred on t4, where control passes to the front leg; the gains cross by `smoothstep5`
    and sum to 1. In STAND both legs have gain 1.
    """
    if fsm == Phase.STAND or active_leg == BOTH:
        return np.ones(2)
    t4 = timing.t4_s - timing.t1_s
    start = t4 - 0.5 * window_s
    gains = np.zeros(2)
    if fsm == Phase.SSP or time_in_step <= start or time_in_step >= start + window_s:
        gains[active_leg] = 1.0
        return gains
    incoming = active_leg if time_in_step >= t4 else 1 - active_leg
    s = float(smoothstep5((time_in_step - start) / window_s))
    gains[incoming] = s
    gains[1 - incoming] = 1.0 - s
    return gains


@dc.dataclass(frozen=True)
class SelectorSchedule:
    """The walk's schedule as the selector tabulates its gains: `num_steps` steps, the first active
    leg `first_leg` (0 left, 1 right), at the plant's step `time_step_s` (s)."""

    num_steps: int
    first_leg: int
    time_step_s: float

    def to_json(self) -> dict:
        return {"num_steps": self.num_steps, "first_leg": self.first_leg, "time_step_s": self.time_step_s}


class SemiActiveSelector(PyLeafSystem):
    """Actuation = leg gain x commanded torque, joint by joint (section VI).

    Inputs  `torque_command` (n_u, N*m), `fsm`, `active_leg`, `time_in_step` (from GaitSchedule).
    Output  `actuation` (n_u, N*m).
    mode "semi-active": the powered leg's joints pass with gain 1, the other leg's with 0 (but for
    `swing_powered` in SSP, `dsp_powered` in DSP1/DSP2 and `passive_powered` always); the
    gains cross smoothly within `controller.handover_fraction_of_cycle` of one walking cycle,
    where a cycle is one step t1..t5 (the paper's eq. 15 cycle; 1.5 % of 1.5 s = 22.5 ms).
    mode "powered": every joint passes with gain 1.
    The result is saturated at each motor's torque limit (`effort_limits`, N*m): a gearmotor
    cannot deliver more than its stall torque.
    """

    def __init__(
        self,
        actuator_legs: np.ndarray,
        config: BipedConfig,
        *,
        mode: str = "semi-active",
        effort_limits: np.ndarray | None = None,
        swing_powered: np.ndarray | None = None,
        passive_powered: np.ndarray | None = None,
        dsp_powered: np.ndarray | None = None,
        schedule: SelectorSchedule | None = None,
    ):
        super().__init__()
        # joints that stay powered on the leg in the air during SSP (the swing ankle, which sets
        # the light foot level for landing; README), one bool per actuator
        self._swing_powered = (
            np.zeros(len(actuator_legs), bool) if swing_powered is None else np.asarray(swing_powered, bool)
        )
        # joints powered on both legs in double support (the passive ankle pitch, when the Gait
        # was designed with it on: optimization.dsp_passive_ankle)
        self._dsp_powered = np.zeros(len(actuator_legs), bool) if dsp_powered is None else np.asarray(dsp_powered, bool)
        # joints powered on the passive leg in every phase (3D: its roll and yaw; README)
        self._passive_powered = (
            np.zeros(len(actuator_legs), bool) if passive_powered is None else np.asarray(passive_powered, bool)
        )
        if mode not in MODES:
            raise ValueError(f"mode = {mode!r}: must be one of {', '.join(MODES)}")
        self._legs = np.asarray(actuator_legs, dtype=int)
        self._timing = config.timing
        self.window_s = config.controller.handover_fraction_of_cycle * config.timing.step_duration_s
        self.mode = mode
        n = len(self._legs)
        self._limit = np.full(n, np.inf) if effort_limits is None else np.asarray(effort_limits, dtype=float)
        self.DeclareVectorInputPort("torque_command", n)
        self.DeclareVectorInputPort("fsm", 1)
        self.DeclareVectorInputPort("active_leg", 1)
        self.DeclareVectorInputPort("time_in_step", 1)
        self.DeclareVectorOutputPort("actuation", n, self._calc)
        self.DeclareVectorOutputPort("leg_gains", 2, self._calc_gains)
        self.DeclareVectorOutputPort("joint_gains", n, lambda c, o: o.SetFromVector(self.joint_gains(c)))
        # with a `schedule` the gains are a function of time alone, so they are tabulated once at
        # the plant's steps (`schedule_at`, the GaitSchedule's own rule); other times read the
        # schedule's ports
        self._h, self._table = None, None
        self._schedule = schedule
        if schedule is not None and mode == "semi-active":
            self._h = float(schedule.time_step_s)
            count = round(schedule.num_steps * self._timing.step_duration_s / self._h)
            self._table = np.array([self.gains_at(i * self._h) for i in range(count)])

    def gains(self, context) -> np.ndarray:
        if self.mode == "powered":
            return np.ones(2)
        fsm = int(round(self.GetInputPort("fsm").Eval(context)[0]))
        leg = int(round(self.GetInputPort("active_leg").Eval(context)[0]))
        tau = float(self.GetInputPort("time_in_step").Eval(context)[0])
        return handover_gains(tau, leg, fsm, timing=self._timing, window_s=self.window_s)

    def joint_gains(self, context) -> np.ndarray:
        """Gain per actuator (0 off .. 1 on)."""
        if self.mode == "powered":
            return np.ones(len(self._legs))
        t = context.get_time()
        if self._table is not None and 0.0 <= t:
            i = round(t / self._h)
            if i < len(self._table) and abs(i * self._h - t) < 1e-9:  # a plant step: tabulated
                return self._table[i]
        fsm = int(round(self.GetInputPort("fsm").Eval(context)[0]))
        leg = int(round(self.GetInputPort("active_leg").Eval(context)[0]))
        tau = float(self.GetInputPort("time_in_step").Eval(context)[0])
        return self._joint_gains_at(fsm, leg, tau)

    def gains_at(self, t: float) -> np.ndarray:
        """Gain per actuator at time t (s) by the schedule's rule (`schedule_at`), at any time."""
        if self.mode == "powered":
            return np.ones(len(self._legs))
        s = self._schedule
        fsm, leg, _, tau = schedule_at(t, self._timing, num_steps=s.num_steps, first_leg=s.first_leg)
        return self._joint_gains_at(fsm, leg, tau)

    def gains_trajectory(self) -> PiecewisePolynomial:
        """The tabulated gains held from half a plant step before each step to half a step after
        it (so the plant's step times, however rounded, read the table itself), then both legs on
        (STAND) after the walk; a TrajectorySource plays it in C++. Needs `schedule`."""
        if self._table is None:
            raise ValueError("gains_trajectory needs the selector's schedule (semi-active mode)")
        return held_at_steps(np.vstack([self._table, self._joint_gains_at(Phase.STAND, BOTH, 0.0)[None]]), self._h)

    def _joint_gains_at(self, fsm: int, leg: int, tau: float) -> np.ndarray:
        g = handover_gains(tau, leg, fsm, timing=self._timing, window_s=self.window_s)[self._legs]
        if self._swing_powered.any() and fsm == Phase.SSP:
            g = np.where(self._swing_powered, 1.0, g)
        if self._dsp_powered.any() and fsm in (Phase.DSP1, Phase.DSP2):
            g = np.where(self._dsp_powered, 1.0, g)
        if self._passive_powered.any():
            g = np.where(self._passive_powered, 1.0, g)
        return g

    def _calc(self, context, output: BasicVector) -> None:
        u = self.GetInputPort("torque_command").Eval(context)
        output.SetFromVector(enabled_command(self.joint_gains(context), u, self._limit))

    def _calc_gains(self, context, output: BasicVector) -> None:
        output.SetFromVector(self.gains(context))


def PdFeedforwardController(  # a System factory, named like the System it returns
    *,
    kp: np.ndarray,
    kd: np.ndarray,
    q_index: np.ndarray,
    v_index: np.ndarray,
    num_positions: int,
    num_velocities: int,
    dead_band_rad: float = 0.0,
) -> Diagram:
    """tau = tau_ff + Kp (q_d - q) + Kd (v_d - v), per actuated joint (section VI), from Drake's
    C++ built-ins: the error x_d - P x (`MatrixGain` -P of the plant state, `Adder`), the gains
    [Kp Kd] (`MatrixGain`), plus the feedforward (`Adder`).
    `dead_band_rad` (rad, >= 0): the gear's backlash, half its band. The position error e then
    passes a dead zone, e - clip(e, -dead_band_rad, dead_band_rad): no PD position torque while
    |e| <= dead_band_rad, Kp (|e| - dead_band_rad) beyond it (a `Saturation` of e, times -Kp,
    added). That is a gear's lost motion seen by a position loop on the motor's side of it, with
    the motor's inertia neglected: inside the band the joint moves without the motor, so the
    loop holds the motor at q_d and nothing reaches the joint; in contact the motor sits half a
    band behind the joint. The rate term and the feedforward pass unchanged. 0: the plain PD
    (no dead-zone Systems are built).

    Inputs  `plant_state` [q; v], `desired_state` [q_d; v_d] (2 n_u, rad and rad/s),
            `feedforward_torque` (n_u, N*m).
    Output  `torque` (n_u, N*m).
    A plain Diagram (`builder.Build()`): a Python subclass built with `BuildInto` is never freed.
    """
    kp, kd = np.asarray(kp, dtype=float), np.asarray(kd, dtype=float)
    n = len(kp)
    select = np.zeros((2 * n, num_positions + num_velocities))  # [q_i; v_i] of the plant state
    select[np.arange(n), np.asarray(q_index, dtype=int)] = 1.0
    select[n + np.arange(n), num_positions + np.asarray(v_index, dtype=int)] = 1.0
    if not (np.isfinite(dead_band_rad) and dead_band_rad >= 0):
        raise ValueError(f"dead_band_rad = {dead_band_rad}: must be >= 0")
    builder = DiagramBuilder()
    measured = builder.AddNamedSystem("minus_measured", MatrixGain(-select))
    error = builder.AddNamedSystem("state_error", Adder(2, 2 * n))
    gains = builder.AddNamedSystem("pd_gains", MatrixGain(np.hstack([np.diag(kp), np.diag(kd)])))
    total = builder.AddNamedSystem("plus_feedforward", Adder(3 if dead_band_rad > 0 else 2, n))
    builder.Connect(measured.get_output_port(), error.get_input_port(1))
    builder.Connect(error.get_output_port(), gains.get_input_port())
    builder.Connect(gains.get_output_port(), total.get_input_port(1))
    if dead_band_rad > 0:  # minus Kp clip(e, -band, band): the torque the band takes away
        position_error = builder.AddNamedSystem("position_error", MatrixGain(np.hstack([np.eye(n), np.zeros((n, n))])))
        band = builder.AddNamedSystem(
            "backlash_band", Saturation(np.full(n, -dead_band_rad), np.full(n, dead_band_rad))
        )
        minus_kp = builder.AddNamedSystem("minus_kp_in_band", MatrixGain(-np.diag(kp)))
        builder.Connect(error.get_output_port(), position_error.get_input_port())
        builder.Connect(position_error.get_output_port(), band.get_input_port())
        builder.Connect(band.get_output_port(), minus_kp.get_input_port())
        builder.Connect(minus_kp.get_output_port(), total.get_input_port(2))
    builder.ExportInput(measured.get_input_port(), "plant_state")
    builder.ExportInput(error.get_input_port(0), "desired_state")
    builder.ExportInput(total.get_input_port(0), "feedforward_torque")
    builder.ExportOutput(total.get_output_port(), "torque")
    return builder.Build()


def pd_feedforward_for_biped(handles, config: BipedConfig) -> Diagram:
    """`PdFeedforwardController` with the config's gains on the plant's actuated joints."""
    kinds = [joint_kind(n) for n in handles.joint_names]
    kp = config.controller.kp_Nm_per_rad.as_dict()
    kd = config.controller.kd_Nms_per_rad.as_dict()
    plant = handles.plant
    return PdFeedforwardController(
        kp=[kp[k] for k in kinds],
        kd=[kd[k] for k in kinds],
        q_index=handles.actuated_position_indices(),
        v_index=handles.actuated_velocity_indices(),
        num_positions=plant.num_positions(),
        num_velocities=plant.num_velocities(),
        dead_band_rad=0.5 * np.deg2rad(config.robot.gear_backlash_deg),
    )


def sensor_offsets_rad(config: BipedConfig, joint_names) -> np.ndarray:
    """Each joint sensor's calibration offset (rad), in `joint_names`' order: the measured angle is
    the true one plus this. Magnitude `robot.sensor_offset_deg`, sign +-1 per joint drawn from
    numpy's generator seeded `robot.sensor_offset_seed`, one draw per joint of both legs in
    LEGS x LEG_JOINTS order (so a joint's sign is the same in the sagittal and the 3D plant)."""
    r = config.robot
    if r.sensor_offset_deg == 0:
        return np.zeros(len(joint_names))
    signs = np.random.default_rng(r.sensor_offset_seed).choice([-1.0, 1.0], size=len(LEGS) * len(LEG_JOINTS))
    by_name = {f"{leg}_{kind}": s for (leg, kind), s in zip(itertools.product(LEGS, LEG_JOINTS), signs)}
    return np.deg2rad(r.sensor_offset_deg) * np.array([by_name[name] for name in joint_names])


class ConstantReference(PyLeafSystem):
    """Outputs a fixed `desired_state` [q_d; v_d] (2 n_u) and `feedforward_torque` (n_u, N*m)."""

    def __init__(self, q_desired: np.ndarray, tau_feedforward: np.ndarray, v_desired: np.ndarray | None = None):
        super().__init__()
        q_desired = np.asarray(q_desired, dtype=float)
        v_desired = np.zeros_like(q_desired) if v_desired is None else np.asarray(v_desired, dtype=float)
        self._xd = np.concatenate([q_desired, v_desired])
        self._ff = np.asarray(tau_feedforward, dtype=float)
        self.DeclareVectorOutputPort("desired_state", len(self._xd), lambda c, o: o.SetFromVector(self._xd))
        self.DeclareVectorOutputPort("feedforward_torque", len(self._ff), lambda c, o: o.SetFromVector(self._ff))
