"""Eight model points, one compile: the exact-gradient programs take the model's numbers as inputs.

Optimizes the default step from the committed warm start at 8 points of a grid over model numbers
(the joint's mechanical damping x the pitch springs held at multiples of the default optimum's K,
`springs.fixed_stiffness`), in one process, with an empty program store (a fresh
BIPED_DRAKE_JAX_CACHE in a temporary folder unless --cache is given). Prints, per point, J, the
evaluator's verdict, the wall time and how many step setups this process has traced so far
(`design.batched.exact.traces`): one for the whole grid. Link masses and lengths are numbers of the
programs too (tests/test_exact_gradients.py varies them; the config's robot sets them, and the URDF
is made from it), so a robot of other masses and lengths compiles nothing more either.

  python benchmarks/compile_once.py [--cache DIR]
"""

import argparse
import os
import tempfile
import time


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cache", default=None, help="program store (default: a fresh temporary folder)")
    args = parser.parse_args()
    os.environ["BIPED_DRAKE_JAX_CACHE"] = args.cache or tempfile.mkdtemp(prefix="biped_drake_jax_")
    import dataclasses as dc
    from pathlib import Path

    from biped_drake.config import PITCH_JOINTS, load_config
    from biped_drake.design.batched import exact
    from biped_drake.design.optimizer.simultaneous import optimize_simultaneous
    from biped_drake.design.optimizer.solution import solution_gait
    from biped_drake.design.optimizer.step_models import StepModels, StepOptimizationError
    from biped_drake.design.optimizer.warm_start import load_warm_start

    warm = load_warm_start(Path(__file__).resolve().parent.parent / "configs" / "warm_starts" / "paper_linear.yaml")
    config = load_config()
    k_star = dict(zip(PITCH_JOINTS, warm["parameters"][42:45]))
    print(f"program store {os.environ['BIPED_DRAKE_JAX_CACHE']}")
    print(f"{'damping (N*m*s/rad)':>20} {'K / K*':>7} {'J':>8} {'feasible':>9} {'wall (s)':>9} {'traces':>7}")
    start = time.perf_counter()
    for damping in (config.robot.joint_damping_Nms_per_rad, 0.05):
        for scale in (0.5, 1.0, 1.5, 2.0):
            stiffness = dc.replace(config.springs.stiffness_Nm_per_rad, **{j: scale * k for j, k in k_star.items()})
            c = dc.replace(
                config,
                robot=dc.replace(config.robot, joint_damping_Nms_per_rad=damping),
                springs=dc.replace(config.springs, stiffness_Nm_per_rad=stiffness, fixed_stiffness=True),
            )
            t = time.perf_counter()
            models = StepModels(c)
            try:
                sol = optimize_simultaneous(c, models=models, warm_start=warm, log=lambda m: None)
                J, ok = f"{sol.J:.4f}", solution_gait(sol, models).info["evaluation"]["feasible"]
            except StepOptimizationError as e:
                J, ok = "no step", str(e).split(":")[0]
            print(
                f"{damping:>20g} {scale:>7g} {J:>8} {str(ok):>9} {time.perf_counter() - t:>9.1f} {exact.traces:>7}",
                flush=True,
            )
    print(f"8 points in {time.perf_counter() - start:.0f} s, {exact.traces} step setup(s) traced")


if __name__ == "__main__":
    main()
