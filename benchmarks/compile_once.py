"""Model points and timings, one compile: the exact-gradient programs take the model's numbers and the
step's durations as inputs.

Two sweeps in one process, with an empty program store (a fresh BIPED_DRAKE_JAX_CACHE in a
temporary folder unless --cache is given):
- `model`: the default step optimized from the committed warm start at 8 points of a grid over
  model numbers (the joint's mechanical damping x the pitch springs held at multiples of the
  default optimum's K, `springs.fixed_stiffness`);
- `timing`: the default step optimized from the same warm start at 6 timings (t3, t4, t5: SSPs
  from 0.4 to 0.5 s, one SSP bucket of `design.optimizer.steplayout.ssp_fractions`, DSPs from
  0.4 to 0.6 s), each at its own timing only (no lengthening: a map's point is its timing).
Prints, per point, J, the evaluator's verdict, the wall time and how many step setups this process
has traced and compiled so far (`design.batched.exact.traces`): one for both sweeps, since both
share the default step's structure. Also the seconds XLA spent compiling (JAX's
backend-compile events), which would show a program compiled again without a trace. Link
masses and lengths are numbers of the programs too (tests/test_exact_gradients.py varies them).
--json: the tables on stderr and one JSON line on stdout: `compiles` (the traces over the run), and
per sweep its points, `compiles` and wall time.

  python benchmarks/compile_once.py [--cache DIR] [--sweep model|timing|both] [--json]
"""

import argparse
import json
import os
import sys
import tempfile
import time

# t3 - t1, t4 - t3, t5 - t4 (s): SSPs of one bucket, (0.25, 0.5] s, and DSPs from 0.4 to 0.6 s
TIMINGS = [(0.5, 0.5, 0.5), (0.45, 0.5, 0.5), (0.5, 0.4, 0.6), (0.4, 0.5, 0.5), (0.5, 0.6, 0.4), (0.45, 0.45, 0.55)]
XLA_COMPILE_S = [0.0]  # s, JAX's backend-compile events in this process


def model_points(config, k_star):
    import dataclasses as dc

    for damping in (config.robot.joint_damping_Nms_per_rad, 0.05):
        for scale in (0.5, 1.0, 1.5, 2.0):
            stiffness = dc.replace(config.springs.stiffness_Nm_per_rad, **{j: scale * k for j, k in k_star.items()})
            c = dc.replace(
                config,
                robot=dc.replace(config.robot, joint_damping_Nms_per_rad=damping),
                springs=dc.replace(config.springs, stiffness_Nm_per_rad=stiffness, fixed_stiffness=True),
            )
            yield {"damping_Nms_per_rad": damping, "K_over_K_star": scale}, c


def timing_points(config):
    import dataclasses as dc

    o = config.optimization
    for d in TIMINGS:
        t = dc.replace(config.timing, t3_s=config.timing.t1_s + d[0], t4_s=config.timing.t1_s + d[0] + d[1])
        t = dc.replace(t, t5_s=t.t4_s + d[2])
        c = dc.replace(
            config, timing=t, optimization=dc.replace(o, ssp_lengthen_factors=[1.0], dsp_lengthen_factors=[1.0])
        )
        yield {"durations_s": list(d)}, c


def sweep(name, points, warm, out):
    """Each point optimized from `warm`; its row printed to `out`; the sweep's record."""
    from biped_drake.design.batched import exact
    from biped_drake.design.optimizer.simultaneous import optimize_simultaneous
    from biped_drake.design.optimizer.solution import solution_gait
    from biped_drake.design.optimizer.step_models import StepModels, StepOptimizationError

    print(f"{name} sweep:", file=out)
    print(f"{'point':>28} {'J':>8} {'feasible':>9} {'wall (s)':>9} {'traces':>7} {'XLA (s)':>8}", file=out)
    traces, start, rows = exact.traces, time.perf_counter(), []
    for point, c in points:
        t = time.perf_counter()
        models = StepModels(c)
        try:
            sol = optimize_simultaneous(c, models=models, warm_start=warm, log=lambda m: None)
            J, ok = sol.J, bool(solution_gait(sol, models).info["evaluation"]["feasible"])
        except StepOptimizationError as e:
            J, ok = None, str(e).split(":")[0]
        row = point | {"J": J, "feasible": ok, "wall_s": time.perf_counter() - t, "traces": exact.traces}
        rows.append(row)
        label = ", ".join(f"{v}" for v in point.values())
        print(
            f"{label:>28} {'no step' if J is None else f'{J:.4f}':>8} {str(ok):>9} {row['wall_s']:>9.1f} "
            f"{exact.traces:>7} {XLA_COMPILE_S[0]:>8.1f}",
            file=out,
            flush=True,
        )
    wall = time.perf_counter() - start
    print(f"{len(rows)} points in {wall:.0f} s, {exact.traces - traces} step setup(s) traced", file=out)
    return {"points": rows, "compiles": exact.traces - traces, "wall_s": wall}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cache", default=None, help="program store (default: a fresh temporary folder)")
    parser.add_argument("--sweep", default="both", choices=("model", "timing", "both"))
    parser.add_argument("--json", action="store_true", help="the tables on stderr, one JSON line on stdout")
    args = parser.parse_args()
    os.environ["BIPED_DRAKE_JAX_CACHE"] = args.cache or tempfile.mkdtemp(prefix="biped_drake_jax_")
    from pathlib import Path

    import jax

    from biped_drake.config import PITCH_JOINTS, load_config
    from biped_drake.design.batched import exact
    from biped_drake.design.optimizer.warm_start import load_warm_start

    def on_event(event, seconds, **_):
        if event == "/jax/core/compile/backend_compile_duration":
            XLA_COMPILE_S[0] += seconds

    jax.monitoring.register_event_duration_secs_listener(on_event)
    out = sys.stderr if args.json else sys.stdout
    warm = load_warm_start(Path(__file__).resolve().parent.parent / "configs" / "warm_starts" / "paper_linear.yaml")
    config = load_config()
    k_star = dict(zip(PITCH_JOINTS, warm["parameters"][42:45]))
    print(f"program store {os.environ['BIPED_DRAKE_JAX_CACHE']}", file=out)
    result, start = {"store": os.environ["BIPED_DRAKE_JAX_CACHE"]}, time.perf_counter()
    if args.sweep in ("model", "both"):
        result["model"] = sweep("model", model_points(config, k_star), warm, out)
    if args.sweep in ("timing", "both"):
        result["timing"] = sweep("timing", timing_points(config), warm, out)
    result |= {"compiles": exact.traces, "xla_compile_s": XLA_COMPILE_S[0], "wall_s": time.perf_counter() - start}
    print(f"in all: {exact.traces} step setup(s) traced, XLA compiling {XLA_COMPILE_S[0]:.0f} s", file=out)
    if args.json:
        print(json.dumps(result))


if __name__ == "__main__":
    main()
