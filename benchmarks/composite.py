"""Composite springs (eqs. 18-19) against linear ones, from the same config in one run.

For each cost (`optimization.cost`: torque_squared, the paper's integral of |tau_a|^2, and
electrical, the step's supply energy through the drive model) this solves the linear step from
the default guess (`optimize_simultaneous`), then the composite re-solve from it
(`design.optimizer.composite.composite_resolve`: three starts, k' bounded by `spring_sizing.k_prime_upper_bounds`,
the CoP margin widened while the evaluator finds a CoP outside between knots), and prints:
  - J_linear and J_composite (the optimizer's cost and J_tau), each start's J, k', activation
    angles and evaluator verdict, and the wall times;
  - the independent evaluator's verdict on both steps, semi-active and powered;
  - the designed supply energy per step, semi-active and powered, and their ratio;
  - with --steps N (default 10; 0 skips): both steps walked N sagittal steps in both modes: steps
    completed, electrical energy per step, C_et, and the semi-active / powered ratio;
  - where the appended springs act: per leg and phase, the fraction of the grid each pitch joint
    spends past its activation angle, the stance joints' angle at posture 3 against their
    activation angle, and the design-level attribution (`design.checks.energy.step_energy`) of the
    stance knee's supply energy to gravity and to the springs.
Usage: python benchmarks/composite.py [--costs torque_squared,electrical] [--steps 10]
"""

import argparse
import dataclasses as dc
import math
import time

import numpy as np

from biped_drake.choices import MODES, STEP_PHASES
from biped_drake.config import PITCH_JOINTS, load_config
from biped_drake.design.checks.energy import step_energy
from biped_drake.design.optimizer.composite import composite_resolve
from biped_drake.design.optimizer.simultaneous import optimize_simultaneous
from biped_drake.design.optimizer.solution import solution_gait
from biped_drake.design.optimizer.step_models import StepModels
from biped_drake.gait import JOINT_ORDER


def verdict(ev) -> str:
    cop = min(ev["min_cop_margin_by_foot_m"].values())
    state = "feasible" if ev["feasible"] else f"REJECTED ({', '.join(ev['failing_checks'])})"
    return f"{state}, least CoP margin {1e3 * cop:.2f} mm, ZMP margin {1e3 * ev['min_zmp_margin_m']:.2f} mm"


def engagement(gait) -> list[str]:
    """Per phase and leg, the fraction of the grid each pitch joint is past its activation angle."""
    s = gait.springs
    lines = []
    for p, name in enumerate(STEP_PHASES):
        idx = np.flatnonzero(gait.phase == p)
        for leg in ("left", "right"):
            parts = []
            for j in PITCH_JOINTS:
                a = s.appended[j]
                col = JOINT_ORDER.index(f"{leg}_{j}")
                q = gait.q[idx, 3 + col]
                on = a.side * (q - a.activation_rad) > 0
                if a.k_prime_Nm_per_rad > 0:
                    parts.append(f"{j} {100 * on.mean():.0f} %")
            role = "active" if gait.powered[p][JOINT_ORDER.index(f"{leg}_knee")] else "passive"
            lines.append(f"    {name} {leg} ({role}): " + (", ".join(parts) or "no appended spring with k' > 0"))
    return lines


def stance_at_posture3(gait) -> str:
    """The stance (left) leg's pitch angles at t3 against the activation angles, deg."""
    s = gait.springs
    i3 = int(np.flatnonzero(gait.phase == 0)[-1])
    parts = []
    for j in PITCH_JOINTS:
        q = gait.q[i3, 3 + JOINT_ORDER.index(f"left_{j}")]
        a = s.appended[j]
        parts.append(
            f"{j} {math.degrees(q):.1f} deg (activation {math.degrees(a.activation_rad):.1f}, "
            f"engaged by {math.degrees(max(0.0, a.side * (q - a.activation_rad))):.1f} deg, k' {a.k_prime_Nm_per_rad:.3f})"
        )
    return "; ".join(parts)


def knee_attribution(se) -> str:
    """The stance (left) knee's supply energy by cause, J per designed step."""
    k = se["joints"].index("left_knee")
    parts = {c: se["causes"][c]["supply_J"][k] for c in ("gravity", "inertia", "damping", "springs")}
    return ", ".join(f"{c} {v:.3f}" for c, v in parts.items()) + f" (total {se['per_joint_supply_J'][k]:.3f} J)"


def walk(gait, config, steps) -> dict:
    """mode -> the Walk of `steps` sagittal steps of `gait`."""
    from biped_drake.analysis.walk import run_walking

    return {mode: run_walking(gait, config, mode=mode, dim="sagittal", steps=steps) for mode in MODES}


def run_cost(cost: str, steps: int):
    config = load_config()
    config = dc.replace(config, optimization=dc.replace(config.optimization, cost=cost))
    models = StepModels(config)
    print(f"\n=== cost {cost} ===", flush=True)
    t0 = time.perf_counter()
    linear = optimize_simultaneous(config, models=models, log=lambda m: None)
    t_lin = time.perf_counter() - t0
    t0 = time.perf_counter()
    composite, starts = composite_resolve(models, linear, solver=config.optimization.solver, log=print)
    t_comp = time.perf_counter() - t0
    composite.info = {"method": "simultaneous", "solver": config.optimization.solver, "spring_mode": "composite"}
    linear.info = {"method": "simultaneous", "solver": config.optimization.solver, "spring_mode": "linear"}
    gaits = {"linear": solution_gait(linear, models), "composite": solution_gait(composite, models)}
    print(
        f"J_linear ({cost}) = {linear.J:.4f} in {t_lin:.0f} s; J_composite = {composite.J:.4f} in {t_comp:.0f} s more "
        f"({100 * (composite.J / linear.J - 1):+.1f} %)"
    )
    for s in starts:
        print(
            f"  start {s['start']}: J {s['J']:.4f}, k' {np.round(s['k_prime_Nm_per_rad'], 3).tolist()} N*m/rad, "
            f"activation {np.round(s['activation_deg'], 1).tolist()} deg, violation {s['worst_violation']:.1e}, "
            f"CoP margin {1e3 * s['cop_margin_m']:.2f} mm, evaluator {'feasible' if s['evaluator_feasible'] else s['evaluator_failing']}"
        )
    walks = {}
    for name, g in gaits.items():
        se = g.info["step_energy"]
        semi, pw = se["semi-active"], se["powered"]
        k = g.springs.stiffness
        print(
            f"{name}: K ankle/knee/hip {k['ankle_pitch']:.3f}/{k['knee']:.3f}/{k['hip_pitch']:.3f} N*m/rad, "
            f"J_tau {semi['J_tau']:.4f}"
        )
        print(f"  evaluator semi-active: {verdict(g.info['evaluation'])}")
        print(f"  evaluator powered:     {verdict(g.info['evaluation_powered'])}")
        print(
            f"  designed step: supply semi-active {semi['supply_J']:.3f} J, powered {pw['supply_J']:.3f} J, "
            f"ratio {semi['supply_J'] / pw['supply_J']:.3f}"
        )
        full = step_energy(g, config, dyn=models.dyn)
        print(f"  stance knee's supply by cause (designed, semi-active): {knee_attribution(full)}")
        if name == "composite":
            print(f"  stance leg at posture 3: {stance_at_posture3(g)}")
            print("  grid fraction past the activation angle:")
            print("\n".join(engagement(g)))
        if steps > 0:
            t0 = time.perf_counter()
            walks[name] = w = walk(g, config, steps)
            for mode, one in w.items():
                m, run = one.metrics, one.run
                n = max(run.steps_completed, 1)
                print(
                    f"  walk {mode}: {run.steps_completed}/{steps} steps, fell {run.fell}, "
                    f"{m.electrical_energy_J / n:.3f} J per step, C_et {m.C_et:.2f}, "
                    f"distance {100 * m.distance_m:.1f} cm"
                )
            semi_e, pw_e = w["semi-active"].metrics.electrical_energy_J, w["powered"].metrics.electrical_energy_J
            print(
                f"  walked ratio semi-active / powered {semi_e / pw_e:.3f} ({time.perf_counter() - t0:.0f} s)",
                flush=True,
            )


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--costs", default="torque_squared,electrical")
    ap.add_argument("--steps", type=int, default=10)
    args = ap.parse_args()
    for cost in args.costs.split(","):
        run_cost(cost, args.steps)


if __name__ == "__main__":
    main()
