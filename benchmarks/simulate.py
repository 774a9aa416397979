"""Real-time factor of the simulation diagram beside the bare plant (the engine's own limit).

Walking: `--walk-steps` sagittal steps of the committed warm-start gait (semi-active, the full
diagram: plant, springs, gait reference, PD/FF, gains, motor drive, leveller in 3D, foot contacts,
fall detector, loggers; docs/model.md says which are C++) beside the same plant with fixed zero
actuation and no other system, for the same simulated time, the two interleaved --repeats times;
then --walk-3d-steps semi-active steps in 3D beside the bare 3D plant. Standing: 3 s in posture 1
for each dim. Medians of --repeats runs, measured in one process.
--profile: where a sagittal walk's time goes (cProfile's own time, by module; the plant's C++ step
is the self time of AdvanceTo).
Usage: python benchmarks/simulate.py [--repeats 3] [--duration 3] [--walk-steps 10] [--walk-3d-steps 10] [--profile]
"""

import argparse
import statistics
import time

from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from biped_drake.config import load_config
from biped_drake.model.plant import AddBipedMultibody
from biped_drake.model.postures import posture_to_q, solve_postures
from biped_drake.model.spring_sizing import resolve_spring_set
from biped_drake.sim.standing import run_standing


def bare_plant_rtf(config, dim, duration):
    builder = DiagramBuilder()
    handles = AddBipedMultibody(builder, config, dim=dim, springs="linear", spring_set=resolve_spring_set(config))
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    plant_context = handles.plant.GetMyContextFromRoot(context)
    handles.plant.SetPositions(plant_context, posture_to_q(handles, solve_postures(config).by_index[1]))
    handles.plant.get_actuation_input_port().FixValue(plant_context, [0.0] * handles.num_actuators)
    simulator.Initialize()
    start = time.perf_counter()
    simulator.AdvanceTo(duration)
    return duration / (time.perf_counter() - start)


def walking_gait(config):
    """The Gait of the committed warm start, without re-solving (benchmarks the simulator only)."""
    from pathlib import Path

    import numpy as np

    from biped_drake.design.engine import Engine, load_warm_start, measure, solution_gait

    warm = load_warm_start(Path(__file__).resolve().parent.parent / "configs" / "warm_starts" / "paper_linear.yaml")
    engine = Engine(config)
    st = engine.shooting(engine.springs("linear"), warm["durations_s"], free_rest_angles=True)
    sol = measure(st, np.asarray(warm["parameters"], float))
    sol.info = {"method": "warm start"}
    return solution_gait(sol, engine, evaluate=False)


def profile_walk(gait, config, steps: int) -> None:
    """Print the share of one walk's wall time per module (own time, cProfile)."""
    import collections
    import cProfile
    import pstats

    from biped_drake.analysis.walk import run_walking

    profiler = cProfile.Profile()
    profiler.enable()
    run_walking(gait, config, mode="semi-active", steps=steps)
    profiler.disable()
    stats = pstats.Stats(profiler).stats
    by_module = collections.Counter()
    for (filename, _, name), (_, _, own, _, _) in stats.items():
        if "biped_drake" in filename:
            key = "biped_drake." + filename.split("biped_drake/", 1)[1].removesuffix(".py").replace("/", ".")
        elif filename == "~":
            key = "plant and Drake C++ (AdvanceTo)" if "AdvanceTo" in name else "pydrake bindings (Eval, ports, ...)"
        elif "numpy" in filename:
            key = "numpy"
        else:
            key = "other Python"
        by_module[key] += own
    total = sum(by_module.values())
    print(f"profile of {steps} sagittal semi-active steps: {total:.1f} s (cProfile's own time by module)")
    for key, own in by_module.most_common(12):
        print(f"  {100 * own / total:5.1f} %  {own:6.2f} s  {key}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--duration", type=float, default=3.0)
    parser.add_argument("--walk-steps", type=int, default=10)
    parser.add_argument("--walk-3d-steps", type=int, default=10)
    parser.add_argument("--profile", action="store_true", help="profile one sagittal walk and stop")
    args = parser.parse_args()
    config = load_config()
    if args.profile:
        profile_walk(walking_gait(config), config, max(args.walk_steps, 1))
        return
    if args.walk_steps > 0:
        from biped_drake.analysis.walk import run_walking
        from biped_drake.design.frontal import walking_gait_3d

        gait = walking_gait(config)
        g3 = walking_gait_3d(gait, config) if args.walk_3d_steps > 0 else None
        for dim, steps in (("sagittal", args.walk_steps), ("3d", args.walk_3d_steps)):
            if steps <= 0:
                continue
            sim_s = steps * gait.step_duration + 0.5
            full, bare = [], []
            for _ in range(args.repeats):  # interleaved, so a change in the machine's load hits both
                m = run_walking(
                    gait, config, mode="semi-active", dim=dim, gait3d=g3 if dim == "3d" else None, steps=steps
                )
                full.append(m[0]["real_time_factor"])
                bare.append(bare_plant_rtf(config, dim, sim_s))
            ratios = [f / b for f, b in zip(full, bare)]
            print(
                f"walking {steps} {dim} semi-active steps ({sim_s:.1f} s simulated), {args.repeats} interleaved runs:"
            )
            print(
                f"  full diagram RTF {statistics.median(full):.2f}, bare plant RTF {statistics.median(bare):.2f}, "
                f"ratio of medians {statistics.median(full) / statistics.median(bare):.2f}, "
                f"median of the run ratios {statistics.median(ratios):.2f} (each {', '.join(f'{r:.2f}' for r in ratios)})"
            )
    print(
        f"standing {args.duration:.1f} s, time step {config.simulation.time_step_s * 1e3:.1f} ms, "
        f"median of {args.repeats} runs"
    )
    print(f"{'dim':<9} {'full diagram RTF':>17} {'bare plant RTF':>15} {'ratio':>7}")
    for dim in ("sagittal", "3d"):
        full = statistics.median(
            run_standing(config, dim=dim, springs="linear", duration_s=args.duration).metrics["real_time_factor"]
            for _ in range(args.repeats)
        )
        bare = statistics.median(bare_plant_rtf(config, dim, args.duration) for _ in range(args.repeats))
        print(f"{dim:<9} {full:>17.2f} {bare:>15.2f} {full / bare:>7.2f}")


if __name__ == "__main__":
    main()
