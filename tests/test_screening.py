"""Row screening (optimization.row_screening: slack): which rows the solver sees, and that a
screened solve's answer meets every row, the dropped ones included."""

import dataclasses as dc
from pathlib import Path

import numpy as np

from biped_drake.choices import STEP_PHASES
from biped_drake.design.optimizer.screening import SCREENING_NEIGHBOURS, screened_rows
from biped_drake.design.optimizer.step_models import FEASIBLE, StepModels
from biped_drake.design.optimizer.subset import solve_subset
from biped_drake.design.optimizer.warm_start import load_warm_start

WARM = Path(__file__).resolve().parent.parent / "configs" / "warm_starts" / "paper_linear.yaml"


def test_screened_rows_keep_equalities_near_rows_and_their_neighbours():
    names = ["SSP: torque limit"] * 12 + ["SSP: left friction"] * 12 + ["SSP: swing leg at posture 3 (angle, rate)"] * 2
    lo = np.r_[np.zeros(24), np.zeros(2)]
    hi = np.r_[np.full(24, np.inf), np.zeros(2)]
    g = np.r_[np.full(12, 5.0), np.full(12, 50.0), 0.3, -0.2]
    g[11] = 0.5  # a torque row within 0.9 N*m of its limit, at the end of its run
    kept = screened_rows(g, lo, hi, names)
    expect = np.zeros(26, bool)
    expect[11 - SCREENING_NEIGHBOURS : 12] = True  # its neighbours, but none across into the friction rows
    expect[24:] = True  # the equalities, whatever their value
    assert np.array_equal(kept, expect), f"kept rows {np.flatnonzero(kept)}, expected {np.flatnonzero(expect)}"


def test_screened_solve_meets_every_row(config):
    """From the warm start with noise: the solver sees a fraction of the rows, and the answer it
    returns meets all of them (the violated dropped rows were added and solved again). In the
    setting the README gives for speed: exact gradients, the variables scaled."""
    fast = dc.replace(config.optimization, row_screening="slack", gradients="exact", variable_scaling="cost_curvature")
    cfg = dc.replace(config, optimization=fast)
    models = StepModels(cfg)
    ws = load_warm_start(WARM)
    st = models.shooting(models.springs("linear"), ws["durations_s"], free_rest_angles=True)
    x0 = np.asarray(ws["parameters"], float) + 0.02 * np.random.default_rng(3).standard_normal(len(ws["parameters"]))
    _, G0, lo, hi, names = st.outputs(x0[None])
    assert screened_rows(G0[0], lo, hi, names).sum() < 0.5 * len(names), "screening keeps most rows"
    x, result, work = solve_subset(st, x0, np.arange(st.layout.size), STEP_PHASES, enforce_zmp=True)
    _, G, lo, hi, names = st.outputs(x[None])
    bad = np.maximum(lo - G[0], G[0] - hi)
    i = int(np.argmax(bad))
    assert result.is_success(), f"screened solve ended with {result.get_solution_result()}"
    assert bad[i] <= FEASIBLE, f"row '{names[i]}' violated by {bad[i]:.3g} after {work.rounds} rounds"
