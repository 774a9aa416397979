"""The Gait artifact: the one thing the optimizer hands to the simulator and the evaluator.

Files: `NAME.npz` (arrays, schema below) and `NAME.yaml` (a human-readable summary). Both are
written atomically. Arrays are on the knot grid of one step (left leg active until t4, starting
at posture 1 with the left foot at y = 0); phase boundaries appear twice (once per phase).

  time (N,) s; phase (N,) int (0 SSP, 1 DSP1, 2 DSP2); q, v, a (N, 9) sagittal coordinates
  [pelvis y, z, pitch; left hip, knee, ankle; right hip, knee, ankle] in m, rad, and their rates;
  tau (N, 6) joint torques in actuator order (zero where a motor is off), N*m;
  wrench_left, wrench_right (N, 3) ground wrench (m_x N*m, f_y N, f_z N) at the ankle point;
  phase_times (4,) t1, t3, t4, t5 s; stiffness, rest_rad, k_prime, activation_rad, side (3,)
  for ankle_pitch, knee, hip_pitch; powered (3, 6) bool: which motors are on in each phase.
"""

from __future__ import annotations

import dataclasses as dc
import io
import json
import math
from pathlib import Path

import numpy as np
import yaml

from biped_drake.choices import FRONTAL_JOINTS, joint_kind
from biped_drake.config import PITCH_JOINTS
from biped_drake.io import write_atomic
from biped_drake.model.postures import Posture, posture_to_q
from biped_drake.model.springs import AppendedSpring, SpringSet

SCHEMA = "biped_drake.gait/1"
JOINT_ORDER = ("left_hip_pitch", "left_knee", "left_ankle_pitch", "right_hip_pitch", "right_knee", "right_ankle_pitch")
ACTIVE_LEG = ("left", "left", "right")  # the powered leg of the stored step in SSP, DSP1, DSP2
LEG_COLUMNS = {"left": range(0, 3), "right": range(3, 6)}  # a leg's columns of tau / powered


class GaitFileError(ValueError):
    """A gait file is missing, corrupt or of another kind."""


def read_npz(path: str | Path, schema: str, kind: str) -> tuple[Path, dict]:
    """(path, arrays) of a biped_drake .npz of `schema` (a .yaml names its .npz); GaitFileError
    naming the file and `kind` ("gait", "3D gait") when it is missing, unreadable or foreign."""
    path = Path(path)
    if path.suffix == ".yaml":
        path = path.with_suffix(".npz")
    if not path.is_file():
        raise GaitFileError(f"{path}: {kind} file not found")
    try:
        with np.load(path, allow_pickle=False) as z:
            data = {k: z[k] for k in z.files}
    except Exception as e:
        raise GaitFileError(f"{path}: not a readable {kind} file ({type(e).__name__}: {e})") from None
    if "schema" not in data or str(data["schema"]) != schema:
        raise GaitFileError(
            f"{path}: not a biped_drake {kind} (schema {data.get('schema', 'missing')!s}, want {schema})"
        )
    return path, data


@dc.dataclass
class Gait:
    time: np.ndarray
    phase: np.ndarray
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    tau: np.ndarray
    wrench_left: np.ndarray
    wrench_right: np.ndarray
    phase_times: np.ndarray
    powered: np.ndarray
    springs: SpringSet
    info: dict = dc.field(default_factory=dict)  # method, solver, seeds, J, evaluation, ...

    @property
    def step_duration(self) -> float:
        return float(self.phase_times[3] - self.phase_times[0])

    def wrench(self, leg: str) -> np.ndarray:
        return self.wrench_left if leg == "left" else self.wrench_right

    def phase_slice(self, index: int) -> np.ndarray:
        return np.flatnonzero(self.phase == index)

    def passive_motors(self, phase: int) -> tuple[str, ...]:
        """Joint kinds whose motors are on at the passive leg in `phase` (0 SSP, 1 DSP1, 2 DSP2):
        the swing ankle in SSP; the ankle in DSP with `optimization.dsp_passive_ankle: powered`.
        The passive leg is the right one in SSP and DSP1 and the left one in DSP2."""
        return tuple(joint_kind(JOINT_ORDER[i]) for i in self.passive_columns(phase) if self.powered[phase][i])

    def passive_columns(self, phase: int) -> range:
        """The passive leg's columns of tau and powered in `phase`."""
        return LEG_COLUMNS["right" if ACTIVE_LEG[phase] == "left" else "left"]

    def powered_version(self) -> "Gait":
        """The same motion and wrenches on the robot without springs, every motor on (the paper's
        comparison); its torques are `powered_torque`'s."""
        return dc.replace(self, powered=np.ones_like(self.powered), springs=self.springs.removed())

    def powered_torque(self, added_damping: float) -> np.ndarray:
        """Motor torques (N, 6) N*m of the same motion with the springs removed and every driver on:
        tau less the springs' K (theta - rest), plus `added_damping` (N*m*s/rad, what a driver adds
        when it goes on: `config.added_powered_damping`) times the rate at the joints this Gait
        leaves unpowered."""
        from biped_drake.model.springs import spring_torque

        tau = self.tau.copy()
        if self.springs.mode != "none":
            kinds = [joint_kind(n) for n in JOINT_ORDER]
            tau = tau - np.stack(
                [spring_torque(k, self.q[:, 3 + i], self.springs) for i, k in enumerate(kinds)], axis=1
            )
        return tau + added_damping * self.v[:, 3:9] * ~self.powered[self.phase]

    # --- files -------------------------------------------------------------------------------
    def save(self, stem: str | Path) -> tuple[Path, Path]:
        stem = Path(stem)
        s = self.springs
        arrays = dict(
            schema=np.array(SCHEMA),
            time=self.time,
            phase=self.phase,
            q=self.q,
            v=self.v,
            a=self.a,
            tau=self.tau,
            wrench_left=self.wrench_left,
            wrench_right=self.wrench_right,
            phase_times=self.phase_times,
            powered=self.powered,
            spring_mode=np.array(s.mode),
            stiffness=np.array([s.stiffness[j] for j in PITCH_JOINTS]),
            rest_rad=np.array([s.rest_rad[j] for j in PITCH_JOINTS]),
            frontal_stiffness=np.array([s.stiffness.get(j, 0.0) for j in FRONTAL_JOINTS]),
            frontal_rest_rad=np.array([s.rest_rad.get(j, 0.0) for j in FRONTAL_JOINTS]),
            k_prime=np.array([s.appended[j].k_prime_Nm_per_rad if j in s.appended else 0.0 for j in PITCH_JOINTS]),
            activation_rad=np.array([s.appended[j].activation_rad if j in s.appended else 0.0 for j in PITCH_JOINTS]),
            side=np.array([s.appended[j].side if j in s.appended else 1 for j in PITCH_JOINTS]),
            info_json=np.array(json.dumps(self.info)),
        )
        buffer = io.BytesIO()
        np.savez_compressed(buffer, **arrays)
        npz = write_atomic(stem.with_suffix(".npz"), buffer.getvalue())
        summary = {
            "schema": SCHEMA,
            **self.info,
            "springs": s.as_summary(),
            "phase_times_s": [float(t) for t in self.phase_times],
            "arrays": npz.name,
        }
        yml = write_atomic(stem.with_suffix(".yaml"), yaml.safe_dump(to_plain(summary), sort_keys=False))
        return npz, yml

    def check_robot(self, config, source) -> None:
        """GaitFileError unless this Gait was designed on the config's robot (`robot_hash`, its
        URDF's; a Gait from before the record passes)."""
        from biped_drake.model.plant import robot_hash

        designed, here = self.info.get("robot_hash"), robot_hash(config)
        if designed is not None and designed != here:
            raise GaitFileError(
                f"--gait {source}: designed on another robot than the config's (robot, foot or motor limits; URDF "
                f"{designed} there, {here} here): pass the --config it was optimized with"
            )

    @classmethod
    def load(cls, path: str | Path) -> "Gait":
        path, data = read_npz(path, SCHEMA, "gait")
        try:
            mode = str(data["spring_mode"])
            stiffness = {j: float(k) for j, k in zip(PITCH_JOINTS, data["stiffness"])}
            rest = {j: float(r) for j, r in zip(PITCH_JOINTS, data["rest_rad"])}
            for j, k, r in zip(FRONTAL_JOINTS, data["frontal_stiffness"], data["frontal_rest_rad"]):
                stiffness[j], rest[j] = float(k), float(r)
            appended = {}
            if mode == "composite":
                appended = {
                    j: AppendedSpring(float(kp), float(act), int(sd))
                    for j, kp, act, sd in zip(PITCH_JOINTS, data["k_prime"], data["activation_rad"], data["side"])
                }
            gait = cls(
                time=data["time"],
                phase=data["phase"].astype(int),
                q=data["q"],
                v=data["v"],
                a=data["a"],
                tau=data["tau"],
                wrench_left=data["wrench_left"],
                wrench_right=data["wrench_right"],
                phase_times=data["phase_times"],
                powered=data["powered"].astype(bool),
                springs=SpringSet(mode, stiffness, rest, appended),
                info=json.loads(str(data["info_json"])),
            )
        except (KeyError, ValueError) as e:
            raise GaitFileError(f"{path}: gait file is incomplete or corrupt ({e})") from None
        n = len(gait.time)
        for name in ("phase", "q", "v", "a", "tau", "wrench_left", "wrench_right"):
            if len(getattr(gait, name)) != n:
                raise GaitFileError(f"{path}: array {name} has {len(getattr(gait, name))} rows, time has {n}")
        return gait

    # --- sampling -----------------------------------------------------------------------------
    def segment(self, t: float, *, phase: int | None = None):
        """(phase, i0, i1, h, s): the grid interval [i0, i1] of `phase` (default: the phase
        holding t) that holds t (clipped to the step), its length h (s) and t's place s in [0, 1]."""
        t = float(np.clip(t, self.phase_times[0], self.phase_times[3]))
        p = int(np.searchsorted(self.phase_times[1:3], t, side="right")) if phase is None else phase
        idx = self.phase_slice(p)
        times = self.time[idx]
        k = int(np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(idx) - 2))
        h = times[k + 1] - times[k]
        return p, idx[k], idx[k + 1], h, (t - times[k]) / h

    def sample(self, t: float, *, phase: int | None = None, scheme: str = "hermite"):
        """(phase, q, v, a) at time t within `phase` (default: the phase holding t).

        scheme "hermite": q cubic from (q, v), v cubic from (v, a) (the transcription's curves);
        "quintic": one quintic through (q, v, a) at both knots (v, a are q's own derivatives).
        """
        p, i0, i1, h, s = self.segment(t, phase=phase)
        if scheme == "quintic":
            q, v, a = quintic(self.q[i0], self.v[i0], self.a[i0], self.q[i1], self.v[i1], self.a[i1], h, s)
        else:
            q = hermite(self.q[i0], self.v[i0], self.q[i1], self.v[i1], h, s)
            v = hermite(self.v[i0], self.a[i0], self.v[i1], self.a[i1], h, s)
            a = hermite_derivative(self.v[i0], self.a[i0], self.v[i1], self.a[i1], h, s)
        return p, q, v, a


def hermite(p0, m0, p1, m1, h, s):
    """Cubic Hermite value at s in [0, 1] on an interval of length h (m: slopes per second)."""
    h00 = 2 * s**3 - 3 * s**2 + 1
    h10 = s**3 - 2 * s**2 + s
    h01 = -2 * s**3 + 3 * s**2
    h11 = s**3 - s**2
    return h00 * p0 + h10 * h * m0 + h01 * p1 + h11 * h * m1


def hermite_derivative(p0, m0, p1, m1, h, s):
    d00 = 6 * s**2 - 6 * s
    d10 = 3 * s**2 - 4 * s + 1
    d01 = -6 * s**2 + 6 * s
    d11 = 3 * s**2 - 2 * s
    return (d00 * p0 + d01 * p1) / h + d10 * m0 + d11 * m1


def to_plain(obj):
    """`obj` as JSON and YAML take it: numpy numbers and arrays as Python ones, dict keys as str,
    non-finite floats as strings."""
    if isinstance(obj, dict):
        return {str(k): to_plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_plain(v) for v in obj]
    if isinstance(obj, (np.floating, float)):
        return float(obj) if math.isfinite(obj) else str(obj)
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    if isinstance(obj, np.ndarray):
        return to_plain(obj.tolist())
    return obj


def quintic(p0, v0, a0, p1, v1, a1, h, s):
    """Quintic Hermite through (p, v, a) at both ends: (value, first, second derivative) at s."""
    # basis in s on [0, 1]; derivatives scaled by 1/h
    s2, s3, s4, s5 = s * s, s**3, s**4, s**5
    H = np.array(
        [
            1 - 10 * s3 + 15 * s4 - 6 * s5,
            s - 6 * s3 + 8 * s4 - 3 * s5,
            0.5 * (s2 - 3 * s3 + 3 * s4 - s5),
            10 * s3 - 15 * s4 + 6 * s5,
            -4 * s3 + 7 * s4 - 3 * s5,
            0.5 * (s3 - 2 * s4 + s5),
        ]
    )
    dH = np.array(
        [
            -30 * s2 + 60 * s3 - 30 * s4,
            1 - 18 * s2 + 32 * s3 - 15 * s4,
            s - 4.5 * s2 + 6 * s3 - 2.5 * s4,
            30 * s2 - 60 * s3 + 30 * s4,
            -12 * s2 + 28 * s3 - 15 * s4,
            1.5 * s2 - 4 * s3 + 2.5 * s4,
        ]
    )
    ddH = np.array(
        [
            -60 * s + 180 * s2 - 120 * s3,
            -36 * s + 96 * s2 - 60 * s3,
            1 - 9 * s + 18 * s2 - 10 * s3,
            60 * s - 180 * s2 + 120 * s3,
            -24 * s + 84 * s2 - 60 * s3,
            3 * s - 12 * s2 + 10 * s3,
        ]
    )
    coeffs = [p0, h * v0, h * h * a0, p1, h * v1, h * h * a1]
    value = sum(c * b for c, b in zip(coeffs, H))
    first = sum(c * b for c, b in zip(coeffs, dH)) / h
    second = sum(c * b for c, b in zip(coeffs, ddH)) / (h * h)
    return value, first, second


def initial_positions(handles, gait: Gait, i: int = 0) -> np.ndarray:
    """The plant's positions at the gait's sample i (roll and yaw zero in 3D)."""
    q = gait.q[i]
    joints = {n: 0.0 for n in handles.joint_names}
    for i, n in enumerate(JOINT_ORDER):
        joints[n] = float(q[3 + i])
    return posture_to_q(handles, Posture(float(q[0]), float(q[1]), float(q[2]), joints))
