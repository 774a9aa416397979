"""The largest push each mode survives, in N*s, forward and backward (sagittal and 3D) and to the
left and right (3D), on the committed warm-start gait.

A push is `sim.push.Push`: the impulse spread over 0.1 s on the pelvis, centred on the middle of
--phase of step --push-step; the walk lasts --steps steps, and surviving means no fall in them.
The largest survived impulse is bracketed (doubling from --start until a fall), then bisected
--bisections times; the figure printed is the largest impulse that walked, with the smallest
that fell beside it. Searches run in parallel, one process per core.
Usage: python benchmarks/pushes.py [--phase ssp] [--push-step 2] [--steps 6] [--bisections 6] [--dims sagittal 3d]
       [--config configs/controllers/paper_pd_feedforward.yaml]
"""

import argparse
import concurrent.futures as cf
import functools
import multiprocessing
import os
import time

from biped_drake.choices import DIMS, MODES, STEP_PHASES


@functools.cache
def _gaits(dim, config_path):
    import simulate

    from biped_drake.config import load_config
    from biped_drake.design.frontal.builder import walking_gait_3d

    config = load_config(config_path)
    gait = simulate.walking_gait(config)
    return config, gait, (walking_gait_3d(gait, config) if dim == "3d" else None)


def walks(impulse, *, dim, mode, direction, phase, push_step, steps, config_path):
    """Whether the robot walks `steps` steps with the push (no fall); also the fall's reason."""
    from biped_drake.sim.push import Push
    from biped_drake.sim.walking import simulate_walking

    config, gait, gait3d = _gaits(dim, config_path)
    push = Push(impulse, direction=direction, phase=phase, step=push_step)
    _, run, _ = simulate_walking(
        gait, config, mode=mode, dim=dim, gait3d=gait3d, steps=steps, push=push, log_period_s=0.05
    )
    return not run.fell, run.fall.reason if run.fall is not None else ""


def largest_survived(job):
    dim, mode, direction, options = job
    start, bisections = options.pop("start"), options.pop("bisections")
    kw = dict(dim=dim, mode=mode, direction=direction, **options)
    ok, _ = walks(0.0, **kw)
    if not ok:
        return job[:3] + (float("nan"), float("nan"), "falls without a push")
    lo, hi = 0.0, start
    reason = ""
    while True:  # bracket: hi falls
        ok, why = walks(hi, **kw)
        if not ok:
            reason = why
            break
        lo, hi = hi, 2 * hi
        if hi > 20.0:
            return job[:3] + (lo, float("inf"), "survives every push tried")
    for _ in range(bisections):
        mid = 0.5 * (lo + hi)
        ok, why = walks(mid, **kw)
        if ok:
            lo = mid
        else:
            hi, reason = mid, why
    return job[:3] + (lo, hi, reason)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--phase", default="ssp", choices=[p.lower() for p in STEP_PHASES])
    parser.add_argument("--push-step", type=int, default=2)
    parser.add_argument("--steps", type=int, default=6)
    parser.add_argument("--start", type=float, default=0.25, help="first impulse tried, N*s")
    parser.add_argument("--bisections", type=int, default=6)
    parser.add_argument("--dims", nargs="+", default=list(DIMS), choices=DIMS)
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    parser.add_argument(
        "--config",
        default=None,
        help="the controller's config (default configs/paper.yaml); the gait is the committed warm start",
    )
    args = parser.parse_args()
    options = dict(phase=args.phase, push_step=args.push_step, steps=args.steps, config_path=args.config)
    jobs = []
    for dim in args.dims:
        directions = ("forward", "backward") if dim == "sagittal" else ("forward", "backward", "left", "right")
        for mode in MODES:
            for direction in directions:
                jobs.append((dim, mode, direction, dict(options, start=args.start, bisections=args.bisections)))
    t0 = time.perf_counter()
    ctx = multiprocessing.get_context("spawn")
    with cf.ProcessPoolExecutor(max_workers=args.workers, mp_context=ctx, initializer=_path) as pool:
        results = list(pool.map(largest_survived, jobs))
    print(
        f"largest push survived: 0.1 s on the pelvis at mid-{args.phase.upper()} of step {args.push_step}, "
        f"{args.steps} steps walked, {args.bisections} bisections, config {args.config or 'configs/paper.yaml'} "
        f"({time.perf_counter() - t0:.0f} s)"
    )
    print(f"{'dim':<9} {'mode':<12} {'direction':<9} {'survived N*s':>13} {'fell N*s':>9}  first fall's reason")
    for dim, mode, direction, lo, hi, reason in results:
        print(f"{dim:<9} {mode:<12} {direction:<9} {lo:>13.3f} {hi:>9.3f}  {reason}")


def _path():
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parent))


if __name__ == "__main__":
    main()
