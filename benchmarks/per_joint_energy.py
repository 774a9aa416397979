"""Energy per joint: the demo's step (the committed warm start) walked --steps steps (default 10) in
3D and in the sagittal plane, semi-active and powered, as `compare` walks it; prints, per dim, a
Markdown table of each joint's supply energy, copper loss and positive mechanical work in both
modes (J, over the walk and its rest, as the walk's totals), the totals, and in 3D the roll joints'
share; then the designed 3D step's own figures per joint (J per step, `gait3d_step_energy`). The
3D gait as the config's `frontal.design` makes it, or --design's: `optimized` (footnote 1) or
`sway` (the earlier builder, the figures before the frontal design).

  python benchmarks/per_joint_energy.py [--steps 10] [--dim sagittal|3d] [--config controller.yaml]
      [--design optimized|sway]
"""

import argparse

from simulate import walking_gait

from biped_drake.analysis.report import PER_JOINT_COLUMNS, per_joint_lines
from biped_drake.analysis.walk import run_walking
from biped_drake.choices import DIMS, FRONTAL_DESIGNS, MODES, joint_kind
from biped_drake.config import load_config
from biped_drake.design.checks.energy import gait3d_step_energy
from biped_drake.design.frontal.builder import walking_gait_3d

ROLLS = ("hip_roll", "ankle_roll")
SHARE = "roll joints' share (hip and ankle roll)"


def roll_share_line(metrics: dict) -> str:
    """The table's row of the roll joints' (both legs' hip and ankle roll) share of each total."""
    cells = []
    for mode, m in metrics.items():
        for field, total, _ in PER_JOINT_COLUMNS:
            part = sum(getattr(e, field) for name, e in m.per_joint.items() if joint_kind(name) in ROLLS)
            whole = getattr(m, total)
            cells.append(f"{100 * part / whole:.1f} %" if whole else "-")
    return f"| {SHARE} | " + " | ".join(cells) + " |"


def designed_lines(gait, g3, config) -> list[str]:
    """A Markdown table of the designed 3D step per joint (J per step), both modes, and its totals."""
    steps = {mode: gait3d_step_energy(gait, g3, config, mode) for mode in MODES}
    fields = ("supply_J", "copper_loss_J", "positive_work_J")
    head = [f"{mode} {header}" for mode in MODES for _, _, header in PER_JOINT_COLUMNS]
    rows = ["| joint | " + " | ".join(head) + " |", "|---" * (1 + len(head)) + "|"]
    for name in g3.joint_names:
        rows.append(
            f"| {name} | " + " | ".join(f"{steps[m].per_joint[name][f]:.3f}" for m in MODES for f in fields) + " |"
        )
    rows.append(
        "| **all joints** | " + " | ".join(f"**{getattr(steps[m], f):.3f}**" for m in MODES for f in fields) + " |"
    )
    shares = [f"{100 * steps[m].share(ROLLS, f):.1f} %" for m in MODES for f in fields]
    rows.append(f"| {SHARE} | " + " | ".join(shares) + " |")
    return rows


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=10)
    parser.add_argument("--dim", choices=DIMS, default=None, help="one dimension only (default both, 3D first)")
    parser.add_argument("--config", default=None, help="YAML config (default: configs/paper.yaml)")
    parser.add_argument("--design", choices=FRONTAL_DESIGNS, default=None, help="the 3D gait (default the config's)")
    args = parser.parse_args()
    config = load_config(args.config)
    gait = walking_gait(config)
    dims = (args.dim,) if args.dim else tuple(reversed(DIMS))
    gait3d = None
    if "3d" in dims:
        if (args.design or config.frontal.design) == "optimized":
            from biped_drake.design.frontal.optimize3d import design_frontal, frontal_gait_3d

            gait3d = frontal_gait_3d(*design_frontal(gait, config))
        else:
            gait3d = walking_gait_3d(gait, config)
    for dim in dims:
        walks = {
            mode: run_walking(
                gait, config, mode=mode, dim=dim, steps=args.steps, gait3d=gait3d if dim == "3d" else None
            )
            for mode in MODES
        }
        facts = "; ".join(
            f"{mode}: {w.run.steps_completed}/{args.steps} steps"
            + (f", FELL in step {w.run.fall.step} ({w.run.fall.phase})" if w.run.fell else "")
            + f", {100 * w.metrics.distance_m:.1f} cm"
            for mode, w in walks.items()
        )
        print(f"\n{dim}, {args.steps} steps ({facts}); J over the walk and its rest\n")
        metrics = {mode: w.metrics for mode, w in walks.items()}
        lines = per_joint_lines(metrics)
        if dim == "3d":
            lines.append(roll_share_line(metrics))
        print("\n".join(lines), flush=True)
        if dim == "3d":
            print("\nthe designed 3D step (gait3d_step_energy), J per step\n")
            print("\n".join(designed_lines(gait, gait3d, config)), flush=True)


if __name__ == "__main__":
    main()
