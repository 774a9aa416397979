"""The 3D gait artifact (`Gait3D`): the sagittal Gait with lateral sway, its 12 joint angles and
both modes' torques, saved and loaded against the Gait it was built from."""

from __future__ import annotations

import dataclasses as dc

import numpy as np

from biped_drake.choices import FRONTAL_JOINTS, MODES, PITCH_JOINTS, STEP_PHASES, mode_key
from biped_drake.gait import Gait
from biped_drake.model.springs import SpringSet

ROLL_YAW = FRONTAL_JOINTS  # the joints the sagittal Gait holds at zero
SCHEMA_3D = "biped_drake.gait3d/2"  # /2: the motors on per sample (`powered`)
MODES_3D = MODES  # both modes' torques are built and saved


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

    def passive_powered(self) -> tuple[str, ...]:
        """The roll and yaw joint kinds whose motors the semi-active gait keeps on at the passive
        leg (the right one in SSP): none on the paper's robot."""
        names = list(self.joint_names)
        on = self.powered["semi-active"][0]  # t1: SSP, the right leg passive
        return tuple(k for k in ROLL_YAW if on[names.index(f"right_{k}")])

    def swing_powered(self) -> tuple[str, ...]:
        """The pitch joint kinds whose motors the semi-active gait keeps on at the swing leg in
        SSP (the right one at t1): the sagittal Gait's choice, or none when the 3D design makes
        the swing leg wholly passive."""
        names = list(self.joint_names)
        on = self.powered["semi-active"][0]
        return tuple(k for k in PITCH_JOINTS if on[names.index(f"right_{k}")])

    def motors_on_per_phase(self, gait: Gait, mode: str = "semi-active") -> dict[str, int]:
        """{SSP, DSP1, DSP2: the most of `mode`'s motors on at once in that phase of the step}."""
        on = np.asarray(self.powered[mode], bool).sum(axis=1)
        return {name: int(on[gait.phase == p].max()) for p, name in enumerate(STEP_PHASES)}

    # --- files -------------------------------------------------------------------------------
    def save(self, stem, gait: Gait, evaluation: dict | None = None):
        """`stem`.npz (arrays, schema, the sagittal Gait's fingerprint) and `stem`.yaml (a summary:
        sway, springs, the design's J, the evaluator's report), both written atomically."""
        import io
        import json
        from pathlib import Path

        import yaml

        from biped_drake.gait import to_plain
        from biped_drake.io import write_atomic

        stem = Path(stem)
        arrays = {
            "schema": np.array(SCHEMA_3D),
            "gait_fingerprint": np.array(gait_fingerprint(gait)),
            "q": self.q,
            "v": self.v,
            "vdot": self.vdot,
            "joints": self.joints,
            "joint_rates": self.joint_rates,
            "joint_names": np.array(self.joint_names),
            "sway_amplitude_m": np.array(self.sway_amplitude_m),
            "springs_json": np.array(json.dumps(_spring_record(self.springs))),
            "info_json": np.array(json.dumps(to_plain(self.info))),
        }
        for mode in MODES_3D:
            key = mode_key(mode)
            arrays[f"tau_{key}"], arrays[f"residual_{key}"] = self.tau[mode], self.residual[mode]
            arrays[f"wrench_{key}"], arrays[f"powered_{key}"] = self.wrench[mode], self.powered[mode]
        buffer = io.BytesIO()
        np.savez_compressed(buffer, **arrays)
        npz = write_atomic(stem.with_suffix(".npz"), buffer.getvalue())
        summary = {
            "schema": SCHEMA_3D,
            "sagittal_gait": gait.info.get("method"),
            "sway_amplitude_m": self.sway_amplitude_m,
            "springs": self.springs.as_summary(),
            **self.info,
            "evaluation": evaluation or {},
            "arrays": npz.name,
        }
        yml = write_atomic(stem.with_suffix(".yaml"), yaml.safe_dump(to_plain(summary), sort_keys=False))
        return npz, yml

    @classmethod
    def load(cls, path, gait: Gait | None = None) -> "Gait3D":
        """A 3D gait file; with `gait`, also checks that it was built from that sagittal Gait.
        GaitFileError when missing, corrupt, foreign or built from another gait."""
        import json

        from biped_drake.gait import GaitFileError, read_npz

        path, data = read_npz(path, SCHEMA_3D, "3D gait")
        try:
            g3 = cls(
                q=data["q"],
                v=data["v"],
                vdot=data["vdot"],
                joints=data["joints"],
                joint_rates=data["joint_rates"],
                tau={m: data[f"tau_{m.replace('-', '_')}"] for m in MODES_3D},
                residual={m: data[f"residual_{m.replace('-', '_')}"] for m in MODES_3D},
                wrench={m: data[f"wrench_{m.replace('-', '_')}"] for m in MODES_3D},
                powered={m: data[f"powered_{m.replace('-', '_')}"].astype(bool) for m in MODES_3D},
                sway_amplitude_m=float(data["sway_amplitude_m"]),
                joint_names=tuple(str(n) for n in data["joint_names"]),
                springs=_spring_set(json.loads(str(data["springs_json"]))),
                info=json.loads(str(data["info_json"])),
            )
            fingerprint = str(data["gait_fingerprint"])
        except (KeyError, ValueError, TypeError) as e:
            raise GaitFileError(f"{path}: 3D gait file is incomplete or corrupt ({e})") from None
        n = len(g3.q)
        for name in ("v", "vdot", "joints", "joint_rates"):
            if len(getattr(g3, name)) != n:
                raise GaitFileError(f"{path}: array {name} has {len(getattr(g3, name))} rows, q has {n}")
        if gait is not None and fingerprint != gait_fingerprint(gait):
            raise GaitFileError(
                f"{path}: this 3D gait was built from another sagittal gait (fingerprint "
                f"{fingerprint[:12]} vs {gait_fingerprint(gait)[:12]})"
            )
        return g3


def gait_fingerprint(gait: Gait) -> str:
    """SHA-256 of the sagittal Gait's time grid, positions and springs: a 3D gait names its source."""
    import hashlib

    h = hashlib.sha256()
    for a in (gait.time, gait.q, gait.phase_times):
        h.update(np.ascontiguousarray(a, dtype=float).tobytes())
    h.update(repr(sorted(gait.springs.stiffness.items())).encode())
    return h.hexdigest()


def _spring_record(springs: SpringSet) -> dict:
    return {
        "mode": springs.mode,
        "stiffness": springs.stiffness,
        "rest_rad": springs.rest_rad,
        "appended": {j: dc.asdict(a) for j, a in springs.appended.items()},
    }


def _spring_set(record: dict) -> SpringSet:
    from biped_drake.model.springs import AppendedSpring

    return SpringSet(
        record["mode"],
        {k: float(v) for k, v in record["stiffness"].items()},
        {k: float(v) for k, v in record["rest_rad"].items()},
        {j: AppendedSpring(**a) for j, a in record["appended"].items()},
    )
