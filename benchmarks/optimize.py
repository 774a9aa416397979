"""Optimizer wall time and J on the default config: simultaneous (median of runs) beside the paper method.

Runs `simultaneous` --repeats times from the default initial guess (the whole lengthening
schedule, same seed each time) and prints each wall time, J and evaluation count, the median
wall time and the spread of J (same seed -> same J). The setting is the config's or
--gradients / --row-screening / --variable-scaling; --against G,S,V runs a second setting
interleaved with it (one run of each in turn) and prints the ratio of their medians.
--perturbed N: N more runs of each setting from the default guess plus noise of 1e-7 (seeds 1..N):
SNOPT's path, and so the evaluations and J, move with rounding-level changes; these show by how much.
With --warm-start also one run from the committed warm start; with --paper the paper's method
once (its K grid from the config, or --paper-grid points per joint) and the ratios paper /
simultaneous of wall time and J.
Every result is checked by the independent evaluator. Measured in one process, one after another.
Each run's wall time is split into the model's value-and-gradient calls and the rest (the solver,
with Drake's C++ around it). Exact gradients: a process's first run includes tracing the
programs (about 20 s) or loading them from the store (about 3 s), and compiling (about a
minute) or loading XLA's code from JAX's cache.
Usage: python benchmarks/optimize.py [--repeats 3] [--gradients forward_difference|exact] [--row-screening none|slack]
       [--variable-scaling none|cost_curvature] [--against forward_difference,none,none] [--perturbed 5]
       [--warm-start] [--paper [--paper-grid 2]] [--solver snopt|ipopt]
"""

import argparse
import dataclasses as dc
import statistics
import time
from pathlib import Path

import numpy as np

from biped_drake.choices import GRADIENTS, ROW_SCREENINGS, SOLVERS, VARIABLE_SCALINGS
from biped_drake.config import ConfigError, load_config, validate_config
from biped_drake.design.optimizer import nlp
from biped_drake.design.optimizer.paper_procedure import optimize_paper
from biped_drake.design.optimizer.shooting import StepShooting
from biped_drake.design.optimizer.simultaneous import optimize_simultaneous
from biped_drake.design.optimizer.solution import solution_gait
from biped_drake.design.optimizer.step_models import StepModels, StepOptimizationError
from biped_drake.design.optimizer.warm_start import load_warm_start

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

START_NOISE = [0, 1e-7]  # seed (0: none), size: --perturbed's noise on the default guess
_initial = StepShooting.initial_parameters


def _perturbed_initial(self):
    x = _initial(self)
    seed, size = START_NOISE
    return x + size * np.random.default_rng(seed).standard_normal(x.size) if seed else x


StepShooting.initial_parameters = _perturbed_initial


def run(optimize, models, **kw):
    start = time.perf_counter()
    model_before = MODEL_TIME[0]
    try:
        sol = optimize(models.config, models=models, log=lambda m: None, **kw)
    except StepOptimizationError as e:
        return {"wall": time.perf_counter() - start, "J": None, "message": str(e)}
    wall = time.perf_counter() - start
    model = MODEL_TIME[0] - model_before
    ev = solution_gait(sol, models).info["evaluation"]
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


SETTING_FIELDS = ("gradients", "row_screening", "variable_scaling")


def with_setting(config, setting):
    return dc.replace(config, optimization=dc.replace(config.optimization, **dict(zip(SETTING_FIELDS, setting))))


def label(setting):
    g, s, v = setting
    return f"{g} gradients, row screening {s}, variable scaling {v}"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--warm-start", action="store_true")
    parser.add_argument("--paper", action="store_true")
    parser.add_argument("--paper-grid", type=int, default=None, help="K grid points per joint (default: config)")
    parser.add_argument("--solver", default="snopt", choices=SOLVERS)
    parser.add_argument("--gradients", default=None, choices=GRADIENTS, help="default: config")
    parser.add_argument("--row-screening", default=None, choices=ROW_SCREENINGS, help="default: config")
    parser.add_argument("--variable-scaling", default=None, choices=VARIABLE_SCALINGS, help="default: config")
    parser.add_argument("--against", default=None, help="a second setting GRADIENTS,SCREENING,SCALING, interleaved")
    parser.add_argument("--perturbed", type=int, default=0, help="runs from the default guess plus 1e-7 noise")
    args = parser.parse_args()
    config = load_config()
    o = config.optimization
    settings = [
        (
            args.gradients or o.gradients,
            args.row_screening or o.row_screening,
            args.variable_scaling or o.variable_scaling,
        )
    ]
    if args.against:
        against = tuple(args.against.split(","))
        if len(against) != 3:
            raise SystemExit(f"error: --against {args.against}: give GRADIENTS,SCREENING,SCALING")
        try:
            validate_config(with_setting(config, against), source="--against")
        except ConfigError as e:
            raise SystemExit(f"error: {e}") from None
        settings.append(against)
    config = with_setting(config, settings[0])
    engines = {s: StepModels(with_setting(config, s)) for s in settings}
    runs = {s: [] for s in settings}
    print(f"simultaneous ({args.solver}) from the default initial guess, {args.repeats} runs each, same seed:")
    for i in range(args.repeats):
        for s in settings:
            r = run(optimize_simultaneous, engines[s], solver=args.solver)
            runs[s].append(r)
            print(f"  {label(s)}, run {i}: {describe(r)}")
    medians = {}
    for s in settings:
        Js = [r["J"] for r in runs[s] if r["J"] is not None]
        medians[s] = statistics.median(r["wall"] for r in runs[s])
        warm = runs[s][1:]
        print(
            f"  {label(s)}: median wall time {medians[s]:.1f} s (first run {runs[s][0]['wall']:.1f} s"
            + (f", later runs' median {statistics.median(r['wall'] for r in warm):.1f} s" if warm else "")
            + f"); J spread over runs {(max(Js) - min(Js)) if Js else float('nan'):.3g}"
        )
    if len(settings) == 2:
        a, b = settings
        print(f"  ratio of medians, {label(a)} / {label(b)}: {medians[a] / medians[b]:.2f}")
    if args.perturbed:
        print(f"from the default guess plus noise of {START_NOISE[1]:g}, seeds 1..{args.perturbed}:")
        perturbed = {s: [] for s in settings}
        for seed in range(1, args.perturbed + 1):
            START_NOISE[0] = seed
            for s in settings:
                r = run(optimize_simultaneous, engines[s], solver=args.solver)
                perturbed[s].append(r)
                print(f"  {label(s)}, seed {seed}: {describe(r)}")
        START_NOISE[0] = 0
        for s in settings:
            ok = [r for r in perturbed[s] if r["J"] is not None]
            if not ok:
                print(f"  {label(s)}: no step from any perturbed start")
                continue
            Js, evals = [r["J"] for r in ok], [r["evaluations"] for r in ok]
            print(
                f"  {label(s)}: {len(ok)}/{len(perturbed[s])} found a step; median wall "
                f"{statistics.median(r['wall'] for r in ok):.1f} s, evaluations median {statistics.median(evals):.0f} "
                f"({min(evals)}-{max(evals)}), J median {statistics.median(Js):.4f} ({min(Js):.4f}-{max(Js):.4f}), "
                f"evaluator feasible {sum(r['feasible'] for r in ok)}/{len(ok)}"
            )
    models = engines[settings[0]]
    median = medians[settings[0]]
    Js = [r["J"] for r in runs[settings[0]] if r["J"] is not None]
    if args.warm_start:
        r = run(optimize_simultaneous, models, solver=args.solver, warm_start=load_warm_start(WARM))
        print(f"simultaneous from {WARM.name}: {describe(r)}")
    if args.paper:
        paper_config = config
        if args.paper_grid:
            paper_config = dc.replace(config, springs=dc.replace(config.springs, stiffness_grid_points=args.paper_grid))
        paper_engine = StepModels(paper_config)
        points = paper_config.springs.stiffness_grid_points
        r = run(optimize_paper, paper_engine, solver=args.solver, progress=False)
        print(f"paper method ({points}^3 K grid): {describe(r)}")
        print(
            f"  ratio paper / simultaneous: wall {r['wall'] / median:.2f}"
            + (f", J {r['J'] / min(Js):.3f}" if r["J"] is not None and Js else ", J: the paper method found no step")
        )


if __name__ == "__main__":
    main()
