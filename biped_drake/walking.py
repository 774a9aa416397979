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
from pydrake.multibody.plant import ContactResults
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, EventStatus, LeafSystem, ValueProducer
from pydrake.systems.primitives import LogVectorOutput

from .config import LEGS, BipedConfig, GaitTiming, added_powered_damping, joint_damping
from .diagram import build_biped_diagram, driver_breakpoints, make_simulator
from .gait import JOINT_ORDER, Gait
from .postures import Posture, posture_to_q
from .springs import spring_torque
from .schedule import Phase, schedule_at

MODES = ("semi-active", "powered")
DSP_CONTACT_GRACE_S = 0.1  # s after landing before a foot without contact counts as a fall


class WalkingError(RuntimeError):
    """The robot fell or the run could not be set up; `result` keeps the log up to the fall."""

    def __init__(self, message, result=None):
        super().__init__(message)
        self.result = result


def gait_timing(gait: Gait, step_length: float) -> GaitTiming:
    t1, t3, t4, t5 = (float(t) for t in gait.phase_times)
    return GaitTiming(t1_s=t1, t3_s=t3, t4_s=t4, t5_s=t5, step_length_m=step_length)


def _swap(x):
    return np.concatenate([x[3:6], x[0:3]])


class GaitReference(LeafSystem):
    """Desired joint angles, rates and feedforward torques along `num_steps` steps of a Gait.

    Step k plays the Gait (left leg active) for even k and the Gait with its legs exchanged for
    odd k; before t = 0 and after the last step it holds the first / last posture.
    Outputs `desired_state` [q_d; v_d] (2 n_u, rad, rad/s) and `feedforward_torque` (n_u, N*m)
    in the plant's actuator order; joints the Gait does not move (roll, yaw) get zeros.
    mode "powered": the feedforward adds the torques the removed springs gave, -K (theta - rest),
    and, at the joints the Gait leaves unpowered, the back-EMF damping their drivers now add
    (`added_damping` theta_dot, N*m*s/rad: b_e for an open-circuit driver, zero for a compensated
    drive or a short-brake).
    `feedforward` (N, 6) in JOINT_ORDER on the Gait's knots replaces it (`open_chain_feedforward`).
    """

    def __init__(self, gait: Gait, joint_names, *, num_steps: int, mode: str, gait3d=None,
                 added_damping: float = 0.0, feedforward: np.ndarray | None = None):
        super().__init__()
        self.gait = gait
        self.gait3d = gait3d
        if gait3d is not None:
            assert tuple(joint_names) == tuple(gait3d.joint_names), "3D gait built for another joint order"
            from .frontal import ROLL_YAW
            self._mirror_sign = np.array([-1.0 if n.split("_", 1)[1] in ROLL_YAW else 1.0 for n in joint_names])
        self.num_steps = int(num_steps)
        self.mode = mode
        self.T = gait.step_duration
        self._cols = np.array([JOINT_ORDER.index(n) if n in JOINT_ORDER else -1 for n in joint_names])
        ff = gait.powered_torque(added_damping) if mode == "powered" else gait.tau
        self._ff = ff if feedforward is None else np.asarray(feedforward, float)
        n = len(joint_names)
        # one sample per context time, shared by both outputs (they are evaluated every step)
        self._sample_cache = self.DeclareCacheEntry(
            "gait_sample", ValueProducer(allocate=lambda: AbstractValue.Make(np.zeros(3 * n)), calc=self._calc_sample),
            {self.time_ticket()})
        self.DeclareVectorOutputPort("desired_state", 2 * n, self._calc_state, {self._sample_cache.ticket()})
        self.DeclareVectorOutputPort("feedforward_torque", n, self._calc_ff, {self._sample_cache.ticket()})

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
        from .gait import hermite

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

    def _calc_sample(self, context, value):
        if self.gait3d is not None:
            value.set_value(np.concatenate(self.sample_3d(context.get_time())))
        else:
            value.set_value(np.concatenate([self._expand(x) for x in self.sample(context.get_time())]))

    def _calc_state(self, context, output: BasicVector):
        n = len(self._cols)
        output.SetFromVector(self._sample_cache.Eval(context)[:2 * n])

    def _calc_ff(self, context, output: BasicVector):
        n = len(self._cols)
        output.SetFromVector(self._sample_cache.Eval(context)[2 * n:])


class SwingFootLeveler(LeafSystem):
    """3D: the passive leg's desired ankle angles corrected, to first order, for what tilts its sole
    away from the reference's: the pelvis's sideways tilt (the reference has it level; under load
    the stance leg's roll joints give a little) and the passive hip's tracking error, so the
    landing foot does not hit an edge. Passive ankle roll: minus (pelvis roll + hip roll error),
    every phase; in SSP the swing ankle pitch: minus (hip pitch error - knee error) (the unpowered
    swing runs a little off the design in 3D).
    Input `desired_state` [q_d; v_d] (2 n_u), `plant_state`, `active_leg` (0 left, 1 right),
    `fsm`; output `desired_state` (2 n_u), other joints unchanged."""

    def __init__(self, handles):
        super().__init__()
        plant = handles.plant
        names = list(handles.joint_names)
        self.n = len(names)
        self._q = {n: plant.GetJointByName(n, handles.model).position_start() for n in names}
        self._col = {n: i for i, n in enumerate(names)}
        self.DeclareVectorInputPort("desired_state", 2 * self.n)
        self.DeclareVectorInputPort("plant_state", plant.num_positions() + plant.num_velocities())
        self.DeclareVectorInputPort("active_leg", 1)
        self.DeclareVectorInputPort("fsm", 1)
        self.DeclareVectorOutputPort("desired_state", 2 * self.n, self._calc)

    def _calc(self, context, output):
        d = self.get_input_port(0).Eval(context).copy()
        x = self.get_input_port(1).Eval(context)
        active = int(round(self.get_input_port(2).Eval(context)[0]))
        fsm = int(round(self.get_input_port(3).Eval(context)[0]))
        if fsm == Phase.STAND:
            output.SetFromVector(d)
            return
        w, qx, qy, qz = x[0:4] / np.linalg.norm(x[0:4])
        # the pelvis z axis's x component: its sideways tilt about the forward axis
        roll = float(np.arcsin(np.clip(2 * (qx * qz + w * qy), -1.0, 1.0)))
        leg = LEGS[1 - active]
        err = lambda k: x[self._q[f"{leg}_{k}"]] - d[self._col[f"{leg}_{k}"]]  # noqa: E731  measured - desired
        d[self._col[f"{leg}_ankle_roll"]] -= roll + err("hip_roll")
        if fsm == Phase.SSP:
            d[self._col[f"{leg}_ankle_pitch"]] -= err("hip_pitch") - err("knee")
        output.SetFromVector(d)


class FootContacts(LeafSystem):
    """Contact results -> per foot [f_x, f_y, f_z (N, on the foot, world), CoP x, y (m), points]
    for left then right, and a last entry: the number of contacts on any other body; and
    `time_without_contact` (2, s) since each foot last touched the floor."""

    def __init__(self, plant, model, period_s: float = 1e-3):
        super().__init__()
        self._feet = {plant.GetBodyByName(f"{leg}_foot", model).index(): i for i, leg in enumerate(LEGS)}
        self._world = plant.world_body().index()
        floor = [b for b in plant.GetBodyIndices(plant.world_body().model_instance())]
        self._ground = set(floor) | {self._world}
        self.DeclareAbstractInputPort("contact_results", plant.get_contact_results_output_port().Allocate())
        self.DeclareVectorOutputPort("feet", 13, self._calc)
        # discrete state: the last time each foot touched the floor, s (updated every period_s)
        self._last = self.DeclareDiscreteState(2)
        self.DeclarePeriodicDiscreteUpdateEvent(period_s, 0.0, self._update)
        self.DeclareVectorOutputPort("time_without_contact", 2, self._calc_without)

    def _update(self, context, state):
        feet = self.get_output_port(0).Eval(context)
        last = context.get_discrete_state(self._last).get_value().copy()
        for k in range(2):
            if feet[6 * k + 5] > 0:
                last[k] = context.get_time()
        state.get_mutable_vector(self._last).SetFromVector(last)

    def _calc_without(self, context, output: BasicVector):
        output.SetFromVector(context.get_time() - context.get_discrete_state(self._last).get_value())

    def _calc(self, context, output: BasicVector):
        results: ContactResults = self.get_input_port(0).Eval(context)
        out = np.zeros(13)
        moment = np.zeros((2, 2))
        for i in range(results.num_point_pair_contacts()):
            info = results.point_pair_contact_info(i)
            a, b = info.bodyA_index(), info.bodyB_index()
            f = info.contact_force()  # on B, world frame
            p = info.contact_point()
            for body, sign in ((b, 1.0), (a, -1.0)):
                if body in self._feet:
                    k = self._feet[body]
                    out[6 * k:6 * k + 3] += sign * f
                    moment[k] += sign * f[2] * p[:2]
                    out[6 * k + 5] += 1
                    break
            else:
                out[12] += 1
        for k in range(2):
            fz = out[6 * k + 2]
            out[6 * k + 3:6 * k + 5] = moment[k] / fz if fz > 1e-9 else np.nan
        output.SetFromVector(out)


@dc.dataclass
class WalkingLog:
    times: np.ndarray
    q: np.ndarray  # (N, nq) plant positions
    v: np.ndarray  # (N, nv)
    tau: np.ndarray  # (N, n_u) motor torques, N*m
    gains: np.ndarray  # (N, n_u) 0 off .. 1 on
    desired: np.ndarray  # (N, 2 n_u)
    feet: np.ndarray  # (N, 13) FootContacts
    joint_q: np.ndarray  # (N, n_u) actuated joint angles
    joint_v: np.ndarray
    pelvis: np.ndarray  # (N, 3) m
    foot_xyz: dict  # leg -> (N, 3) ankle frame position, m
    joint_names: list
    spring_torque: np.ndarray  # (N, n_u) N*m (zeros in powered mode)
    foot_tilt_deg: dict  # leg -> (N,) angle between the sole's normal and the vertical, deg
    foot_yaw_rad: dict  # leg -> (N,) the sole's turn about the vertical, rad
    plant_actuation: np.ndarray | None = None  # (N, n_u) N*m, the plant's actuation input (the drive's output)
    drive: object = None  # motor.DriveLog: current (A), voltage (V), supply power (W), losses (W), (N, n_u)
    gear_friction_torque: np.ndarray | None = None  # (N, n_u) N*m, the gears' dry friction the plant applied (zeros without)


FEEDFORWARDS = ("gait", "open_chain")


def open_chain_feedforward(gait: Gait, config: BipedConfig, dyn=None) -> np.ndarray:
    """Powered feedforward (N, 6) N*m on the Gait's knots, as a controller on a real robot has it:
    without the closed chain's wrench split. Springs removed, every driver on; the inverse
    dynamics with the whole load on one foot: the stance foot in SSP, and in double support the
    rear-foot-only and front-foot-only solutions blended linearly in time, t3 to t5 (a time-based
    weight transfer). The PD corrects what that split gets wrong."""
    from .dynamics import SagittalDynamics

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


def initial_positions(handles, gait: Gait, i: int = 0) -> np.ndarray:
    """The plant's positions at the gait's sample i (roll and yaw zero in 3D)."""
    q = gait.q[i]
    joints = {n: 0.0 for n in handles.joint_names}
    for i, n in enumerate(JOINT_ORDER):
        joints[n] = float(q[3 + i])
    return posture_to_q(handles, Posture(float(q[0]), float(q[1]), float(q[2]), joints))


def run_walking(gait: Gait, config: BipedConfig, *, mode: str = "semi-active", dim: str = "sagittal",
                steps: int = 10, rest_s: float = 0.5, meshcat=None, log_period_s: float = 0.005,
                sway_amplitude_m: float | None = None, swing_powered=None, passive_powered=None,
                level_passive_foot: bool | None = None, gait3d=None, feedforward: str = "gait"):
    """Simulate `steps` steps of `gait`; returns (metrics dict, WalkingLog). WalkingError on a fall.

    dim "3d" (README): the gait with lateral sway (frontal.build_gait_3d) on the
    free-floating 12-DOF plant, the passive leg's roll and yaw motors on (`passive_powered`);
    `gait3d`: one already built (it holds both modes' torques), else built here.
    feedforward "open_chain" (powered, sagittal): `open_chain_feedforward`, in place of the Gait's
    closed-chain torques less the springs'."""
    from .metrics import walking_metrics

    if mode not in MODES:
        raise ValueError(f"mode = {mode!r}: must be one of {', '.join(MODES)}")
    if steps < 1:
        raise ValueError(f"steps = {steps}: must be >= 1")
    if feedforward not in FEEDFORWARDS:
        raise ValueError(f"feedforward = {feedforward!r}: must be one of {', '.join(FEEDFORWARDS)}")
    if feedforward != "gait" and (mode != "powered" or dim != "sagittal"):
        raise ValueError(f"feedforward = {feedforward!r} is a powered, sagittal baseline")
    ff_table = open_chain_feedforward(gait, config) if feedforward == "open_chain" else None
    timing = gait_timing(gait, config.timing.step_length_m)
    springs = gait.springs.mode if mode == "semi-active" else "none"
    spring_set = gait.springs if mode == "semi-active" else None

    swing_powered = tuple(swing_powered) if swing_powered is not None else gait.passive_motors(0)
    dsp_powered = tuple(sorted(set(gait.passive_motors(1)) | set(gait.passive_motors(2))))
    if dim == "3d":
        from .frontal import PASSIVE_POWERED_3D, SWAY_AMPLITUDE_M, build_gait_3d
        passive_powered = tuple(passive_powered) if passive_powered is not None else PASSIVE_POWERED_3D
        if gait3d is None:
            amplitude = sway_amplitude_m if sway_amplitude_m is not None else SWAY_AMPLITUDE_M
            gait3d = build_gait_3d(gait, config, amplitude_m=amplitude, swing_powered=swing_powered,
                                   passive_powered=passive_powered)
        if mode == "semi-active":
            spring_set = gait3d.springs  # with the frontal springs designed on the 3D motion

    def make_reference(handles):
        return GaitReference(gait, handles.joint_names, num_steps=steps, mode=mode, gait3d=gait3d,
                             added_damping=added_powered_damping(config), feedforward=ff_table)

    def extra(builder, handles, schedule):
        contacts = builder.AddNamedSystem("foot_contacts", FootContacts(handles.plant, handles.model))
        builder.Connect(handles.plant.get_contact_results_output_port(), contacts.get_input_port(0))
        reference = builder.GetSubsystemByName("reference")
        return {"contacts": contacts,
                "contacts_logger": LogVectorOutput(contacts.get_output_port(0), builder, log_period_s),
                "desired_logger": LogVectorOutput(reference.GetOutputPort("desired_state"), builder, log_period_s)}

    bd = build_biped_diagram(config, dim=dim, springs=springs, mode=mode, make_reference=make_reference,
                             num_steps=steps, spring_set=spring_set, meshcat=meshcat, timing=timing,
                             swing_powered=swing_powered, passive_powered=passive_powered,
                             dsp_powered=dsp_powered, extra=extra,
                             log_period_s=log_period_s,
                             level_passive_foot=(dim == "3d" and mode == "semi-active") if level_passive_foot is None
                             else level_passive_foot)
    handles = bd.handles
    plant = handles.plant
    q0 = gait3d.q[0] if gait3d is not None else initial_positions(handles, gait)
    simulator = make_simulator(bd, q0, config=config)
    pelvis = plant.GetBodyByName("pelvis", handles.model)
    fall_height = config.simulation.fall_pelvis_height_m
    fall_roll = config.simulation.fall_pelvis_roll_deg
    loss_limit = config.simulation.dsp_contact_loss_s
    fall = {}

    def monitor(root_context):
        pc = plant.GetMyContextFromRoot(root_context)
        X = plant.EvalBodyPoseInWorld(pc, pelvis)
        z = X.translation()[2]
        roll = float(np.degrees(np.arcsin(np.clip(X.rotation().matrix()[2, 0], -1.0, 1.0))))  # lateral axis's rise
        other = bd.extras["contacts"].get_output_port(0).Eval(
            bd.extras["contacts"].GetMyContextFromRoot(root_context))[12]
        t = root_context.get_time()
        phase, leg, k, tau = schedule_at(t, timing, num_steps=steps)
        lost = None
        if phase in (Phase.DSP1, Phase.DSP2) and tau - (timing.t3_s - timing.t1_s) > DSP_CONTACT_GRACE_S:
            contacts = bd.extras["contacts"]
            off = contacts.GetOutputPort("time_without_contact").Eval(contacts.GetMyContextFromRoot(root_context))
            lost = [name for i, name in enumerate(LEGS) if off[i] > loss_limit]
        if z < fall_height or abs(roll) > fall_roll or other > 0 or lost:
            fall.update(t=t, step=int(k), phase=Phase(phase).name,
                        reason=f"pelvis at {z:.3f} m < {fall_height} m" if z < fall_height
                        else f"pelvis tilted {roll:.1f} deg sideways (limit {fall_roll:g} deg)" if abs(roll) > fall_roll
                        else f"{int(other)} contact(s) on a body other than the feet" if other > 0
                        else f"the {lost[0]} foot off the floor for more than {loss_limit} s in double support")
            return EventStatus.ReachedTermination(bd.diagram, "fell")
        return EventStatus.Succeeded()

    simulator.set_monitor(monitor)
    if meshcat is not None:
        bd.meshcat_visualizer.StartRecording()
    duration = steps * timing.step_duration_s + rest_s
    start = time.perf_counter()
    if added_powered_damping(config) > 0:  # the joints' damping follows their drivers' gains
        context = simulator.get_mutable_context()
        for t in driver_breakpoints(timing, num_steps=steps, window_s=bd.selector.window_s,
                                    time_step_s=config.simulation.time_step_s):
            if t > 0 and not fall:
                simulator.AdvanceTo(min(t, duration))
                bd.apply_driver_damping(context, config)
    if not fall:
        simulator.AdvanceTo(duration)
    wall = time.perf_counter() - start
    if meshcat is not None:
        bd.meshcat_visualizer.StopRecording()
        bd.meshcat_visualizer.PublishRecording()
    context = simulator.get_context()
    log = _collect(bd, context, gait, spring_set)
    metrics = walking_metrics(log, config, gait, timing=timing, steps=steps, mode=mode, dim=dim)
    sim_time = float(context.get_time())
    metrics.update({"fell": bool(fall), "real_time_factor": sim_time / wall, "wall_time_s": wall,
                    "simulated_s": sim_time})
    if fall:
        metrics["fall"] = fall
        metrics["steps_completed"] = fall["step"]
    else:
        metrics["steps_completed"] = steps
    return metrics, log, bd


def _collect(bd, context, gait, spring_set=None) -> WalkingLog:
    """The run's logs; the motor torques and electrical quantities are the drive's (`MotorDrive`:
    its `log` port, the joint torque net of the back-EMF damping the plant applies)."""
    from .motor import DriveLog

    handles = bd.handles
    plant = handles.plant
    xs = bd.state_logger.FindLog(context)
    times = xs.sample_times()
    X = xs.data().T
    nq = plant.num_positions()
    drive_rows = bd.drive_logger.FindLog(context).data().T
    actuation = bd.actuation_logger.FindLog(context).data().T
    gains = bd.gains_logger.FindLog(context).data().T
    feet = bd.extras["contacts_logger"].FindLog(context).data().T
    desired = bd.extras["desired_logger"].FindLog(context).data().T
    n = min(len(times), len(drive_rows), len(actuation), len(gains), len(feet), len(desired))
    times, X, drive_rows, gains, feet, desired = times[:n], X[:n], drive_rows[:n], gains[:n], feet[:n], desired[:n]
    actuation = actuation[:n]
    drive = DriveLog.from_rows(drive_rows, len(handles.joint_names))
    n_u = len(handles.joint_names)
    friction = (bd.friction_logger.FindLog(context).data().T[:n, n_u:] if bd.friction_logger is not None
                else np.zeros((n, n_u)))
    from .standing import track_bodies
    tracks = track_bodies(handles, times, X.T, ["pelvis", "left_foot", "right_foot"])
    qi = handles.actuated_position_indices()
    vi = handles.actuated_velocity_indices() + nq
    kinds = [n_.split("_", 1)[1] for n_ in handles.joint_names]
    springs = spring_set if spring_set is not None else gait.springs
    if handles.springs == "none":
        ks = np.zeros((n, len(kinds)))
    else:
        ks = np.stack([spring_torque(k, X[:, qi[i]], springs) if k in springs.stiffness else np.zeros(n)
                       for i, k in enumerate(kinds)], axis=1)
    return WalkingLog(times, X[:, :nq], X[:, nq:], drive.joint_torque, gains, desired, feet, X[:, qi], X[:, vi],
                      tracks["pelvis"], {leg: tracks[f"{leg}_foot"] for leg in LEGS}, list(handles.joint_names), ks,
                      *foot_orientations(handles, X[:, :nq]), drive=drive, plant_actuation=actuation,
                      gear_friction_torque=friction)


def foot_orientations(handles, Q):
    """Per leg along positions Q: the angle (deg) between each foot's z axis and the world's, and
    the foot's turn about the vertical (rad, the heading of its x axis)."""
    plant = handles.plant
    context = plant.CreateDefaultContext()
    feet = {leg: plant.GetBodyByName(f"{leg}_foot", handles.model) for leg in LEGS}
    tilt = {leg: np.zeros(len(Q)) for leg in LEGS}
    yaw = {leg: np.zeros(len(Q)) for leg in LEGS}
    for i, q in enumerate(Q):
        plant.SetPositions(context, q)
        for leg, body in feet.items():
            R = plant.EvalBodyPoseInWorld(context, body).rotation().matrix()
            tilt[leg][i] = np.degrees(np.arccos(np.clip(R[2, 2], -1.0, 1.0)))
            yaw[leg][i] = np.arctan2(R[1, 0], R[0, 0])
    return tilt, yaw
