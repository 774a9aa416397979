"""The simulation diagram: plant + springs + schedule + reference + PD/FF + selector + drives + loggers.

  reference (TrajectorySource) ──desired_state, feedforward──► PdFeedforward (MatrixGain, Adder) ──torque──►
  selector's gains (its schedule, played by the drive) ──► MotorDrive ──actuation──► plant
  plant ──state──► PdFeedforward, MotorDrive, CompositeSpring (composite mode) ──► plant
  GaitSchedule ──fsm, active_leg, time_in_step──► SemiActiveSelector (the rule; Systems of the
  diagram only where its port is the gains, semi-active without steps); the schedule's table
  (TrajectorySource) ──[fsm, active_leg]──► SwingFootLeveler (3D)
One logger (a `Multiplexer` of the logged signals into one `VectorLogSink`, `SharedLogger`)
records the plant state, the drive's actuation and its inputs (the electrical quantities follow
from them, `model.motor.DriveLog`), and the drivers' gains; with gear friction
(`model.plant.add_gear_friction`) the plant's actuation is [drive; zeros] and its net actuation,
the friction included, is logged too; `extra` adds its own signals to it.
"""

from __future__ import annotations

import dataclasses as dc

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import Adder, ConstantVectorSource, LogVectorOutput, Multiplexer, TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from biped_drake.choices import joint_kind
from biped_drake.config import LEGS, BipedConfig, joint_damping
from biped_drake.model.motor import MotorDrive
from biped_drake.model.plant import AddBipedMultibody, BipedHandles
from biped_drake.sim.control import (
    SelectorSchedule,
    SemiActiveSelector,
    pd_feedforward_for_biped,
    sensor_offsets_rad,
)
from biped_drake.sim.schedule import GaitSchedule


class SharedLogger:
    """Signals logged at one period by one logger: `add(port)` returns the signal's view, whose
    `FindLog(context)` has `sample_times()` and `data()` (its rows) like a `LogVectorOutput`'s log;
    `build()` (once, after the last `add`) muxes the ports into one `VectorLogSink`. One logger
    of a Multiplexer is one publish event per period where a logger per signal is one each."""

    def __init__(self, builder: DiagramBuilder, period_s: float):
        self._builder, self._period_s = builder, period_s
        self._ports, self.logger = [], None

    def add(self, port) -> "LoggedRows":
        start = sum(p.size() for p in self._ports)
        self._ports.append(port)
        return LoggedRows(self, slice(start, start + port.size()))

    def build(self) -> None:
        mux = self._builder.AddNamedSystem("logged_signals", Multiplexer([p.size() for p in self._ports]))
        for i, port in enumerate(self._ports):
            self._builder.Connect(port, mux.get_input_port(i))
        self.logger = LogVectorOutput(mux.get_output_port(), self._builder, self._period_s)


class LoggedRows:
    """One signal of a `SharedLogger`: `FindLog(context)` is its log (sample times, its rows)."""

    def __init__(self, shared: SharedLogger, rows: slice):
        self._shared, self._rows = shared, rows

    def FindLog(self, context) -> "_Rows":
        return _Rows(self._shared.logger.FindLog(context), self._rows)


class _Rows:
    def __init__(self, log, rows: slice):
        self._log, self._rows = log, rows

    def sample_times(self) -> np.ndarray:
        return self._log.sample_times()

    def data(self) -> np.ndarray:
        return self._log.data()[self._rows]

    def num_samples(self) -> int:
        return self._log.num_samples()


@dc.dataclass
class BipedDiagram:
    diagram: Diagram
    handles: BipedHandles
    schedule: GaitSchedule
    selector: SemiActiveSelector
    controller: Diagram  # sim.control.PdFeedforwardController
    reference: object
    state_logger: object
    actuation_logger: object
    gains_logger: object
    drive: object = None
    drive_logger: object = None
    friction_logger: object = None  # the plant's net actuation, [motors; gear friction], when it has gear friction
    meshcat_visualizer: object | None = None
    extras: dict = dc.field(default_factory=dict)

    def plant_context(self, root_context):
        return self.handles.plant.GetMyContextFromRoot(root_context)

    def apply_driver_damping(self, root_context, config: BipedConfig) -> None:
        """Each joint's damping from its driver's state, as the plant's joint damping parameter:
        mechanical always, plus the motor's back-EMF damping b_e times its driver gain (the
        selector's gains now, by its rule). SAP integrates joint damping implicitly; the same torque
        fed back through the actuation input would be explicit, and unstable on the light swing
        foot (b_e dt / I_foot >> 2). Call it wherever the gains change (`driver_breakpoints`)."""
        gains = self.selector.gains_at(root_context.get_time())
        context = self.plant_context(root_context)
        damping = joint_damping(config, gains)
        for name, b in zip(self.handles.joint_names, damping):
            self.handles.joint(name).SetDamping(context, float(b))


def driver_breakpoints(timing, *, num_steps: int, window_s: float, time_step_s: float) -> np.ndarray:
    """Times (s) at which a driver gain can change: each phase start, and every plant step
    inside each hand-over window (the gains cross there, section VI)."""
    T = timing.step_duration_s
    t4 = timing.t4_s - timing.t1_s
    times = [0.0]
    for k in range(num_steps):
        t0 = k * T
        window = t0 + t4 - 0.5 * window_s + np.arange(0.0, window_s + time_step_s, time_step_s)
        times.extend([t0, t0 + timing.t3_s - timing.t1_s, *window, t0 + T])
    return np.unique(np.round(times, 9))


def add_plant(builder: DiagramBuilder, config: BipedConfig, *, dim: str, springs: str, spring_set=None) -> BipedHandles:
    """The MultibodyPlant and its SceneGraph (`model.plant.AddBipedMultibody`), with the springs:
    `springs` the spring mode ("none": no spring force elements), `spring_set` the stiffnesses
    (N*m/rad) and rest angles (rad) of the designed springs."""
    return AddBipedMultibody(builder, config, dim=dim, springs=springs, spring_set=spring_set)


def add_schedule(builder: DiagramBuilder, config: BipedConfig, timing, *, num_steps: int, in_diagram: bool):
    """The GaitSchedule of `num_steps` steps at `timing` (s), the first active leg from the config;
    a System of the diagram only when `in_diagram` (a semi-active diagram without steps), else a
    plain object whose rule the selector tabulates (a Python System costs every plant step: the
    simulator asks each for its witness functions)."""
    schedule = GaitSchedule(timing, num_steps=num_steps, first_leg=config.controller.first_active_leg)
    return builder.AddNamedSystem("schedule", schedule) if in_diagram else schedule


def add_controller(builder: DiagramBuilder, handles: BipedHandles, config: BipedConfig):
    """The PD + feedforward controller (`sim.control.pd_feedforward_for_biped`): tau = tau_ff +
    Kp (q_d - q) + Kd (v_d - v), N*m per actuated joint, the config's gains."""
    return builder.AddNamedSystem("pd_feedforward", pd_feedforward_for_biped(handles, config))


def add_selector(
    builder: DiagramBuilder,
    handles: BipedHandles,
    config: BipedConfig,
    timing,
    *,
    mode: str,
    num_steps: int,
    in_diagram: bool,
    swing_powered=None,
    passive_powered=None,
    dsp_powered=None,
) -> SemiActiveSelector:
    """The semi-active selector: each driver's gain (0 off .. 1 on) by the rule of section VI at
    `timing`, with the joint kinds in `swing_powered` (SSP), `dsp_powered` (DSP1/DSP2) and
    `passive_powered` (always) kept on on the passive leg; its gains tabulated at the plant's
    steps. A System of the diagram only when `in_diagram`."""

    def mask(kinds):  # joint kinds -> one bool per actuator
        return None if kinds is None else [joint_kind(n) in kinds for n in handles.joint_names]

    selector = SemiActiveSelector(
        handles.actuator_legs,
        dc.replace(config, timing=timing),
        mode=mode,
        effort_limits=handles.effort_limits(),
        swing_powered=mask(swing_powered),
        passive_powered=mask(passive_powered),
        dsp_powered=mask(dsp_powered),
        schedule=SelectorSchedule(
            num_steps=num_steps,
            first_leg=LEGS.index(config.controller.first_active_leg),
            time_step_s=config.simulation.time_step_s,
        ),
    )
    return builder.AddNamedSystem("selector", selector) if in_diagram else selector


def add_measured_state(builder: DiagramBuilder, handles: BipedHandles, config: BipedConfig, sensor_noise=None):
    """The plant state [q; v] (rad, m; rad/s, m/s) as the controller and the leveller measure it:
    plus `sensor_noise(handles)`'s trajectory (nx) when it gives one (an `Adder`
    "measured_state"), plus the joint sensors' calibration offsets (rad, `robot.sensor_offset_deg`)
    when any is nonzero (an `Adder` "offset_state"). Returns the measured state's output port."""
    plant = handles.plant
    nx = plant.num_positions() + plant.num_velocities()
    measured = plant.get_state_output_port()
    noise_trajectory = sensor_noise(handles) if sensor_noise is not None else None
    if noise_trajectory is not None:
        noise = builder.AddNamedSystem("sensor_noise", TrajectorySource(noise_trajectory))
        noisy = builder.AddNamedSystem("measured_state", Adder(2, nx))
        builder.Connect(measured, noisy.get_input_port(0))
        builder.Connect(noise.get_output_port(), noisy.get_input_port(1))
        measured = noisy.get_output_port()
    offsets = sensor_offsets_rad(config, handles.joint_names)
    if offsets.any():
        x_offset = np.zeros(nx)
        x_offset[handles.actuated_position_indices()] = offsets
        offset = builder.AddNamedSystem("sensor_offsets", ConstantVectorSource(x_offset))
        offset_state = builder.AddNamedSystem("offset_state", Adder(2, nx))
        builder.Connect(measured, offset_state.get_input_port(0))
        builder.Connect(offset.get_output_port(), offset_state.get_input_port(1))
        measured = offset_state.get_output_port()
    return measured


def add_leveller(builder: DiagramBuilder, handles: BipedHandles, schedule, config: BipedConfig, desired, measured):
    """The passive foot's leveller (`sim.reference.SwingFootLeveler`, 3D): the passive ankle's
    desired roll (and in SSP its pitch) corrected, rad, for the pelvis's tilt and the passive
    hip's tracking error in the measured state; the schedule's [fsm, active_leg] tabulated at the
    plant's steps (`config.simulation.time_step_s`, s) and played in C++. Returns the levelled
    desired state's output port."""
    from biped_drake.sim.reference import SwingFootLeveler

    leveler = builder.AddNamedSystem("passive_foot_leveler", SwingFootLeveler(handles))
    table = builder.AddNamedSystem(
        "schedule_table", TrajectorySource(schedule.trajectory(config.simulation.time_step_s))
    )
    builder.Connect(desired, leveler.GetInputPort("desired_state"))
    builder.Connect(measured, leveler.GetInputPort("plant_state"))
    builder.Connect(table.get_output_port(), leveler.GetInputPort("schedule"))
    return leveler.GetOutputPort("desired_state")


def add_balance(builder: DiagramBuilder, handles: BipedHandles, command, balance, measured):
    """The command (n_u, N*m) plus the torques of `balance(builder, handles, measured)` (an
    `Adder` "plus_balance"). Returns the sum's output port."""
    plus_balance = builder.AddNamedSystem("plus_balance", Adder(2, handles.num_actuators))
    builder.Connect(command, plus_balance.get_input_port(0))
    builder.Connect(balance(builder, handles, measured), plus_balance.get_input_port(1))
    return plus_balance.get_output_port()


def drive_gains(handles: BipedHandles, selector: SemiActiveSelector, *, mode: str, num_steps: int):
    """The drivers' gains (0 off .. 1 on per actuator) as a trajectory the drive plays itself: all
    on when powered, the selector's tabulated schedule when it has steps; None for a semi-active
    diagram without steps, whose drive reads the selector's `joint_gains` port."""
    if mode == "powered":
        return PiecewisePolynomial(np.ones((handles.num_actuators, 1)))
    if num_steps > 0:
        return selector.gains_trajectory()
    return None


def add_drive(builder: DiagramBuilder, handles: BipedHandles, config: BipedConfig, enable) -> MotorDrive:
    """The motor drive (`model.motor.MotorDrive`): the commanded torque (N*m) through each
    gearmotor at its gain, limited by its voltage, back-EMF and stall torque; `enable` the gains'
    trajectory (`drive_gains`), or None to read them from its `enable` port. Not metered: the logs
    hold its inputs, from which `DriveLog` has every quantity."""
    plant = handles.plant
    drive = MotorDrive(
        config.motor,
        v_index=handles.actuated_velocity_indices(),
        num_positions=plant.num_positions(),
        num_velocities=plant.num_velocities(),
        effort_limits=handles.effort_limits(),
        meter=False,
        enable=enable,
    )
    return builder.AddNamedSystem("motor_drive", drive)


def connect_controller(builder: DiagramBuilder, controller, measured, desired, feedforward):
    """The controller's inputs: the measured state [q; v], the desired state [q_d; v_d] (rad,
    rad/s) and the feedforward torque (N*m). Returns its torque command's output port."""
    builder.Connect(measured, controller.GetInputPort("plant_state"))
    builder.Connect(desired, controller.GetInputPort("desired_state"))
    builder.Connect(feedforward, controller.GetInputPort("feedforward_torque"))
    return controller.GetOutputPort("torque")


def connect_selector(builder: DiagramBuilder, schedule, selector: SemiActiveSelector, command) -> None:
    """The selector's inputs, when it is a System of the diagram: the torque command (N*m) and the
    schedule's fsm, active leg and time in step (s)."""
    builder.Connect(command, selector.GetInputPort("torque_command"))
    for name in ("fsm", "active_leg", "time_in_step"):
        builder.Connect(schedule.GetOutputPort(name), selector.GetInputPort(name))


def connect_drive(builder: DiagramBuilder, handles: BipedHandles, drive: MotorDrive, command, selector_gains=None):
    """The drive's inputs: the torque command (N*m), the plant's true state (its joint rates, rad/s)
    and, when its gains are not its own trajectory, the selector's `selector_gains` port. Returns
    the port of the gains it applies (0 off .. 1 on per actuator), to be logged."""
    if selector_gains is not None:
        builder.Connect(selector_gains, drive.GetInputPort("enable"))
    builder.Connect(command, drive.GetInputPort("torque_command"))
    builder.Connect(handles.plant.get_state_output_port(), drive.GetInputPort("plant_state"))
    return selector_gains if selector_gains is not None else drive.GetOutputPort("enable")


def connect_actuation(builder: DiagramBuilder, handles: BipedHandles, actuation):
    """The drive's actuation (n_u, N*m) into the plant. With gear friction
    (`model.plant.add_gear_friction`) the plant's actuation is [drive; zeros] (its own friction
    actuators: zero input, zero desired rate) and its net actuation, the friction included, is
    returned to be logged; else None."""
    plant = handles.plant
    if not handles.gear_friction:
        builder.Connect(actuation, plant.get_actuation_input_port())
        return None
    n = handles.num_actuators
    mux = builder.AddNamedSystem("actuation_with_gear_friction", Multiplexer([n, n]))
    builder.Connect(actuation, mux.get_input_port(0))
    builder.Connect(builder.AddSystem(ConstantVectorSource(np.zeros(n))).get_output_port(), mux.get_input_port(1))
    builder.Connect(mux.get_output_port(), plant.get_actuation_input_port())
    desired_zero = np.zeros(plant.get_desired_state_input_port(handles.model).size())
    builder.Connect(
        builder.AddSystem(ConstantVectorSource(desired_zero)).get_output_port(),
        plant.get_desired_state_input_port(handles.model),
    )
    return plant.get_net_actuation_output_port()


def add_visualizer(builder: DiagramBuilder, handles: BipedHandles, meshcat):
    """Drake's MeshcatVisualizer of the scene on `meshcat`, with the feet's contact forces
    (`add_contact_forces`)."""
    from pydrake.geometry import MeshcatVisualizer

    visualizer = MeshcatVisualizer.AddToBuilder(builder, handles.scene_graph, meshcat)
    add_contact_forces(builder, handles, meshcat)
    return visualizer


def build_biped_diagram(
    config: BipedConfig,
    *,
    dim: str,
    springs: str,
    mode: str,
    make_reference,
    num_steps: int,
    spring_set=None,
    log_period_s: float = 0.005,
    meshcat=None,
    timing=None,
    swing_powered=None,
    passive_powered=None,
    dsp_powered=None,
    level_passive_foot=False,
    extra=None,
    sensor_noise=None,
    balance=None,
) -> BipedDiagram:
    """Assemble the diagram: each subsystem added by its function, then the wiring.
    `make_reference(handles)` returns the reference LeafSystem.
    `sensor_noise(handles)`: a PiecewisePolynomial (nx), or None, added to the plant state that
    the controller and the leveller measure (the drive's physics keeps the true rates).
    `balance(builder, handles, measured_state_port)`: an output port of torques (n_u, N*m) added
    to the controller's command (the active leg's balance feedback).
    `extra(builder, handles, schedule, log)`: a dict of extras; `log(port)` logs a port with the
    diagram's signals (`SharedLogger.add`)."""
    builder = DiagramBuilder()
    log = SharedLogger(builder, log_period_s)
    handles = add_plant(builder, config, dim=dim, springs=springs, spring_set=spring_set)
    plant = handles.plant
    timing = timing or config.timing
    # only a semi-active diagram without steps has the schedule and the selector as Systems; else
    # the drivers' gains, known in advance, play from a trajectory (`drive_gains`)
    selector_in_diagram = mode != "powered" and num_steps <= 0
    schedule = add_schedule(builder, config, timing, num_steps=num_steps, in_diagram=selector_in_diagram)
    reference = builder.AddNamedSystem("reference", make_reference(handles))
    controller = add_controller(builder, handles, config)
    selector = add_selector(
        builder,
        handles,
        config,
        timing,
        mode=mode,
        num_steps=num_steps,
        in_diagram=selector_in_diagram,
        swing_powered=swing_powered,
        passive_powered=passive_powered,
        dsp_powered=dsp_powered,
    )
    measured = add_measured_state(builder, handles, config, sensor_noise)
    desired = reference.GetOutputPort("desired_state")
    if level_passive_foot:
        desired = add_leveller(builder, handles, schedule, config, desired, measured)
    command = connect_controller(builder, controller, measured, desired, reference.GetOutputPort("feedforward_torque"))
    if balance is not None:
        command = add_balance(builder, handles, command, balance, measured)
    if selector_in_diagram:
        connect_selector(builder, schedule, selector, command)
    enable = drive_gains(handles, selector, mode=mode, num_steps=num_steps)
    drive = add_drive(builder, handles, config, enable)
    selector_gains = selector.GetOutputPort("joint_gains") if enable is None else None
    gains_port = connect_drive(builder, handles, drive, command, selector_gains)
    net_actuation = connect_actuation(builder, handles, drive.GetOutputPort("actuation"))
    friction_logger = log.add(net_actuation) if net_actuation is not None else None
    state_logger = log.add(plant.get_state_output_port())
    actuation_logger = log.add(drive.GetOutputPort("actuation"))
    drive_logger = log.add(drive.GetOutputPort("command_gain_rate"))
    gains_logger = log.add(gains_port)
    extras = extra(builder, handles, schedule, log.add) if extra is not None else {}
    log.build()
    visualizer = add_visualizer(builder, handles, meshcat) if meshcat is not None else None
    return BipedDiagram(
        builder.Build(),
        handles,
        schedule,
        selector,
        controller,
        reference,
        state_logger,
        actuation_logger,
        gains_logger,
        drive,
        drive_logger,
        friction_logger=friction_logger,
        meshcat_visualizer=visualizer,
        extras=extras,
    )


CONTACT_ARROW_WEIGHT_M = 0.2  # m: the length of an arrow carrying the robot's whole weight


def add_contact_forces(builder: DiagramBuilder, handles: BipedHandles, meshcat):
    """Drake's ContactVisualizer on `meshcat`: one arrow per foot corner sphere in contact, its
    length the contact force at CONTACT_ARROW_WEIGHT_M per robot weight (m g; none below 0.1 % of
    it), drawn at its publish period and kept in a recording (`Meshcat.StartRecording`) with the
    robot's poses. From the contact results alone (its overload without the scene's query port):
    the plant still lists the URDF's foot collision geometries that `model.plant._register_contact`
    removed from the scene graph, and the named overload fails on them at initialization."""
    from pydrake.multibody.meshcat import ContactVisualizer, ContactVisualizerParams

    plant = handles.plant
    mass = sum(plant.get_body(i).default_mass() for i in plant.GetBodyIndices(handles.model))
    weight = mass * float(np.linalg.norm(plant.gravity_field().gravity_vector()))
    params = ContactVisualizerParams()
    params.newtons_per_meter = weight / CONTACT_ARROW_WEIGHT_M
    params.force_threshold = 1e-3 * weight
    return ContactVisualizer.AddToBuilder(builder, plant.get_contact_results_output_port(), meshcat, params)


def make_simulator(bd: BipedDiagram, q0, v0=None, config: BipedConfig | None = None, prepare_plant=None) -> Simulator:
    """A simulator at positions q0 (and velocities v0); with `config`, the joints' damping
    set from the drivers' state at t = 0 (`apply_driver_damping`); `prepare_plant(plant_context)`
    runs before the simulator initializes (a model error's parameters). While a
    `progress.simulated_time_bar` is open, the simulator moves it."""
    from biped_drake.progress import open_bar

    simulator = Simulator(bd.diagram)
    bar = open_bar()
    monitor = bar.monitor() if bar is not None else None
    if monitor is not None:
        simulator.set_monitor(monitor)
    context = simulator.get_mutable_context()
    plant_context = bd.plant_context(context)
    bd.handles.plant.SetPositions(plant_context, q0)
    if v0 is not None:
        bd.handles.plant.SetVelocities(plant_context, v0)
    if config is not None:
        bd.apply_driver_damping(context, config)
    if prepare_plant is not None:
        prepare_plant(plant_context)
    simulator.Initialize()
    return simulator
