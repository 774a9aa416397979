"""Optimizer wall time and J on the default config, and same-seed reproducibility.

Runs `simultaneous` --repeats times from the committed warm start (same seed each time) and
prints each wall time and J, the median wall time and the spread of J (same seed -> same J);
with --from-scratch also one run from the default initial guess (the lengthening search).
Every result is checked by the independent evaluator. Measured in one process, one after another.
Usage: python benchmarks/optimize.py [--repeats 3] [--from-scratch] [--solver snopt|ipopt]
"""

import argparse
import statistics
import time
from pathlib import Path

from biped_drake.config import load_config
from biped_drake.gaitopt import Engine, StepOptimizationError, load_warm_start, optimize_simultaneous, solution_gait

WARM = Path(__file__).resolve().parent.parent / "configs" / "warm_starts" / "paper_linear.yaml"


def run(config, engine, solver, warm):
    start = time.perf_counter()
    try:
        sol = optimize_simultaneous(config, solver=solver, warm_start=warm, engine=engine, log=lambda m: None)
    except StepOptimizationError as e:
        return time.perf_counter() - start, None, str(e), None
    wall = time.perf_counter() - start
    gait = solution_gait(sol, engine)
    return wall, sol.J, gait.info["evaluation"]["feasible"], sol.shooting.durations


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--from-scratch", action="store_true")
    parser.add_argument("--solver", default="snopt", choices=("snopt", "ipopt"))
    args = parser.parse_args()
    config = load_config()
    engine = Engine(config)
    warm = load_warm_start(WARM)
    print(f"simultaneous ({args.solver}) from {WARM.name}, {args.repeats} runs, same seed:")
    walls, Js = [], []
    for i in range(args.repeats):
        wall, J, feasible, durations = run(config, engine, args.solver, warm)
        walls.append(wall)
        if J is not None:
            Js.append(J)
        print(f"  run {i}: wall {wall:.1f} s, J = {J}, evaluator feasible: {feasible}, durations {durations}")
    print(f"  median wall time {statistics.median(walls):.1f} s; J spread over runs "
          f"{(max(Js) - min(Js)) if Js else float('nan'):.3g}")
    if args.from_scratch:
        wall, J, feasible, durations = run(config, engine, args.solver, None)
        print(f"simultaneous from the default initial guess: wall {wall:.1f} s, J = {J}, "
              f"evaluator feasible: {feasible}, durations {durations}")


if __name__ == "__main__":
    main()
