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
