"""The sweep's maps (`sweep.png`): a heatmap per quantity over a spec's first two axes, or lines
over one."""

from __future__ import annotations

import io
from pathlib import Path

from biped_drake.io import write_atomic

MAPPED = (
    ("ratio", "electrical ratio semi-active / powered"),
    ("C_et_semi", "C_et semi-active"),
    ("J", "J (N^2*m^2*s)"),
    ("feasible", "feasible (evaluator, both modes)"),
)


def _tick(x) -> str:
    return f"{x:.3g}" if isinstance(x, float) else str(x)


def sweep_figures(spec, table, out: Path) -> list[Path]:
    """A heatmap per quantity of `table` over the `sweep.SweepSpec`'s first two axes, lines over one;
    written atomically."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    names = list(spec.axes)
    mapped = [(c, t) for c, t in MAPPED if "compare" in spec.stages or c in ("J", "feasible")]
    if "robustness" in spec.stages:
        mapped += [
            (f"survival_{m.split('-')[0]}", f"{m} survival (share of samples)") for m in spec.robustness["modes"]
        ]
    fig, axs = plt.subplots(1, len(mapped), figsize=(4.2 * len(mapped), 3.6), squeeze=False)
    for ax, (column, title) in zip(axs[0], mapped):
        values = table[column].astype(float)
        if len(names) >= 2 and spec.combine == "grid":
            a, b = names[0], names[1]
            xa, xb = spec.axis_values(a), spec.axis_values(b)
            grid = np.full((len(xb), len(xa)), np.nan)
            for (_, r), v in zip(table.iterrows(), values):
                grid[int(r[f"axis_{b}"]), int(r[f"axis_{a}"])] = v
            im = ax.imshow(grid, origin="lower", aspect="auto", cmap="viridis")
            ax.set_xticks(range(len(xa)), [_tick(x) for x in xa])
            ax.set_yticks(range(len(xb)), [_tick(x) for x in xb])
            ax.set_xlabel(f"{a}: {next(iter(spec.axes[a]))}")
            ax.set_ylabel(f"{b}: {next(iter(spec.axes[b]))}")
            fell = {(int(r[f"axis_{b}"]), int(r[f"axis_{a}"])) for _, r in table.iterrows() if r["fell"]}
            for (j, i), v in np.ndenumerate(grid):
                if not np.isnan(v):
                    text = f"{v:.3g}" + ("\nfell" if (j, i) in fell else "")
                    ax.text(i, j, text, ha="center", va="center", color="w", fontsize=8)
            fig.colorbar(im, ax=ax)
        else:
            a = names[0]
            xs = spec.axis_values(a)
            ax.plot(range(len(xs)), values, "o-")
            fell = table["fell"].to_numpy(bool)
            if fell.any():
                ax.plot(np.arange(len(xs))[fell], values[fell], "rx", ms=10, mew=2, label="a walk fell")
                ax.legend(fontsize=8)
            ax.set_xticks(range(len(xs)), [_tick(x) for x in xs])
            ax.set_xlabel(f"{a}: {next(iter(spec.axes[a]))}")
            ax.set_ylabel(title)
        if (column == "feasible" or column.startswith("survival")) and not (len(names) >= 2 and spec.combine == "grid"):
            ax.set_ylim(-0.1, 1.1)
        ax.set_title(title, fontsize=10)
    fig.suptitle(f"sweep {spec.path.stem}: {len(table)} points (blank: no step, or a failed point)")
    fig.tight_layout()
    path = out / "sweep.png"
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100)
    plt.close(fig)
    write_atomic(path, buf.getvalue())
    return [path]
