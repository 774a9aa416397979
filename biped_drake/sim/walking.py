"""Walking in simulation: a Gait played step after step, semi-active or powered (section VI).

  GaitSchedule (timing from the Gait) ──fsm──► SemiActiveSelector
  GaitReference ──desired_state, feedforward_torque──► PdFeedforward ──► selector ──► plant
  plant ──contact results──► FootContacts ──► logger (per-foot force and centre of pressure)
semi-active: springs as designed, the passive leg's motors off (the swing ankle stays on in SSP,
README); powered: springs removed, every joint tracked, the feedforward from the spring-less
robot's inverse dynamics along the same Gait (same contact wrenches: tau - K (theta - rest)).
"""

from __future__ import annotations

import dataclasses as dc
import time

import numpy as np
from pydrake.systems.analysis import SimulatorStatus
from pydrake.systems.primitives import TrajectorySource

from biped_drake.choices import MODES
from biped_drake.config import BipedConfig, GaitTiming, added_powered_damping, joint_damping
from biped_drake.gait import Gait, initial_positions
from biped_drake.sim.contacts import FootContacts
from biped_drake.sim.diagram import build_biped_diagram, driver_breakpoints, make_simulator
from biped_drake.sim.falls import FallDetector
from biped_drake.sim.logs import collect_walking_log
from biped_drake.sim.reference import GaitReference
from biped_drake.sim.schedule import Phase, schedule_at


class WalkingError(RuntimeError):
    """The robot fell or the run could not be set up; `result` keeps the log up to the fall."""

    def __init__(self, message, result=None):
        super().__init__(message)
        self.result = result


@dc.dataclass(frozen=True)
class Fall:
    """Where and why a walk fell: at `t` (s), in step `step` (0-based) and its `phase` (a Phase's
    name), for `reason` (the fall detector's message)."""

    t: float
    step: int
    phase: str
    reason: str

    def to_json(self) -> dict:
        return {"t": self.t, "step": self.step, "phase": self.phase, "reason": self.reason}

    @classmethod
    def from_json(cls, data: dict) -> Fall:
        """The fall from its to_json()."""
        return cls(t=float(data["t"]), step=data["step"], phase=data["phase"], reason=data["reason"])


@dc.dataclass(frozen=True)
class WalkRun:
    """The facts of one walk: its `mode`, `dim`, `steps` asked for and `timing` (the Gait's, s);
    `fall` (None when it walked them all); the simulated seconds, the wall-clock seconds of the
    simulator's advance, and their ratio."""

    mode: str
    dim: str
    steps: int
    timing: GaitTiming
    real_time_factor: float
    wall_time_s: float
    simulated_s: float
    fall: Fall | None = None

    @property
    def fell(self) -> bool:
        return self.fall is not None

    @property
    def steps_completed(self) -> int:
        """The steps walked: the fall's step (the one it fell in is not counted), else all."""
        return self.fall.step if self.fall is not None else self.steps

    def to_json(self) -> dict:
        """The facts as the walk's metrics hold them (the timing left out, it is the config's):
        mode, dim, steps, fell, real_time_factor, wall_time_s, simulated_s, steps_completed, and
        `fall` when it fell."""
        out = {
            "mode": self.mode,
            "dim": self.dim,
            "steps": self.steps,
            "fell": self.fell,
            "real_time_factor": self.real_time_factor,
            "wall_time_s": self.wall_time_s,
            "simulated_s": self.simulated_s,
            "steps_completed": self.steps_completed,
        }
        if self.fall is not None:
            out["fall"] = self.fall.to_json()
        return out

    @classmethod
    def from_json(cls, data: dict, timing: GaitTiming) -> WalkRun:
        """The facts from their to_json(), or from a walk's metrics, which hold them, with the
        `timing` (s) the JSON leaves out; fell and steps_completed follow from `fall`."""
        fall = data.get("fall")
        return cls(
            mode=data["mode"],
            dim=data["dim"],
            steps=data["steps"],
            timing=timing,
            real_time_factor=float(data["real_time_factor"]),
            wall_time_s=float(data["wall_time_s"]),
            simulated_s=float(data["simulated_s"]),
            fall=Fall.from_json(fall) if fall is not None else None,
        )


def gait_timing(gait: Gait, step_length: float) -> GaitTiming:
    t1, t3, t4, t5 = (float(t) for t in gait.phase_times)
    return GaitTiming(t1_s=t1, t3_s=t3, t4_s=t4, t5_s=t5, step_length_m=step_length)


FEEDFORWARDS = ("gait", "open_chain")


def open_chain_feedforward(gait: Gait, config: BipedConfig, dyn=None) -> np.ndarray:
    """Powered feedforward (N, 6) N*m on the Gait's knots, as a controller on a real robot has it:
    without the closed chain's wrench split. Springs removed, every driver on; the inverse
    dynamics with the whole load on one foot: the stance foot in SSP, and in double support the
    rear-foot-only and front-foot-only solutions blended linearly in time, t3 to t5 (a time-based
    weight transfer). The PD corrects what that split gets wrong."""
    from biped_drake.model.dynamics import SagittalDynamics

    dyn = dyn or SagittalDynamics(config)
    g = gait.powered_version()
    zero_k = {j: 0.0 for j in g.springs.stiffness}
    rows, base = 3 + np.arange(6), np.arange(3)
    b_on = joint_damping(config, True)
    t3, t5 = float(gait.phase_times[1]), float(gait.phase_times[3])
    out = np.zeros((len(g.time), 6))
    for i in range(len(g.time)):
        q, v, a = g.q[i], g.v[i], g.a[i]
        r0 = dyn.residual(q, v, a, np.zeros(6), {}, zero_k, g.springs.rest_rad, damping=b_on)

        def on_one_foot(leg):
            G = dyn.foot_jacobian(q, leg).T  # nv x 3
            F = np.linalg.solve(G[base], r0[base])
            return (r0 - G @ F)[rows]

        if int(g.phase[i]) == 0:
            out[i] = on_one_foot("left")
        else:
            s = float(np.clip((g.time[i] - t3) / (t5 - t3), 0.0, 1.0))
            out[i] = (1 - s) * on_one_foot("left") + s * on_one_foot("right")
    return out


def stance_balance(gait: Gait, config: BipedConfig, timing: GaitTiming, steps: int, mode: str):
    """The diagram's `balance` hook (`sim.balance`) for `controller.step_advance_gain_Nm_per_m` > 0
    (the controller's, so the design's config), else None; on a robot whose motors are all on
    (powered mode, or a Gait that powers every joint) only with `controller.step_advance_powered`."""
    gain = config.controller.step_advance_gain_Nm_per_m
    every_motor_on = mode == "powered" or bool(np.all(gait.powered))
    if gain <= 0 or (every_motor_on and not config.controller.step_advance_powered):
        return None

    def add(builder, handles, measured):
        from biped_drake.sim.balance import StanceAnkleBalance

        system = builder.AddNamedSystem(
            "stance_ankle_balance",
            StanceAnkleBalance(
                handles,
                gait,
                timing,
                num_steps=steps,
                gain_Nm_per_m=gain,
                limit_Nm=config.controller.stance_ankle_bias_limit_Nm,
                time_step_s=config.simulation.time_step_s,
            ),
        )
        builder.Connect(measured, system.GetInputPort("plant_state"))
        return system.GetOutputPort("torque")

    return add


def check_walk_options(*, mode: str, dim: str, steps: int, feedforward: str) -> None:
    """ValueError unless `mode` is one of MODES, `steps` >= 1 and `feedforward` one of
    FEEDFORWARDS, "open_chain" only for a powered, sagittal walk."""
    if mode not in MODES:
        raise ValueError(f"mode = {mode!r}: must be one of {', '.join(MODES)}")
    if steps < 1:
        raise ValueError(f"steps = {steps}: must be >= 1")
    if feedforward not in FEEDFORWARDS:
        raise ValueError(f"feedforward = {feedforward!r}: must be one of {', '.join(FEEDFORWARDS)}")
    if feedforward != "gait" and (mode != "powered" or dim != "sagittal"):
        raise ValueError(f"feedforward = {feedforward!r} is a powered, sagittal baseline")


def plant_springs(gait: Gait, *, mode: str, dim: str, gait3d=None, deviation=None):
    """The springs the simulated robot has (a SpringSet, N*m/rad and rad): the Gait's when
    semi-active (in 3D the Gait3D's, with the frontal springs designed on the 3D motion), None when
    powered (springs removed); scaled by `deviation` (model error) when it is given."""
    spring_set = gait.springs if mode == "semi-active" else None
    if dim == "3d" and mode == "semi-active":
        spring_set = gait3d.springs
    return deviation.springs(spring_set) if deviation is not None else spring_set


def walk_reference(gait: Gait, config: BipedConfig, *, steps: int, mode: str, gait3d=None, feedforward=None):
    """`make_reference(handles)` for the diagram: the Gait's desired state (rad, rad/s) and
    feedforward torque (N*m) played step after step (`sim.reference.GaitReference`), the torque
    from `feedforward` (N, 6) when it is given (`open_chain_feedforward`)."""

    def make_reference(handles):
        return GaitReference(
            gait,
            handles.joint_names,
            num_steps=steps,
            mode=mode,
            gait3d=gait3d,
            added_damping=added_powered_damping(config),
            feedforward=feedforward,
            time_step_s=config.simulation.time_step_s,
        )

    return make_reference


def add_contacts(builder, handles, config: BipedConfig) -> FootContacts:
    """The feet's contact forces (N) and centres of pressure (m), from the plant's contact
    results, sampled every `simulation.fall_check_period_s` s (`sim.contacts.FootContacts`)."""
    contacts = builder.AddNamedSystem(
        "foot_contacts", FootContacts(handles.plant, handles.model, period_s=config.simulation.fall_check_period_s)
    )
    builder.Connect(handles.plant.get_contact_results_output_port(), contacts.get_input_port(0))
    return contacts


def add_fall_check(builder, handles, contacts, timing: GaitTiming, *, steps: int, config: BipedConfig):
    """The fall detector (`sim.falls.FallDetector`), which ends the simulation on a fall by the
    config's limits (m, deg, s), from the plant's state and body poses and the feet's contacts."""
    falls = builder.AddNamedSystem(
        "fall_detector", FallDetector(handles.plant, handles.model, timing, num_steps=steps, config=config)
    )
    builder.Connect(handles.plant.get_state_output_port(), falls.GetInputPort("plant_state"))
    builder.Connect(handles.plant.get_body_poses_output_port(), falls.GetInputPort("body_poses"))
    builder.Connect(contacts.GetOutputPort("feet"), falls.GetInputPort("feet"))
    builder.Connect(contacts.GetOutputPort("last_contact"), falls.GetInputPort("last_contact"))
    return falls


def add_push(builder, handles, push, timing: GaitTiming, *, end_s: float) -> None:
    """The push's generalized force on the pelvis (N, N*m; `sim.push.Push`), played until
    `end_s` (s) into the plant's applied generalized force."""
    shove = builder.AddNamedSystem("push", TrajectorySource(push.generalized_force(handles, timing, end_s=end_s)))
    builder.Connect(shove.get_output_port(), handles.plant.get_applied_generalized_force_input_port())


def walk_extras(config: BipedConfig, timing: GaitTiming, *, steps: int, push=None, end_s: float):
    """`extra(builder, handles, schedule, log)` for the diagram: the feet's contacts, the fall
    check, the push when one is given; logged: the contacts and the reference's desired state."""

    def extra(builder, handles, schedule, log):
        contacts = add_contacts(builder, handles, config)
        falls = add_fall_check(builder, handles, contacts, timing, steps=steps, config=config)
        if push is not None:
            add_push(builder, handles, push, timing, end_s=end_s)
        return {
            "contacts": contacts,
            "fall_detector": falls,
            "contacts_logger": log(contacts.get_output_port(0)),
            "desired_logger": log(builder.GetSubsystemByName("reference").GetOutputPort("desired_state")),
        }

    return extra


def start_positions(handles, gait: Gait, *, gait3d=None, deviation=None) -> np.ndarray:
    """The plant's positions at t = 0 (rad, m): the Gait's first knot (the Gait3D's in 3D), plus
    the deviation's start error of the actuated joints (rad) when it has one."""
    q0 = gait3d.q[0] if gait3d is not None else initial_positions(handles, gait)
    if deviation is not None and deviation.joint_error_rad is not None:
        q0 = q0.copy()
        q0[handles.actuated_position_indices()] += deviation.joint_error_rad
    return q0


def advance(simulator, bd, timing: GaitTiming, *, steps: int, duration_s: float, physics: BipedConfig, config):
    """Run the simulator to `duration_s` (s) or a fall; returns its SimulatorStatus. With the
    motors' back-EMF damping (`added_powered_damping`), it stops at every `driver_breakpoints`
    time (at the plant's step `config.simulation.time_step_s`) to set the joints' damping from
    their drivers' gains (`apply_driver_damping`, by the `physics` config)."""
    status = None
    if added_powered_damping(physics) > 0:
        context = simulator.get_mutable_context()
        for t in driver_breakpoints(
            timing, num_steps=steps, window_s=bd.selector.window_s, time_step_s=config.simulation.time_step_s
        ):
            if t > 0:
                status = simulator.AdvanceTo(min(t, duration_s))
                if status.reason() == SimulatorStatus.ReturnReason.kReachedTerminationCondition:
                    break
                bd.apply_driver_damping(context, physics)
    if status is None or status.reason() != SimulatorStatus.ReturnReason.kReachedTerminationCondition:
        status = simulator.AdvanceTo(duration_s)
    return status


def fall_of(status, timing: GaitTiming, *, steps: int) -> Fall | None:
    """The fall a SimulatorStatus reports (the fall detector's termination); None when the walk
    did not fall."""
    if status.reason() != SimulatorStatus.ReturnReason.kReachedTerminationCondition:
        return None
    t = status.return_time()
    phase, _, k, _ = schedule_at(t, timing, num_steps=steps)
    return Fall(t=t, step=int(k), phase=Phase(phase).name, reason=status.message())


def simulate_walking(
    gait: Gait,
    config: BipedConfig,
    *,
    mode: str = "semi-active",
    dim: str = "sagittal",
    steps: int = 10,
    rest_s: float = 0.5,
    meshcat=None,
    log_period_s: float = 0.005,
    swing_powered=None,
    passive_powered=None,
    level_passive_foot: bool | None = None,
    gait3d=None,
    feedforward: str = "gait",
    deviation=None,
    push=None,
):
    """Simulate `steps` steps of `gait`; returns (WalkingLog, WalkRun, diagram).
    `analysis.walk.run_walking` adds the metrics.

    dim "3d": the gait with lateral sway (a Gait3D, from design.frontal) on the
    free-floating 12-DOF plant, the passive leg's motors off but those of the config's
    `controller.passive_powered_3d` (none by default), the swing leg's in SSP those the Gait3D
    powers (`Gait3D.swing_powered`; sagittal, the Gait's `passive_motors(0)`);
    `gait3d` (required for 3D): the Gait3D of `gait`, which holds both modes' torques.
    feedforward "open_chain" (powered, sagittal): `open_chain_feedforward`, in place of the Gait's
    closed-chain torques less the springs'.
    `deviation` (a `sim.deviation.RobotDeviation`): the simulated robot differs from the designed
    one (model error); the controller keeps `config` and the Gait.
    `push` (a `sim.push.Push`): a shove on the pelvis during the walk."""
    check_walk_options(mode=mode, dim=dim, steps=steps, feedforward=feedforward)
    if dim == "3d" and gait3d is None:
        raise ValueError("dim = '3d' walks a Gait3D of the gait: pass gait3d (design.frontal.builder.build_gait_3d)")
    ff_table = open_chain_feedforward(gait, config) if feedforward == "open_chain" else None
    timing = gait_timing(gait, config.timing.step_length_m)
    duration = steps * timing.step_duration_s + rest_s
    if swing_powered is None:
        swing_powered = gait3d.swing_powered() if dim == "3d" else gait.passive_motors(0)
    swing_powered = tuple(swing_powered)
    dsp_powered = tuple(sorted(set(gait.passive_motors(1)) | set(gait.passive_motors(2))))
    if dim == "3d":
        passive_powered = tuple(passive_powered) if passive_powered is not None else gait3d.passive_powered()
    if level_passive_foot is None:
        level_passive_foot = dim == "3d" and mode == "semi-active"
    spring_set = plant_springs(gait, mode=mode, dim=dim, gait3d=gait3d, deviation=deviation)
    physics = deviation.config if deviation is not None else config  # the robot the plant is
    noise = None
    if deviation is not None:
        dt = config.simulation.time_step_s
        noise = lambda handles: deviation.sensor_noise(handles, duration_s=duration, time_step_s=dt)
    bd = build_biped_diagram(
        physics,
        dim=dim,
        springs=gait.springs.mode if mode == "semi-active" else "none",
        mode=mode,
        make_reference=walk_reference(gait, config, steps=steps, mode=mode, gait3d=gait3d, feedforward=ff_table),
        num_steps=steps,
        spring_set=spring_set,
        meshcat=meshcat,
        timing=timing,
        swing_powered=swing_powered,
        passive_powered=passive_powered,
        dsp_powered=dsp_powered,
        extra=walk_extras(config, timing, steps=steps, push=push, end_s=duration),
        log_period_s=log_period_s,
        level_passive_foot=level_passive_foot,
        balance=stance_balance(gait, config, timing, steps, mode),
        sensor_noise=noise,
    )
    handles = bd.handles
    q0 = start_positions(handles, gait, gait3d=gait3d, deviation=deviation)
    prepare = (lambda c: deviation.apply(handles.plant, handles.model, c)) if deviation is not None else None
    simulator = make_simulator(bd, q0, config=physics, prepare_plant=prepare)
    if meshcat is not None:
        bd.meshcat_visualizer.StartRecording()
    start = time.perf_counter()
    status = advance(simulator, bd, timing, steps=steps, duration_s=duration, physics=physics, config=config)
    wall = time.perf_counter() - start
    fall = fall_of(status, timing, steps=steps)
    if meshcat is not None:
        bd.meshcat_visualizer.StopRecording()
        bd.meshcat_visualizer.PublishRecording()
    context = simulator.get_context()
    log = collect_walking_log(bd, context, gait, spring_set)
    sim_time = float(context.get_time())
    run = WalkRun(mode, dim, steps, timing, sim_time / wall, wall, sim_time, fall)
    return log, run, bd
