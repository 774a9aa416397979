"""Independent gait evaluator: the proof of a gait, not the solver's word.

It resamples a Gait (cubic Hermite within each phase) at `oversample` points per knot
interval and, at every sample, re-solves eq. (2) for the ground wrenches and the powered
torques by linear algebra: the wrenches must balance the pelvis rows exactly; in double support
the remaining freedom (the feet's internal force) is used to relieve the unpowered joints;
what the unpowered joints would still need is the "passive torque" (zero for a truly
semi-active gait). A motor on the passive leg in double support (its ankle pitch, with
`optimization.dsp_passive_ankle: powered`) gives the torque the Gait plans for it, as the
feedforward does in the simulation, so the split of the load between the feet is the Gait's.
Then it checks sections III's constraints on those numbers, and that each loaded foot's own
centre of pressure is inside its sole (a flat foot can make no other wrench).
"""

from __future__ import annotations

import dataclasses as dc
import math

import numpy as np

from biped_drake.choices import MODES, STEP_PHASES, must_be_one_of
from biped_drake.config import BipedConfig, joint_damping
from biped_drake.gait import Gait
from biped_drake.model.dynamics import SagittalDynamics

CONTACTS = {0: ("left",), 1: ("left", "right"), 2: ("left", "right")}
PASSIVE_TORQUE_LIMIT = 0.02  # of the peak motor torque: what an unpowered joint may still need (a semi-active gait)


@dc.dataclass(frozen=True)
class GaitEvaluation:
    """The evaluator's report on one Gait (`evaluate_gait`): its figures over the resampled
    instants, the checks' verdict, and the per-sample rows (not written out)."""

    mode: str  # "semi-active" or "powered"
    samples: int  # instants evaluated (a phase boundary counted in both phases)
    oversample: int  # samples per knot interval
    interpolation: str  # the scheme between knots (`Gait.sample`)
    max_passive_torque_Nm: float  # the most an unpowered joint still needs
    max_active_torque_Nm: float  # the peak powered torque
    max_passive_torque_ratio: float  # of the two above (inf without active torque)
    min_clearance_m: float  # the swing sole's lowest point in SSP, its first and last 2 % excluded
    max_friction_ratio: float  # |f_y| / f_z of a loaded foot
    min_normal_force_N: float
    min_zmp_margin_m: float  # to the support's edge, outside the lift-off window
    liftoff_window_s: float  # after lift-off, where the ZMP is reported, not checked
    liftoff_min_zmp_margin_m: float  # inside that window (nan when empty)
    liftoff_zmp_outside_s: float  # time the ZMP spends outside inside that window
    worst_passive_torque_at: dict  # {"phase": name, "t_s": time (s)} of max_passive_torque_Nm
    zmp_rule: str  # the config's `optimization.zmp_rule`
    min_cop_margin_m: float  # a loaded foot's CoP to its sole's edge, outside the lift-off window
    min_cop_margin_by_foot_m: dict  # "<phase> <leg>" -> that margin (m)
    max_stance_foot_drift: float  # a contact foot's pose off its place (m or rad)
    max_contact_acceleration_projected: float  # the foot acceleration removed (m/s^2 or rad/s^2)
    max_continuity_error: float  # q, v jumps at the phase boundary knots (rad, rad/s)
    max_posture_speed: float  # |v| at the postures (rad/s or m/s)
    periodicity_error: float  # the step's end against its start mirrored (rad, m, or rad/s)
    J: float  # int |u|^2 dt over the step (N^2*m^2*s)
    J_phases: dict  # phase name -> its part of J (N^2*m^2*s)
    feasible: bool  # every check passes
    first_failing_check: str | None
    failing_checks: list  # the checks' names that fail, in order
    # per sample: phase, t, u, passive, wrenches, q, zmp_y, margins, ...; not in to_json()
    rows: list = dc.field(repr=False, compare=False)

    def to_json(self) -> dict:
        """The report as the Gait's info holds it: every field but `rows`, in the fields' order."""
        out = {}
        for f in dc.fields(self):
            if f.name != "rows":
                value = getattr(self, f.name)
                out[f.name] = type(value)(value) if isinstance(value, (dict, list)) else value
        return out


def prescribed_joints(gait: Gait, phase: int) -> np.ndarray:
    """Columns of the motors on the passive leg in double support, whose torque the Gait plans
    (the wrench split cannot set it: it sets the split)."""
    if phase == 0:
        return np.zeros(0, int)
    return np.array([i for i in gait.passive_columns(phase) if gait.powered[phase][i]], int)


def solve_sample(dyn: SagittalDynamics, gait: Gait, phase: int, q, v, a, planned=None, planned_wrenches=None):
    """(powered torques (6,), wrenches {leg: (3,)}, passive torques (6,)) at one sample;
    `planned` (6,) the Gait's torques there, used at `prescribed_joints` (none when None); `planned_wrenches`
    {leg: (3,)}: where the unpowered joints leave the feet's split free, the split nearest them."""
    springs = gait.springs
    appended = springs.appended if springs.mode == "composite" else None
    fixed = prescribed_joints(gait, phase) if planned is not None else np.zeros(0, int)
    given = np.zeros(6)
    if fixed.size:
        given[fixed] = planned[fixed]
    damping = joint_damping(dyn.config, gait.powered[phase])  # back-EMF damping only where the driver is on
    r0 = dyn.residual(q, v, a, given, {}, springs.stiffness, springs.rest_rad, appended, damping=damping)
    legs = CONTACTS[phase]
    # generalized force of each foot's (m_x, f_y, f_z) at its ankle point
    G = np.hstack([dyn.foot_jacobian(q, leg).T for leg in legs])
    powered = np.array([i for i in np.flatnonzero(gait.powered[phase]) if i not in fixed], int)
    joint_rows = 3 + np.arange(6)  # the planar base owns rows 0..2; joints follow in actuator order
    unpowered_rows = np.array([joint_rows[i] for i in range(6) if i not in powered], dtype=int)
    base = np.arange(3)
    # exact base rows: G_b F = r0_b; minimise |(r0 - G F)_unpowered| over the rest
    Gb = G[base]
    F0, *_ = np.linalg.lstsq(Gb, r0[base], rcond=None)
    _, s, Vt = np.linalg.svd(Gb)
    rank = int(np.sum(s > 1e-10 * s[0]))
    N = Vt[rank:].T
    if N.size and unpowered_rows.size:
        Gu = G[unpowered_rows]
        y, *_ = np.linalg.lstsq(Gu @ N, r0[unpowered_rows] - Gu @ F0, rcond=None)
        F = F0 + N @ y
    elif N.size and planned_wrenches is not None:
        F = F0 + N @ (N.T @ (np.concatenate([planned_wrenches[leg] for leg in legs]) - F0))
    else:
        F = F0
    rest = r0 - G @ F
    u = given.copy()
    u[powered] = rest[joint_rows[powered]]
    passive = np.zeros(6)
    passive[[i for i in range(6) if i not in powered]] = rest[unpowered_rows]
    wrenches = {leg: F[3 * i : 3 * i + 3] for i, leg in enumerate(legs)}
    return u, wrenches, passive


def project_on_contacts(dyn: SagittalDynamics, q, v, a, legs):
    """Least-change v, a with the contact feet still: v - J+ J v, a - J+ (J a + Jdot v).

    Returns (v, a, size of the foot acceleration removed in m/s^2 or rad/s^2)."""
    J = np.vstack([dyn.foot_jacobian(q, leg) for leg in legs])
    pinv = np.linalg.pinv(J)
    v = v - pinv @ (J @ v)
    foot_acc = np.concatenate([dyn.foot_motion(q, v, a, leg)[3:] for leg in legs])
    return v, a - pinv @ foot_acc, float(np.max(np.abs(foot_acc)))


def _sample_instants(gait: Gait, oversample: int) -> list[tuple[int, float]]:
    """(phase, t s) of every evaluated instant: `oversample` per knot interval of each phase and
    the phase's last knot, so a boundary instant is sampled in both of its phases."""
    samples = []
    for p in range(3):
        idx = gait.phase_slice(p)
        t = gait.time[idx]
        fine = np.concatenate(
            [np.linspace(t[k], t[k + 1], oversample, endpoint=False) for k in range(len(t) - 1)] + [t[-1:]]
        )
        for ti in fine:
            samples.append((p, ti))
    return samples


def _evaluate_instant(dyn, gait: Gait, config: BipedConfig, mode: str, p: int, t: float, scheme: str) -> dict:
    """One evaluated instant's row: the torques, wrenches and the passive joints' residual
    (`solve_sample`), then its ZMP and each foot's CoP margin (m), friction ratio, least normal
    force (N), stance feet's drift (m) and, in SSP, the swing sole's clearance (m)."""
    foot = config.foot
    L2, ha = foot.length_m / 2, foot.ankle_height_m
    foot_y = {"left": 0.0, "right": config.timing.ankle_separation_m}
    _, q, v, a = gait.sample(t, phase=p, scheme=scheme)
    # the interpolant between knots leaves the contact feet's velocity and acceleration
    # slightly off zero; project them back (reported, so it is not hidden)
    v, a, contact_acc = project_on_contacts(dyn, q, v, a, CONTACTS[p])
    _, i0, i1, _, s = gait.segment(t, phase=p)
    if mode == "powered":  # every motor on: the split is the feedforward's, no torque is prescribed
        planned = None
        planned_wrenches = {leg: (1 - s) * gait.wrench(leg)[i0] + s * gait.wrench(leg)[i1] for leg in CONTACTS[p]}
    else:
        planned = (1 - s) * gait.tau[i0] + s * gait.tau[i1]  # as GaitReference plays it
        planned_wrenches = None
    u, wrenches, passive = solve_sample(dyn, gait, p, q, v, a, planned, planned_wrenches)
    row = {"phase": p, "t": t, "u": u, "passive": passive, "wrenches": wrenches, "q": q, "contact_acc": contact_acc}
    legs = CONTACTS[p]
    fz = sum(w[2] for w in wrenches.values())
    num = sum(foot_y[leg] * w[2] + w[0] - ha * w[1] for leg, w in wrenches.items())
    row["zmp_y"] = num / fz if fz > 1e-9 else math.nan
    ys = [foot_y[leg] for leg in legs]
    lo, hi = min(ys) - L2, max(ys) + L2
    row["zmp_margin"] = min(row["zmp_y"] - lo, hi - row["zmp_y"]) if fz > 1e-9 else -math.inf
    row["friction"] = max(abs(w[1]) / w[2] if w[2] > 1e-9 else math.inf for w in wrenches.values())
    row["min_fn"] = min(w[2] for w in wrenches.values())
    # each foot's own CoP (m from its ankle, on the sole) against its half-length
    row["cop_margin_by_foot"] = {
        leg: L2 - abs((w[0] - ha * w[1]) / w[2]) if w[2] > 1e-9 else -math.inf for leg, w in wrenches.items()
    }
    row["cop_margin"] = min(row["cop_margin_by_foot"].values())
    row["stance_drift"] = max(float(np.max(np.abs(dyn.foot_pose(q, leg) - [foot_y[leg], ha, 0.0]))) for leg in legs)
    if p == 0:
        row["clearance"] = float(np.min(dyn.sole_heights(q, "right")))
    return row


def _knot_errors(gait: Gait, dyn, spacing: float) -> tuple[float, float, float]:
    """On the Gait's knots: the largest jump of q or v at t3 and t4 (the phase boundaries), the
    largest joint speed at the postures, and the step's periodicity error (the last knot against
    the first mirrored and moved on by `spacing` m)."""
    cont = 0.0
    for p in range(2):
        a_end, b_start = gait.phase_slice(p)[-1], gait.phase_slice(p + 1)[0]
        cont = max(
            cont,
            float(np.max(np.abs(gait.q[a_end] - gait.q[b_start]))),
            float(np.max(np.abs(gait.v[a_end] - gait.v[b_start]))),
        )
    first, t3_end, t3_start, last = 0, gait.phase_slice(0)[-1], gait.phase_slice(1)[0], len(gait.time) - 1
    posture_speed = max(float(np.max(np.abs(gait.v[i]))) for i in (first, t3_end, t3_start, last))
    q1 = gait.q[first].copy()
    q5_expected = dyn.mirror(q1)
    q5_expected[0] += spacing
    periodicity = max(
        float(np.max(np.abs(gait.q[last] - q5_expected))),
        float(np.max(np.abs(gait.v[last] - dyn.mirror_v(gait.v[first])))),
    )
    return cont, posture_speed, periodicity


def evaluate_gait(
    gait: Gait,
    config: BipedConfig,
    *,
    dyn: SagittalDynamics | None = None,
    oversample: int = 10,
    scheme: str = "hermite",
    mode: str = "semi-active",
) -> GaitEvaluation:
    """Report of section III's constraints on a densely resampled gait; see module docstring.

    `scheme` is the interpolation between knots (`Gait.sample`). mode "powered": the same motion
    on the robot without springs and with every motor on (the paper's comparison), the feet's
    split of the load the one the Gait plans (its feedforward's) as far as balance allows."""
    if mode not in MODES:
        raise ValueError(f"mode = {mode!r}: {must_be_one_of(MODES)}")
    if mode == "powered":
        gait = gait.powered_version()
    dyn = dyn or SagittalDynamics(config)
    mu = config.foot.mu_static
    rows = [_evaluate_instant(dyn, gait, config, mode, p, t, scheme) for p, t in _sample_instants(gait, oversample)]

    peak_active = max(float(np.max(np.abs(r["u"]))) for r in rows)
    worst_passive = max(rows, key=lambda r: float(np.max(np.abs(r["passive"]))))
    max_passive = float(np.max(np.abs(worst_passive["passive"])))
    # lift-off: the swing leg's loaded springs shake the stance foot for a few ms (README);
    # the ZMP is reported there and checked everywhere else
    window = config.optimization.liftoff_zmp_window_s
    in_window = [r for r in rows if r["phase"] == 0 and r["t"] < gait.phase_times[0] + window]
    outside = [r for r in rows if not (r["phase"] == 0 and r["t"] < gait.phase_times[0] + window)]
    dt_window = [b["t"] - a["t"] for a, b in zip(in_window[:-1], in_window[1:]) if a["zmp_margin"] < 0]
    t_ssp = gait.phase_times[:2]
    span = t_ssp[1] - t_ssp[0]
    inside = [
        r["clearance"] for r in rows if r["phase"] == 0 and t_ssp[0] + 0.02 * span < r["t"] < t_ssp[1] - 0.02 * span
    ]
    J_phases = {}
    for p in range(3):
        pr = [r for r in rows if r["phase"] == p]
        tt = np.array([r["t"] for r in pr])
        uu = np.array([float(np.sum(r["u"] ** 2)) for r in pr])
        J_phases[STEP_PHASES[p]] = float(np.trapezoid(uu, tt))
    # continuity at t3, t4 (phase boundary knots) and speeds at the postures
    cont, posture_speed, periodicity = _knot_errors(gait, dyn, config.timing.ankle_separation_m)
    figures = {
        "mode": mode,
        "samples": len(rows),
        "oversample": oversample,
        "interpolation": scheme,
        "max_passive_torque_Nm": max_passive,
        "max_active_torque_Nm": peak_active,
        "max_passive_torque_ratio": max_passive / peak_active if peak_active > 0 else math.inf,
        "min_clearance_m": float(min(inside)) if inside else math.nan,
        "max_friction_ratio": max(r["friction"] for r in rows),
        "min_normal_force_N": min(r["min_fn"] for r in rows),
        "min_zmp_margin_m": min(r["zmp_margin"] for r in outside),
        "liftoff_window_s": window,
        "liftoff_min_zmp_margin_m": min((r["zmp_margin"] for r in in_window), default=math.nan),
        "liftoff_zmp_outside_s": float(sum(dt_window)),
        "worst_passive_torque_at": {"phase": STEP_PHASES[worst_passive["phase"]], "t_s": float(worst_passive["t"])},
        "zmp_rule": config.optimization.zmp_rule,
        "min_cop_margin_m": min(r["cop_margin"] for r in outside),
        "min_cop_margin_by_foot_m": {
            f"{STEP_PHASES[p]} {leg}": min(r["cop_margin_by_foot"][leg] for r in outside if r["phase"] == p)
            for p in range(3)
            for leg in CONTACTS[p]
        },
        "max_stance_foot_drift": max(r["stance_drift"] for r in rows),
        "max_contact_acceleration_projected": max(r["contact_acc"] for r in rows),
        "max_continuity_error": cont,
        "max_posture_speed": posture_speed,
        "periodicity_error": periodicity,
        "J": float(sum(J_phases.values())),
        "J_phases": J_phases,
    }
    checks = [
        ("passive_torque", figures["max_passive_torque_ratio"] <= PASSIVE_TORQUE_LIMIT),
        ("clearance", figures["min_clearance_m"] > 1e-6),  # above the floor by more than 1 um
        ("friction", figures["max_friction_ratio"] <= mu),
        ("normal_force", figures["min_normal_force_N"] >= -1e-6),
        ("zmp", figures["min_zmp_margin_m"] >= 0),
        ("cop_per_foot", config.optimization.zmp_rule != "per_foot" or figures["min_cop_margin_m"] >= 0),
        ("continuity", figures["max_continuity_error"] <= 1e-6),
        ("posture_speed", figures["max_posture_speed"] <= 1e-6),
        ("periodicity", figures["periodicity_error"] <= 1e-6),
    ]
    failing = [name for name, ok in checks if not ok]
    return GaitEvaluation(
        **figures,
        feasible=not failing,
        first_failing_check=failing[0] if failing else None,
        failing_checks=failing,
        rows=rows,
    )
