"""The frontal plane: lateral sway over the stance foot, and the 3D gait built from a sagittal one.

The sagittal Gait fixes the pitch joints, the pelvis's forward position, height and pitch. In 3D
the pelvis also moves sideways by delta(t): over the stance foot in SSP (delta = -A for the left
foot, the left hip at x = -w/2), across to the other foot during DSP1 + DSP2 along a QP path that
keeps the sideways ZMP between the feet, so each step hands over to the mirrored one. The pelvis
stays level and square (DESIGN). Every sample's 12 joint angles and pelvis height come from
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
from pydrake.multibody.tree import JacobianWrtVariable, MultibodyForces

from .config import LEGS, BipedConfig, joint_damping
from .gait import ACTIVE_LEG, JOINT_ORDER, Gait
from .model import make_biped_plant
from .springs import SpringSet, spring_generalized_force

ROLL_YAW = ("hip_yaw", "hip_roll", "ankle_roll")
PASSIVE_POWERED_3D = ROLL_YAW  # the passive leg's motors kept on in 3D (README: why)
SWAY_AMPLITUDE_M = 0.04  # m, pelvis sideways over the stance foot (hip roll about 12 deg; Table II:
# 22.5 deg); an assumption: at 5 cm the 0.5 s DSP2 cannot stop the sway in time, and the sideways
# ZMP passes the new stance sole's outer edge by 8.8 mm at t5 (README)


class FrontalError(RuntimeError):
    """The 3D gait cannot be built (a solver failure; see SwayUnreachable)."""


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


def lateral_com_path(gait: Gait, com_reach_m: float, foot_half_width_m: float, track_m: float,
                     com_height_m: float, *, handover_s: float = 0.0, margin_m: float = 0.004,
                     smoothing: float = 1e-5):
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
        dd[i - 1, i - 1:i + 2] = 2 / (a * (a + b)), -2 / (a * b), 2 / (b * (a + b))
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
    # at rest at full sway at both ends: the pelvis at -A on the first two nodes, +A on the last two
    for i, v in ((0, -reach[0]), (1, -reach[1]), (n - 2, reach[n - 2]), (n - 1, reach[n - 1])):
        prog.AddLinearEqualityConstraint(x[i] == v)
    prog.AddBoundingBoxConstraint(-reach, reach, x)  # no further out than in single support
    result = ClarabelSolver().Solve(prog)
    if not result.is_success():
        worst = int(np.argmin(hi - lo))
        raise SwayUnreachable(f"3D sway: no sideways centre-of-mass path keeps the ZMP between the feet in "
                              f"double support (narrowest at t = {t_all[worst]:.2f} s, band {1000 * (hi[worst] - lo[worst]):.1f} mm; "
                              f"reach {1000 * float(np.min(reach)):.1f} mm)")
    xc = result.GetSolution(x)
    return times, xc, lo, hi


@dc.dataclass
class Gait3D:
    """A sagittal Gait's 3D counterpart on the same time grid (plant coordinates of dim "3d")."""

    q: np.ndarray  # (N, 19) positions: pelvis quaternion, pelvis position (m), 12 joint angles (rad)
    v: np.ndarray  # (N, 18) velocities: pelvis angular, linear (world), 12 joint rates
    vdot: np.ndarray  # (N, 18)
    joints: np.ndarray  # (N, 12) joint angles in the 3D plant's actuator order, rad
    joint_rates: np.ndarray  # (N, 12) rad/s
    tau: dict  # mode -> (N, 12) joint torques for that mode's motors, N*m
    residual: dict  # mode -> (N,) largest generalized force neither motors nor feet supply (N, N*m): in
    # SSP the swing leg's unpowered joints (the 3D motion is not exactly its own passive swing)
    wrench: dict  # mode -> (N, 2, 6) ground wrench on each foot (left, right) at its ankle, world
    # [m_x, m_y, m_z (N*m), f_x, f_y, f_z (N)]; zero when the foot is in the air
    powered: dict  # mode -> (N, 12) bool: the motors whose drivers are on (their back-EMF damps them)
    sway_amplitude_m: float
    joint_names: tuple
    springs: SpringSet  # the semi-active robot's springs: the Gait's pitch springs and the frontal ones
    info: dict = dc.field(default_factory=dict)  # frontal spring design: J with and without them (N^2*m^2*s)

    # --- files -------------------------------------------------------------------------------
    def save(self, stem, gait: Gait, evaluation: dict | None = None):
        """`stem`.npz (arrays, schema, the sagittal Gait's fingerprint) and `stem`.yaml (a summary:
        sway, springs, the design's J, the evaluator's report), both written atomically."""
        import io
        import json
        from pathlib import Path

        import yaml

        from .gait import _plain
        from .io import write_atomic

        stem = Path(stem)
        arrays = {"schema": np.array(SCHEMA_3D), "gait_fingerprint": np.array(gait_fingerprint(gait)),
                  "q": self.q, "v": self.v, "vdot": self.vdot, "joints": self.joints, "joint_rates": self.joint_rates,
                  "joint_names": np.array(self.joint_names), "sway_amplitude_m": np.array(self.sway_amplitude_m),
                  "springs_json": np.array(json.dumps(_spring_record(self.springs))),
                  "info_json": np.array(json.dumps(_plain(self.info)))}
        for mode in MODES_3D:
            key = mode.replace("-", "_")
            arrays[f"tau_{key}"], arrays[f"residual_{key}"] = self.tau[mode], self.residual[mode]
            arrays[f"wrench_{key}"], arrays[f"powered_{key}"] = self.wrench[mode], self.powered[mode]
        buffer = io.BytesIO()
        np.savez_compressed(buffer, **arrays)
        npz = write_atomic(stem.with_suffix(".npz"), buffer.getvalue())
        summary = {"schema": SCHEMA_3D, "sagittal_gait": gait.info.get("method"), "sway_amplitude_m": self.sway_amplitude_m,
                   "springs": self.springs.as_summary(), **self.info, "evaluation": evaluation or {}, "arrays": npz.name}
        yml = write_atomic(stem.with_suffix(".yaml"), yaml.safe_dump(_plain(summary), sort_keys=False))
        return npz, yml

    @classmethod
    def load(cls, path, gait: Gait | None = None) -> "Gait3D":
        """A 3D gait file; with `gait`, also checks that it was built from that sagittal Gait.
        GaitFileError when missing, corrupt, foreign or built from another gait."""
        import json

        from .gait import GaitFileError, read_npz

        path, data = read_npz(path, SCHEMA_3D, "3D gait")
        try:
            g3 = cls(q=data["q"], v=data["v"], vdot=data["vdot"], joints=data["joints"], joint_rates=data["joint_rates"],
                     tau={m: data[f"tau_{m.replace('-', '_')}"] for m in MODES_3D},
                     residual={m: data[f"residual_{m.replace('-', '_')}"] for m in MODES_3D},
                     wrench={m: data[f"wrench_{m.replace('-', '_')}"] for m in MODES_3D},
                     powered={m: data[f"powered_{m.replace('-', '_')}"].astype(bool) for m in MODES_3D},
                     sway_amplitude_m=float(data["sway_amplitude_m"]),
                     joint_names=tuple(str(n) for n in data["joint_names"]),
                     springs=_spring_set(json.loads(str(data["springs_json"]))), info=json.loads(str(data["info_json"])))
            fingerprint = str(data["gait_fingerprint"])
        except (KeyError, ValueError, TypeError) as e:
            raise GaitFileError(f"{path}: 3D gait file is incomplete or corrupt ({e})") from None
        n = len(g3.q)
        for name in ("v", "vdot", "joints", "joint_rates"):
            if len(getattr(g3, name)) != n:
                raise GaitFileError(f"{path}: array {name} has {len(getattr(g3, name))} rows, q has {n}")
        if gait is not None and fingerprint != gait_fingerprint(gait):
            raise GaitFileError(f"{path}: this 3D gait was built from another sagittal gait (fingerprint "
                                f"{fingerprint[:12]} vs {gait_fingerprint(gait)[:12]})")
        return g3


SCHEMA_3D = "biped_drake.gait3d/2"  # /2: the motors on per sample (`powered`)
MODES_3D = ("semi-active", "powered")


def gait_fingerprint(gait: Gait) -> str:
    """SHA-256 of the sagittal Gait's time grid, positions and springs: a 3D gait names its source."""
    import hashlib

    h = hashlib.sha256()
    for a in (gait.time, gait.q, gait.phase_times):
        h.update(np.ascontiguousarray(a, dtype=float).tobytes())
    h.update(repr(sorted(gait.springs.stiffness.items())).encode())
    return h.hexdigest()


def _spring_record(springs: SpringSet) -> dict:
    return {"mode": springs.mode, "stiffness": springs.stiffness, "rest_rad": springs.rest_rad,
            "appended": {j: dc.asdict(a) for j, a in springs.appended.items()}}


def _spring_set(record: dict) -> SpringSet:
    from .springs import AppendedSpring

    return SpringSet(record["mode"], {k: float(v) for k, v in record["stiffness"].items()},
                     {k: float(v) for k, v in record["rest_rad"].items()},
                     {j: AppendedSpring(**a) for j, a in record["appended"].items()})


def _flat_q(handles, gait: Gait, i: int) -> np.ndarray:
    from .walking import initial_positions

    return initial_positions(handles, gait, i)


class _RollIK:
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
                J.append(self.plant.CalcJacobianSpatialVelocity(self.context, JacobianWrtVariable.kV, self.frames[leg],
                                                                np.zeros(3), self.plant.world_frame(),
                                                                self.plant.world_frame())[:, v_cols])
            r, J = np.concatenate(r), np.vstack(J)
            # a stance leg leaves one freedom (pelvis height against its knee): the pitch joints
            # and height are pulled toward the reference within it, the rolls are not
            pinv = np.linalg.pinv(J)
            toward = np.where(rolls, 0.0, reference[q_cols] - q[q_cols])
            pull = (np.eye(len(q_cols)) - pinv @ J) @ toward
            if np.max(np.abs(r)) < tol and np.max(np.abs(pull)) < tol:
                return q
            q[q_cols] += pinv @ r + pull
        raise SwayUnreachable(f"3D sway: feet cannot be kept on their tracks (pose error {np.max(np.abs(r)):.2e}); "
                           f"sway amplitude too large for the legs?")


TRACK_M = 0.045  # m, each foot's track sideways of the midline (under its hip)
LATERAL_FORCE_COST_N = 5.0  # N: a sideways force of f_z / 5 on a foot costs as much as 1 N*m of torque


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


def build_gait_3d(gait: Gait, config: BipedConfig, *, amplitude_m: float, swing_powered=("ankle_pitch",),
                  passive_powered=(), lateral: str = "load-share", frontal_springs: str = "designed") -> Gait3D:
    """The 3D motion of `gait` with sway amplitude A (pelvis, m), and the motor torques of each mode.

    lateral "load-share": in DSP the sideways path follows `lateral_com_path` (the ZMP between
    the feet in the proportion of the sagittal gait's loads); "quintic": `sway` alone.
    frontal_springs "designed": the roll and yaw springs of the semi-active robot by
    `design_frontal_springs` on this motion; "config": as the Gait carries them (the config's)."""
    if frontal_springs not in ("designed", "config"):
        raise ValueError(f"frontal_springs = {frontal_springs!r}: must be 'designed' or 'config'")
    handles = make_biped_plant(config, dim="3d", springs="none")
    plant = handles.plant
    ik = _RollIK(handles)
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
        times, xc, _, _ = lateral_com_path(gait, amplitude_m * reach[gait.phase > 0],
                                           config.foot.width_m / 2, TRACK_M, com_z, handover_s=handover)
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
    kw = dict(swing_powered=swing_powered, passive_powered=passive_powered)
    springs, info = gait.springs, {"frontal_springs": frontal_springs}
    if frontal_springs == "designed":
        bare = dc.replace(gait.springs, stiffness=gait.springs.stiffness | {k: 0.0 for k in ROLL_YAW})
        tau0, _, _, on0 = _torques(handles, config, gait, Q, V, A, mode="semi-active", springs=bare, **kw)
        springs = design_frontal_springs(bare, names, Q[:, jq], tau0, on0, gait.time,
                                         config.springs.stiffness_bounds_Nm_per_rad)
        info["J_without_frontal_springs"] = _effort(tau0, gait.time)
    taus, residuals, wrenches, on = {}, {}, {}, {}
    for mode in MODES_3D:
        taus[mode], residuals[mode], wrenches[mode], on[mode] = _torques(handles, config, gait, Q, V, A, mode=mode,
                                                                      springs=springs, **kw)
    info["J"] = {mode: _effort(taus[mode], gait.time) for mode in taus}
    return Gait3D(Q, V, A, Q[:, jq], V[:, jv], taus, residuals, wrenches, on, float(amplitude_m), names, springs,
                  info)


def optimize_sway(gait: Gait, config: BipedConfig, *, bounds=(0.02, 0.06), step_m: float = 0.005,
                  tolerance_m: float = 0.001, progress: bool = True, **build_kw):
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
                failing = next((r["first_failing_check"] for r in reports if not r["feasible"]), None)
                if failing is None and min(r["min_zmp_margin_m"] for r in reports) < margin:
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
        raise SwayUnreachable(f"3D sway: no amplitude in [{lo}, {hi}] m passes the 3D evaluator "
                              f"(at {worst[0]} m: {worst[1][2]})")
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
        for symbol, joint, paper in (("theta1_r", "left_ankle_roll", table.theta1_roll_deg),
                                     ("theta3_r", "left_hip_roll", table.theta3_roll_deg)):
            ours = abs(math.degrees(float(g3.joints[i, names.index(joint)])))
            row[symbol] = {"ours_deg": ours, "table_ii_deg": abs(paper), "difference_deg": ours - abs(paper)}
        out[f"posture{posture}"] = row
    return out


def _effort(tau, time) -> float:
    """int |u|^2 dt over the step, N^2*m^2*s (eq. 15 on all 12 motors)."""
    return float(np.trapezoid(np.sum(tau**2, axis=1), time))


def design_frontal_springs(springs: SpringSet, names, joints, tau_without, powered, time, bounds) -> SpringSet:
    """`springs` with linear springs on the roll and yaw joints (both legs equal, rest angles
    kept) that minimize the motors' int u^2 dt there. With a spring k the motor gives
    u = u0 + k (q - rest), u0 the torque without it, so per joint kind
        k = -int u0 (q - rest) dt / int (q - rest)^2 dt
    over the samples where that motor is on, within the stiffness bounds (N*m/rad).
    names (12,), joints (N, 12) rad, tau_without (N, 12) N*m, powered (N, 12) bool, time (N,) s."""
    stiffness = dict(springs.stiffness)
    lo, hi = bounds
    for kind in ROLL_YAW:
        cols = [i for i, n in enumerate(names) if n.split("_", 1)[1] == kind]
        d = (joints[:, cols] - springs.rest_rad.get(kind, 0.0)) * powered[:, cols]
        num = -np.trapezoid(np.sum(tau_without[:, cols] * d, axis=1), time)
        den = np.trapezoid(np.sum(d * d, axis=1), time)
        stiffness[kind] = float(np.clip(num / den, lo, hi)) if den > 0 else float(lo)
    return dc.replace(springs, stiffness=stiffness)


@dc.dataclass
class _FootLimits:
    """What a sole can carry (config.foot): friction mu (a hair inside mu_s, so the check holds
    to the solver's tolerance), CoP half-extents less the ZMP margin, ankle height."""

    mu: float
    half_width_m: float
    half_length_m: float
    ankle_height_m: float
    per_foot_cop: bool  # optimization.zmp_rule "per_foot": each foot's CoP in its sole

    def __init__(self, config: BipedConfig):
        f, m = config.foot, config.optimization.zmp_margin_m
        self.per_foot_cop = config.optimization.zmp_rule == "per_foot"
        self.mu = f.mu_static * (1 - 1e-3)
        self.half_width_m, self.half_length_m = f.width_m / 2 - m, f.length_m / 2 - m
        self.ankle_height_m = f.ankle_height_m


SAGITTAL_WRENCH_WEIGHT = 10.0  # a foot's sagittal wrench moved 0.1 N (N*m) off the design costs 1 N*m of torque
LATERAL_MOMENT_WEIGHT = 20.0  # a foot's m_y, m_z: 0.1 N*m on 5 N moves its CoP 2 cm
PASSIVE_TORQUE_WEIGHT = 100.0  # 0.01 N*m at an unpowered joint costs as much as 1 N*m at a motor
SLACK_COST = 1.0e3  # per N of friction or CoP shortfall (exact penalty: used only where nothing else works)


def _wrench_qp(M, b, n_u, n_r, design, foot: _FootLimits, *, time, phase):
    """min |u|^2 + |W r|^2 + sum_feet |D (F - F_design)|^2 + SLACK_COST s  subject to
    M [u; r; F] = b (u motor torques, r torques at unpowered joints of legs on the floor, W =
    PASSIVE_TORQUE_WEIGHT), each foot's F = [m_x, m_y, m_z, f_x, f_y, f_z] (world, at its ankle)
    in the friction cone mu f_z >= |f_t| and, by the `per_foot` ZMP rule, with its CoP in its
    sole (linear in F), both relaxed by s >= 0 so the QP always has a solution (a shortfall
    shows in the evaluator's friction and ZMP checks, which read F).
    Returns x = [u; r; F...]; FrontalError if the solver fails."""
    from pydrake.solvers import ClarabelSolver, MathematicalProgram

    prog = MathematicalProgram()
    x = prog.NewContinuousVariables(M.shape[1], "x")
    s = prog.NewContinuousVariables(1, "s")[0]
    prog.AddLinearEqualityConstraint(M, b, x)
    prog.AddQuadraticCost(2 * np.eye(n_u), np.zeros(n_u), x[:n_u])
    if n_r:
        prog.AddQuadraticCost(2 * PASSIVE_TORQUE_WEIGHT**2 * np.eye(n_r), np.zeros(n_r), x[n_u:n_u + n_r])
    prog.AddLinearCost(SLACK_COST * s)
    prog.AddBoundingBoxConstraint(0.0, np.inf, s)
    h, cx, cy = foot.ankle_height_m, foot.half_width_m, foot.half_length_m
    for j, F_design in enumerate(design):
        F = x[n_u + n_r + 6 * j: n_u + n_r + 6 * (j + 1)]
        mx, my, mz, fx, fy, fz = F
        fz_design = max(F_design[5], 0.1)
        # a sideways force costs by the friction it uses (f_x / f_z)
        D = np.array([SAGITTAL_WRENCH_WEIGHT, LATERAL_MOMENT_WEIGHT, LATERAL_MOMENT_WEIGHT,
                      LATERAL_FORCE_COST_N / fz_design, SAGITTAL_WRENCH_WEIGHT, SAGITTAL_WRENCH_WEIGHT])
        prog.AddQuadraticErrorCost(np.diag(D**2), F_design, F)
        prog.AddLinearConstraint(fz + s >= 0)
        # (mu f_z + s, f_x, f_y) in the Lorentz cone
        prog.AddLorentzConeConstraint(np.array([[0, 0, 0, 0, 0, foot.mu, 1], [0, 0, 0, 1, 0, 0, 0],
                                                [0, 0, 0, 0, 1, 0, 0]], float), np.zeros(3), np.r_[F, s])
        if not foot.per_foot_cop:
            continue
        # CoP (sideways -(m_y + h f_x) / f_z, forward (m_x - h f_y) / f_z) inside the sole
        prog.AddLinearConstraint(my + h * fx <= cx * fz + s)
        prog.AddLinearConstraint(-(my + h * fx) <= cx * fz + s)
        prog.AddLinearConstraint(mx - h * fy <= cy * fz + s)
        prog.AddLinearConstraint(-(mx - h * fy) <= cy * fz + s)
    result = ClarabelSolver().Solve(prog)
    if not result.is_success():
        raise FrontalError(f"3D torques: the wrench QP failed at t = {time:.3f} s ({('SSP', 'DSP1', 'DSP2')[phase]}): "
                           f"{result.get_solution_result()}")
    return result.GetSolution(x)


def _torques(handles, config: BipedConfig, gait: Gait, Q, V, A, *, mode: str, swing_powered, passive_powered,
             springs: SpringSet | None = None):
    """Eq. (2) in 3D per sample: M a + C v - tau_g + damping - springs = B u + sum J_i^T F_i over
    the feet on the floor, u on that mode's powered motors, solved by `_wrench_qp`: the least
    torque with each foot's wrench near the sagittal gait's (m_x, f_y, f_z at the ankle) and
    little sideways load, inside its friction cone and with its CoP in its sole. In single
    support the motion fixes everything; in double support the split between the feet is free.
    springs: the semi-active robot's (default the Gait's); the powered robot has none.
    Returns (torques (N, 12), residual (N,), foot wrenches (N, 2, 6), powered motors (N, 12) bool)."""
    plant = handles.plant
    context = plant.CreateDefaultContext()
    names = handles.joint_names
    B = plant.MakeActuationMatrix()
    jv = np.array([plant.GetJointByName(n, handles.model).velocity_start() for n in names])
    damping = np.zeros(plant.num_velocities())
    damping[jv] = [plant.GetJointByName(n, handles.model).default_damping() for n in names]  # mechanical
    frames = {leg: plant.GetFrameByName(f"{leg}_foot", handles.model) for leg in LEGS}
    sag_rows = np.array([0, 4, 5])  # of [m_x, m_y, m_z, f_x, f_y, f_z]: the sagittal gait's part
    foot = _FootLimits(config)
    leg_of = np.array([0 if n.startswith("left") else 1 for n in names])
    kind = [n.split("_", 1)[1] for n in names]
    out = np.zeros((len(Q), len(names)))
    res = np.zeros(len(Q))
    wrench = np.zeros((len(Q), 2, 6))
    powered = np.zeros((len(Q), len(names)), bool)
    forces = MultibodyForces(plant)
    for i in range(len(Q)):
        plant.SetPositions(context, Q[i])
        plant.SetVelocities(context, V[i])
        forces.SetZero()
        # CalcInverseDynamics with no applied forces is M a + C v; gravity, damping, springs added here
        b = plant.CalcInverseDynamics(context, A[i], forces) - plant.CalcGravityGeneralizedForces(context) \
            + damping * V[i]
        if mode == "semi-active":
            b = b - spring_generalized_force(handles, Q[i], springs if springs is not None else gait.springs)
        p = int(gait.phase[i])
        support = ("left",) if p == 0 else ("left", "right")
        if mode == "powered":
            on = np.ones(len(names), bool)
        else:
            active = LEGS.index(ACTIVE_LEG[p])
            on = (leg_of == active) | np.array([k in passive_powered or k in gait.passive_motors(p) for k in kind])
            if p == 0:
                on |= np.array([k in swing_powered for k in kind])
        b[jv] += (joint_damping(config, on) - config.robot.joint_damping_Nms_per_rad) * V[i][jv]  # the back-EMF's part
        Js = [plant.CalcJacobianSpatialVelocity(context, JacobianWrtVariable.kV, frames[leg], np.zeros(3),
                                                plant.world_frame(), plant.world_frame()) for leg in support]
        # an unpowered joint of a leg in the air has neither motor nor floor to balance its row:
        # that row is what the motion would need there (reported), the others are met exactly;
        # an unpowered joint of a leg on the floor gets a penalized torque (reported) should its
        # foot's friction not suffice to hold it on the designed motion
        free = np.array([not on[k] and LEGS[leg_of[k]] not in support for k in range(len(names))])
        held = np.array([not on[k] and LEGS[leg_of[k]] in support for k in range(len(names))])
        rows = np.setdiff1d(np.arange(len(b)), jv[free])
        P = np.zeros((len(b), int(held.sum())))
        P[jv[held], np.arange(held.sum())] = 1.0
        M = np.hstack([B[:, on], P] + [J.T for J in Js])
        design = [np.zeros(6) for _ in support]
        for d, leg in zip(design, support):
            d[sag_rows] = gait.wrench(leg)[i]
        n_u, n_r = int(on.sum()), int(held.sum())
        x = _wrench_qp(M[rows], b[rows], n_u, n_r, design, foot, time=gait.time[i], phase=p)
        out[i, on] = x[:n_u]
        powered[i] = on
        x_motors = x.copy()
        x_motors[n_u:n_u + n_r] = 0.0
        res[i] = float(np.max(np.abs(M @ x_motors - b)))  # the passive torques the motion needs
        for j, leg in enumerate(support):
            wrench[i, LEGS.index(leg)] = x[n_u + n_r + 6 * j: n_u + n_r + 6 * (j + 1)]
    return out, res, wrench, powered


def evaluate_gait_3d(gait: Gait, g3: Gait3D, config: BipedConfig, mode: str = "semi-active") -> dict:
    """The evaluator's checks on a 3D gait (its own grid), from its kinematics and foot wrenches,
    by the sagittal evaluator's rules: friction |f_t| / f_n per foot against mu_s, the smallest
    normal force of a foot on the floor, the ZMP (from both feet's wrenches) margin to the soles'
    2D polygon outside the lift-off window (`optimization.liftoff_zmp_window_s`; reported inside
    it), the swing sole's lowest corner inside the SSP (its first and last 2 % excluded: lift-off
    and landing), and periodicity (the step's end, legs exchanged and mirrored, against its start:
    joint angles, rad); reported too: each foot's CoP margin in its sole, and the largest torque
    the motion needs at an unpowered joint against the peak motor torque. `feasible` with the
    first failing check named."""
    from .metrics import polygon_margin, support_polygon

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
                cop_margins.append(min(f.width_m / 2 - abs(offset[0]), f.length_m / 2 - abs(offset[1])))
        if cops:
            zmp = np.average(np.array(cops), axis=0, weights=loads)
            yaw = [np.arctan2(X[leg].rotation().matrix()[1, 0], X[leg].rotation().matrix()[0, 0]) for leg in LEGS]
            poly = support_polygon([X[leg].translation()[:2] for leg in LEGS], on[i], f.length_m / 2,
                                   f.width_m / 2, yaw)
            in_window = gait.phase[i] == 0 and gait.time[i] < t1 + window
            (liftoff_margins if in_window else margins).append(polygon_margin(zmp, poly))
        if gait.phase[i] == 0 and t1 + 0.02 * span < gait.time[i] < t3 - 0.02 * span:
            corners = plant.CalcPointsPositions(context, frames["right"], sole, plant.world_frame())
            clearance = min(clearance, float(np.min(corners[2])))
    n = len(g3.joint_names) // 2
    sign = np.array([-1.0 if nm.split("_", 1)[1] in ROLL_YAW else 1.0 for nm in g3.joint_names])
    end = sign * np.r_[g3.joints[-1, n:], g3.joints[-1, :n]]
    periodicity = float(np.max(np.abs(end - g3.joints[0])))
    peak = float(np.max(np.abs(g3.tau[mode])))
    report = {"max_friction_ratio": friction, "mu_s": f.mu_static, "min_normal_force_N": min_fz,
              "min_zmp_margin_m": float(np.min(margins)), "liftoff_window_s": window,
              "liftoff_min_zmp_margin_m": float(np.min(liftoff_margins)) if liftoff_margins else math.nan,
              "min_cop_margin_m": float(np.min(cop_margins)), "min_clearance_m": clearance,
              "periodicity_error_rad": periodicity, "max_passive_torque_Nm": float(np.max(g3.residual[mode])),
              "max_active_torque_Nm": peak,
              "max_passive_torque_ratio": float(np.max(g3.residual[mode])) / peak if peak > 0 else math.inf}
    checks = [("friction", friction <= f.mu_static), ("normal force", min_fz >= 0.0),
              ("ZMP", report["min_zmp_margin_m"] >= 0.0), ("clearance", clearance > 0.0),
              ("periodicity", periodicity <= 1e-6)]
    failing = [name for name, ok in checks if not ok]
    report["feasible"] = not failing
    report["first_failing_check"] = failing[0] if failing else None
    return report
