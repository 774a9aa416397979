"""Balance from the active leg, beyond the paper: in single support the stance leg (the powered one)
adds to its ankle pitch torque k (v - v_ref), v the pelvis's measured forward speed and v_ref the
Gait's at that instant (m/s), k = `controller.stance_ankle_speed_gain_Nms_per_m`. A robot that
lags its gait (v < v_ref) gets an ankle torque that tips it forward, one that runs ahead is held
back; the passive leg stays unpowered. The paper's controller is k = 0 (no such term)."""

from __future__ import annotations

import numpy as np
from pydrake import symbolic
from pydrake.multibody.tree import JacobianWrtVariable
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import MatrixGain, Multiplexer, SymbolicVectorSystem, TrajectorySource

from biped_drake.config import LEGS
from biped_drake.sim.schedule import Phase, held_at_steps, schedule_at


def forward_speed_row(handles) -> np.ndarray:
    """The row (nx) that maps the plant state to the pelvis origin's forward speed (world +y, m/s);
    constant, because the pelvis is the root body."""
    plant = handles.plant
    context = plant.CreateDefaultContext()
    J = plant.CalcJacobianTranslationalVelocity(
        context,
        JacobianWrtVariable.kV,
        plant.GetBodyByName("pelvis", handles.model).body_frame(),
        np.zeros(3),
        plant.world_frame(),
        plant.world_frame(),
    )
    return np.concatenate([np.zeros(plant.num_positions()), J[1]])


def balance_table(gait, timing, *, num_steps: int, time_step_s: float) -> np.ndarray:
    """Rows [v_ref (m/s), left stance gate, right stance gate] at every plant step of the walk, then
    zeros: the gate is 1 for the active leg in SSP (it is the stance leg), else 0."""
    count = round(num_steps * timing.step_duration_s / time_step_s) + 2
    t_gait = gait.time - gait.time[0]
    rows = np.zeros((count, 3))
    for j in range(count):
        phase, leg, _, tau = schedule_at(j * time_step_s, timing, num_steps=num_steps)
        if phase == Phase.SSP:
            rows[j, 0] = np.interp(tau, t_gait, gait.v[:, 0])
            rows[j, 1 + leg] = 1.0
    return rows


class StanceAnkleBalance(Diagram):
    """Input `plant_state` (measured); output `torque` (n_u, N*m): k gate_leg(t) (v - v_ref(t)) at
    each leg's ankle pitch, zero elsewhere. Built from C++ systems: a `MatrixGain` for v, a
    `TrajectorySource` of `balance_table`, a `SymbolicVectorSystem` for the product."""

    def __init__(self, handles, gait, timing, *, num_steps: int, gain_Nms_per_m: float, time_step_s: float):
        super().__init__()
        names = list(handles.joint_names)
        v, v_ref, gate_left, gate_right = (symbolic.Variable(n) for n in ("v", "v_ref", "gate_left", "gate_right"))
        gates = dict(zip(LEGS, (gate_left, gate_right)))
        out = [
            gain_Nms_per_m * gates[name.split("_", 1)[0]] * (v - v_ref)
            if name.endswith("_ankle_pitch")
            else symbolic.Expression(0.0)
            for name in names
        ]
        table = balance_table(gait, timing, num_steps=num_steps, time_step_s=time_step_s)
        builder = DiagramBuilder()
        speed = builder.AddNamedSystem("forward_speed", MatrixGain(forward_speed_row(handles)[None, :]))
        schedule = builder.AddNamedSystem("reference_and_gates", TrajectorySource(held_at_steps(table, time_step_s)))
        inputs = builder.AddNamedSystem("inputs", Multiplexer([1, 3]))
        rule = builder.AddNamedSystem(
            "rule", SymbolicVectorSystem(input=[v, v_ref, gate_left, gate_right], output=np.array(out))
        )
        builder.Connect(speed.get_output_port(), inputs.get_input_port(0))
        builder.Connect(schedule.get_output_port(), inputs.get_input_port(1))
        builder.Connect(inputs.get_output_port(), rule.get_input_port())
        builder.ExportInput(speed.get_input_port(), "plant_state")
        builder.ExportOutput(rule.get_output_port(), "torque")
        builder.BuildInto(self)
