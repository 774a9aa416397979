"""Nominal endurance: the demo's step (the committed warm start) walked --steps steps (default 100)
in the sagittal plane and in 3D, semi-active and powered; prints each walk's steps completed, the
fall if any, distance, lateral drift and heading change (3D), and its real-time factor.

  python benchmarks/nominal.py [--steps 100] [--dim sagittal|3d] [--config controller.yaml] [--log-period 0.005]
  (both dims by default; --config: another config, e.g. configs/controllers/paper_pd_feedforward.yaml)
"""

import argparse

from simulate import walking_gait

from biped_drake.analysis.walk import run_walking
from biped_drake.choices import DIMS, MODES
from biped_drake.config import load_config
from biped_drake.design.frontal.builder import walking_gait_3d


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=100)
    parser.add_argument("--dim", choices=DIMS, default=None, help="one dimension only (default both)")
    parser.add_argument("--config", default=None, help="YAML config (default: configs/paper.yaml)")
    parser.add_argument(
        "--log-period", type=float, default=0.02, help="s between logged samples (compare's is 0.005; default 0.02)"
    )
    args = parser.parse_args()
    config = load_config(args.config)
    gait = walking_gait(config)
    dims = (args.dim,) if args.dim else DIMS
    gait3d = walking_gait_3d(gait, config) if "3d" in dims else None
    for dim in dims:
        for mode in MODES:
            walk = run_walking(
                gait,
                config,
                mode=mode,
                dim=dim,
                steps=args.steps,
                gait3d=gait3d if dim == "3d" else None,
                log_period_s=args.log_period,
            )
            m, run = walk.metrics, walk.run
            line = (
                f"{dim:<8} {mode:<11} {run.steps_completed:>3}/{args.steps} steps, "
                f"{100 * m.distance_m:.1f} cm, {100 * m.speed_m_s:.2f} cm/s, {m.electrical_energy_J:.2f} J, "
                f"C_et {m.C_et:.2f}, ZMP margin {1e3 * m.min_zmp_margin_m:.2f} mm, "
                f"RTF {run.real_time_factor:.2f}"
            )
            if dim == "3d":
                line += f", drift {100 * m.lateral_drift_m:.1f} cm, heading {m.heading_change_deg:+.1f} deg"
            if run.fell:
                f = run.fall
                line += f"; FELL in step {f.step} ({f.phase}): {f.reason}"
            print(line, flush=True)


if __name__ == "__main__":
    main()
