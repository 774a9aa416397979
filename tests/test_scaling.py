"""The solver's variable scaling (optimization.variable_scaling: cost_curvature): a scaled program
has the unscaled one's answer, and the scale's curvature is the cost's."""

import numpy as np
import pytest

from biped_drake.design.optimizer.nlp import BatchedProblem, Outputs
from biped_drake.design.optimizer.scaling import variable_scale
from biped_drake.design.optimizer.step_models import StepModels
from biped_drake.design.optimizer.warm_start import load_warm_start

WARM = "configs/warm_starts/paper_linear.yaml"


def _evaluate(X):
    """min (x0 - 3)^2 + 100 (x1 + 1)^2 s.t. x0 + x1 >= 4, x0 <= 4.5: the answer (4.5, -0.5), on
    the bound and the constraint (on the line alone it would be x0 = 1006/202 = 4.98)."""
    return Outputs((X[:, 0] - 3) ** 2 + 100 * (X[:, 1] + 1) ** 2, (X[:, 0] + X[:, 1])[:, None])


def _jacobian(x):
    c = _evaluate(x[None])
    return c.cost[0], np.array([2 * (x[0] - 3), 200 * (x[1] + 1)]), c.constraints[0], np.array([[1.0, 1.0]])


@pytest.mark.parametrize("solver", ["snopt", "ipopt"])
@pytest.mark.parametrize("gradients", ["forward_difference", "exact"])
@pytest.mark.parametrize("scale", [None, (10.0, 0.1)])
def test_scaled_program_has_the_unscaled_answer(solver, gradients, scale):
    prob = BatchedProblem(
        _evaluate,
        2,
        [4.0],
        [np.inf],
        x_lo=[-10.0, -10.0],
        x_hi=[4.5, 10.0],
        jacobian=_jacobian if gradients == "exact" else None,
        variable_scale=scale,
    )
    result = prob.solve(np.array([0.0, 0.0]), solver)
    x = prob.solution(result)
    assert result.is_success(), f"{solver}, scale {scale}: {result.get_solution_result()}"
    assert np.allclose(x, [4.5, -0.5], atol=1e-5), f"{solver}, {gradients}, scale {scale}: answer {x}"


def test_bad_variable_scale_is_refused():
    with pytest.raises(ValueError, match="variable_scale"):
        BatchedProblem(_evaluate, 2, [4.0], [np.inf], variable_scale=(1.0, 0.0))


@pytest.fixture(scope="module")
def step(config):
    from pathlib import Path

    models = StepModels(config)
    ws = load_warm_start(Path(__file__).resolve().parent.parent / WARM)
    st = models.shooting(models.springs("linear"), ws["durations_s"], free_rest_angles=True)
    return st, st.initial_parameters()


def test_cost_curvature_is_the_gauss_newton_diagonal(step):
    """Against central differences of the powered torques (step 1e-4), integrated with explicit
    trapezoid weights: the same rule by a second method, within 1e-4 of the largest entry."""
    st, x = step
    n, h = x.size, 1e-4
    plus, minus = st.phases(x + h * np.eye(n)), st.phases(x - h * np.eye(n))
    expect = np.zeros(n)
    for p, m in zip(plus, minus):
        d_tau = (p.tau[..., p.powered] - m.tau[..., m.powered]) / (2 * h)  # (n, grid, motors)
        dt = np.diff(p.time)
        weights = np.r_[dt, 0.0] / 2 + np.r_[0.0, dt] / 2
        expect += 2 * np.einsum("t,itk->i", weights, d_tau**2)
    got = st.cost_curvature(x)
    i = int(np.argmax(np.abs(got - expect)))
    assert abs(got[i] - expect[i]) <= 1e-4 * expect.max(), f"column {i}: {got[i]} against {expect[i]}"


def test_cost_curvature_is_the_cost_hessian_where_the_torques_are_near_linear(step):
    """The SSP's active-leg coefficients: the Gauss-Newton diagonal within 5 % of J's second
    differences (step 1e-3; measured within 2 %), where the residual's curvature is small."""
    st, x = step
    cols = np.arange(st.layout.size)[st.layout.ssp]
    h = 1e-3
    E = h * np.eye(st.layout.size)[cols]
    J = st.outputs(np.vstack([x, x + E, x - E]))[0]
    k = len(cols)
    second = (J[1 : k + 1] + J[k + 1 :] - 2 * J[0]) / h**2
    got = st.cost_curvature(x)[cols]
    err = np.abs(got / second - 1)
    i = int(np.argmax(err))
    assert err[i] < 0.05, f"SSP column {cols[i]}: Gauss-Newton {got[i]:.4g} against the Hessian {second[i]:.4g}"


def test_variable_scale_evens_the_curvature(step):
    """In y = x / scale every free variable's curvature is the same (their geometric mean), but
    those raised to the floor."""
    st, x = step
    free = np.arange(st.layout.size)
    scale = variable_scale(st, x, free)
    curvature = st.cost_curvature(x) * scale**2
    from biped_drake.design.optimizer.scaling import CURVATURE_FLOOR

    raw = st.cost_curvature(x)
    above = raw >= CURVATURE_FLOOR * np.median(raw)
    assert np.ptp(curvature[above]) <= 1e-9 * curvature[above].max(), "the scaled curvatures differ"
    assert abs(np.mean(np.log(scale))) < 1e-12, "the scale's geometric mean is not 1"
