"""Probe one step's transcription directly: which joints are powered, contact scheme, SSP length.

Prints SNOPT's status, J, the worst constraint violation, and the evaluator at the collocation
points (x2) and at 10x. Used to study whether a semi-active step exists (README, "Gait
optimization: status"). Example, the semi-active step with bounded knot accelerations:
  python benchmarks/probe_step.py --swing-powered ankle_pitch --scheme posa --ssp 1.0 --max-acc 50
"""

import argparse
import time

import numpy as np

from biped_drake.config import load_config
from biped_drake.evaluate import evaluate_gait, public
from biped_drake.optimize import StepProblem, _violation, gait_from_solution, initial_guess, solved_springs
from biped_drake.transcription import StepTranscription, TranscriptionOptions, step_phases

KEYS = ("max_passive_torque_ratio", "min_normal_force_N", "max_friction_ratio", "min_zmp_margin_m", "J",
        "failing_checks")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--swing-powered", default="ankle_pitch",
                        help="comma-separated swing-leg joints powered in SSP (default ankle_pitch)")
    parser.add_argument("--scheme", choices=("position", "posa"), default="posa")
    parser.add_argument("--ssp", type=float, default=1.0, help="SSP duration, s")
    parser.add_argument("--max-acc", type=float, default=np.inf, help="bound on knot accelerations")
    parser.add_argument("--damping", type=float, default=None, help="joint damping, N*m*s/rad (default: config)")
    parser.add_argument("--intervals", default="12,5,5")
    parser.add_argument("--restarts", type=int, default=3)
    args = parser.parse_args()
    config = load_config()
    if args.damping is not None:
        config.robot.joint_damping_Nms_per_rad = args.damping
    problem = StepProblem.make(config)
    t = config.timing
    phases = step_phases(config, problem.dyn, durations=(args.ssp, t.t4_s - t.t3_s, t.t5_s - t.t4_s),
                         intervals=tuple(int(i) for i in args.intervals.split(",")),
                         passive_powered=tuple(j for j in args.swing_powered.split(",") if j))
    tr = StepTranscription(problem.dyn, config, phases, springs=problem.springs,
                           options=TranscriptionOptions(contact_scheme=args.scheme, max_acceleration=args.max_acc),
                           foot_y=problem.foot_y, fixed_knots=[(0, 0), (0, -1), (2, -1)])
    zero = np.zeros(problem.dyn.nv)
    tr.fix_state(0, 0, problem.posture_q(1), zero)
    tr.fix_state(0, -1, problem.posture_q(3), zero)
    tr.fix_state(2, -1, problem.posture_q(5), zero)
    start = time.perf_counter()
    result = tr.solve("snopt", initial_guess(problem, tr))
    for _ in range(args.restarts):
        if result.is_success():
            break
        result = tr.solve("snopt", result.GetSolution())
    print(f"{vars(args)}: {time.perf_counter() - start:.1f} s, {result.get_solution_result().name}, "
          f"J {result.get_optimal_cost():.4f}, worst violation {_violation(tr, result):.2e}")
    gait = gait_from_solution(problem, tr, result, springs=solved_springs(problem, tr, result, problem.springs), info={})
    for oversample in (2, 10):
        report = public(evaluate_gait(gait, config, oversample=oversample))
        print(f"  evaluator x{oversample}: " + ", ".join(f"{k}={report[k]}" for k in KEYS))


if __name__ == "__main__":
    main()
