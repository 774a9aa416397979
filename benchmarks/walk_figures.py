"""Every figure of a few walks, saved, or compared with a saved set: to check that a change to the
simulation diagram's systems changes no walk figure.

Walks of the committed warm-start gait (`benchmarks/simulate.py`'s `walking_gait`): --steps
sagittal and 3D semi-active steps, and four that fall (a hard push forward in SSP, a hard push
sideways in 3D, a fall height above the pelvis, a foot off the floor in double support for more
than 2 ms in 3D and 8 ms sagittal). Each walk's metrics (`Walk.to_json()`, without its
wall-clock figures) and every array of its WalkingLog are stored; --compare prints the largest
relative difference per walk, |a - b| / max(|a|, |b|, 1e-12) elementwise, and exits 1 above
--tolerance or when a string, a flag or an array's shape differs.
Usage: python benchmarks/walk_figures.py --save before.pkl | --compare before.pkl [--steps 10]
"""

import argparse
import dataclasses as dc
import pickle
import sys

import numpy as np

WALL_CLOCK = ("real_time_factor", "wall_time_s")


def walks(steps: int):
    """(name, options of run_walking, config overrides) of each walk."""
    from biped_drake.sim.push import Push

    return [
        ("sagittal", {"dim": "sagittal", "steps": steps}, None),
        ("3d", {"dim": "3d", "steps": steps}, None),
        ("sagittal pushed", {"dim": "sagittal", "steps": 4, "push": Push(2.0, step=1)}, None),
        ("3d pushed left", {"dim": "3d", "steps": 4, "push": Push(1.5, direction="left", step=1)}, None),
        ("sagittal too low", {"dim": "sagittal", "steps": 2}, {"fall_pelvis_height_m": 0.3}),
        ("3d foot lifts", {"dim": "3d", "steps": 3}, {"dsp_contact_loss_s": 0.002}),
        ("sagittal foot lifts 8 ms", {"dim": "sagittal", "steps": 3}, {"dsp_contact_loss_s": 0.008}),
    ]


def figures(steps: int) -> dict:
    from simulate import walking_gait

    from biped_drake.analysis.walk import run_walking
    from biped_drake.config import load_config
    from biped_drake.design.frontal.builder import walking_gait_3d

    config = load_config()
    gait = walking_gait(config)
    g3 = walking_gait_3d(gait, config)
    out = {}
    for name, options, overrides in walks(steps):
        cfg = config
        if overrides:
            cfg = dc.replace(config, simulation=dc.replace(config.simulation, **overrides))
        walk = run_walking(gait, cfg, mode="semi-active", gait3d=g3 if options["dim"] == "3d" else None, **options)
        log = walk.log
        arrays = {f.name: getattr(log, f.name) for f in dc.fields(log) if getattr(log, f.name) is not None}
        if log.drive is not None:
            arrays["drive"] = log.drive.data
        metrics = {k: v for k, v in walk.to_json().items() if k not in WALL_CLOCK}
        out[name] = {"metrics": metrics, "log": arrays}
        fall = walk.run.fall.to_json() if walk.run.fell else ""
        print(f"{name}: fell {walk.run.fell} {fall}, {walk.run.real_time_factor:.2f} x real time", flush=True)
    return out


def difference(a, b, path="") -> tuple[float, list]:
    """(largest relative difference over numbers, mismatches that are not numbers) of a and b."""
    if isinstance(a, dict) and isinstance(b, dict):
        worst, bad = 0.0, []
        if set(a) != set(b):
            bad.append(f"{path}: keys {sorted(set(a) ^ set(b))}")
        for key in set(a) & set(b):
            w, m = difference(a[key], b[key], f"{path}.{key}")
            worst, bad = max(worst, w), bad + m
        return worst, bad
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)) and len(a) == len(b):
        worst, bad = 0.0, []
        for i, (x, y) in enumerate(zip(a, b)):
            w, m = difference(x, y, f"{path}[{i}]")
            worst, bad = max(worst, w), bad + m
        return worst, bad
    if isinstance(a, (bool, str, type(None))) or isinstance(b, (bool, str, type(None))):
        return 0.0, ([] if a == b else [f"{path}: {a!r} != {b!r}"])
    try:
        x, y = np.asarray(a, float), np.asarray(b, float)
    except (TypeError, ValueError):
        return 0.0, ([] if a == b else [f"{path}: {a!r} != {b!r}"])
    if x.shape != y.shape:
        return 0.0, [f"{path}: shape {x.shape} != {y.shape}"]
    same = (x == y) | (np.isnan(x) & np.isnan(y))
    if np.any(np.isnan(x) != np.isnan(y)):
        return 0.0, [f"{path}: NaN in one only"]
    scale = np.maximum(np.maximum(np.abs(x), np.abs(y)), 1e-12)
    rel = np.where(same, 0.0, np.abs(x - y) / scale)
    return (float(np.max(rel)) if rel.size else 0.0), []


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    group = parser.add_mutually_exclusive_group(required=True)
    group.add_argument("--save", help="write the figures to this pickle")
    group.add_argument("--compare", help="compare the figures with this pickle")
    parser.add_argument("--steps", type=int, default=10)
    parser.add_argument("--tolerance", type=float, default=1e-9)
    args = parser.parse_args()
    now = figures(args.steps)
    if args.save:
        with open(args.save, "wb") as f:
            pickle.dump(now, f)
        return
    with open(args.compare, "rb") as f:
        before = pickle.load(f)
    failed = False
    for name in before:
        worst, bad = difference(before[name], now.get(name, {}), name)
        failed |= bool(bad) or worst > args.tolerance
        print(f"{name}: largest relative difference {worst:.3g}" + "".join(f"\n  {b}" for b in bad))
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
