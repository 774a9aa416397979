"""Energy, cost of transport, ZMP and tracking metrics: plain numpy on logged arrays (section VI).

The electrical quantities are the motor drives' own, logged from their ports during the run
(`model.motor.MotorDrive`, `WalkingLog.drive`): supply power by drive type, current, copper and gear
losses. Mechanical power per joint: tau w.
"""

from __future__ import annotations

import dataclasses as dc
import math

import numpy as np

from biped_drake.choices import LEGS
from biped_drake.model.support import polygon_margin, support_interval, support_polygon


def integrate(t, p):
    """Trapezoidal integral over time of p (N, ...) -> (...)."""
    t = np.asarray(t, float)
    p = np.asarray(p, float)
    if len(t) < 2:
        return np.zeros(p.shape[1:])
    dt = np.diff(t).reshape((-1,) + (1,) * (p.ndim - 1))
    return np.sum(0.5 * (p[1:] + p[:-1]) * dt, axis=0)


def zmp_xy_from_feet(feet):
    """ZMP (x, y) (m) from `FootContacts` rows (N, 13): the centre of pressure of both feet."""
    fz = np.nan_to_num(feet[:, [2, 8]])
    total = fz.sum(axis=1)
    out = np.full((len(feet), 2), np.nan)
    for c, cols in enumerate(([3, 9], [4, 10])):
        cop = np.nan_to_num(feet[:, cols])
        with np.errstate(invalid="ignore", divide="ignore"):
            out[:, c] = np.where(total > 1e-9, (fz * cop).sum(axis=1) / total, np.nan)
    return out


def zmp_from_feet(feet):
    """ZMP y (m) from per-foot force and CoP rows (N, 13) of `FootContacts`: the CoP of all."""
    fz = np.nan_to_num(feet[:, [2, 8]])
    cop = np.nan_to_num(feet[:, [4, 10]])
    total = fz.sum(axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(total > 1e-9, (fz * cop).sum(axis=1) / total, np.nan)


def foot_slip(foot_xy, in_contact):
    """Largest horizontal travel (m) of a foot during any one contact episode."""
    worst, anchor = 0.0, None
    for p, c in zip(foot_xy, in_contact):
        if c:
            anchor = p if anchor is None else anchor
            worst = max(worst, float(np.linalg.norm(p - anchor)))
        else:
            anchor = None
    return worst


def motors_on_per_phase(t, gains, timing, *, steps: int, handover_s: float) -> dict[str, int]:
    """The most motors on (driver gain > 0) at any logged instant of each phase (SSP, DSP1, DSP2)
    of the walk's `steps` steps, leaving out the hand-over window of `handover_s` (s) centred on t4,
    where both legs' drivers are on by design (section VI); 0 for a phase never logged."""
    T = timing.step_duration_s
    tau = np.mod(np.asarray(t, float) - timing.t1_s, T)
    walking = np.asarray(t, float) < steps * T
    t3, t4 = timing.t3_s - timing.t1_s, timing.t4_s - timing.t1_s
    outside = np.abs(tau - t4) > 0.5 * handover_s + 1e-9
    on = (np.asarray(gains) > 0).sum(axis=1)
    phases = {"SSP": tau < t3, "DSP1": (tau >= t3) & (tau < t4), "DSP2": tau >= t4}
    return {name: int(np.max(on[walking & outside & mask], initial=0)) for name, mask in phases.items()}


@dc.dataclass(frozen=True)
class JointEnergy:
    """One joint's energy over a walk (J), over the window of the totals it adds up to (the whole
    log, `WalkMetrics`): the supply's, the winding's copper loss i^2 R, and the positive mechanical
    work at the joint, the integral of max(tau w, 0)."""

    supply_J: float
    copper_loss_J: float
    positive_work_J: float

    def to_json(self) -> dict:
        return dc.asdict(self)

    @classmethod
    def from_json(cls, data: dict) -> JointEnergy:
        """From its to_json()."""
        return cls(**{f.name: float(data[f.name]) for f in dc.fields(cls)})


def per_joint_energy(t, drive, joint_names) -> dict[str, JointEnergy]:
    """Joint name -> its `JointEnergy` (J) from the drives' log `drive` (`model.motor.DriveLog`, its
    columns the joints `joint_names`) over the logged times `t` (s): each the integral whose sum
    over the joints is the walk's total (`walking_metrics`: electrical_energy_J, copper_loss_J,
    mechanical_positive_work_J), to rounding."""
    supply = integrate(t, drive.supply_power)
    copper = integrate(t, drive.copper_loss)
    work = integrate(t, np.maximum(drive.joint_power, 0.0))
    return {name: JointEnergy(float(supply[k]), float(copper[k]), float(work[k])) for k, name in enumerate(joint_names)}


@dc.dataclass(frozen=True)
class WalkMetrics:
    """Everything section VI measures of one walk (`walking_metrics`), over its walking time (the
    steps asked for, or up to the end of the log) unless said otherwise."""

    mode: str
    dim: str
    steps: int
    distance_m: float  # the pelvis's advance, forward (m)
    speed_m_s: float  # distance over the walking time
    # the energies (J) over the whole log (the walk and its rest), as the cost of transport's
    electrical_energy_J: float  # the supply's energy
    copper_loss_J: float
    gear_loss_J: float
    drive_loss_J: float
    gear_friction_loss_J: float  # the gears' dry friction (0 without it)
    supply_saturated_fraction: float  # of the (walking instant, drive) pairs, those saturated (`DriveLog`)
    mechanical_positive_work_J: float  # the joints' positive tau w
    mechanical_abs_energy_J: float  # the joints' |tau w|
    C_et: float  # electrical cost of transport, E / (m g d); inf without advance
    mean_electrical_power_W: float
    zmp_inside_fraction: float  # of the walking instants with a support polygon
    min_zmp_margin_m: float
    max_foot_slip_m: float  # a loaded foot's horizontal travel in one contact
    max_loaded_foot_tilt_deg: float
    tracking_rms_rad: dict  # joint name -> RMS of its angle's tracking error (rad)
    max_tracking_rms_rad: float
    peak_motor_torque_Nm: float
    peak_motor_current_A: float
    peak_motor_voltage_V: float
    motors_on_per_phase: dict  # SSP, DSP1, DSP2 -> the most motors on (`motors_on_per_phase`)
    motor: str  # the config's motor and drive names
    drive: str
    mass_kg: float
    per_joint: dict  # joint name -> JointEnergy: supply, copper loss, positive work (J), summing to the totals
    lateral_drift_m: float | None = None  # 3D: the feet's midline sideways (m)
    heading_change_deg: float | None = None  # 3D: the pelvis's turn about the vertical (deg)

    def to_json(self) -> dict:
        """The metrics as metrics.json holds them: the 3D ones first (in 3D only), then the rest in
        the fields' order."""
        three_d = ("lateral_drift_m", "heading_change_deg")
        out = {} if self.dim != "3d" else {name: getattr(self, name) for name in three_d}
        for f in dc.fields(self):
            if f.name == "per_joint":
                out[f.name] = {name: e.to_json() for name, e in self.per_joint.items()}
            elif f.name not in three_d:
                value = getattr(self, f.name)
                out[f.name] = dict(value) if isinstance(value, dict) else value
        return out

    @classmethod
    def from_json(cls, data: dict) -> WalkMetrics:
        """The metrics from their to_json(), or from a walk's (`analysis.walk.Walk.to_json`: the
        run's facts beside them are left out); a number as a file holds it too, non-finite as a
        string ("inf", `gait.to_plain`)."""
        values = {}
        for f in dc.fields(cls):
            if f.name not in data:
                continue  # the 3D ones, in a sagittal walk's
            value = data[f.name]
            if f.type.startswith("float") and value is not None:
                value = float(value)
            if f.name == "per_joint":
                value = {name: JointEnergy.from_json(e) for name, e in value.items()}
            values[f.name] = dict(value) if isinstance(value, dict) else value
        return cls(**values)


def _zmp_margins(log, config, dim: str, bearing, zmp) -> np.ndarray:
    """(n,) m: the ZMP's margin inside the support of the soles `bearing` load at each logged
    instant (NaN where there is none): the 2D polygon of the soles in 3D, their interval along
    the walk in the sagittal plane (`zmp`, the ZMP's forward coordinate)."""
    t = log.times
    half = config.foot.length_m / 2
    margins = np.full(len(t), np.nan)
    if dim == "3d":
        zmp_xy = zmp_xy_from_feet(log.feet)
        for i in range(len(t)):
            poly = support_polygon(
                [log.foot_xyz["left"][i, :2], log.foot_xyz["right"][i, :2]],
                bearing[i],
                half,
                config.foot.width_m / 2,
                [log.foot_yaw_rad["left"][i], log.foot_yaw_rad["right"][i]],
            )
            margins[i] = polygon_margin(zmp_xy[i], poly)
    else:
        for i in range(len(t)):
            lo, hi = support_interval([log.foot_xyz["left"][i, 1], log.foot_xyz["right"][i, 1]], bearing[i], half)
            if not math.isnan(lo) and not math.isnan(zmp[i]):
                margins[i] = min(zmp[i] - lo, hi - zmp[i])
    return margins


def _drift_and_heading(log) -> dict:
    """3D: how far the feet's midline moved sideways (m), and the pelvis's turn about the vertical
    (deg), from the first logged instant to the last."""
    mid = 0.5 * (log.foot_xyz["left"][:, 0] + log.foot_xyz["right"][:, 0])
    w, x, y, z = (log.q[:, k] for k in range(4))
    yaw = np.unwrap(np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)))
    return {"lateral_drift_m": float(mid[-1] - mid[0]), "heading_change_deg": float(np.degrees(yaw[-1] - yaw[0]))}


def walking_metrics(log, config, gait, *, timing, steps, mode, dim) -> WalkMetrics:
    """Everything section VI measures, from a WalkingLog."""
    t = log.times
    m = float(gait.info.get("mass_kg", 0.0)) or _mass(config)
    weight = m * 9.81
    d = log.drive
    p_mech = d.joint_power
    e_el = float(integrate(t, d.supply_power.sum(axis=1)))
    copper = float(integrate(t, d.copper_loss.sum(axis=1)))
    gear = float(integrate(t, d.gear_loss.sum(axis=1)))
    w_pos = float(integrate(t, np.maximum(p_mech, 0.0).sum(axis=1)))
    e_abs = float(integrate(t, np.abs(p_mech).sum(axis=1)))
    distance = float(log.pelvis[-1, 1] - log.pelvis[0, 1])
    walk_time = min(float(t[-1]), steps * timing.step_duration_s)
    contact_threshold = 0.02 * weight
    fz = np.nan_to_num(log.feet[:, [2, 8]])
    in_contact = fz > contact_threshold
    zmp = zmp_from_feet(log.feet)
    # the polygon holds every sole whose force enters the ZMP (a landing foot's first newtons
    # already move it), the threshold only decides which feet are loaded (slip, tilt)
    bearing = fz > 0
    margins = _zmp_margins(log, config, dim, bearing, zmp)
    walking = t <= walk_time
    valid = walking & ~np.isnan(margins)
    slip = max(foot_slip(log.foot_xyz[leg][:, :2], in_contact[:, k]) for k, leg in enumerate(LEGS))
    # the simulated CoP always lies among the contact points: a ZMP "outside" shows as a foot that
    # tips instead, so the feet's tilt while they carry load is the telling number
    tilt = max(
        float(np.max(log.foot_tilt_deg[leg][walking & in_contact[:, k]], initial=0.0)) for k, leg in enumerate(LEGS)
    )
    n = len(log.joint_names)
    err = log.joint_q - log.desired[:, :n]
    rms = {name: float(np.sqrt(np.mean(err[walking, i] ** 2))) for i, name in enumerate(log.joint_names)}
    extra = _drift_and_heading(log) if dim == "3d" else {}  # the 3D fields
    return WalkMetrics(
        mode=mode,
        dim=dim,
        steps=steps,
        distance_m=distance,
        speed_m_s=distance / walk_time if walk_time > 0 else 0.0,
        electrical_energy_J=e_el,
        copper_loss_J=copper,
        gear_loss_J=gear,
        drive_loss_J=float(integrate(t, d.drive_loss.sum(axis=1))),
        gear_friction_loss_J=float(integrate(t, -(log.gear_friction_torque * log.joint_v).sum(axis=1)))
        if log.gear_friction_torque is not None
        else 0.0,
        supply_saturated_fraction=float(np.mean(d.saturated[walking] > 0)),
        mechanical_positive_work_J=w_pos,
        mechanical_abs_energy_J=e_abs,
        C_et=e_el / (weight * distance) if distance > 1e-6 else math.inf,
        mean_electrical_power_W=e_el / float(t[-1]) if t[-1] > 0 else 0.0,
        zmp_inside_fraction=float(np.mean(margins[valid] >= 0)) if valid.any() else 0.0,
        min_zmp_margin_m=float(np.min(margins[valid])) if valid.any() else -math.inf,
        max_foot_slip_m=slip,
        max_loaded_foot_tilt_deg=tilt,
        tracking_rms_rad=rms,
        max_tracking_rms_rad=max(rms.values()),
        peak_motor_torque_Nm=float(np.max(np.abs(log.tau))),
        peak_motor_current_A=float(np.max(np.abs(d.current))),
        peak_motor_voltage_V=float(np.max(np.abs(d.voltage))),
        motors_on_per_phase=motors_on_per_phase(
            t,
            log.gains,
            timing,
            steps=steps,
            handover_s=config.controller.handover_fraction_of_cycle * timing.step_duration_s,
        ),
        motor=config.motor.name,
        drive=config.motor.drive,
        mass_kg=m,
        per_joint=per_joint_energy(t, d, log.joint_names),
        **extra,
    )


def _mass(config) -> float:
    from biped_drake.model.plant import make_biped_plant

    h = make_biped_plant(config, dim="sagittal", springs="none")
    return float(h.plant.CalcTotalMass(h.plant.CreateDefaultContext()))
