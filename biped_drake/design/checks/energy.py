"""Energy of a designed step through the motor drive model: per joint and per cause (section VI).

A Gait's motor torque at each knot is split exactly into its causes, by eq. (2) on the joint rows:
  u = gravity + inertia + damping + springs
  gravity  = tau_g(q) - J^T F_s: the weight, with each foot's wrench scaled to carry only m g
  inertia  = M a + C v - J^T (F - F_s): the rest of the inverse dynamics
  damping  = b v, the joint's mechanical damping (always there)
  springs  = K (theta - rest) (zero with the springs removed)
This u is the torque the motor delivers at the joint. A voltage drive's own back-EMF damping b_e
is not a load: its command is u + b_e v, and b_e v is the back-EMF's voltage k N w, which draws no
current (`model.motor`).
The drive makes supply power linear in the current given its operating point: P = lambda i, with
lambda = V where V i > 0 (pwm; 0 elsewhere), V (pwm_regenerative), V_supply sign(i) (linear).
So cause c's share is lambda i_c and of the copper loss R i i_c, with i_c its current through the
gear (the gear's direction that of the whole torque): the shares sum to the totals exactly.

A 3D step (`gait3d_step_energy`): the Gait3D's torques per mode are the drivers' commands, the
back-EMF's part g b_e w included, so the joint torque the motor delivers is tau_j = u - g b_e w
(the drive's rule, `model.motor.drive_rows`); per joint its supply energy, copper loss and positive
mechanical work (the integral of max(tau_j w, 0)), on the sagittal Gait's time grid.
"""

from __future__ import annotations

import dataclasses as dc

import numpy as np

from biped_drake.choices import joint_kind
from biped_drake.config import BipedConfig, added_powered_damping, driver_damping_gain
from biped_drake.gait import JOINT_ORDER, Gait
from biped_drake.model.arrays import trapezoid
from biped_drake.model.motor import amps_per_newton_metre, drive_quantities, supply_per_amp

CAUSES = ("gravity", "inertia", "damping", "springs")
WHEN = {
    "semi-active": "springs as designed, the passive leg's drivers off",
    "powered": "springs removed, every driver on (the same motion and split)",
}


def torque_causes(gait: Gait, config: BipedConfig, *, mode: str = "semi-active", dyn=None) -> dict:
    """Per knot, each cause's share (N, 6) of the joint torque the motors deliver (N*m, JOINT_ORDER),
    their sum `total` and the drivers `on`. mode "powered": springs removed, every driver on."""
    from biped_drake.model.dynamics import SagittalDynamics

    if mode not in WHEN:
        raise ValueError(f"mode = {mode!r}: must be one of {', '.join(WHEN)}")
    dyn = dyn or SagittalDynamics(config)
    g = gait.powered_version() if mode == "powered" else gait
    springs = g.springs
    zero_k = {j: 0.0 for j in springs.stiffness}
    appended = springs.appended if springs.mode == "composite" else None
    rows = 3 + np.arange(6)
    weight = dyn.mass * 9.81
    out = {c: np.zeros((len(g.time), 6)) for c in CAUSES}
    for i in range(len(g.time)):
        q, v, a = g.q[i], g.v[i], g.a[i]
        F = {"left": g.wrench_left[i], "right": g.wrench_right[i]}
        F = {leg: w for leg, w in F.items() if np.any(w != 0)}
        fz = sum(w[2] for w in F.values())
        Fs = {leg: w * (weight / fz) for leg, w in F.items()} if fz > 0 else {}
        full = dyn.residual(q, v, a, np.zeros(6), F, zero_k, springs.rest_rad, damping=0.0)[rows]
        grav = dyn.residual(q, 0 * v, 0 * a, np.zeros(6), Fs, zero_k, springs.rest_rad, damping=0.0)[rows]
        out["gravity"][i] = grav
        out["inertia"][i] = full - grav
        out["damping"][i] = config.robot.joint_damping_Nms_per_rad * v[3:9]
        if springs.mode != "none":
            out["springs"][i] = dyn.spring_torque(q, springs.stiffness, springs.rest_rad, appended)
    out["total"] = sum(out[c] for c in CAUSES)
    out["on"] = g.powered[g.phase]
    return out


def step_energy(gait: Gait, config: BipedConfig, *, mode: str = "semi-active", dyn=None, motor=None) -> dict:
    """One designed step through the drive model (`motor`, default the config's): J_tau (the
    paper's cost, of the commands u + b_e v of the drivers that are on, N^2 m^2 s), supply, copper
    and |mechanical| energy (J), and per joint and cause the supply and copper shares (J)."""
    motor = motor or config.motor
    parts = torque_causes(gait, config, mode=mode, dyn=dyn)
    on = parts["on"]
    u = np.where(on, parts["total"], 0.0)
    w = gait.v[:, 3:9]
    d = drive_quantities(u, w, on.astype(float), motor)
    to_current = amps_per_newton_metre(u, w, motor) * on
    i = d["current"]
    lam = supply_per_amp(d["voltage"], i, motor)
    R = motor.winding_resistance_ohm
    phases = [np.flatnonzero(gait.phase == p) for p in range(3)]

    def integral(x):
        return phase_integral(gait, x)

    shares = {c: {"supply_J": [], "copper_J": []} for c in CAUSES}
    for c in CAUSES:
        ic = np.where(on, parts[c], 0.0) * to_current
        for j in range(6):
            shares[c]["supply_J"].append(integral(lam[:, j] * ic[:, j]))
            shares[c]["copper_J"].append(integral(R * i[:, j] * ic[:, j]))
    return {
        "mode": mode,
        "drive": motor.drive,
        "J_tau": integral(np.sum((u + motor.back_emf_damping_Nms_per_rad * w * on) ** 2, axis=1)),
        "supply_J": integral(d["supply_power"].sum(axis=1)),
        "copper_J": integral(d["copper_loss"].sum(axis=1)),
        "mechanical_abs_J": integral(np.abs(d["joint_power"]).sum(axis=1)),
        "per_joint_supply_J": [integral(d["supply_power"][:, j]) for j in range(6)],
        "per_phase_joint_supply_J": [
            [float(trapezoid(d["supply_power"][idx, j], gait.time[idx])) for j in range(6)] for idx in phases
        ],
        "causes": shares,
        "joints": list(JOINT_ORDER),
        "model_residual_Nm": float(
            np.max(
                np.abs(
                    np.where(
                        on,
                        parts["total"]
                        + config.motor.back_emf_damping_Nms_per_rad * w
                        - gait_torque(gait, mode, config),
                        0,
                    )
                )
            )
        ),
    }


def phase_integral(gait: Gait, x: np.ndarray):
    """The integral over one step of x (N, ...) on the Gait's knots, trapezoidal phase by phase on
    each phase's grid (the boundary knots belong to both): (...)."""
    x = np.moveaxis(np.asarray(x, float), 0, -1)  # time last, as `trapezoid` takes it
    total = np.zeros(x.shape[:-1])
    for p in range(3):
        idx = np.flatnonzero(gait.phase == p)
        total = total + trapezoid(x[..., idx], gait.time[idx])
    return float(total) if total.ndim == 0 else total


@dc.dataclass(frozen=True)
class StepEnergy3D:
    """One designed 3D step through the drive model, J per step (`gait3d_step_energy`): per joint
    (the 3D plant's actuator order) and in all, the supply energy, the copper loss i^2 R and the
    positive mechanical work; the totals are the integrals of the joints' summed powers, which the
    joints add up to (to rounding)."""

    mode: str
    drive: str
    per_joint: dict  # joint name -> {"supply_J", "copper_loss_J", "positive_work_J"} (J per step)
    supply_J: float
    copper_loss_J: float
    positive_work_J: float

    def to_json(self) -> dict:
        return {
            "mode": self.mode,
            "drive": self.drive,
            "supply_J": self.supply_J,
            "copper_loss_J": self.copper_loss_J,
            "positive_work_J": self.positive_work_J,
            "per_joint": {name: dict(e) for name, e in self.per_joint.items()},
        }

    def share(self, kinds, field: str = "supply_J") -> float:
        """The part of a total (`field`: supply_J, copper_loss_J or positive_work_J) that the joints
        of `kinds` (e.g. ("hip_roll", "ankle_roll")) take on both legs, 0..1 (NaN of a zero total)."""
        part = sum(e[field] for name, e in self.per_joint.items() if joint_kind(name) in kinds)
        whole = getattr(self, field)
        return part / whole if whole != 0 else float("nan")

    def lines(self) -> list[str]:
        """The figures as printed lines: a header, one line per joint, the totals."""
        out = [f"designed 3D step, {self.mode} ({self.drive}), J per step: supply, copper loss, positive work"]
        for name, e in self.per_joint.items():
            out.append(f"  {name:<18} {e['supply_J']:8.4f} {e['copper_loss_J']:8.4f} {e['positive_work_J']:8.4f}")
        out.append(f"  {'all joints':<18} {self.supply_J:8.4f} {self.copper_loss_J:8.4f} {self.positive_work_J:8.4f}")
        return out


def gait3d_step_energy(gait: Gait, g3, config: BipedConfig, mode: str = "semi-active") -> StepEnergy3D:
    """One designed 3D step (`g3`, the Gait3D of `gait`, on its time grid) of `mode` through the
    config's drive model: the joint torque each motor delivers, tau_j = u - g b_e w (u the Gait3D's
    command `tau[mode]` where `powered[mode]`, 0 elsewhere; g the driver's gain, 1 on and 0 off, or
    1 for a shorted winding, `config.driver_damping_gain`; w `joint_rates`, rad/s), through
    `model.motor.drive_quantities`, integrated over the step phase by phase (`phase_integral`)."""
    if mode not in WHEN:
        raise ValueError(f"mode = {mode!r}: must be one of {', '.join(WHEN)}")
    motor = config.motor
    on = np.asarray(g3.powered[mode], bool)
    gain = on.astype(float)
    w = np.asarray(g3.joint_rates, float)
    tau = np.where(on, g3.tau[mode], 0.0) - driver_damping_gain(motor, gain) * motor.back_emf_damping_Nms_per_rad * w
    d = drive_quantities(tau, w, gain, motor)
    powers = {
        "supply_J": d["supply_power"],
        "copper_loss_J": d["copper_loss"],
        "positive_work_J": np.maximum(d["joint_power"], 0.0),
    }
    per_joint_arrays = {key: phase_integral(gait, p) for key, p in powers.items()}
    per_joint = {
        name: {key: float(per_joint_arrays[key][j]) for key in powers} for j, name in enumerate(g3.joint_names)
    }
    totals = {key: phase_integral(gait, p.sum(axis=1)) for key, p in powers.items()}
    return StepEnergy3D(mode=mode, drive=motor.drive, per_joint=per_joint, **totals)


def passive_leg_share(gait: Gait, powered_energy: dict) -> float:
    """Of the powered step's supply energy (`step_energy(..., mode="powered")`), the part drawn by the
    joints that the semi-active step leaves unpowered, phase by phase (J): what switching them
    off saves at most, if the springs cost the active leg nothing."""
    E = np.asarray(powered_energy["per_phase_joint_supply_J"])
    return float(sum(E[p, j] for p in range(3) for j in range(6) if not gait.powered[p][j]))


def gait_torque(gait: Gait, mode: str, config: BipedConfig) -> np.ndarray:
    """The motor torques the walk's feedforward plays (GaitReference): the Gait's, or powered,
    `Gait.powered_torque`."""
    return gait.tau if mode == "semi-active" else gait.powered_torque(added_powered_damping(config))


def attribution_figure(energies: dict, title: str):
    """Per joint, each mode's supply energy per step by cause (stacked), copper loss hatched."""
    import matplotlib.pyplot as plt

    colors = {"gravity": "#4c72b0", "inertia": "#dd8452", "damping": "#55a868", "springs": "#c44e52"}
    modes = list(energies)
    fig, axes = plt.subplots(1, len(modes), figsize=(5.2 * len(modes), 4.2), sharey=True)
    axes = np.atleast_1d(axes)
    for ax, mode in zip(axes, modes):
        e = energies[mode]
        x = np.arange(6)
        pos = np.zeros(6)
        neg = np.zeros(6)
        for c in CAUSES:
            s = np.array(e["causes"][c]["supply_J"])
            cu = np.array(e["causes"][c]["copper_J"])
            base = np.where(s >= 0, pos, neg)
            ax.bar(x, s, bottom=base, color=colors[c], label=c, edgecolor="white", lw=0.5)
            ax.bar(x, cu, bottom=base, fill=False, hatch="///", edgecolor="k", lw=0, alpha=0.35)
            pos += np.maximum(s, 0)
            neg += np.minimum(s, 0)
        ax.plot(x, e["per_joint_supply_J"], "k_", ms=18, mew=2, label="net supply")
        ax.axhline(0, color="k", lw=0.6)
        ax.set_xticks(x, [j.replace("_", "\n") for j in e["joints"]], fontsize=8)
        ax.set_title(f"{mode}: {e['supply_J']:.2f} J per step ({e['copper_J']:.2f} J copper)", fontsize=9)
        ax.grid(axis="y", alpha=0.3)
    axes[0].set_ylabel("supply energy per step (J); hatched: copper loss i²R")
    axes[0].legend(fontsize=8)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return fig
