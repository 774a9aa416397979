"""Solves of a step's parameters: a subset of them on a subset of the constraint rows
(`solve_subset`, with row screening and variable scaling), all of them with warm restarts, and
the ZMP enforced by homotopy on the CoP margin."""

from __future__ import annotations

import dataclasses as dc

import numpy as np

from biped_drake.choices import STEP_PHASES
from biped_drake.design.optimizer.bounds import bounds
from biped_drake.design.optimizer.nlp import BatchedProblem, Outputs
from biped_drake.design.optimizer.scaling import variable_scale
from biped_drake.design.optimizer.screening import SCREENING_ROUNDS, SCREENING_TOLERANCE, screened_rows, with_neighbours
from biped_drake.design.optimizer.shooting import StepShooting
from biped_drake.design.optimizer.step_models import FEASIBLE, solution_at
from biped_drake.model.arrays import trapezoid


def solve_subset(
    st: StepShooting, x, free, phase_prefixes, *, solver="snopt", enforce_zmp=True, drop=(), cost_phases=None
):
    """Optimize x[free] with the constraints whose name starts with one of `phase_prefixes`
    (and does not contain any of `drop`); cost J of `cost_phases` (default: those phases).

    With `optimization.row_screening: slack` the solver sees only the rows that can bind (see
    `screened_rows`); every row is checked at its answer, the violated ones (and their
    neighbours) join, and it solves again from there, up to SCREENING_ROUNDS times, then on
    every row. Returns (x, the last solver result, SolveEffort: the evaluations of all rounds)."""
    x = np.array(x, float)
    _, G0, lo, hi, names = st.outputs(x[None], enforce_zmp=enforce_zmp)
    keep = np.array([n.split(":")[0] in phase_prefixes and not any(d in n for d in drop) for n in names])
    cost_phases = cost_phases or phase_prefixes
    free = np.asarray(free)
    work = SolveEffort()
    rows = keep & screened_rows(G0[0], lo, hi, names) if st.config.optimization.row_screening == "slack" else keep
    scale = variable_scale(st, x, free) if st.config.optimization.variable_scaling == "cost_curvature" else None
    for round_ in range(SCREENING_ROUNDS + 1):
        x_new, result, prob = _solve_rows(st, x, free, rows, lo, hi, cost_phases, solver, enforce_zmp, scale)
        work.evaluations += prob.evaluations
        work.rounds += 1
        if rows.sum() == keep.sum():
            break
        G = st.outputs(x_new[None], enforce_zmp=enforce_zmp)[1][0]
        violated = keep & ~rows & ((G < lo - SCREENING_TOLERANCE) | (G > hi + SCREENING_TOLERANCE))
        if not violated.any() and result.is_success():
            break
        if violated.any():  # from its answer, the violated rows and their neighbours added
            x = x_new
            rows = keep if round_ + 1 == SCREENING_ROUNDS else rows | (with_neighbours(violated, names) & keep)
        else:  # a failed solve with every dropped row met: again from the same start, on every row
            rows = keep
    return x_new, result, work


@dc.dataclass
class SolveEffort:
    """What a solve cost: value-and-gradient evaluations over its screening rounds."""

    evaluations: int = 0
    rounds: int = 0


def _solve_rows(st, x, free, rows, lo, hi, cost_phases, solver, enforce_zmp, scale=None):
    """One solve of x[free] on the constraint rows `rows` (bool mask over st.outputs' rows),
    the solver's variables scaled by `scale` (see `variable_scale`)."""

    def evaluate(Xs):
        X = np.tile(x, (Xs.shape[0], 1))
        X[:, free] = Xs
        phases = st.phases(X)
        J = np.zeros(X.shape[0])
        for ph in phases:
            if ph.name in cost_phases:
                e = st.cost_rate(ph)
                J += trapezoid(e, ph.time)
        G = st.constraints_from_phases(phases, enforce_zmp=enforce_zmp)[1]
        return Outputs(J, G[:, rows])

    jacobian = None
    if st.config.optimization.gradients == "exact":
        exact = st.exact_step()
        in_cost = np.array([name in cost_phases for name in STEP_PHASES])

        def jacobian(xs):
            X = x.copy()
            X[free] = xs
            J, g, dJ, dg = exact(X, st.zmp_margin)
            return J[in_cost].sum(), dJ[in_cost][:, free].sum(axis=0), g[rows], dg[rows][:, free]

    x_lo, x_hi = bounds(st)
    prob = BatchedProblem(
        evaluate,
        len(free),
        lo[rows],
        hi[rows],
        x_lo=x_lo[free],
        x_hi=x_hi[free],
        jacobian=jacobian,
        variable_scale=scale,
    )
    result = prob.solve(x[free], solver)
    x_new = x.copy()
    x_new[free] = prob.solution(result)
    return x_new, result, prob


def solve_all_parameters(st: StepShooting, x, *, solver, enforce_zmp, restarts=2):
    """All parameters at once; warm restarts (up to `restarts`) while a small violation is left."""
    free = np.arange(st.layout.size)
    x, result, prob = solve_subset(st, x, free, STEP_PHASES, solver=solver, enforce_zmp=enforce_zmp)
    n = prob.evaluations
    m = solution_at(st, x, enforce_zmp=enforce_zmp)
    for _ in range(restarts):
        if m.violation <= FEASIBLE or m.violation > 1e-2:
            break
        again, _, prob = solve_subset(st, x, free, STEP_PHASES, solver=solver, enforce_zmp=enforce_zmp)
        n += prob.evaluations
        m2 = solution_at(st, again, enforce_zmp=enforce_zmp)
        if m2.violation < m.violation:
            x, m = again, m2
    return x, m, n


ZMP_HOMOTOPY_M = (-0.03, -0.02, -0.01, -0.005, 0.0)  # m, CoP margins on the way to the config's


def solve_zmp_enforced(st: StepShooting, x, *, solver):
    """ZMP enforced from a ZMP-relaxed step: directly, and if that fails, by homotopy on the CoP
    margin (the CoPs first allowed 3 cm outside their soles, then drawn in step by step to
    `optimization.zmp_margin_m`); a jump from far outside can land SNOPT in a poor infeasible
    point (docs/results.md).
    Returns (x, its StepSolution, evaluations, path: the margins used)."""
    final, m, n = solve_all_parameters(st, x, solver=solver, enforce_zmp=True)
    if m.violation <= FEASIBLE:
        return final, m, n, [st.zmp_margin]
    target = st.zmp_margin
    path = [h for h in ZMP_HOMOTOPY_M if h < target] + [target]
    try:
        for margin in path:
            st.zmp_margin = margin
            x, m, k = solve_all_parameters(st, x, solver=solver, enforce_zmp=True)
            n += k
            if m.violation > FEASIBLE:
                break
    finally:
        st.zmp_margin = target
    return x, solution_at(st, x), n, path
