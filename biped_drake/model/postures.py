"""Quasi-static postures 1, 3, 5 (section III-2) by inverse kinematics on the sagittal model.

Posture 1: both feet flat, the active (left) foot at y = 0, the passive foot l_step / 2 behind;
posture 3: the swing foot has just landed l_step / 2 ahead of the active foot (it travelled
l_step); posture 5: posture 1 with the legs exchanged, l_step / 2 further on (periodicity,
theta_d^1 = theta_d^5 mirrored). l_step / 2 = `timing.ankle_separation_m`.
At 1 and 3 the COM is over the active foot (inside its sole, `postures.com_margin_m` in from
the edges) and joint speeds are zero. Among such postures we take the one closest (least
squares, rad) to Table II's active-leg angles, mapped onto the URDF convention as
  ankle_pitch = theta_1p,  knee = theta_2p,  hip_pitch = -theta_3p
(Table II "X/180 rad" read as X degrees, docs/paper.md). With that mapping Table II's posture 1 has
a nearly level pelvis (-4.9 deg), which is how we chose it.
"""

from __future__ import annotations

import dataclasses as dc
import math

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.inverse_kinematics import InverseKinematics
from pydrake.solvers import Solve

from biped_drake.choices import FRONTAL_JOINTS, joint_kind
from biped_drake.config import LEG_JOINTS, LEGS, PITCH_JOINTS, BipedConfig, TableIIPosture
from biped_drake.model.plant import make_biped_plant


class PostureError(ValueError):
    """No posture satisfies the request; the message names the posture and the reason."""


@dc.dataclass
class Posture:
    """A whole-robot configuration: pelvis (y, z, pitch) and all 12 joint angles (rad, m)."""

    base_y_m: float
    base_z_m: float
    base_pitch_rad: float
    joints: dict[str, float]

    def mirrored(self, shift_y_m: float) -> "Posture":
        """Legs exchanged, moved forward by shift_y_m."""
        swapped = {}
        for name, value in self.joints.items():
            leg, j = name.split("_", 1)
            other = "right" if leg == "left" else "left"
            sign = -1.0 if j in FRONTAL_JOINTS else 1.0
            swapped[f"{other}_{j}"] = sign * value
        return Posture(self.base_y_m + shift_y_m, self.base_z_m, self.base_pitch_rad, swapped)


def table_ii_targets(t: TableIIPosture) -> dict[str, float]:
    """Table II (degrees, paper signs) as URDF joint angles of the active leg, rad."""
    return {
        "ankle_pitch": math.radians(t.theta1_pitch_deg),
        "knee": math.radians(t.theta2_pitch_deg),
        "hip_pitch": -math.radians(t.theta3_pitch_deg),
    }


@dc.dataclass
class Postures:
    """Postures 1, 3, 5 of one step with the left leg active, and how far they are from Table II."""

    by_index: dict[int, Posture]
    active_leg: str
    targets: dict[int, dict[str, float]]  # Table II as URDF angles, rad
    handles: object = dc.field(repr=False, compare=False, default=None)  # the sagittal plant used

    def active_angle(self, index: int, joint: str) -> float:
        return self.by_index[index].joints[f"{self.active_leg}_{joint}"]

    def q_sagittal(self, index: int) -> np.ndarray:
        return posture_to_q(self.handles, self.by_index[index])

    def table_ii_difference_deg(self) -> dict[str, dict[str, float]]:
        """Chosen minus Table II, per posture and active-leg joint, in the paper's signs, deg."""
        sign = {"ankle_pitch": 1.0, "knee": 1.0, "hip_pitch": -1.0}
        out = {}
        for index in (1, 3):
            out[f"posture{index}"] = {
                j: sign[j] * math.degrees(self.active_angle(index, j) - self.targets[index][j]) for j in PITCH_JOINTS
            }
        return out

    def report(self) -> dict:
        """Chosen active-leg angles and Table II, in the paper's signs and degrees."""
        sign = {"ankle_pitch": 1.0, "knee": 1.0, "hip_pitch": -1.0}
        paper = {"ankle_pitch": "theta1_p", "knee": "theta2_p", "hip_pitch": "theta3_p"}
        out = {}
        for index in (1, 3):
            out[f"posture{index}"] = {
                paper[j]: {
                    "chosen_deg": sign[j] * math.degrees(self.active_angle(index, j)),
                    "table_ii_deg": sign[j] * math.degrees(self.targets[index][j]),
                }
                for j in PITCH_JOINTS
            }
            out[f"posture{index}"]["pelvis_pitch_deg"] = math.degrees(self.by_index[index].base_pitch_rad)
        return out


def posture_to_q(handles, posture: Posture) -> np.ndarray:
    """The plant's position vector for `posture` (sagittal, 3d or fixed plant)."""
    plant = handles.plant
    context = plant.CreateDefaultContext()
    for name in handles.joint_names:
        plant.GetJointByName(name, handles.model).set_angle(context, posture.joints[name])
    if handles.dim == "sagittal":
        planar = plant.GetJointByName("pelvis_sagittal")
        planar.set_pose(context, [posture.base_y_m, posture.base_z_m], posture.base_pitch_rad)
    elif handles.dim == "3d":
        pelvis = plant.GetBodyByName("pelvis", handles.model)
        X = RigidTransform(
            RotationMatrix.MakeXRotation(posture.base_pitch_rad), [0.0, posture.base_y_m, posture.base_z_m]
        )
        plant.SetFreeBodyPose(context, pelvis, X)
    return plant.GetPositions(context, handles.model) if handles.dim == "fixed" else plant.GetPositions(context)


def solve_postures(config: BipedConfig) -> Postures:
    """Postures 1, 3, 5 closest to Table II; PostureError when a posture cannot be reached."""
    key = config.hash()
    if key in _POSTURES_CACHE:
        return _POSTURES_CACHE[key]
    handles = make_biped_plant(config, dim="sagittal", springs="none")
    spacing = config.timing.ankle_separation_m
    targets = {1: table_ii_targets(config.postures.posture1), 3: table_ii_targets(config.postures.posture3)}
    p1 = _solve_one(handles, config, index=1, passive_foot_y=-spacing, target=targets[1])
    p3 = _solve_one(handles, config, index=3, passive_foot_y=+spacing, target=targets[3])
    result = Postures(
        by_index={1: p1, 3: p3, 5: p1.mirrored(spacing)}, active_leg="left", targets=targets, handles=handles
    )
    _POSTURES_CACHE[key] = result
    return result


_POSTURES_CACHE: dict = {}  # config hash -> Postures (IK is deterministic)


def _solve_one(handles, config: BipedConfig, *, index: int, passive_foot_y: float, target: dict[str, float]) -> Posture:
    plant = handles.plant
    result, q = _ik(handles, config, passive_foot_y, target)
    if not result.is_success():
        what = f"posture {index} (both feet flat, {abs(passive_foot_y):.3f} m apart, COM over the left foot)"
        raise PostureError(
            f"{what}: unreachable ({result.get_solver_id().name()}: {result.get_solution_result().name}); "
            + _why_unreachable(handles, config, passive_foot_y, target)
        )
    qs = result.GetSolution(q)
    base = plant.GetJointByName("pelvis_sagittal").position_start()
    joints = {f"{leg}_{j}": 0.0 for leg in LEGS for j in LEG_JOINTS}
    for name in handles.joint_names:
        joints[name] = float(qs[plant.GetJointByName(name, handles.model).position_start()])
    return Posture(float(qs[base]), float(qs[base + 1]), float(qs[base + 2]), joints)


HIP_HEIGHT_GUESS = 0.825  # 1, the IK's first hip height above the ankles, x the legs' length (knees bent); a start only


def _ik(handles, config: BipedConfig, passive_foot_y: float, target: dict[str, float], *, com="inside", limits=True):
    """The posture program, solved: both feet flat at their places, knees bent, the COM inside the
    active sole (com "inside"; "nearest": unbounded, its distance from the active ankle the cost in
    place of Table II's), within the joint limits unless `limits` is False. (result, q)."""
    plant = handles.plant
    foot = config.foot
    ik = InverseKinematics(plant, with_joint_limits=limits)
    q = ik.q()
    prog = ik.get_mutable_prog()
    world = plant.world_frame()
    h = foot.ankle_height_m
    active, passive = "left", "right"
    inf = np.inf
    for leg, y in ((active, 0.0), (passive, passive_foot_y)):
        frame = plant.GetFrameByName(f"{leg}_foot", handles.model)
        ik.AddPositionConstraint(frame, [0, 0, 0], world, [-inf, y, h], [inf, y, h])
        # flat foot: pitch_pelvis + hip - knee + ankle = 0 (the joint signs of model.plant)
        idx = [plant.GetJointByName("pelvis_sagittal").position_start() + 2] + [
            plant.GetJointByName(f"{leg}_{j}", handles.model).position_start()
            for j in ("hip_pitch", "knee", "ankle_pitch")
        ]
        prog.AddLinearEqualityConstraint(np.array([[1.0, 1.0, -1.0, 1.0]]), [0.0], q[idx])
        knee = plant.GetJointByName(f"{leg}_knee", handles.model).position_start()
        prog.AddBoundingBoxConstraint(math.radians(config.postures.min_knee_flexion_deg), inf, q[knee])
    half = foot.length_m / 2 - config.postures.com_margin_m
    com_y = _com_y_function(plant)
    if com == "inside":
        prog.AddConstraint(com_y, [-half], [half], q)
    guess = np.zeros(plant.num_positions())
    target_idx = []
    for j, value in target.items():
        i = plant.GetJointByName(f"{active}_{j}", handles.model).position_start()
        target_idx.append((i, value))
        guess[i] = value
    for j, value in target.items():  # passive leg starts mirrored-ish, knee bent
        i = plant.GetJointByName(f"{passive}_{j}", handles.model).position_start()
        guess[i] = value
    base = plant.GetJointByName("pelvis_sagittal").position_start()
    r = config.robot
    guess[base + 1] = h + HIP_HEIGHT_GUESS * (r.thigh.length_m + r.shank.length_m)
    if com == "nearest":
        prog.AddCost(lambda x: com_y(x)[0] ** 2, q)
    else:
        for i, value in target_idx:
            prog.AddQuadraticErrorCost(np.eye(1), [value], q[[i]])
    return Solve(prog, guess), q


def _why_unreachable(handles, config: BipedConfig, passive_foot_y: float, target) -> str:
    """Which of the robot's numbers keeps a posture out of reach, named by its config field: the
    COM the sole cannot hold, a joint limit, or legs that cannot span the step."""
    plant = handles.plant
    r, f, p = config.robot, config.foot, config.postures
    legs = r.thigh.length_m + r.shank.length_m
    nearest, q = _ik(handles, config, passive_foot_y, target, com="nearest")
    if nearest.is_success():
        y = float(_com_y_function(plant)(nearest.GetSolution(q))[0])
        half = f.length_m / 2 - p.com_margin_m
        if abs(y) > half:
            return (
                f"with the feet {abs(passive_foot_y):.3f} m apart (timing.step_length_m = {config.timing.step_length_m} m) "
                f"on legs of {legs:.3f} m (robot.thigh.length_m + robot.shank.length_m), the robot's centre of mass "
                f"(robot.*.mass_kg, com_m) comes no nearer than {1e3 * abs(y):.1f} mm to the left ankle, and the sole "
                f"holds it within {1e3 * half:.1f} mm (foot.length_m = {f.length_m} m less postures.com_margin_m = "
                f"{p.com_margin_m} m at each end)"
            )
    free, q = _ik(handles, config, passive_foot_y, target, limits=False)
    if free.is_success():
        qs = free.GetSolution(q)
        for name in handles.joint_names:
            joint = plant.GetJointByName(name, handles.model)
            angle = math.degrees(qs[joint.position_start()])
            lo, hi = getattr(r.joint_limits_deg, joint_kind(name))
            if not lo - 1e-6 <= angle <= hi + 1e-6:
                return (
                    f"robot.joint_limits_deg.{name.split('_', 1)[1]} = [{lo}, {hi}] deg: {name} needs {angle:.1f} deg"
                )
    return (
        f"legs of {legs:.3f} m (robot.thigh.length_m + robot.shank.length_m) with knees bent at least "
        f"postures.min_knee_flexion_deg = {p.min_knee_flexion_deg} deg cannot span timing.step_length_m = "
        f"{config.timing.step_length_m} m (ankles {abs(passive_foot_y):.3f} m apart) with the COM over the left foot"
    )


def _com_y_function(plant):
    """q -> [COM y] for the sagittal plant, float and AutoDiff."""
    plant_ad = plant.ToAutoDiffXd()
    ctx = plant.CreateDefaultContext()
    ctx_ad = plant_ad.CreateDefaultContext()

    def com_y(q):
        if q.dtype == float:
            plant.SetPositions(ctx, q)
            return plant.CalcCenterOfMassPositionInWorld(ctx)[1:2]
        plant_ad.SetPositions(ctx_ad, q)
        return plant_ad.CalcCenterOfMassPositionInWorld(ctx_ad)[1:2]

    return com_y
