"""The walk's logs as one `WalkingLog`: plant state, the drive's electrical quantities, gains,
foot contacts, body poses, spring and gear-friction torques."""

from __future__ import annotations

import dataclasses as dc

import numpy as np

from biped_drake.choices import joint_kind
from biped_drake.config import LEGS
from biped_drake.model.springs import spring_torque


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
    gear_friction_torque: np.ndarray | None = (
        None  # (N, n_u) N*m, the gears' dry friction the plant applied (zeros without)
    )


def collect_walking_log(bd, context, gait, spring_set=None) -> WalkingLog:
    """The run's logs; the motor torques and electrical quantities are the drive's (`MotorDrive`'s
    rule on its logged inputs, the joint torque net of the back-EMF damping the plant applies)."""
    from biped_drake.model.motor import DriveLog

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
    drive = DriveLog.from_inputs(drive_rows, bd.drive)
    n_u = len(handles.joint_names)
    friction = (
        bd.friction_logger.FindLog(context).data().T[:n, n_u:] if bd.friction_logger is not None else np.zeros((n, n_u))
    )
    from biped_drake.sim.logs import track_bodies

    tracks = track_bodies(handles, times, X.T, ["pelvis", "left_foot", "right_foot"])
    qi = handles.actuated_position_indices()
    vi = handles.actuated_velocity_indices() + nq
    kinds = [joint_kind(n_) for n_ in handles.joint_names]
    springs = spring_set if spring_set is not None else gait.springs
    if handles.springs == "none":
        ks = np.zeros((n, len(kinds)))
    else:
        ks = np.stack(
            [
                spring_torque(name, X[:, qi[i]], springs) if k in springs.stiffness else np.zeros(n)
                for i, (name, k) in enumerate(zip(handles.joint_names, kinds))
            ],
            axis=1,
        )
    return WalkingLog(
        times,
        X[:, :nq],
        X[:, nq:],
        drive.joint_torque,
        gains,
        desired,
        feet,
        X[:, qi],
        X[:, vi],
        tracks["pelvis"],
        {leg: tracks[f"{leg}_foot"] for leg in LEGS},
        list(handles.joint_names),
        ks,
        *foot_orientations(handles, X[:, :nq]),
        drive=drive,
        plant_actuation=actuation,
        gear_friction_torque=friction,
    )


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


def track_bodies(handles, times, states, body_names):
    """World positions (N, 3) of the listed bodies' frames along a logged state trajectory."""
    plant = handles.plant
    context = plant.CreateDefaultContext()
    out = {name: np.zeros((len(times), 3)) for name in body_names}
    bodies = {name: plant.GetBodyByName(name, handles.model) for name in body_names}
    nq = plant.num_positions()
    for i in range(len(times)):
        plant.SetPositions(context, states[:nq, i])
        for name, body in bodies.items():
            out[name][i] = plant.EvalBodyPoseInWorld(context, body).translation()
    return out
