"""Balance from the active leg, beyond the paper: a step-to-step correction of the stance ankle.

At the start of every step the pelvis's advance over the last step, d_k (m, measured), is set
against the Gait's, L; the stance ankle's torque bias b (N*m) moves by K (L - d_k), within
+-`controller.stance_ankle_bias_limit_Nm`, and the stance leg (the powered one) adds b to its
ankle pitch torque through the next single support. A robot that falls behind its gait gets an
ankle push that tips it forward; one that runs ahead is held back. The passive leg stays
unpowered. K = `controller.step_advance_gain_Nm_per_m`; K = 0 is the paper's controller.
Measured (docs/results.md): a pure speed feedback in single support (k (v_ref - v)) bought
nothing under model error; this step-to-step integral does.
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import TrajectoryAffineSystem
from pydrake.trajectories import PiecewisePolynomial

from biped_drake.config import LEGS
from biped_drake.model.leaf import PyLeafSystem
from biped_drake.sim.schedule import Phase, held_at_steps, schedule_at


def forward_position_index(handles) -> int:
    """Index in the plant's positions of the pelvis origin's forward coordinate (world +y): the
    planar joint's first coordinate (sagittal), the floating base's y (3D)."""
    plant = handles.plant
    pelvis = plant.GetBodyByName("pelvis", handles.model)
    if pelvis.is_floating_base_body():
        return pelvis.floating_positions_start() + 5  # [quaternion (4); x, y, z]
    return plant.GetJointByName("pelvis_sagittal", handles.model).position_start()


def stance_gates(timing, *, num_steps: int, time_step_s: float) -> np.ndarray:
    """Rows [left, right] at every plant step of the walk, then zeros: 1 for the active leg in SSP
    (it is the stance leg), else 0."""
    count = round(num_steps * timing.step_duration_s / time_step_s) + 2
    rows = np.zeros((count, 2))
    for j in range(count):
        phase, leg, _, _ = schedule_at(j * time_step_s, timing, num_steps=num_steps)
        if phase == Phase.SSP:
            rows[j, leg] = 1.0
    return rows


class StepAdvanceRegulator(PyLeafSystem):
    """Discrete state [b (N*m), pelvis forward position at the last step's start (m)], updated once
    per step, at each step's start (module docstring); output `bias` b. The output depends on the
    state alone, so between updates the plant reads it from the cache, without calling Python."""

    def __init__(
        self, *, position_index: int, nx: int, advance_m: float, gain: float, limit: float, timing, num_steps: int
    ):
        super().__init__()
        self._i, self._advance, self._gain, self._limit = position_index, advance_m, gain, limit
        self._T, self._num_steps = timing.step_duration_s, num_steps
        self.DeclareVectorInputPort("plant_state", nx)
        self._state = self.DeclareDiscreteState([0.0, np.nan])
        self.DeclarePeriodicDiscreteUpdateEvent(self._T, 0.0, self._update)
        self.DeclareVectorOutputPort(
            "bias",
            1,
            lambda c, o: o.SetAtIndex(0, c.get_discrete_state(self._state).get_value()[0]),
            {self.xd_ticket()},
        )

    def _update(self, context, state) -> None:
        b, last = context.get_discrete_state(self._state).get_value()
        x = self.get_input_port().Eval(context)[self._i]
        k = round(context.get_time() / self._T)
        if np.isfinite(last) and k <= self._num_steps:
            b = float(np.clip(b + self._gain * (self._advance - (x - last)), -self._limit, self._limit))
        state.get_mutable_vector(self._state).SetFromVector([b, x])


def StanceAnkleBalance(  # a System factory, named like the System it returns
    handles, gait, timing, *, num_steps: int, gain_Nm_per_m: float, limit_Nm: float, time_step_s: float
) -> Diagram:
    """Input `plant_state` (measured); output `torque` (n_u, N*m): b gate_leg(t) at each leg's
    ankle pitch, zero elsewhere (b from `StepAdvanceRegulator`; the product a C++
    `TrajectoryAffineSystem`, y = D(t) b, D the column of gates, `stance_gates` held at the steps)."""
    plant = handles.plant
    names = list(handles.joint_names)
    n = len(names)
    gates = stance_gates(timing, num_steps=num_steps, time_step_s=time_step_s)
    column = np.zeros((len(gates), n))  # D(t) per plant step: the ankle pitch's gate, else 0
    for i, name in enumerate(names):
        if name.endswith("_ankle_pitch"):
            column[:, i] = gates[:, LEGS.index(name.split("_", 1)[0])]
    D = held_at_steps(column, time_step_s)
    D.Reshape(n, 1)
    builder = DiagramBuilder()
    regulator = builder.AddNamedSystem(
        "step_advance_regulator",
        StepAdvanceRegulator(
            position_index=forward_position_index(handles),
            nx=plant.num_positions() + plant.num_velocities(),
            advance_m=float(gait.q[-1, 0] - gait.q[0, 0]),
            gain=gain_Nm_per_m,
            limit=limit_Nm,
            timing=timing,
            num_steps=num_steps,
        ),
    )

    def constant(rows, cols):  # a matrix of zeros at all times
        return PiecewisePolynomial(np.zeros((rows, cols)))

    rule = builder.AddNamedSystem(
        "rule",
        TrajectoryAffineSystem(constant(0, 0), constant(0, 1), constant(0, 1), constant(n, 0), D, constant(n, 1)),
    )
    builder.Connect(regulator.get_output_port(), rule.get_input_port())
    builder.ExportInput(regulator.get_input_port(), "plant_state")
    builder.ExportOutput(rule.get_output_port(), "torque")
    diagram = builder.Build()
    return diagram
