"""Figures (matplotlib, Agg-safe). Every axis carries its unit."""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from biped_drake.io import write_atomic


def figure_bytes(fig) -> bytes:
    """The figure as PNG bytes (for atomic writes)."""
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=120, bbox_inches="tight")
    return buffer.getvalue()


def plot_standing(result, path: str | Path) -> Path:
    """Pelvis displacement and foot slip over a standing run."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    m = result.metrics
    t = result.times
    d = 1e3 * (result.pelvis_xyz - result.pelvis_xyz[0])
    fig, axes = plt.subplots(2, 1, figsize=(7, 5.5), sharex=True)
    for i, name in enumerate(("x (lateral)", "y (forward)", "z (up)")):
        axes[0].plot(t, d[:, i], label=name)
    axes[0].set_ylabel("pelvis displacement [mm]")
    axes[0].set_title(
        f"standing in posture 1, {m['dim']}, springs {m['springs']}: max drift {1e3 * m['max_pelvis_drift_m']:.3f} mm"
    )
    axes[0].legend(loc="best", fontsize=8)
    axes[0].grid(True, alpha=0.3)
    for leg, xyz in result.feet_xyz.items():
        slip = 1e3 * np.linalg.norm(xyz[:, :2] - xyz[0, :2], axis=1)
        axes[1].plot(t, slip, label=f"{leg} foot")
    axes[1].set_ylabel("foot slip (horizontal) [mm]")
    axes[1].set_xlabel("time [s]")
    axes[1].legend(loc="best", fontsize=8)
    axes[1].grid(True, alpha=0.3)
    data = figure_bytes(fig)
    plt.close(fig)
    return write_atomic(path, data)


# the per-joint energy figure's rows: (JointEnergy field, axis label with its unit)
PER_JOINT_ROWS = (
    ("supply_J", "supply energy (J)"),
    ("copper_loss_J", "copper loss i²R (J)"),
    ("positive_work_J", "positive mechanical work (J)"),
)


def per_joint_energy_figure(walks):
    """Per joint, each mode's supply energy, copper loss and positive mechanical work over its walk
    (`walks`: mode -> Walk, read from `metrics.per_joint`), grouped bars side by side, one row per
    quantity; the legend gives each mode's total."""
    import matplotlib.pyplot as plt

    modes = list(walks)
    joints = list(walks[modes[0]].metrics.per_joint)
    x = np.arange(len(joints))
    width = 0.8 / len(modes)
    fig, axes = plt.subplots(len(PER_JOINT_ROWS), 1, figsize=(max(7.0, 0.75 * len(joints) + 2), 7.5), sharex=True)
    for ax, (field, label) in zip(axes, PER_JOINT_ROWS):
        for k, mode in enumerate(modes):
            per_joint = walks[mode].metrics.per_joint
            values = np.array([getattr(per_joint[j], field) for j in joints])
            ax.bar(x + (k - (len(modes) - 1) / 2) * width, values, width, label=f"{mode} ({values.sum():.2f} J)")
        ax.set_ylabel(label, fontsize=8)
        ax.legend(fontsize=8)
        ax.grid(axis="y", alpha=0.3)
    axes[-1].set_xticks(x, [j.replace("_", "\n", 1) for j in joints], fontsize=8)
    run = walks[modes[0]].run
    axes[0].set_title(f"Energy per joint over the walk and its rest ({run.dim}, {run.steps} steps)")
    return fig
