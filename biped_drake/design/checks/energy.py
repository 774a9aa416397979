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
"""

from __future__ import annotations

import numpy as np

from biped_drake.config import BipedConfig, added_powered_damping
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

    def integral(x):  # per phase on its grid (the boundary knots belong to both)
        return sum(float(trapezoid(x[idx], gait.time[idx])) for idx in phases)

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
