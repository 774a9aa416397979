"""The 3D robot designed for energy: the frontal design (`design.frontal.optimize3d`) of the demo's
step (the committed warm start), its time, its verdicts, and its walks beside the sagittal robot's.

Prints:
- the design's first run (its programs compiled, or loaded from the program store) and then
  --repeats runs with the programs compiled in this process (wall times and their median), J per
  phase, the solver's verdict and the worst row;
- the 3D evaluator's verdict per mode, the postures' rolls against Table II, the sway, the
  frontal springs and the most motors on per phase;
- the designed step's energy per joint and mode (J per step, `gait3d_step_energy`);
- --steps steps walked in 3D and in the sagittal plane, both modes: distance, speed, electrical
  energy, C_et, motors on per phase, fall; the ratios 3D / sagittal (semi-active) and semi-active
  / powered (3D). --json: one JSON line of the figures on stdout, the tables on stderr.

Every run starts from --warm-start (default configs/warm_starts/frontal_paper.yaml, as make demo's
`frontal`); `--warm-start none`: from the design's own start.

  python benchmarks/frontal_design.py [--config CONFIG] [--repeats 3] [--steps 10] [--warm-start FILE|none] [--json]
"""

import argparse
import json
import math
import statistics
import sys
import time
from pathlib import Path

import yaml
from simulate import walking_gait

from biped_drake.analysis.walk import run_walking
from biped_drake.choices import MODES
from biped_drake.config import load_config
from biped_drake.design.checks.energy import gait3d_step_energy
from biped_drake.design.checks.evaluate_3d import evaluate_gait_3d
from biped_drake.design.frontal.builder import posture_rolls_vs_table_ii
from biped_drake.design.frontal.optimize3d import design_frontal, frontal_gait_3d

WARM_START = Path(__file__).resolve().parent.parent / "configs" / "warm_starts" / "frontal_paper.yaml"


def timed_designs(gait, config, repeats: int, say, x0=None):
    """(the step problem, its design, [wall s of each run]): the first run, then `repeats` more on
    the programs it compiled, each from x0 (None: the design's own start)."""
    walls = []
    for run in range(1 + repeats):
        start = time.perf_counter()
        fs, design = design_frontal(gait, config, x0=x0, log=say)
        walls.append(time.perf_counter() - start)
        say(f"run {run + 1}: {walls[-1]:.1f} s (compile {design.compile_s:.1f} s, {design.evaluations} evaluations)")
    return fs, design, walls


def walk_figures(gait, config, g3, steps: int) -> dict:
    """{(dim, mode): figures} of `steps` steps walked in both dims and modes."""
    out = {}
    for dim in ("3d", "sagittal"):
        for mode in MODES:
            w = run_walking(gait, config, mode=mode, dim=dim, steps=steps, gait3d=g3 if dim == "3d" else None)
            m = w.metrics
            out[dim, mode] = {
                "fell": bool(w.run.fell),
                "steps_completed": w.run.steps_completed,
                "distance_cm": 100 * m.distance_m,
                "speed_cm_s": 100 * m.speed_m_s,
                "electrical_energy_J": m.electrical_energy_J,
                "C_et": m.C_et,
                "motors_on_per_phase": m.motors_on_per_phase,
                "min_zmp_margin_mm": 1e3 * m.min_zmp_margin_m,
            }
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", default=None, help="YAML config (default: configs/paper.yaml)")
    parser.add_argument("--repeats", type=int, default=3, help="runs after the first, on compiled programs")
    parser.add_argument("--steps", type=int, default=10, help="steps walked per dim and mode (0: no walks)")
    parser.add_argument("--json", action="store_true", help="one JSON line on stdout, the tables on stderr")
    parser.add_argument("--warm-start", default=str(WARM_START), help="parameters to start from, or none")
    args = parser.parse_args()
    out = sys.stderr if args.json else sys.stdout

    def say(line):
        print(line, file=out, flush=True)

    config = load_config(args.config)
    gait = walking_gait(config)
    x0 = None if args.warm_start == "none" else yaml.safe_load(Path(args.warm_start).read_text())["parameters"]
    fs, design, walls = timed_designs(gait, config, args.repeats, say, x0)
    g3 = frontal_gait_3d(fs, design)
    figures = {
        "first_run_s": walls[0],
        "compiled_runs_s": walls[1:],
        "median_compiled_s": statistics.median(walls[1:]) if walls[1:] else None,
        "J_phases": design.J_phases,
        "solver": design.solver,
        "solver_result": design.solver_result,
        "worst_row": design.worst,
        "violation": design.violation,
        "sway_m": g3.sway_amplitude_m,
        "springs": {
            k: [g3.springs.stiffness[k], math.degrees(g3.springs.rest_rad[k])]
            for k in ("hip_roll", "ankle_roll", "hip_yaw")
        },
        "rolls_vs_table_ii": posture_rolls_vs_table_ii(gait, g3, config),
    }
    say(
        f"median of {args.repeats} compiled runs {figures['median_compiled_s']} s, first run {walls[0]:.1f} s; "
        f"sway {100 * g3.sway_amplitude_m:.2f} cm; springs (K N*m/rad, rest deg, left leg) {figures['springs']}"
    )
    for posture, row in figures["rolls_vs_table_ii"].items():
        say(
            f"  {posture}: "
            + ", ".join(f"{k} {v['ours_deg']:.1f} deg (Table II {v['table_ii_deg']:.1f})" for k, v in row.items())
        )
    figures["evaluation"], figures["design_energy"] = {}, {}
    for mode in MODES:
        e = evaluate_gait_3d(gait, g3, config, mode)
        figures["evaluation"][mode] = {"feasible": bool(e.feasible), "first_failing_check": e.first_failing_check}
        say(f"  3D evaluator, {mode}: feasible {e.feasible} ({e.first_failing_check or 'all checks pass'})")
        energy = gait3d_step_energy(gait, g3, config, mode)
        figures["design_energy"][mode] = energy.to_json()
        say("\n".join("  " + line for line in energy.lines()))
    figures["design_motors_on_per_phase"] = g3.motors_on_per_phase(gait)
    say(f"  designed step, motors on per phase (semi-active): {figures['design_motors_on_per_phase']}")
    if args.steps:
        walks = walk_figures(gait, config, g3, args.steps)
        for (dim, mode), w in walks.items():
            say(
                f"  {dim} {mode}: {w['steps_completed']}/{args.steps} steps{' FELL' if w['fell'] else ''}, "
                f"{w['distance_cm']:.1f} cm, {w['speed_cm_s']:.3f} cm/s, {w['electrical_energy_J']:.2f} J, "
                f"C_et {w['C_et']:.2f}, motors on {w['motors_on_per_phase']}, ZMP margin {w['min_zmp_margin_mm']:.2f} mm"
            )
        e = {k: w["electrical_energy_J"] for k, w in walks.items()}
        figures["walks"] = {f"{dim} {mode}": w for (dim, mode), w in walks.items()}
        figures["ratio_3d_to_sagittal_semi_active"] = e["3d", "semi-active"] / e["sagittal", "semi-active"]
        figures["ratio_semi_active_to_powered_3d"] = e["3d", "semi-active"] / e["3d", "powered"]
        say(
            f"3D / sagittal, semi-active: {figures['ratio_3d_to_sagittal_semi_active']:.3f}; "
            f"3D semi-active / powered: {figures['ratio_semi_active_to_powered_3d']:.3f}"
        )
    if args.json:
        print(json.dumps(figures, default=float))


if __name__ == "__main__":
    main()
