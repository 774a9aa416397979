"""Real-time factor of the standing diagram beside the bare plant (the engine's own limit).

Prints, for each dim: the full diagram (plant + springs + schedule + reference + PD/FF +
selector + loggers, all Python LeafSystems) and the same plant with fixed zero actuation and no
Python systems, standing 3 s from posture 1. Median of --repeats runs, measured in one process.
Usage: python benchmarks/simulate.py [--repeats 3] [--duration 3]
"""

import argparse
import statistics
import time

from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from biped_drake.config import load_config
from biped_drake.model import AddBipedMultibody
from biped_drake.postures import posture_to_q, solve_postures
from biped_drake.standing import run_standing


def bare_plant_rtf(config, dim, duration):
    builder = DiagramBuilder()
    handles = AddBipedMultibody(builder, config, dim=dim, springs="linear")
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


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--duration", type=float, default=3.0)
    args = parser.parse_args()
    config = load_config()
    print(f"standing {args.duration:.1f} s, time step {config.simulation.time_step_s * 1e3:.1f} ms, "
          f"median of {args.repeats} runs")
    print(f"{'dim':<9} {'full diagram RTF':>17} {'bare plant RTF':>15} {'ratio':>7}")
    for dim in ("sagittal", "3d"):
        full = statistics.median(run_standing(config, dim=dim, springs="linear", duration_s=args.duration)
                                 .metrics["real_time_factor"] for _ in range(args.repeats))
        bare = statistics.median(bare_plant_rtf(config, dim, args.duration) for _ in range(args.repeats))
        print(f"{dim:<9} {full:>17.2f} {bare:>15.2f} {full / bare:>7.2f}")


if __name__ == "__main__":
    main()
