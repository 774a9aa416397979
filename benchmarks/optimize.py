"""Collocation on the default config: wall time, J, and the independent evaluator's verdict.

Work in progress (see README, "Gait optimization: status"): prints, in one run, the SSP
durations tried, whether SNOPT succeeded, J by the optimizer, and the evaluator at the
collocation points (oversample 2) and at 10x resampling. The `paper` method is not built yet.
Usage: python benchmarks/optimize.py [--solver snopt|ipopt]
"""

import argparse
import time

from biped_drake.config import load_config
from biped_drake.evaluate import evaluate_gait, public
from biped_drake.optimize import optimize_collocation

KEYS = ("feasible", "failing_checks", "J", "max_passive_torque_ratio", "min_clearance_m", "max_friction_ratio",
        "min_normal_force_N", "min_zmp_margin_m", "periodicity_error")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--solver", choices=("snopt", "ipopt"), default="snopt")
    args = parser.parse_args()
    config = load_config()
    start = time.perf_counter()
    gait = optimize_collocation(config, solver=args.solver)
    wall = time.perf_counter() - start
    print(f"collocation ({args.solver}): wall {wall:.1f} s, success {gait.info['solver_success']}, "
          f"J_optimizer {gait.info['J_optimizer']:.4f}, durations {gait.info['durations_s']} s")
    for tried in gait.info["durations_tried"]:
        print(f"  SSP {tried['ssp_s']:.2f} s: success {tried['success']}, J {tried['J']:.4f}")
    print("  springs:", {j: round(k, 4) for j, k in gait.springs.stiffness.items()}, "N*m/rad")
    for oversample in (2, 10):
        report = public(evaluate_gait(gait, config, oversample=oversample))
        print(f"  evaluator x{oversample}: " + ", ".join(f"{k}={report[k]}" for k in KEYS))


if __name__ == "__main__":
    main()
