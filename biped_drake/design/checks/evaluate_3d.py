"""The 3D evaluator: the sagittal evaluator's checks on a 3D gait, from its kinematics and the
foot wrenches of its torque split."""

from __future__ import annotations

import dataclasses as dc
import math

import numpy as np

from biped_drake.choices import joint_kind
from biped_drake.config import LEGS, BipedConfig
from biped_drake.design.checks.evaluate import PASSIVE_TORQUE_LIMIT
from biped_drake.gait import Gait
from biped_drake.gait3d import ROLL_YAW, Gait3D
from biped_drake.model.plant import make_biped_plant


@dc.dataclass(frozen=True)
class Gait3DEvaluation:
    """The 3D evaluator's report on one mode of a 3D gait (`evaluate_gait_3d`), on its own grid."""

    max_friction_ratio: float  # |f_t| / f_n of a loaded foot
    mu_s: float  # the static friction coefficient it is checked against
    min_normal_force_N: float  # of a foot on the floor
    min_zmp_margin_m: float  # to the soles' polygon, outside the lift-off window
    min_zmp_margin_t_s: float  # where (s)
    liftoff_window_s: float  # after lift-off, where the ZMP is reported, not checked
    liftoff_min_zmp_margin_m: float  # inside that window (nan when empty)
    min_cop_margin_m: float  # a loaded foot's CoP to its sole's edge
    min_cop_margin_t_s: float  # where (s)
    min_clearance_m: float  # the swing sole's lowest corner in SSP, its first and last 2 % excluded
    periodicity_error_rad: float  # the step's end, legs exchanged and mirrored, against its start
    max_passive_torque_Nm: float  # the most an unpowered joint still needs
    max_active_torque_Nm: float  # the peak motor torque
    max_passive_torque_ratio: float  # of the two above (inf without motor torque)
    feasible: bool  # every check passes
    first_failing_check: str | None

    def to_json(self) -> dict:
        """The report as the 3D gait's YAML and `frontal --json` hold it, in the fields' order."""
        return {f.name: getattr(self, f.name) for f in dc.fields(self)}


def evaluate_gait_3d(gait: Gait, g3: Gait3D, config: BipedConfig, mode: str = "semi-active") -> Gait3DEvaluation:
    """The evaluator's checks on a 3D gait (its own grid), from its kinematics and foot wrenches,
    by the sagittal evaluator's rules: friction |f_t| / f_n per foot against mu_s, the smallest
    normal force of a foot on the floor, the ZMP (from both feet's wrenches) margin to the soles'
    2D polygon outside the lift-off window (`optimization.liftoff_zmp_window_s`; reported inside
    it), the swing sole's lowest corner inside the SSP (its first and last 2 % excluded: lift-off
    and landing), periodicity (the step's end, legs exchanged and mirrored, against its start:
    joint angles, rad), and by the `per_foot` ZMP rule each loaded foot's CoP in its sole, and the largest
    torque the motion needs at an unpowered joint against the peak motor torque (at most
    `PASSIVE_TORQUE_LIMIT`, as the sagittal evaluator's). `feasible` with the first failing check
    named."""
    from biped_drake.model.support import polygon_margin, support_polygon

    handles = make_biped_plant(config, dim="3d", springs="none")
    plant = handles.plant
    context = plant.CreateDefaultContext()
    frames = {leg: plant.GetFrameByName(f"{leg}_foot", handles.model) for leg in LEGS}
    f = config.foot
    h = f.ankle_height_m
    sole = np.array([[sx * f.width_m / 2, sy * f.length_m / 2, -h] for sx in (-1, 1) for sy in (-1, 1)]).T
    W = g3.wrench[mode]
    fz = W[:, :, 5]
    on = fz > 0
    ft = np.hypot(W[:, :, 3], W[:, :, 4])
    friction = float(np.max(np.where(on, ft / np.where(on, fz, 1.0), 0.0)))
    min_fz = float(np.min(np.where(on | (gait.phase[:, None] > 0), fz, np.inf)))
    t1, t3 = gait.phase_times[0], gait.phase_times[1]
    window = config.optimization.liftoff_zmp_window_s
    span = t3 - t1
    margins, liftoff_margins, cop_margins, clearance = [], [], [], np.inf
    for i in range(len(gait.time)):
        plant.SetPositions(context, g3.q[i])
        X = {leg: plant.CalcRelativeTransform(context, plant.world_frame(), frames[leg]) for leg in LEGS}
        cops, loads = [], []
        for k, leg in enumerate(LEGS):
            if on[i, k]:
                p, (mx, my, _mz, fx, fy, f_z) = X[leg].translation(), W[i, k]
                # the point on the floor about which the wrench has no horizontal moment
                offset = np.array([-(my + h * fx) / f_z, (mx - h * fy) / f_z])
                cops.append(p[:2] + offset)
                loads.append(f_z)
                cop_margins.append((min(f.width_m / 2 - abs(offset[0]), f.length_m / 2 - abs(offset[1])), i))
        if cops:
            zmp = np.average(np.array(cops), axis=0, weights=loads)
            yaw = [np.arctan2(X[leg].rotation().matrix()[1, 0], X[leg].rotation().matrix()[0, 0]) for leg in LEGS]
            poly = support_polygon(
                [X[leg].translation()[:2] for leg in LEGS], on[i], f.length_m / 2, f.width_m / 2, yaw
            )
            in_window = gait.phase[i] == 0 and gait.time[i] < t1 + window
            (liftoff_margins if in_window else margins).append((polygon_margin(zmp, poly), i))
        if gait.phase[i] == 0 and t1 + 0.02 * span < gait.time[i] < t3 - 0.02 * span:
            corners = plant.CalcPointsPositions(context, frames["right"], sole, plant.world_frame())
            clearance = min(clearance, float(np.min(corners[2])))
    n = len(g3.joint_names) // 2
    sign = np.array([-1.0 if joint_kind(nm) in ROLL_YAW else 1.0 for nm in g3.joint_names])
    end = sign * np.r_[g3.joints[-1, n:], g3.joints[-1, :n]]
    periodicity = float(np.max(np.abs(end - g3.joints[0])))
    peak = float(np.max(np.abs(g3.tau[mode])))
    figures = {
        "max_friction_ratio": friction,
        "mu_s": f.mu_static,
        "min_normal_force_N": min_fz,
        "min_zmp_margin_m": min(margins)[0],
        "min_zmp_margin_t_s": float(gait.time[min(margins)[1]]),
        "liftoff_window_s": window,
        "liftoff_min_zmp_margin_m": min(liftoff_margins)[0] if liftoff_margins else math.nan,
        "min_cop_margin_m": min(cop_margins)[0],
        "min_cop_margin_t_s": float(gait.time[min(cop_margins)[1]]),
        "min_clearance_m": clearance,
        "periodicity_error_rad": periodicity,
        "max_passive_torque_Nm": float(np.max(g3.residual[mode])),
        "max_active_torque_Nm": peak,
        "max_passive_torque_ratio": float(np.max(g3.residual[mode])) / peak if peak > 0 else math.inf,
    }
    checks = [
        ("friction", friction <= f.mu_static),
        ("normal force", min_fz >= 0.0),
        ("ZMP", figures["min_zmp_margin_m"] >= 0.0),
        ("CoP", figures["min_cop_margin_m"] >= 0.0 or config.optimization.zmp_rule != "per_foot"),
        ("clearance", clearance > 0.0),
        ("periodicity", periodicity <= 1e-6),
        ("passive torque", figures["max_passive_torque_ratio"] <= PASSIVE_TORQUE_LIMIT),
    ]
    failing = [name for name, ok in checks if not ok]
    return Gait3DEvaluation(**figures, feasible=not failing, first_failing_check=failing[0] if failing else None)
