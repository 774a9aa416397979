"""The frontal springs of the 3D semi-active robot, on a grid: for each hip roll, ankle roll and hip
yaw stiffness, the rest angles that `design.frontal.springs.design_frontal_springs` gives them (the spring
carries the passive swing leg), the 3D evaluator's verdict on the gait, and a 10-step walk with the
passive leg's frontal motors off. Prints one row per point; the default config's point is marked.
The swing stays on its IK path (`passive_swing="kinematics"`): the relaxation that `frontal` runs
by default redesigns these springs, so a grid point would not keep its stiffness.

On the committed warm-start gait (no optimization), one process per core.
Usage: python benchmarks/frontal_springs.py [--hip-roll 0.2 0.5 1 2] [--ankle-roll 0.2 0.5]
       [--hip-yaw 0.5 2] [--steps 10] [--config configs/paper.yaml]
"""

import argparse
import concurrent.futures as cf
import functools
import itertools
import math
import multiprocessing
import os
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))


@functools.cache
def _base(config_path):
    import simulate

    from biped_drake.config import load_config

    config = load_config(config_path)
    return config, simulate.walking_gait(config)


def point(stiffness, *, steps, config_path):
    """(stiffness, designed rest angles deg, evaluator report, the walk's WalkMetrics and WalkRun, J)
    at one grid point (the walk's log and diagram stay in the worker)."""
    import dataclasses as dc

    from biped_drake.analysis.walk import run_walking
    from biped_drake.design.checks.evaluate_3d import evaluate_gait_3d
    from biped_drake.design.frontal.builder import SWAY_AMPLITUDE_M, build_gait_3d

    config, gait = _base(config_path)
    springs = dc.replace(gait.springs, stiffness=gait.springs.stiffness | stiffness)
    gait = dc.replace(gait, springs=springs)
    g3 = build_gait_3d(
        gait,
        config,
        amplitude_m=SWAY_AMPLITUDE_M,
        swing_powered=gait.passive_motors(0),
        passive_powered=(),
        passive_swing="kinematics",
    )
    report = evaluate_gait_3d(gait, g3, config, "semi-active")
    walk = run_walking(gait, config, mode="semi-active", dim="3d", steps=steps, gait3d=g3)
    rest = {k: math.degrees(g3.springs.rest_rad[k]) for k in stiffness}
    return stiffness, rest, report, walk.metrics, walk.run, g3.info["J"]["semi-active"]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--hip-roll", type=float, nargs="+", default=[0.2, 0.5, 1.0, 2.0], help="N*m/rad")
    parser.add_argument("--ankle-roll", type=float, nargs="+", default=[0.2, 0.5], help="N*m/rad")
    parser.add_argument("--hip-yaw", type=float, nargs="+", default=[0.5, 2.0], help="N*m/rad")
    parser.add_argument("--steps", type=int, default=10)
    parser.add_argument("--config", default=None)
    args = parser.parse_args()
    from biped_drake.config import load_config

    default = load_config(args.config).springs.stiffness_Nm_per_rad
    grid = [
        {"hip_roll": a, "ankle_roll": b, "hip_yaw": c}
        for a, b, c in itertools.product(args.hip_roll, args.ankle_roll, args.hip_yaw)
    ]
    job = functools.partial(point, steps=args.steps, config_path=args.config)
    workers = min(len(grid), os.cpu_count() or 1)
    print(
        "k hip roll/ankle roll/hip yaw (N*m/rad) | rest hip roll/ankle roll/hip yaw (deg) | J (N^2*m^2*s) | "
        "3D evaluator | passive torque (% of peak) | least CoP margin (mm) | walk"
    )
    with cf.ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn")) as pool:
        for stiffness, rest, r, m, run, J in pool.map(job, grid):
            mark = " (default)" if all(abs(getattr(default, k) - v) < 1e-12 for k, v in stiffness.items()) else ""
            walk = (
                f"fell in step {run.fall.step} ({run.fall.phase}: {run.fall.reason})"
                if run.fell
                else f"{run.steps_completed} steps, {100 * m.distance_m:.1f} cm, {m.electrical_energy_J:.2f} J, "
                f"heading {m.heading_change_deg:+.1f} deg, drift {100 * m.lateral_drift_m:+.1f} cm"
            )
            verdict = "passes" if r.feasible else f"fails {r.first_failing_check}"
            print(
                f"{stiffness['hip_roll']:.2f}/{stiffness['ankle_roll']:.2f}/{stiffness['hip_yaw']:.2f}{mark} | "
                f"{rest['hip_roll']:.1f}/{rest['ankle_roll']:.1f}/{rest['hip_yaw']:.1f} | {J:.3f} | {verdict} | "
                f"{100 * r.max_passive_torque_ratio:.2f} | {1e3 * r.min_cop_margin_m:.2f} | {walk}",
                flush=True,
            )


if __name__ == "__main__":
    main()
