"""What the controller tracks: the Gait played step after step (mirrored per step), and the passive
foot's levelling in 3D."""

from __future__ import annotations

import numpy as np
from pydrake import symbolic
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import Demultiplexer, MatrixGain, Multiplexer, SymbolicVectorSystem, TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from biped_drake.config import LEGS
from biped_drake.gait import JOINT_ORDER, Gait
from biped_drake.model.elementwise import SYMBOLIC
from biped_drake.sim.schedule import Phase


class GaitSampler:
    """Desired joint angles, rates and feedforward torques along `num_steps` steps of a Gait, at
    any time (the rule GaitReference plays; not a System: no state, no ports).

    Step k plays the Gait (left leg active) for even k and the Gait with its legs exchanged for
    odd k; before t = 0 and after the last step it holds the first / last posture, at rest.
    Samples are [q_d; v_d] (2 n_u, rad, rad/s) and tau_ff (n_u, N*m) in the plant's actuator
    order; joints the Gait does not move (roll, yaw) get zeros.
    mode "powered": the feedforward adds the torques the removed springs gave, -K (theta - rest),
    and, at the joints the Gait leaves unpowered, the back-EMF damping their drivers now add
    (`added_damping` theta_dot, N*m*s/rad: b_e for an open-circuit driver, zero for a compensated
    drive or a short-brake).
    `feedforward` (N, 6) in JOINT_ORDER on the Gait's knots replaces it (`open_chain_feedforward`).
    """

    def __init__(
        self,
        gait: Gait,
        joint_names,
        *,
        num_steps: int,
        mode: str,
        gait3d=None,
        added_damping: float = 0.0,
        feedforward: np.ndarray | None = None,
    ):
        self.gait = gait
        self.gait3d = gait3d
        if gait3d is not None:
            assert tuple(joint_names) == tuple(gait3d.joint_names), "3D gait built for another joint order"
            from biped_drake.gait3d import ROLL_YAW

            self._mirror_sign = np.array([-1.0 if n.split("_", 1)[1] in ROLL_YAW else 1.0 for n in joint_names])
        self.num_steps = int(num_steps)
        self.mode = mode
        self.T = gait.step_duration
        self.num_joints = len(joint_names)
        self._cols = np.array([JOINT_ORDER.index(n) if n in JOINT_ORDER else -1 for n in joint_names])
        ff = gait.powered_torque(added_damping) if mode == "powered" else gait.tau
        self._ff = ff if feedforward is None else np.asarray(feedforward, float)

    def _step_time(self, t: float):
        if t <= 0.0:
            return 0, 0.0
        if t >= self.num_steps * self.T:
            return self.num_steps - 1, self.T
        k = int(t // self.T)
        return k, t - k * self.T

    def sample_3d(self, t: float):
        """(q, v, tau_ff) of the 12 joints in actuator order at time t: the 3D gait, its legs
        exchanged on odd steps (mirrored: roll and yaw change sign)."""
        from biped_drake.gait import hermite

        g3 = self.gait3d
        k, tau = self._step_time(t)
        _, i0, i1, h, s = self.gait.segment(tau)
        q = hermite(g3.joints[i0], g3.joint_rates[i0], g3.joints[i1], g3.joint_rates[i1], h, s)
        v = (1 - s) * g3.joint_rates[i0] + s * g3.joint_rates[i1]
        ff = (1 - s) * g3.tau[self.mode][i0] + s * g3.tau[self.mode][i1]
        if t >= self.num_steps * self.T:
            v = np.zeros_like(v)
        if k % 2 == 1:
            n = len(q) // 2
            q, v, ff = (self._mirror_sign * np.r_[x[n:], x[:n]] for x in (q, v, ff))
        return q, v, ff

    def sample(self, t: float):
        """(q_j, v_j, tau_ff) of the six pitch joints in JOINT_ORDER at time t."""
        g = self.gait
        k, tau = self._step_time(t)
        p, q, v, _ = g.sample(tau)
        idx = g.phase_slice(p)
        ff = np.array([np.interp(tau, g.time[idx], self._ff[idx, j]) for j in range(6)])
        qj, vj = q[3:9], v[3:9]
        if t >= self.num_steps * self.T:
            vj = np.zeros(6)
        if k % 2 == 1:
            qj, vj, ff = _swap(qj), _swap(vj), _swap(ff)
        return qj, vj, ff

    def _expand(self, x):
        out = np.zeros(len(self._cols))
        m = self._cols >= 0
        out[m] = x[self._cols[m]]
        return out

    def at(self, t: float) -> np.ndarray:
        """[q_d; v_d; tau_ff] in actuator order at time t."""
        if self.gait3d is not None:
            return np.concatenate(self.sample_3d(t))
        return np.concatenate([self._expand(x) for x in self.sample(t)])

    def trajectory(self, time_step_s: float) -> PiecewisePolynomial:
        """The whole walk as a first-order hold through `at` at every plant step (the plant samples
        its inputs there, so it sees `at` itself), then the last posture at rest. The first two
        steps are sampled; the others repeat them (even steps the first, odd the second)."""
        per_step = round(self.T / time_step_s)
        if per_step < 1 or abs(per_step * time_step_s - self.T) > 1e-9:
            raise ValueError(f"the step ({self.T} s) is not a whole number of plant steps ({time_step_s} s)")
        steps = [
            np.array([self.at(k * self.T + j * time_step_s) for j in range(per_step)])
            for k in range(min(2, self.num_steps))
        ]
        values = np.vstack([steps[k % 2] for k in range(self.num_steps)] + [self.at(self.num_steps * self.T)[None]])
        times = np.arange(len(values)) * time_step_s
        return PiecewisePolynomial.FirstOrderHold(times, values.T)


def GaitReference(gait: Gait, joint_names, *, time_step_s: float, **options) -> Diagram:  # a System factory
    """`GaitSampler`'s walk as Drake built-ins: a `TrajectorySource` of its first-order hold at
    the plant's steps (built once), split by a `Demultiplexer`; `.sampler` is the GaitSampler.

    Outputs `desired_state` [q_d; v_d] (2 n_u, rad, rad/s) and `feedforward_torque` (n_u, N*m).
    A plain Diagram (`builder.Build()`): a Python subclass built with `BuildInto` is never freed,
    nor the trajectory it holds.
    """
    sampler = GaitSampler(gait, joint_names, **options)
    n = sampler.num_joints
    builder = DiagramBuilder()
    source = builder.AddNamedSystem("gait_trajectory", TrajectorySource(sampler.trajectory(time_step_s)))
    split = builder.AddNamedSystem("split", Demultiplexer([2 * n, n]))
    builder.Connect(source.get_output_port(), split.get_input_port())
    builder.ExportOutput(split.get_output_port(0), "desired_state")
    builder.ExportOutput(split.get_output_port(1), "feedforward_torque")
    diagram = builder.Build()
    diagram.sampler = sampler
    return diagram


LEVELED_JOINTS = ("hip_roll", "hip_pitch", "knee")  # each leg's measured joints the leveller reads


def SwingFootLeveler(handles) -> Diagram:  # a System factory, named like the System it returns
    """3D: the passive leg's desired ankle angles corrected, to first order, for what tilts its sole
    away from the reference's: the pelvis's sideways tilt (the reference has it level; under load
    the stance leg's roll joints give a little) and the passive hip's tracking error, so the
    landing foot does not hit an edge. Passive ankle roll: minus (pelvis roll + hip roll error),
    every phase; in SSP the swing ankle pitch: minus (hip pitch error - knee error) (the unpowered
    swing runs a little off the design in 3D).
    Inputs `desired_state` [q_d; v_d] (2 n_u), `plant_state`, `schedule` [fsm, active_leg]
    (`GaitSchedule.trajectory`); output `desired_state` (2 n_u), other joints unchanged.
    The rule (`leveled_desired`) compiled into a C++ `SymbolicVectorSystem`, fed the pelvis
    quaternion and the legs' hip roll, hip pitch and knee angles by a `MatrixGain`; a plain Diagram."""
    plant = handles.plant
    names = list(handles.joint_names)
    n = len(names)
    measured = [f"{leg}_{k}" for leg in LEGS for k in LEVELED_JOINTS]
    rows = [0, 1, 2, 3] + [plant.GetJointByName(m, handles.model).position_start() for m in measured]
    select = np.zeros((len(rows), plant.num_positions() + plant.num_velocities()))
    select[np.arange(len(rows)), rows] = 1.0
    variables = lambda name, k: np.array([symbolic.Variable(f"{name}_{i}") for i in range(k)])  # noqa: E731
    d, x, fa = variables("desired", 2 * n), variables("measured", len(rows)), variables("schedule", 2)
    with np.errstate(invalid="ignore"):  # numpy reads stale FP flags after pydrake's operators
        out = leveled_desired(d, x, fa, names)
    builder = DiagramBuilder()
    pick = builder.AddNamedSystem("pelvis_and_hips", MatrixGain(select))
    inputs = builder.AddNamedSystem("inputs", Multiplexer([2 * n, len(rows), 2]))
    rule = builder.AddNamedSystem("rule", SymbolicVectorSystem(input=np.concatenate([d, x, fa]), output=out))
    builder.Connect(pick.get_output_port(), inputs.get_input_port(1))
    builder.Connect(inputs.get_output_port(), rule.get_input_port())
    builder.ExportInput(inputs.get_input_port(0), "desired_state")
    builder.ExportInput(pick.get_input_port(), "plant_state")
    builder.ExportInput(inputs.get_input_port(2), "schedule")
    builder.ExportOutput(rule.get_output_port(), "desired_state")
    return builder.Build()


def leveled_desired(desired, measured, schedule, joint_names):
    """`SwingFootLeveler`'s rule, on symbolic Variables: `desired` [q_d; v_d] (2 n_u, rad, rad/s)
    corrected; `measured` the pelvis quaternion (w, x, y, z) then each leg's (hip roll, hip pitch,
    knee) angles (rad), left leg first; `schedule` [fsm (Phase), active leg (0 left, 1 right, -1
    both)]. Returns the corrected desired state as Expressions."""
    xp = SYMBOLIC
    col = {name: i for i, name in enumerate(joint_names)}
    quat = measured[:4]
    w, qx, qy, qz = quat / xp.sqrt(quat[0] ** 2 + quat[1] ** 2 + quat[2] ** 2 + quat[3] ** 2)
    # the pelvis z axis's x component: its sideways tilt about the forward axis
    roll = xp.arcsin(xp.minimum(xp.maximum(2 * (qx * qz + w * qy), -1.0), 1.0))
    fsm, active = schedule
    out = np.array(desired, dtype=object)
    for k, leg in enumerate(LEGS):
        angle = dict(zip(LEVELED_JOINTS, measured[4 + 3 * k : 7 + 3 * k]))
        err = {j: angle[j] - desired[col[f"{leg}_{j}"]] for j in LEVELED_JOINTS}  # measured - desired
        # this leg is passive: the other leg active (active = 1 - k), walking (fsm not STAND)
        passive = xp.logical_and(xp.less(xp.abs(active - (1 - k)), 0.5), xp.less(fsm, Phase.STAND - 0.5))
        swing = xp.logical_and(passive, xp.less(fsm, Phase.SSP + 0.5))
        roll_col, pitch_col = col[f"{leg}_ankle_roll"], col[f"{leg}_ankle_pitch"]
        out[roll_col] = xp.where(passive, desired[roll_col] - (roll + err["hip_roll"]), desired[roll_col])
        out[pitch_col] = xp.where(swing, desired[pitch_col] - (err["hip_pitch"] - err["knee"]), desired[pitch_col])
    return out


def _swap(x):
    return np.concatenate([x[3:6], x[0:3]])
