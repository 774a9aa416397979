"""Real-time factor of the simulation diagram beside the bare plant (the engine's own limit).

Walking: `--walk-steps` sagittal steps of the committed warm-start gait (semi-active, the full
diagram: plant, springs, gait reference, PD/FF, gains, motor drive, leveller in 3D, foot contacts,
fall detector, loggers; docs/model.md says which are C++) beside the same plant with fixed zero
actuation and no other system, for the same simulated time, the two interleaved --repeats times;
then --walk-3d-steps semi-active steps in 3D beside the bare 3D plant. Standing: 3 s in posture 1
for each dim. Medians of --repeats runs, measured in one process.
--profile: where a sagittal walk's time goes (cProfile's own time, by module; the plant's C++ step
is the self time of AdvanceTo).
--ablate: CPU time per plant step (process time, so another job's load counts less) of the walk's
diagram as built, with its Python systems' bodies made trivial (FootContacts outputs zeros, the
fall check passes), and without them; each 0.2 s from the same state 0.05 s into the walk,
interleaved --repeats times; then each Python callback's cost inside the running simulation; then
the plant's own step (`CalcForcedUnrestrictedUpdate`) at the walk's states against the bare
plant's, to show whether the plant works harder when walking.
--drive-rules: CPU time per plant step of the walk's diagram as built (the drive's rule compiled as
clamps between lines, `model.motor.lines_actuation`) against the same diagram with the drive's own
rule compiled; each 0.2 s, interleaved --repeats times, both rebuilt 0.05 s into the walk every 5
(the order of building and of running alternated: the one built second ran faster).
Usage: python benchmarks/simulate.py [--repeats 3] [--duration 3] [--walk-steps 10] [--walk-3d-steps 10]
       [--profile | --ablate | --drive-rules]
"""

import argparse
import statistics
import time

from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from biped_drake.choices import DIMS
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

    from biped_drake.design.optimizer.solution import warm_start_gait

    return warm_start_gait(
        config, Path(__file__).resolve().parent.parent / "configs" / "warm_starts" / "paper_linear.yaml"
    )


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


def _walk_simulator(gait, config, dim, g3, variant: str):
    """The walk's Simulator 0.05 s in, built with `variant`: "as built", "trivial Python" or "without
    them" (no FootContacts, no fall detector)."""
    import numpy as np
    from pydrake.systems import analysis
    from pydrake.systems.framework import EventStatus

    import biped_drake.sim.walking as walking
    from biped_drake.sim.contacts import FootContacts
    from biped_drake.sim.falls import FallDetector

    class TrivialContacts(FootContacts):
        def _calc(self, context, output):
            output.SetFromVector(np.zeros(13))

        def _update(self, context, state):
            pass

    class TrivialFalls(FallDetector):
        def _check(self, context):
            return EventStatus.Succeeded()

    class Stop(Exception):
        pass

    captured = {}
    advance, build = analysis.Simulator.AdvanceTo, walking.build_biped_diagram

    def first_advance(simulator, t):
        advance(simulator, min(t, 0.05))
        captured["simulator"] = simulator
        raise Stop

    def build_without(*args, **kwargs):
        return build(*args, **(kwargs | {"extra": None}))

    saved = walking.FootContacts, walking.FallDetector
    try:
        analysis.Simulator.AdvanceTo = first_advance
        if variant == "trivial Python":
            walking.FootContacts, walking.FallDetector = TrivialContacts, TrivialFalls
        if variant == "without them":
            walking.build_biped_diagram = build_without
        try:
            walking.simulate_walking(gait, config, mode="semi-active", dim=dim, gait3d=g3, steps=3)
        except Stop:
            pass
    finally:
        analysis.Simulator.AdvanceTo, walking.build_biped_diagram = advance, build
        walking.FootContacts, walking.FallDetector = saved
    return captured["simulator"]


def _plant_for_steps(config, dim, spring_set):
    """(handles, plant context in a built diagram): the plant alone, its geometry connected."""
    builder = DiagramBuilder()
    handles = AddBipedMultibody(builder, config, dim=dim, springs="linear", spring_set=spring_set)
    diagram = builder.Build()
    root = diagram.CreateDefaultContext()
    return handles, handles.plant.GetMyMutableContextFromRoot(root), root


def _plant_step_s(plant_for_steps, x, u, damping) -> float:
    """Least of 3 timings (s) of the plant's own step from state x, actuation u, joint damping."""
    handles, context, root = plant_for_steps
    plant = handles.plant
    plant.get_actuation_input_port().FixValue(context, u)
    for name, b in zip(handles.joint_names, damping):
        handles.joint(name).SetDamping(context, float(b))
    scratch = plant.CreateDefaultContext().get_mutable_state()
    best = []
    for _ in range(3):
        plant.SetPositionsAndVelocities(context, x)  # invalidates the step's cache
        start = time.perf_counter()
        plant.CalcForcedUnrestrictedUpdate(context, scratch)
        best.append(time.perf_counter() - start)
    return min(best)


def ablate(gait, config, repeats: int) -> None:
    """Print where the walk's time goes beyond the plant (module docstring, --ablate)."""
    import collections

    import numpy as np

    from biped_drake.analysis.walk import run_walking
    from biped_drake.config import joint_damping
    from biped_drake.design.frontal.builder import walking_gait_3d
    from biped_drake.sim.contacts import FootContacts
    from biped_drake.sim.falls import FallDetector

    for dim in DIMS:
        g3 = walking_gait_3d(gait, config) if dim == "3d" else None
        variants = ("as built", "trivial Python", "without them")
        simulators = {v: _walk_simulator(gait, config, dim, g3, v) for v in variants}
        per_step = {v: [] for v in variants}
        steps = round(0.2 / config.simulation.time_step_s)
        for _ in range(repeats):
            for v, simulator in simulators.items():
                t0, cpu = simulator.get_context().get_time(), time.process_time()
                simulator.AdvanceTo(t0 + 0.2)
                per_step[v].append((time.process_time() - cpu) / steps)
        print(f"{dim}: CPU per plant step, median of {repeats} interleaved runs of 0.2 s")
        for v in variants:
            print(f"  {v:<16} {1e6 * statistics.median(per_step[v]):6.0f} us")
        calls, spent = collections.Counter(), collections.Counter()
        originals = [(FootContacts, "_calc"), (FootContacts, "_update"), (FallDetector, "_check")]
        saved = {(c, n): getattr(c, n) for c, n in originals}

        def timed(cls, name):
            f = saved[(cls, name)]

            def g(self, *args):
                cpu = time.process_time()
                out = f(self, *args)
                spent[name] += time.process_time() - cpu
                calls[name] += 1
                return out

            return g

        try:
            for cls, name in originals:
                setattr(cls, name, timed(cls, name))
            simulator = _walk_simulator(gait, config, dim, g3, "as built")
            simulator.AdvanceTo(simulator.get_context().get_time() + 0.2)
        finally:
            for (cls, name), f in saved.items():
                setattr(cls, name, f)
        print("  Python callbacks in the running simulation (CPU per call; _check includes a _calc when it is first):")
        for name in calls:
            print(f"    {name:<8} {calls[name]:4d} calls, {1e6 * spent[name] / calls[name]:6.1f} us each")
        log = run_walking(gait, config, mode="semi-active", dim=dim, gait3d=g3, steps=2).log
        walk_plant = _plant_for_steps(config, dim, g3.springs if g3 else gait.springs)
        X = np.hstack([log.q, log.v])
        rows = range(0, len(X), 4)
        walk_cost = [
            _plant_step_s(walk_plant, X[i], log.plant_actuation[i], joint_damping(config, log.gains[i])) for i in rows
        ]
        bare_plant = _plant_for_steps(config, dim, resolve_spring_set(config))
        zero = np.zeros(bare_plant[0].num_actuators)
        bare_cost = [
            _plant_step_s(bare_plant, x, zero, joint_damping(config, zero))
            for x in _bare_states(config, dim, len(walk_cost))
        ]
        print(
            f"  the plant's own step, median: at the walk's states {1e6 * statistics.median(walk_cost):.0f} us, "
            f"at the bare plant's {1e6 * statistics.median(bare_cost):.0f} us"
        )


def drive_rules(gait, config, repeats: int) -> None:
    """Print the walk's CPU per plant step with each compiled drive rule (module docstring)."""
    import biped_drake.model.motor as motor
    from biped_drake.design.frontal import walking_gait_3d

    holds = motor.lines_rule_holds
    steps = round(0.2 / config.simulation.time_step_s)
    for dim in DIMS:
        g3 = walking_gait_3d(gait, config) if dim == "3d" else None
        cpu = {"lines": [], "own rule": []}
        for r in range(repeats):
            if r % 5 == 0:  # a walk of 3 steps: rebuilt before its end, in turn in either order
                simulators = {}
                for rule in list(cpu) if r % 10 == 0 else reversed(cpu):
                    motor.lines_rule_holds = holds if rule == "lines" else (lambda *args: False)
                    try:
                        simulators[rule] = _walk_simulator(gait, config, dim, g3, "as built")
                    finally:
                        motor.lines_rule_holds = holds
            for rule in cpu if r % 2 == 0 else reversed(cpu):
                simulator = simulators[rule]
                t0, start = simulator.get_context().get_time(), time.process_time()
                simulator.AdvanceTo(t0 + 0.2)
                cpu[rule].append((time.process_time() - start) / steps)
        saved = [1e6 * (b - a) for a, b in zip(cpu["lines"], cpu["own rule"])]
        print(
            f"{dim}: CPU per plant step, median of {repeats} interleaved runs of 0.2 s: lines "
            f"{1e6 * statistics.median(cpu['lines']):.1f} us, own rule {1e6 * statistics.median(cpu['own rule']):.1f} us; "
            f"saved per run, median {statistics.median(saved):+.1f} us (from {min(saved):+.1f} to {max(saved):+.1f})"
        )


def _bare_states(config, dim, count: int):
    """`count` states of the bare plant's own motion from posture 1 (zero actuation), 20 ms apart."""
    import numpy as np

    builder = DiagramBuilder()
    h = AddBipedMultibody(builder, config, dim=dim, springs="linear", spring_set=resolve_spring_set(config))
    simulator = Simulator(builder.Build())
    context = h.plant.GetMyMutableContextFromRoot(simulator.get_mutable_context())
    h.plant.SetPositions(context, posture_to_q(h, solve_postures(config).by_index[1]))
    h.plant.get_actuation_input_port().FixValue(context, np.zeros(h.num_actuators))
    simulator.Initialize()
    states = []
    for k in range(count):
        simulator.AdvanceTo((k + 1) * 0.02)
        states.append(h.plant.GetPositionsAndVelocities(context).copy())
    return states


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--duration", type=float, default=3.0)
    parser.add_argument("--walk-steps", type=int, default=10)
    parser.add_argument("--walk-3d-steps", type=int, default=10)
    parser.add_argument("--profile", action="store_true", help="profile one sagittal walk and stop")
    parser.add_argument("--ablate", action="store_true", help="where the walk's time goes beyond the plant, and stop")
    parser.add_argument("--drive-rules", action="store_true", help="the drive's two compiled rules in a walk, and stop")
    args = parser.parse_args()
    config = load_config()
    if args.profile:
        profile_walk(walking_gait(config), config, max(args.walk_steps, 1))
        return
    if args.ablate:
        ablate(walking_gait(config), config, max(args.repeats, 1))
        return
    if args.drive_rules:
        drive_rules(walking_gait(config), config, max(args.repeats, 1))
        return
    if args.walk_steps > 0:
        from biped_drake.analysis.walk import run_walking
        from biped_drake.design.frontal.builder import walking_gait_3d

        gait = walking_gait(config)
        g3 = walking_gait_3d(gait, config) if args.walk_3d_steps > 0 else None
        for dim, steps in (("sagittal", args.walk_steps), ("3d", args.walk_3d_steps)):
            if steps <= 0:
                continue
            sim_s = steps * gait.step_duration + 0.5
            full, bare = [], []
            for _ in range(args.repeats):  # interleaved, so a change in the machine's load hits both
                walk = run_walking(
                    gait, config, mode="semi-active", dim=dim, gait3d=g3 if dim == "3d" else None, steps=steps
                )
                full.append(walk.run.real_time_factor)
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
    for dim in DIMS:
        full = statistics.median(
            run_standing(config, dim=dim, springs="linear", duration_s=args.duration).metrics["real_time_factor"]
            for _ in range(args.repeats)
        )
        bare = statistics.median(bare_plant_rtf(config, dim, args.duration) for _ in range(args.repeats))
        print(f"{dim:<9} {full:>17.2f} {bare:>15.2f} {full / bare:>7.2f}")


if __name__ == "__main__":
    main()
