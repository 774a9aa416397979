"""Walking under model error (`biped-drake robustness`): a Monte Carlo over the robot the gait was
not designed on. Each sample draws every model quantity within +-FRACTION of its design value
(`sim.deviation.sample_deviation`: masses, COMs, springs, damping, gear friction, the foot's
friction, the floor's stiffness, the joints' start; encoder noise), walks it in each mode, with a
push if one is given (`sim.push.Push`), and records how many steps it made and why it fell.
Samples run in parallel in a process pool; sample i of seed s draws from numpy's generator seeded
[s, i], so a sample is the same in any run and on any worker."""

from __future__ import annotations

import concurrent.futures as cf
import dataclasses as dc
import io
import math
import multiprocessing
import os
from pathlib import Path

import numpy as np

from biped_drake.choices import MODES
from biped_drake.io import write_atomic, write_json


def run_sample(
    gait,
    config,
    *,
    index: int,
    seed: int,
    fraction: float,
    dim: str,
    modes,
    steps: int,
    gait3d=None,
    push=None,
    sensor_noise: bool = True,
):
    """One sample: its deviation, then a walk per mode (with `push`, a `sim.push.Push`). Returns a
    row per mode."""
    from biped_drake.analysis.walk import run_walking
    from biped_drake.model.plant import make_biped_plant
    from biped_drake.sim.deviation import sample_deviation

    n = len(make_biped_plant(config, dim=dim, springs="none").joint_names)
    deviation = sample_deviation(
        config, fraction, np.random.default_rng([seed, index]), num_joints=n, sensor_noise=sensor_noise
    )
    rows = []
    for mode in modes:
        walk = run_walking(
            gait,
            config,
            mode=mode,
            dim=dim,
            steps=steps,
            gait3d=gait3d,
            deviation=deviation,
            push=push,
            log_period_s=0.02,
        )
        fall = walk.run.fall
        rows.append(
            {
                "sample": index,
                "mode": mode,
                "dim": dim,
                "survived": not walk.run.fell,
                "steps_completed": int(walk.run.steps_completed),
                "fall_phase": fall.phase if fall is not None else "",
                "fall_reason": fall.reason if fall is not None else "",
                "distance_m": float(walk.metrics.distance_m),
            }
        )
    return rows


def run_robustness(
    gait,
    config,
    *,
    samples: int,
    fraction: float,
    seed: int = 0,
    dim: str = "sagittal",
    modes=MODES,
    steps: int = 20,
    gait3d=None,
    workers: int | None = None,
    progress: bool = True,
    push=None,
    sensor_noise: bool = True,
) -> dict:
    """Every sample in a process pool (one process per core by default); returns {"rows": [...],
    "survival": {mode: fraction}, ...}."""
    from tqdm import tqdm

    workers = workers or os.cpu_count() or 1
    kw = dict(
        seed=seed,
        fraction=fraction,
        dim=dim,
        modes=tuple(modes),
        steps=steps,
        gait3d=gait3d,
        push=push,
        sensor_noise=sensor_noise,
    )
    rows = []
    ctx = multiprocessing.get_context("spawn")
    # a fresh process per sample: pydrake does not free a Python-built diagram (its plant, scene
    # graph and trajectories), so a long-lived worker grows
    with cf.ProcessPoolExecutor(max_workers=workers, mp_context=ctx, max_tasks_per_child=1) as pool:
        futures = [pool.submit(run_sample, gait, config, index=i, **kw) for i in range(samples)]
        for future in tqdm(
            cf.as_completed(futures), total=samples, desc="samples", unit="sample", disable=not progress
        ):
            rows.extend(future.result())
    rows.sort(key=lambda r: (r["sample"], r["mode"]))
    survival = {mode: float(np.mean([r["survived"] for r in rows if r["mode"] == mode])) for mode in modes}
    return {
        "dim": dim,
        "samples": samples,
        "fraction": fraction,
        "seed": seed,
        "steps": steps,
        "sensor_noise": sensor_noise,
        "push": None if push is None else dc.asdict(push),
        "survival": survival,
        "rows": rows,
    }


def write_robustness(result: dict, out: Path) -> list[Path]:
    """robustness.json, robustness.csv and robustness.png (steps before a fall, per sample and mode)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out)
    paths = [write_json(out / "robustness.json", result)]
    keys = list(result["rows"][0])
    csv = (
        ",".join(keys)
        + "\n"
        + "".join(",".join(str(r[k]).replace(",", ";") for k in keys) + "\n" for r in result["rows"])
    )
    paths.append(write_atomic(out / "robustness.csv", csv))
    fig, ax = plt.subplots(figsize=(7, 3.5))
    modes = list(result["survival"])
    width = 0.8 / len(modes)
    for k, mode in enumerate(modes):
        rows = [r for r in result["rows"] if r["mode"] == mode]
        ax.bar(
            np.array([r["sample"] for r in rows]) + (k - (len(modes) - 1) / 2) * width,
            [r["steps_completed"] for r in rows],
            width,
            label=f"{mode}: {100 * result['survival'][mode]:.0f} % survive",
        )
    ax.axhline(result["steps"], color="k", lw=0.8, ls="--")
    ax.set_xlabel("sample")
    ax.set_ylabel("steps walked before a fall")
    ax.set_title(
        f"{result['dim']}, model error within ±{100 * result['fraction']:g} %, "
        f"{result['samples']} samples, seed {result['seed']}"
        + (", encoder noise" if result.get("sensor_noise") else "")
        + (
            f", push {result['push']['impulse_Ns']:g} N·s {result['push']['direction']} "
            f"at step {result['push']['step']} {result['push']['phase'].upper()}"
            if result.get("push")
            else ""
        ),
        fontsize=9,
    )
    ax.legend(fontsize=8)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100)
    plt.close(fig)
    paths.append(write_atomic(out / "robustness.png", buf.getvalue()))
    return paths


def summary_lines(result: dict) -> list[str]:
    lines = []
    for mode, share in result["survival"].items():
        rows = [r for r in result["rows"] if r["mode"] == mode]
        falls = [r for r in rows if not r["survived"]]
        lines.append(
            f"{result['dim']} {mode}: {sum(r['survived'] for r in rows)}/{len(rows)} survive "
            f"{result['steps']} steps ({100 * share:.0f} %)"
            + (f"; falls after {sorted(r['steps_completed'] for r in falls)} steps" if falls else "")
        )
        for r in falls[:3]:
            lines.append(f"  sample {r['sample']}: step {r['steps_completed']} {r['fall_phase']}: {r['fall_reason']}")
    return lines if lines else [f"no samples ({math.nan})"]
