"""The simulation diagram: plant + springs + schedule + reference + PD/FF + selector + loggers.

  GaitSchedule ──fsm, active_leg, time_in_step──────────────┐
  reference ──desired_state, feedforward──► PdFeedforward ──► SemiActiveSelector ──► plant
  plant ──state──► PdFeedforward, CompositeSpring (composite mode) ──► plant
Loggers record the plant state, the actuation and the selector's leg gains.
"""

from __future__ import annotations

import dataclasses as dc

from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput

from .config import BipedConfig
from .control import PdFeedforwardController, SemiActiveSelector
from .model import AddBipedMultibody, BipedHandles
from .schedule import GaitSchedule


@dc.dataclass
class BipedDiagram:
    diagram: Diagram
    handles: BipedHandles
    schedule: GaitSchedule
    selector: SemiActiveSelector
    controller: PdFeedforwardController
    reference: object
    state_logger: object
    actuation_logger: object
    gains_logger: object
    meshcat_visualizer: object | None = None
    extras: dict = dc.field(default_factory=dict)

    def plant_context(self, root_context):
        return self.handles.plant.GetMyContextFromRoot(root_context)


def build_biped_diagram(config: BipedConfig, *, dim: str, springs: str, mode: str,
                        make_reference, num_steps: int, spring_set=None, log_period_s: float = 0.005,
                        meshcat=None, timing=None, swing_powered=None, passive_powered=None,
                        level_passive_foot=False, extra=None) -> BipedDiagram:
    """Assemble the diagram. `make_reference(handles)` returns the reference LeafSystem."""
    builder = DiagramBuilder()
    handles = AddBipedMultibody(builder, config, dim=dim, springs=springs, spring_set=spring_set)
    plant = handles.plant
    timing = timing or config.timing
    schedule = builder.AddNamedSystem("schedule", GaitSchedule(
        timing, num_steps=num_steps, first_leg=config.controller.first_active_leg))
    reference = builder.AddNamedSystem("reference", make_reference(handles))
    controller = builder.AddNamedSystem("pd_feedforward", PdFeedforwardController.for_biped(handles, config))
    selector = builder.AddNamedSystem("selector", SemiActiveSelector(
        handles.actuator_legs, dc.replace(config, timing=timing), mode=mode, effort_limits=handles.effort_limits(),
        swing_powered=None if swing_powered is None else [n.split("_", 1)[1] in swing_powered
                                                           for n in handles.joint_names],
        passive_powered=None if passive_powered is None else [n.split("_", 1)[1] in passive_powered
                                                               for n in handles.joint_names]))
    builder.Connect(plant.get_state_output_port(), controller.GetInputPort("plant_state"))
    desired = reference.GetOutputPort("desired_state")
    if level_passive_foot:
        from .walking import SwingFootLeveler
        leveler = builder.AddNamedSystem("passive_foot_leveler", SwingFootLeveler(handles))
        builder.Connect(desired, leveler.GetInputPort("desired_state"))
        builder.Connect(plant.get_state_output_port(), leveler.GetInputPort("plant_state"))
        builder.Connect(schedule.GetOutputPort("active_leg"), leveler.GetInputPort("active_leg"))
        builder.Connect(schedule.GetOutputPort("fsm"), leveler.GetInputPort("fsm"))
        desired = leveler.GetOutputPort("desired_state")
    builder.Connect(desired, controller.GetInputPort("desired_state"))
    builder.Connect(reference.GetOutputPort("feedforward_torque"), controller.GetInputPort("feedforward_torque"))
    builder.Connect(controller.GetOutputPort("torque"), selector.GetInputPort("torque_command"))
    for name in ("fsm", "active_leg", "time_in_step"):
        builder.Connect(schedule.GetOutputPort(name), selector.GetInputPort(name))
    builder.Connect(selector.GetOutputPort("actuation"), plant.get_actuation_input_port())
    state_logger = LogVectorOutput(plant.get_state_output_port(), builder, log_period_s)
    actuation_logger = LogVectorOutput(selector.GetOutputPort("actuation"), builder, log_period_s)
    gains_logger = LogVectorOutput(selector.GetOutputPort("joint_gains"), builder, log_period_s)
    extras = extra(builder, handles, schedule) if extra is not None else {}
    visualizer = None
    if meshcat is not None:
        from pydrake.geometry import MeshcatVisualizer
        visualizer = MeshcatVisualizer.AddToBuilder(builder, handles.scene_graph, meshcat)
    diagram = builder.Build()
    return BipedDiagram(diagram, handles, schedule, selector, controller, reference,
                        state_logger, actuation_logger, gains_logger, visualizer, extras)


def make_simulator(bd: BipedDiagram, q0, v0=None) -> Simulator:
    simulator = Simulator(bd.diagram)
    context = simulator.get_mutable_context()
    plant_context = bd.plant_context(context)
    bd.handles.plant.SetPositions(plant_context, q0)
    if v0 is not None:
        bd.handles.plant.SetVelocities(plant_context, v0)
    simulator.Initialize()
    return simulator
