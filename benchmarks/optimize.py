"""Optimizer wall time and J on the default config: simultaneous (median of runs) beside the paper method.

Runs `simultaneous` --repeats times from the default initial guess (the whole lengthening
schedule, same seed each time) and prints each wall time, J and evaluation count, the median
wall time and the spread of J (same seed -> same J); with --warm-start also one run from the
committed warm start; with --paper the paper's method once (its K grid from the config, or
--paper-grid points per joint) and the ratios paper / simultaneous of wall time and J.
Every result is checked by the independent evaluator. Measured in one process, one after another.
Each run's wall time is split into the model's value-and-gradient calls and the rest (the solver,
with Drake's C++ around it). --gradients exact: forward-mode AD (design.exact); its first run
includes tracing and compiling the program, or loading it from JAX's persistent cache.
Usage: python benchmarks/optimize.py [--repeats 3] [--gradients forward_difference|exact] [--row-screening none|slack]
       [--warm-start]
       [--paper [--paper-grid 2]] [--solver snopt|ipopt]
"""

import argparse
import dataclasses as dc
import statistics
import time
from pathlib import Path

from biped_drake.config import load_config
from biped_drake.design import nlp
from biped_drake.design.engine import Engine, StepOptimizationError, load_warm_start, solution_gait
from biped_drake.design.paper_procedure import optimize_paper
from biped_drake.design.simultaneous import optimize_simultaneous

WARM = Path(__file__).resolve().parent.parent / "configs" / "warm_starts" / "paper_linear.yaml"


MODEL_TIME = [0.0]  # s inside BatchedProblem's value-and-gradient calls, this process
_eval = nlp.BatchedProblem._eval


def _timed_eval(self, x):
    start = time.perf_counter()
    try:
        return _eval(self, x)
    finally:
        MODEL_TIME[0] += time.perf_counter() - start


nlp.BatchedProblem._eval = _timed_eval


def run(optimize, engine, **kw):
    start = time.perf_counter()
    model_before = MODEL_TIME[0]
    try:
        sol = optimize(engine.config, engine=engine, log=lambda m: None, **kw)
    except StepOptimizationError as e:
        return {"wall": time.perf_counter() - start, "J": None, "message": str(e)}
    wall = time.perf_counter() - start
    model = MODEL_TIME[0] - model_before
    ev = solution_gait(sol, engine).info["evaluation"]
    return {
        "wall": wall,
        "model": model,
        "J": sol.J,
        "feasible": ev["feasible"],
        "durations": sol.shooting.durations,
        "evaluations": sol.info.get("evaluations"),
    }


def describe(r):
    if r["J"] is None:
        return f"wall {r['wall']:.1f} s, no step: {r['message']}"
    return (
        f"wall {r['wall']:.1f} s (model {r['model']:.1f} s, solver and the rest {r['wall'] - r['model']:.1f} s), "
        f"J = {r['J']:.10g}, evaluator feasible: {r['feasible']}, durations "
        f"{tuple(round(d, 3) for d in r['durations'])} s, evaluations {r['evaluations']}"
    )


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--warm-start", action="store_true")
    parser.add_argument("--paper", action="store_true")
    parser.add_argument("--paper-grid", type=int, default=None, help="K grid points per joint (default: config)")
    parser.add_argument("--solver", default="snopt", choices=("snopt", "ipopt"))
    parser.add_argument("--gradients", default=None, choices=("forward_difference", "exact"), help="default: config")
    parser.add_argument("--row-screening", default=None, choices=("none", "slack"), help="default: config")
    args = parser.parse_args()
    config = load_config()
    o = config.optimization
    config = dc.replace(
        config,
        optimization=dc.replace(
            o, gradients=args.gradients or o.gradients, row_screening=args.row_screening or o.row_screening
        ),
    )
    engine = Engine(config)
    print(
        f"simultaneous ({args.solver}, {config.optimization.gradients} gradients, row screening "
        f"{config.optimization.row_screening}) from the default initial guess, "
        f"{args.repeats} runs, same seed:"
    )
    runs = []
    for i in range(args.repeats):
        r = run(optimize_simultaneous, engine, solver=args.solver)
        runs.append(r)
        print(f"  run {i}: {describe(r)}")
    Js = [r["J"] for r in runs if r["J"] is not None]
    median = statistics.median(r["wall"] for r in runs)
    print(f"  median wall time {median:.1f} s; J spread over runs {(max(Js) - min(Js)) if Js else float('nan'):.3g}")
    if args.warm_start:
        r = run(optimize_simultaneous, engine, solver=args.solver, warm_start=load_warm_start(WARM))
        print(f"simultaneous from {WARM.name}: {describe(r)}")
    if args.paper:
        paper_config = config
        if args.paper_grid:
            paper_config = dc.replace(config, springs=dc.replace(config.springs, stiffness_grid_points=args.paper_grid))
        paper_engine = Engine(paper_config)
        points = paper_config.springs.stiffness_grid_points
        r = run(optimize_paper, paper_engine, solver=args.solver, progress=False)
        print(f"paper method ({points}^3 K grid): {describe(r)}")
        print(
            f"  ratio paper / simultaneous: wall {r['wall'] / median:.2f}"
            + (f", J {r['J'] / min(Js):.3f}" if r["J"] is not None and Js else ", J: the paper method found no step")
        )


if __name__ == "__main__":
    main()
