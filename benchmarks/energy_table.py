"""The energy table: springs (none, linear, composite) x motors (the passive leg off, every motor on),
each cell walked 10 sagittal steps and compared by electrical energy per step and C_et (J sums
different joints in the two modes, so it is not the yardstick).

Cells, on the default config (`make demo` writes the linear step):
  none x passive leg off     `optimize` with K held at 0 (`springs.fixed_stiffness`): its verdict;
  none x every motor on      the linear step walked powered (baseline a, the paper's experiment), and
                             the powered robot's own optimal gait (baseline b: `optimize` on
                             configs/readings/powered_optimum.yaml, K = 0, every motor on, the swing
                             leg's polynomials, the least-norm DSP split), from the default guess and
                             from (a)'s motion, and under the electrical cost, each checked by the
                             evaluator and walked powered;
  linear x passive leg off   the linear step, semi-active;
  linear x every motor on    the same motion with the semi-active step's springs kept, and with
                             springs fitted for every motor on (`design.optimizer.parallel_elastic`: the
                             parallel-elastic powered robot), on the linear step's motion and on (b)'s;
  composite x both           the same two, on `--composite-gait`'s step, if given.
The designed step's supply energy (`design.checks.energy.step_energy`) is printed beside each walk.
Usage: python benchmarks/energy_table.py [--gait results/gait_simultaneous_linear.npz]
       [--composite-gait G.npz] [--steps 10] [--skip-no-spring-search]
       [--powered-reading configs/readings/powered_optimum.yaml]
"""

import argparse
import dataclasses as dc
import time

from biped_drake.analysis.walk import run_walking
from biped_drake.config import load_config
from biped_drake.design.checks.energy import step_energy
from biped_drake.design.optimizer.parallel_elastic import parallel_elastic_gait
from biped_drake.gait import Gait


def no_spring_step(config) -> str:
    """The optimizer's verdict with every pitch spring held at K = 0, one line."""
    from biped_drake.design.optimizer.simultaneous import optimize_simultaneous
    from biped_drake.design.optimizer.step_models import StepOptimizationError

    zero = {k: 0.0 for k in config.springs.stiffness_Nm_per_rad.as_dict()}
    springs = dc.replace(
        config.springs,
        fixed_stiffness=True,
        stiffness_Nm_per_rad=dc.replace(config.springs.stiffness_Nm_per_rad, **zero),
    )
    start = time.perf_counter()
    try:
        sol = optimize_simultaneous(dc.replace(config, springs=springs), log=lambda m: None)
    except StepOptimizationError as e:
        return f"no step ({time.perf_counter() - start:.0f} s): {str(e).splitlines()[0]}"
    return f"a step, J = {sol.J:.4f} N^2*m^2*s ({time.perf_counter() - start:.0f} s): walk it with compare"


def powered_optimum(reading, warm_start=None, cost=None):
    """Baseline (b) on `reading`: the optimizer's step from the default guess (or from `warm_start`'s
    motion, a semi-active Gait; under `cost` if given, else the reading's) and the evaluator's
    verdict with every motor on; (Gait or None, one line)."""
    from biped_drake.design.optimizer.simultaneous import optimize_simultaneous
    from biped_drake.design.optimizer.solution import solution_gait
    from biped_drake.design.optimizer.step_models import StepModels, StepOptimizationError

    config = load_config(reading)
    config.optimization.cost = cost or config.optimization.cost
    models = StepModels(config)
    start = time.perf_counter()
    try:
        sol = optimize_simultaneous(config, warm_start=warm_start, models=models, log=lambda m: None)
    except StepOptimizationError as e:
        return None, f"no step ({time.perf_counter() - start:.0f} s): {str(e).splitlines()[0]}"
    gait = solution_gait(sol, models)
    ev = gait.info["evaluation_powered"]
    cop = min(ev["min_cop_margin_by_foot_m"].values())
    verdict = "feasible" if ev["feasible"] else f"infeasible ({ev['first_failing_check']})"
    unit = "J of supply" if config.optimization.cost == "electrical" else "N^2*m^2*s"
    line = (
        f"J = {sol.J:.4f} {unit} ({time.perf_counter() - start:.0f} s), evaluator with every motor on: {verdict}, "
        f"least CoP margin {1e3 * cop:.2f} mm, peak torque {ev['max_active_torque_Nm']:.3f} N*m"
    )
    return gait, line


def cell(name, gait, config, mode, steps):
    design = step_energy(gait, config, mode=mode)
    walk = run_walking(gait, config, mode=mode, steps=steps)
    m, fall = walk.metrics, walk.run.fall
    on = m.motors_on_per_phase
    walked = (
        f"fell in step {fall.step} ({fall.phase})"
        if walk.run.fell
        else f"{100 * m.distance_m:5.1f} cm  {m.electrical_energy_J / steps:6.3f} J/step  C_et {m.C_et:5.2f}"
    )
    print(
        f"{name:<44} {on['SSP']}/{on['DSP1']}/{on['DSP2']}  designed {design['supply_J']:6.3f} J/step  walk: {walked}",
        flush=True,
    )
    return walk


def springs_line(gait) -> str:
    s = gait.springs
    return ", ".join(f"{k} {s.stiffness[k]:.3f} N*m/rad at {s.rest_rad[k] * 57.29578:.1f} deg" for k in s.stiffness)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--gait", default="results/gait_simultaneous_linear.npz")
    parser.add_argument("--composite-gait", default=None)
    parser.add_argument("--steps", type=int, default=10)
    parser.add_argument("--skip-no-spring-search", action="store_true")
    parser.add_argument("--powered-reading", default="configs/readings/powered_optimum.yaml")
    args = parser.parse_args()
    config = load_config()
    gait = Gait.load(args.gait)
    print(f"{'cell':<44} motors on SSP/DSP1/DSP2, designed supply, {args.steps} sagittal steps")
    if not args.skip_no_spring_search:
        print(f"{'none x passive leg off':<44} {no_spring_step(config)}", flush=True)
    cell("none x every motor on (a)", gait, config, "powered", args.steps)
    walks = {}
    for label, warm, cost in (
        ("(b)", None, None),
        ("(b) from (a)'s motion", gait, None),
        ("(b) electrical", None, "electrical"),
    ):
        b, line = powered_optimum(args.powered_reading, warm, cost)
        print(f"{'none x every motor on ' + label:<44} {line}", flush=True)
        if b is not None:
            walks[label] = cell(f"none x every motor on {label}", b, config, "powered", args.steps)
            if label == "(b)":  # springs fitted to (b)'s motion, every motor on
                pe = parallel_elastic_gait(b, config)
                cell("(b) -> fitted linear x every motor on", pe, config, "semi-active", args.steps)
                print(f"    fitted springs: {springs_line(pe)}")
    families = [("linear", gait)]
    if args.composite_gait:
        families.append(("composite", Gait.load(args.composite_gait)))
    for family, g in families:
        semi = cell(f"{family} x passive leg off", g, config, "semi-active", args.steps)
        for label, powered in walks.items():
            if not (semi.run.fell or powered.run.fell):
                ratio = semi.metrics.electrical_energy_J / powered.metrics.electrical_energy_J
                print(f"    semi-active / {label}: {ratio:.3f} (electrical energy over the walk)")
        cell(
            f"{family} x every motor on, its springs",
            parallel_elastic_gait(g, config, g.springs),
            config,
            "semi-active",
            args.steps,
        )
        pe = parallel_elastic_gait(g, config)
        cell(f"{family} -> fitted linear x every motor on", pe, config, "semi-active", args.steps)
        print(f"    fitted springs: {springs_line(pe)}")


if __name__ == "__main__":
    main()
