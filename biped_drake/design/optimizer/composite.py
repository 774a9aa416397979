"""Composite springs (section V) re-solved simultaneously: the appended springs added to the linear
optimum, every number re-optimized from three starts, each start's step checked by the evaluator."""

from __future__ import annotations

import numpy as np

from biped_drake.choices import MODES
from biped_drake.design.optimizer.bounds import bounds
from biped_drake.design.optimizer.shooting import StepShooting
from biped_drake.design.optimizer.solution import gait_from_shooting
from biped_drake.design.optimizer.step_models import (
    FEASIBLE,
    StepModels,
    StepOptimizationError,
    StepSolution,
    solution_at,
)
from biped_drake.design.optimizer.subset import solve_all_parameters
from biped_drake.model.spring_sizing import with_appended_springs

EVALUATOR_ROUNDS = 3  # re-solves with a wider CoP margin while the evaluator finds a CoP outside between knots


def evaluator_cop_shortfall(models: StepModels, st: StepShooting, m: "StepSolution") -> tuple[float, str]:
    """(m, where): how far (m) the evaluator finds a foot's CoP or the ZMP outside its sole or
    polygon at its between-knot samples, semi-active and powered (0 when inside), and where."""
    from biped_drake.design.checks.evaluate import evaluate_gait

    gait = gait_from_shooting(st, m.x, {})
    worst, where = 0.0, ""
    for mode in MODES:
        report = evaluate_gait(gait, models.config, dyn=models.dyn, mode=mode)
        margins = dict(report.min_cop_margin_by_foot_m) if models.config.optimization.zmp_rule == "per_foot" else {}
        margins["ZMP"] = report.min_zmp_margin_m
        for place, margin in margins.items():
            if -margin > worst:
                worst, where = -margin, f"{mode}, {place}"
    return worst, where


def solve_composite_start(models: StepModels, st: StepShooting, x, *, solver, log, label):
    """One start of the composite re-solve: the whole step with ZMP enforced; then, while the evaluator
    finds a CoP outside its sole between the knots (the appended springs' kinks make the wrenches
    bend between them), the optimizer's CoP margin widened by that shortfall plus the config's
    margin and the step re-solved from there, up to EVALUATOR_ROUNDS times. The evaluator's
    check is not changed: the optimizer keeps a wider margin at its knots instead.
    Returns (StepSolution, evaluations, the CoP margin used in m)."""
    _, m, n = solve_all_parameters(st, x, solver=solver, enforce_zmp=True)
    base = st.zmp_margin
    margin = base
    try:
        for _ in range(EVALUATOR_ROUNDS):
            if m.violation > FEASIBLE:
                break
            short, where = evaluator_cop_shortfall(models, st, m)
            if short <= 0.0:
                break
            margin += short + base
            log(
                f"  composite springs, start {label}: the evaluator finds {where} {1e3 * short:.2f} mm outside "
                f"between knots; CoP margin {1e3 * margin:.2f} mm"
            )
            st.zmp_margin = margin
            _, m, k = solve_all_parameters(st, m.x, solver=solver, enforce_zmp=True)
            n += k
    finally:
        st.zmp_margin = base
    return solution_at(st, m.x), n, margin


def composite_resolve(models: StepModels, sol: StepSolution, *, solver, log):
    """Section V, simultaneously: appended springs added to the linear optimum and every number
    re-optimized at once (trajectories, K, rest angles, k' from 0 to the motor's torque over the
    stance travel, `spring_sizing.k_prime_upper_bounds`, and the activation angles). Starts: k'
    and activation by eq. (19) with the activation 5 deg from posture 3 (the paper's sizing);
    k' = 0 (the linear optimum itself, so composite J <= linear J by construction); and
    k' = 0.5 N*m/rad at those activation angles (so the optimizer sees the appended springs
    engaged). Each start as `solve_composite_start`; the lowest J whose step the evaluator
    passes (semi-active and powered) is kept, else the lowest feasible J."""
    from biped_drake.design.checks.evaluate import evaluate_gait

    st0 = sol.shooting
    composite = with_appended_springs(models.config, st0.spring_set(sol.x), models.postures)
    st = models.shooting(
        composite, st0.durations, free_rest_angles=st0.layout.rest is not None, free_k_prime=True, free_activation=True
    )
    L = st.layout
    start = st.initial_parameters()
    start[: len(sol.x)] = sol.x
    lo, hi = bounds(st)
    results, records = [], []
    for label, kp in (
        ("eq. (19)", np.clip(start[L.k_prime], lo[L.k_prime], hi[L.k_prime])),
        ("k' = 0", np.zeros(3)),
        ("k' = 0.5", np.full(3, 0.5)),
    ):
        x = start.copy()
        x[L.k_prime] = kp
        m, evaluations, margin = solve_composite_start(models, st, x, solver=solver, log=log, label=label)
        gait = gait_from_shooting(st, m.x, {})
        verdicts = {mode: evaluate_gait(gait, models.config, dyn=models.dyn, mode=mode) for mode in MODES}
        passed = all(r.feasible for r in verdicts.values())
        failing = "; ".join(f"{mode} {r.first_failing_check}" for mode, r in verdicts.items() if not r.feasible)
        log(
            f"  composite springs, start {label}: J = {m.J:.4g}, k' = {np.round(m.x[L.k_prime], 3).tolist()} N*m/rad, "
            f"activation {np.round(np.degrees(m.x[L.activation]), 1).tolist()} deg, worst violation {m.violation:.2e} "
            f"({m.worst}), evaluator {'feasible' if passed else 'rejects: ' + failing} [{evaluations} evaluations]"
        )
        results.append((m, passed))
        records.append(
            {
                "start": label,
                "J": m.J,
                "k_prime_Nm_per_rad": [float(v) for v in m.x[L.k_prime]],
                "activation_deg": [float(v) for v in np.degrees(m.x[L.activation])],
                "worst_violation": m.violation,
                "worst_constraint": m.worst,
                "cop_margin_m": margin,
                "evaluator_feasible": passed,
                "evaluator_failing": failing,
            }
        )
    ok = [m for m, _ in results if m.violation <= FEASIBLE]
    if not ok:
        m = min((r for r, _ in results), key=lambda r: r.violation)
        raise StepOptimizationError(f"composite re-solve infeasible: '{m.worst}' violated by {m.violation:.3g}", m)
    passed = [m for m, p in results if p and m.violation <= FEASIBLE]
    return min(passed or ok, key=lambda r: r.J), records
