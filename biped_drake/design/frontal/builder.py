"""The frontal plane: lateral sway over the stance foot, and the 3D gait built from a sagittal one.

The sagittal Gait fixes the pitch joints, the pelvis's forward position, height and pitch. In 3D
the pelvis also moves sideways by delta(t): over the stance foot in SSP (delta = -A for the left
foot, the left hip at x = -w/2), across to the other foot during DSP1 + DSP2 along a QP path that
keeps the sideways ZMP between the feet, so each step hands over to the mirrored one. The pelvis
stays level and square (docs/paper.md). Every sample's 12 joint angles and pelvis height come from
inverse kinematics on the 3D plant with each foot at its sagittal pose moved onto its track
(x = -+w/2): a foot on the floor neither twists nor slides, and roll (and a little yaw) follow
from the sway. Rates and accelerations are the sagittal gait's plus the derivatives of what the
sway adds; joint torques and foot wrenches come from the 3D eq. (2) by a QP per sample with
friction cones (`_wrench_qp`).
"""

from __future__ import annotations

import dataclasses as dc
import math

import numpy as np
from pydrake.multibody.tree import JacobianWrtVariable

from biped_drake.choices import FRONTAL_SPRING_CHOICES, PASSIVE_SWING_CHOICES, must_be_one_of
from biped_drake.config import LEGS, BipedConfig
from biped_drake.design.checks.evaluate_3d import evaluate_gait_3d
from biped_drake.design.frontal.springs import (
    MARGIN_TOLERANCE_M,
    design_frontal_springs,
    optimize_frontal_springs,
)
from biped_drake.design.frontal.swing import relax_passive_swing
from biped_drake.design.frontal.wrench import FrontalError, joint_torques_3d, motors_on
from biped_drake.gait import ACTIVE_LEG, JOINT_ORDER, Gait
from biped_drake.gait3d import MODES_3D, ROLL_YAW, Gait3D
from biped_drake.model.plant import make_biped_plant

SWAY_AMPLITUDE_M = 0.04  # m, pelvis sideways over the stance foot (hip roll about 12 deg; Table II:
# 22.5 deg); an assumption: the largest sway whose semi-active 3D gait passes the 3D evaluator
# (docs/results.md, Table II's roll)


class SwayUnreachable(FrontalError):
    """The requested sway cannot be reached: the legs cannot keep the feet on their tracks, or no
    sideways path keeps the ZMP between the feet (bad input, like an unreachable posture)."""


def sway(time, phase, phase_times, amplitude_m: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Lateral pelvis offset delta (m) and its two time derivatives over one step (left stance):
    -A in SSP, a quintic from -A to +A over DSP1 + DSP2."""
    t1, t3, t4, t5 = (float(t) for t in phase_times)
    s = np.clip((np.asarray(time, float) - t3) / (t5 - t3), 0.0, 1.0)
    s = np.where(np.asarray(phase) == 0, 0.0, s)
    T = t5 - t3
    shape = 10 * s**3 - 15 * s**4 + 6 * s**5
    d1 = (30 * s**2 - 60 * s**3 + 30 * s**4) / T
    d2 = (60 * s - 180 * s**2 + 120 * s**3) / T**2
    A = float(amplitude_m)
    return -A + 2 * A * shape, 2 * A * d1, 2 * A * d2


def lateral_com_path(
    gait: Gait,
    com_reach_m: float,
    foot_half_width_m: float,
    track_m: float,
    com_height_m: float,
    *,
    handover_s: float = 0.0,
    margin_m: float = 0.004,
    smoothing: float = 1e-5,
):
    """The centre of mass's sideways path x_c (m) over DSP1 + DSP2 (left stance before, right after),
    a QP (MathematicalProgram): with two feet the ZMP lies between them in the proportion of
    their loads, so at every DSP instant the sideways ZMP x_c - (z_c / g) x_c'' must stay in
        [ -(t + w)(1 - s) + (t - w) s ,  -(t - w)(1 - s) + (t + w) s ]   (minus a margin),
    s = f_z,right / (f_z,left + f_z,right) from the sagittal gait's wrenches, t the feet's track
    half-width, w a sole's half-width. Minimizes the distance to the middle of that band plus
    a smoothing term on x_c'' (one convex QP, Clarabel); x_c from -reach to +reach, at rest at
    both ends, within +-reach (the single-support sway) throughout. com_reach_m: a number, or one per DSP sample (the
    centre of mass's offset at full sway in that posture, so the path ends exactly at full
    sway on both sides). Instants within
    the hand-over window around t4 (handover_s wide) are left free: there the selector blends
    the legs' torques, and the loads jump in the sagittal gait.
    Returns (times (n,), x_c (n,), band lo (n,), hi (n,)) on the DSP grid (t4 once)."""
    from pydrake.solvers import ClarabelSolver, MathematicalProgram

    idx = np.flatnonzero(gait.phase > 0)
    t_all = gait.time[idx]
    fz = np.stack([gait.wrench_left[idx, 2], gait.wrench_right[idx, 2]], axis=1)
    share = fz[:, 1] / fz.sum(axis=1)
    lo = -(track_m + foot_half_width_m) * (1 - share) + (track_m - foot_half_width_m) * share + margin_m
    hi = -(track_m - foot_half_width_m) * (1 - share) + (track_m + foot_half_width_m) * share - margin_m
    times, node = np.unique(t_all, return_inverse=True)  # t4 appears in both phases: one node
    n = len(times)
    reach = np.zeros(n)
    reach[node] = np.broadcast_to(np.asarray(com_reach_m, float), t_all.shape)
    # second differences on the (possibly uneven) grid: row i-1 gives x''(t_i), 0 < i < n - 1
    h = np.diff(times)
    dd = np.zeros((n - 2, n))
    for i in range(1, n - 1):
        a, b = h[i - 1], h[i]
        dd[i - 1, i - 1 : i + 2] = 2 / (a * (a + b)), -2 / (a * b), 2 / (b * (a + b))
    k = com_height_m / 9.81
    zmp = np.eye(n)
    zmp[1:-1] -= k * dd  # sideways ZMP x - (z / g) x'' at each node (the end nodes are at rest)
    t4 = float(gait.phase_times[2])
    kept = np.abs(t_all - t4) >= 0.5 * handover_s
    rows = zmp[node[kept]]
    mid = 0.5 * (lo + hi)[kept]
    prog = MathematicalProgram()
    x = prog.NewContinuousVariables(n, "x_c")
    pick = np.eye(n)[node[kept]]
    # smoothing |x''|^2 + sum over kept instants of (x_i - band middle)^2
    prog.AddQuadraticCost(2 * (smoothing * dd.T @ dd + pick.T @ pick), -2 * pick.T @ mid, x)
    prog.AddLinearConstraint(rows, lo[kept], hi[kept], x)
    # at rest at full sway at both ends, as single support holds it (no speed, no acceleration):
    # the first three nodes at -reach, the last three at +reach
    for i in (0, 1, 2):
        prog.AddLinearEqualityConstraint(x[i] == -reach[i])
    for i in (n - 3, n - 2, n - 1):
        prog.AddLinearEqualityConstraint(x[i] == reach[i])
    prog.AddBoundingBoxConstraint(-reach, reach, x)  # no further out than in single support
    result = ClarabelSolver().Solve(prog)
    if not result.is_success():
        worst = int(np.argmin(hi - lo))
        raise SwayUnreachable(
            f"3D sway: no sideways centre-of-mass path keeps the ZMP between the feet in "
            f"double support (narrowest at t = {t_all[worst]:.2f} s, band {1000 * (hi[worst] - lo[worst]):.1f} mm; "
            f"reach {1000 * float(np.min(reach)):.1f} mm)"
        )
    xc = result.GetSolution(x)
    return times, xc, lo, hi


def _flat_q(handles, gait: Gait, i: int) -> np.ndarray:
    from biped_drake.gait import initial_positions

    return initial_positions(handles, gait, i)


class FeetOnTracksIK:
    """Newton iterations on all 12 joints and the pelvis height, the pelvis's other coordinates
    prescribed (sagittal y and pitch, the sway sideways, level, square): each foot at the sagittal
    gait's pose (flat on the floor, or the swing's height and pitch) moved onto its track
    sideways, so a foot on the floor neither twists nor slides. That leaves one freedom (pelvis
    height against the knees), spent on staying nearest the sagittal pitch joints and height."""

    def __init__(self, handles):
        self.plant = handles.plant
        self.context = self.plant.CreateDefaultContext()
        self.frames = {leg: self.plant.GetFrameByName(f"{leg}_foot", handles.model) for leg in LEGS}
        joint = {n: self.plant.GetJointByName(n, handles.model) for n in handles.joint_names}
        self.roll_q = {leg: [joint[f"{leg}_{k}"].position_start() for k in ("hip_roll", "ankle_roll")] for leg in LEGS}
        # the roll axes tilt with the pelvis's pitch: yaw and pitch joints correct by ~1 deg
        adjust = ("hip_roll", "ankle_roll", "hip_yaw", "hip_pitch", "knee", "ankle_pitch")
        self.adjust_q = {leg: [joint[f"{leg}_{k}"].position_start() for k in adjust] for leg in LEGS}
        self.adjust_v = {leg: [joint[f"{leg}_{k}"].velocity_start() for k in adjust] for leg in LEGS}

    def pose(self, q, leg):
        self.plant.SetPositions(self.context, q)
        return self.plant.CalcRelativeTransform(self.context, self.plant.world_frame(), self.frames[leg])

    def solve(self, q, targets, reference, tol=1e-12, iterations=40):
        """q with both feet at `targets` (whole poses); of the poses that do so, the one whose yaw
        and pitch joints and pelvis height are nearest `reference`'s (the rolls are free)."""
        q = q.copy()
        q_cols = np.array([c for leg in LEGS for c in self.adjust_q[leg]] + [6], dtype=int)  # pelvis z: q 6
        v_cols = np.array([c for leg in LEGS for c in self.adjust_v[leg]] + [5], dtype=int)  # its velocity: v 5
        rolls = np.isin(q_cols, [c for leg in LEGS for c in self.roll_q[leg]])
        for _ in range(iterations):
            self.plant.SetPositions(self.context, q)
            r, J = [], []
            for leg in LEGS:
                X = self.plant.CalcRelativeTransform(self.context, self.plant.world_frame(), self.frames[leg])
                T = targets[leg]
                R_err = T.rotation().matrix() @ X.rotation().matrix().T
                w = 0.5 * np.array([R_err[2, 1] - R_err[1, 2], R_err[0, 2] - R_err[2, 0], R_err[1, 0] - R_err[0, 1]])
                r.append(np.r_[w, T.translation() - X.translation()])  # the whole pose: no twist, no slide
                J.append(
                    self.plant.CalcJacobianSpatialVelocity(
                        self.context,
                        JacobianWrtVariable.kV,
                        self.frames[leg],
                        np.zeros(3),
                        self.plant.world_frame(),
                        self.plant.world_frame(),
                    )[:, v_cols]
                )
            r, J = np.concatenate(r), np.vstack(J)
            # a stance leg leaves one freedom (pelvis height against its knee): the pitch joints
            # and height are pulled toward the reference within it, the rolls are not
            pinv = np.linalg.pinv(J)
            toward = np.where(rolls, 0.0, reference[q_cols] - q[q_cols])
            pull = (np.eye(len(q_cols)) - pinv @ J) @ toward
            if np.max(np.abs(r)) < tol and np.max(np.abs(pull)) < tol:
                return q
            q[q_cols] += pinv @ r + pull
        raise SwayUnreachable(
            f"3D sway: feet cannot be kept on their tracks (pose error {np.max(np.abs(r)):.2e}); "
            f"sway amplitude too large for the legs?"
        )


def foot_track_m(config: BipedConfig) -> float:
    """Each foot's track sideways of the midline, m: under its hip (half the hips' spacing)."""
    return config.robot.pelvis.length_m / 2


def _com(plant, context, q):
    plant.SetPositions(context, q)
    return plant.CalcCenterOfMassPositionInWorld(context)


def _com_per_sway(ik, flats, targets, amplitude_m: float) -> np.ndarray:
    """(N,) d(COM x)/d(pelvis x) at each sample, at sway +A (the legs rolled, feet on track)."""
    out = np.zeros(len(flats))
    for i, (flat, target) in enumerate(zip(flats, targets)):
        q = flat.copy()
        q[4] += amplitude_m
        out[i] = _com(ik.plant, ik.context, ik.solve(q, target, flat))[0] / amplitude_m
    return out


def _sagittal_to_3d(handles, rates) -> np.ndarray:
    """(N, 18) 3D velocities (or accelerations) from the sagittal gait's (N, 9) (y, z, pitch, joints):
    pelvis angular about x, linear along y, z; the pitch joints; roll and yaw zero."""
    plant = handles.plant
    out = np.zeros((len(rates), plant.num_velocities()))
    out[:, 0], out[:, 4], out[:, 5] = rates[:, 2], rates[:, 0], rates[:, 1]
    for k, name in enumerate(JOINT_ORDER):
        out[:, plant.GetJointByName(name, handles.model).velocity_start()] = rates[:, 3 + k]
    return out


def _differentiate(values, time, phase):
    """d/dt along each phase's own grid (second order, non-uniform spacing)."""
    out = np.zeros_like(values)
    for p in np.unique(phase):
        idx = np.flatnonzero(phase == p)
        out[idx] = np.gradient(values[idx], time[idx], axis=0, edge_order=2)
    return out


def _swayed_motion(handles, gait: Gait, config: BipedConfig, amplitude_m: float, lateral: str):
    """(Q, V, A) on the 3D plant of `handles`: the sagittal gait with the pelvis swayed sideways
    (`build_gait_3d`'s `lateral`), each pose by IK with the feet square on their tracks, and its
    rates the sagittal gait's plus the derivatives of what the sway adds."""
    plant = handles.plant
    ik = FeetOnTracksIK(handles)
    names = tuple(handles.joint_names)
    N = len(gait.time)
    flats = np.array([_flat_q(handles, gait, i) for i in range(N)])  # the sagittal poses on the 3D plant
    targets = [{leg: ik.pose(flat, leg) for leg in LEGS} for flat in flats]
    delta, _, _ = sway(gait.time, gait.phase, gait.phase_times, amplitude_m)
    if lateral == "load-share":
        # how far the centre of mass moves sideways per metre of pelvis sway, sample by sample
        reach = _com_per_sway(ik, flats, targets, amplitude_m)
        com_z = float(np.mean([_com(ik.plant, ik.context, flat)[2] for flat in flats[::10]]))
        handover = config.controller.handover_fraction_of_cycle * gait.step_duration
        times, xc, _, _ = lateral_com_path(
            gait,
            amplitude_m * reach[gait.phase > 0],
            config.foot.width_m / 2,
            foot_track_m(config),
            com_z,
            handover_s=handover,
        )
        dsp = gait.phase > 0
        delta[dsp] = np.interp(gait.time[dsp], times, xc) / reach[dsp]
    Q = np.zeros((N, plant.num_positions()))
    q_prev = None
    for i in range(N):
        q = flats[i].copy()
        q[4] += delta[i]
        if q_prev is not None:  # start from the previous sample's roll and height
            for leg in LEGS:
                q[ik.roll_q[leg]] = q_prev[ik.roll_q[leg]]
            q[6] = q_prev[6]
        Q[i] = ik.solve(q, targets[i], flats[i])
        q_prev = Q[i]
    # rates: the sagittal gait's own (exact: the swing's lift-off transient is too fast to
    # differentiate on its grid) plus the derivatives of what the sway adds to it
    jq = handles.actuated_position_indices()
    jv = np.array([plant.GetJointByName(n, handles.model).velocity_start() for n in names])
    extra = np.zeros((N, plant.num_velocities()))
    extra[:, 3:6] = Q[:, 4:7] - flats[:, 4:7]  # pelvis position (the pelvis's pitch is the sagittal one)
    extra[:, jv] = Q[:, jq] - flats[:, jq]
    extra_rate = _differentiate(extra, gait.time, gait.phase)
    V = _sagittal_to_3d(handles, gait.v) + extra_rate
    A = _sagittal_to_3d(handles, gait.a) + _differentiate(extra_rate, gait.time, gait.phase)
    return Q, V, A


def _frontal_springs_on(
    handles, config: BipedConfig, gait: Gait, Q, V, A, frontal_springs: str, *, motors: dict, amplitude_m, progress
):
    """The semi-active robot's springs with the roll and yaw ones of `frontal_springs` (see
    `build_gait_3d`) designed on the motion (Q, V, A), `motors` the swing and passive legs' motors
    on (`joint_torques_3d`'s swing_powered, passive_powered), and what the design records."""
    names = tuple(handles.joint_names)
    jq = handles.actuated_position_indices()
    jv = np.array([handles.plant.GetJointByName(n, handles.model).velocity_start() for n in names])
    springs, info = gait.springs, {"frontal_springs": frontal_springs}
    if frontal_springs in ("designed", "optimized"):
        bare = dc.replace(gait.springs, stiffness=gait.springs.stiffness | {k: 0.0 for k in ROLL_YAW})
        tau0, needed0, _, on0 = joint_torques_3d(
            handles, config, gait, Q, V, A, mode="semi-active", springs=bare, **motors
        )
        in_air = np.array([[p == 0 and not n.startswith(ACTIVE_LEG[0]) for n in names] for p in gait.phase])

        def design(base):
            return design_frontal_springs(
                base,
                names,
                Q[:, jq],
                tau0,
                on0,
                gait.time,
                config.springs.stiffness_bounds_Nm_per_rad,
                needed_without=needed0,
                in_air=in_air,
            )

        springs = design(gait.springs)
        info["J_without_frontal_springs"] = _effort(tau0, gait.time)
        if frontal_springs == "optimized":
            margin = config.optimization.zmp_margin_m

            def attempt(candidate):
                tau, needed, wrench, on = joint_torques_3d(
                    handles, config, gait, Q, V, A, mode="semi-active", springs=candidate, **motors
                )
                probe = Gait3D(
                    Q, V, A, Q[:, jq], V[:, jv], {"semi-active": tau}, {"semi-active": np.max(np.abs(needed), axis=1)},
                    {"semi-active": wrench}, {"semi-active": on}, float(amplitude_m), names, candidate,
                )  # fmt: skip
                report = evaluate_gait_3d(gait, probe, config, "semi-active")
                failing = report.first_failing_check
                short = min(report.min_zmp_margin_m, report.min_cop_margin_m) < margin - MARGIN_TOLERANCE_M
                if failing is None and short:
                    failing = f"ZMP or CoP margin < {1e3 * margin:g} mm"
                return _effort(tau, gait.time), failing is None, failing

            carried = tuple(k for k in ROLL_YAW if k not in motors["passive_powered"])
            springs, info["frontal_spring_search"] = optimize_frontal_springs(
                springs, carried, config.springs.frontal_stiffness_grid_Nm_per_rad, design, attempt, progress=progress
            )
    return springs, info


def build_gait_3d(
    gait: Gait,
    config: BipedConfig,
    *,
    amplitude_m: float,
    swing_powered=("ankle_pitch",),
    passive_powered=(),
    lateral: str = "load-share",
    frontal_springs: str = "designed",
    passive_swing: str = "dynamics",
    progress: bool = False,
) -> Gait3D:
    """The 3D motion of `gait` with sway amplitude A (pelvis, m), and the motor torques of each mode.

    lateral "load-share": in DSP the sideways path follows `lateral_com_path` (the ZMP between
    the feet in the proportion of the sagittal gait's loads); "quintic": `sway` alone.
    frontal_springs "designed": the roll and yaw springs of the semi-active robot by
    `design_frontal_springs` on this motion at the config's stiffness; "optimized": also their
    stiffness, by `optimize_frontal_springs`; "config": as the Gait carries them (the config's).
    passive_swing "dynamics": then the swing leg's unpowered joints are relaxed onto their springs
    and the dynamics in SSP, the roll and yaw springs of the joints the passive leg rides designed
    with them unless frontal_springs is "config" (`relax_passive_swing`); "kinematics": they keep
    the IK path."""
    if frontal_springs not in FRONTAL_SPRING_CHOICES:
        raise ValueError(f"frontal_springs = {frontal_springs!r}: {must_be_one_of(FRONTAL_SPRING_CHOICES)}")
    if passive_swing not in PASSIVE_SWING_CHOICES:
        raise ValueError(f"passive_swing = {passive_swing!r}: {must_be_one_of(PASSIVE_SWING_CHOICES)}")
    handles = make_biped_plant(config, dim="3d", springs="none")
    plant = handles.plant
    names = tuple(handles.joint_names)
    jq = handles.actuated_position_indices()
    jv = np.array([plant.GetJointByName(n, handles.model).velocity_start() for n in names])
    Q, V, A = _swayed_motion(handles, gait, config, amplitude_m, lateral)
    motors = dict(swing_powered=swing_powered, passive_powered=passive_powered)
    springs, info = _frontal_springs_on(
        handles, config, gait, Q, V, A, frontal_springs, motors=motors, amplitude_m=amplitude_m, progress=progress
    )
    if passive_swing == "dynamics":
        on_semi = np.array([motors_on(names, gait, int(p), "semi-active", **motors) for p in gait.phase])
        kinds = () if frontal_springs == "config" else tuple(k for k in ROLL_YAW if k not in passive_powered)
        relaxed = relax_passive_swing(handles, config, gait, Q, V, A, springs, on_semi, spring_kinds=kinds)
        Q, V, A, springs = relaxed.q, relaxed.v, relaxed.vdot, relaxed.springs
        info["passive_swing"] = relaxed.to_json()
    info["passive_swing_model"] = passive_swing
    taus, residuals, wrenches, on = {}, {}, {}, {}
    for mode in MODES_3D:
        taus[mode], needed, wrenches[mode], on[mode] = joint_torques_3d(
            handles, config, gait, Q, V, A, mode=mode, springs=springs, **motors
        )
        residuals[mode] = np.max(np.abs(needed), axis=1)
    info["J"] = {mode: _effort(taus[mode], gait.time) for mode in taus}
    return Gait3D(Q, V, A, Q[:, jq], V[:, jv], taus, residuals, wrenches, on, float(amplitude_m), names, springs, info)


def walking_gait_3d(gait: Gait, config: BipedConfig, **options) -> Gait3D:
    """The Gait3D that `compare --dim 3d` walks when given none: the default sway, the Gait's swing
    motors, and the passive leg's roll and yaw motors the config keeps on
    (`controller.passive_powered_3d`; none by default); `options` go to `build_gait_3d`."""
    return build_gait_3d(
        gait,
        config,
        amplitude_m=SWAY_AMPLITUDE_M,
        swing_powered=gait.passive_motors(0),
        passive_powered=tuple(config.controller.passive_powered_3d),
        **options,
    )


def optimize_sway(
    gait: Gait,
    config: BipedConfig,
    *,
    bounds=(0.02, 0.06),
    step_m: float = 0.005,
    tolerance_m: float = 0.001,
    progress: bool = True,
    **build_kw,
):
    """The sway amplitude A (m) of least semi-active int u^2 dt whose 3D gait passes the 3D
    evaluator in both modes with a ZMP margin of at least `optimization.zmp_margin_m`: a grid
    over `bounds` every `step_m`, then bisection to `tolerance_m` toward the infeasible
    neighbour of the best point. Returns (A, its Gait3D, the table of tries
    [(A, J, feasible, first failing check or None)]). SwayUnreachable if no A passes."""
    from tqdm import tqdm

    margin = config.optimization.zmp_margin_m
    tried = {}

    def attempt(a):
        a = round(float(a), 6)  # the key of `tried`
        if a not in tried:
            try:
                g3 = build_gait_3d(gait, config, amplitude_m=a, **build_kw)
                reports = [evaluate_gait_3d(gait, g3, config, m) for m in MODES_3D]
                failing = next((r.first_failing_check for r in reports if not r.feasible), None)
                if failing is None and min(r.min_zmp_margin_m for r in reports) < margin:
                    failing = f"ZMP margin < {1e3 * margin:g} mm"
                tried[a] = (g3.info["J"]["semi-active"], failing is None, failing, g3)
            except SwayUnreachable as e:
                tried[a] = (math.inf, False, str(e), None)
        return tried[a]

    lo, hi = bounds
    grid = np.arange(hi, lo - 1e-12, -step_m)
    for a in tqdm(grid, desc="sway amplitude", disable=not progress, unit="A"):
        attempt(a)
    ok = [a for a, t in tried.items() if t[1]]
    if not ok:
        worst = min(tried.items(), key=lambda kv: kv[0])
        raise SwayUnreachable(
            f"3D sway: no amplitude in [{lo}, {hi}] m passes the 3D evaluator (at {worst[0]} m: {worst[1][2]})"
        )
    best = min(ok, key=lambda a: tried[a][0])
    below = [a for a in tried if a < best and not tried[a][1]]
    if below:  # the best sits on the feasibility edge: close in on it
        bad = max(below)
        while best - bad > tolerance_m:
            mid = round(0.5 * (best + bad), 6)
            J, ok_mid, _, _ = attempt(mid)
            if ok_mid and J <= tried[best][0]:
                best = mid
            else:
                bad = mid
    table = [(a, t[0], t[1], t[2]) for a, t in sorted(tried.items())]
    return best, tried[best][3], table


def posture_rolls_vs_table_ii(gait: Gait, g3: Gait3D, config: BipedConfig) -> dict:
    """The active (left) leg's ankle roll (theta_1,r) and hip roll (theta_3,r) at postures 1 and 3
    (t1 and t3), deg, beside Table II's (config.postures) and the difference. The paper's sign
    convention for roll is not given: magnitudes are compared."""
    names = list(g3.joint_names)
    out = {}
    for posture, i in ((1, 0), (3, int(gait.phase_slice(0)[-1]))):
        table = getattr(config.postures, f"posture{posture}")
        row = {}
        for symbol, joint, paper in (
            ("theta1_r", "left_ankle_roll", table.theta1_roll_deg),
            ("theta3_r", "left_hip_roll", table.theta3_roll_deg),
        ):
            ours = abs(math.degrees(float(g3.joints[i, names.index(joint)])))
            row[symbol] = {"ours_deg": ours, "table_ii_deg": abs(paper), "difference_deg": ours - abs(paper)}
        out[f"posture{posture}"] = row
    return out


def _effort(tau, time) -> float:
    """int |u|^2 dt over the step, N^2*m^2*s (eq. 15 on all 12 motors)."""
    return float(np.trapezoid(np.sum(tau**2, axis=1), time))
