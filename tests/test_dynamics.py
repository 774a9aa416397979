"""The sagittal dynamics of eq. (2) against Drake's own forward dynamics of the same plant."""

import numpy as np
import pytest
from pydrake.autodiffutils import ExtractGradient, ExtractValue, InitializeAutoDiff

from biped_drake.model.dynamics import SagittalDynamics
from biped_drake.model.plant import make_biped_plant
from biped_drake.model.spring_sizing import resolve_spring_set


@pytest.fixture(scope="module")
def dyn(config):
    return SagittalDynamics(config)


@pytest.mark.parametrize("seed", range(5))
def test_residual_vanishes_on_the_plants_forward_dynamics(config, postures, dyn, seed):
    """Second method: a plant with RevoluteSprings and joint damping, EvalTimeDerivatives."""
    springs = resolve_spring_set(config, postures, mode="linear")
    handles = make_biped_plant(config, dim="sagittal", springs="linear", spring_set=springs)
    plant = handles.plant
    context = plant.CreateDefaultContext()
    rng = np.random.default_rng(seed)
    q, v, u = rng.uniform(-0.6, 0.6, 9), rng.uniform(-2, 2, 9), rng.uniform(-1, 1, 6)
    plant.SetPositions(context, q)
    plant.SetVelocities(context, v)
    plant.get_actuation_input_port().FixValue(context, u)
    a = plant.EvalTimeDerivatives(context).CopyToVector()[9:]
    r = dyn.residual(q, v, a, u, {}, springs.stiffness, springs.rest_rad)
    assert np.max(np.abs(r)) < 1e-9, f"seed {seed}: residual {np.max(np.abs(r)):.2e} N*m"


def test_contact_wrench_enters_as_a_foot_force(config, postures, dyn):
    """A pure vertical force on the left foot equals J^T F from the plant's own Jacobian."""
    from biped_drake.model.statics import foot_wrench_jacobian

    springs = resolve_spring_set(config, postures, mode="linear")
    q = postures.q_sagittal(1)
    v = a = np.zeros(9)
    u = np.zeros(6)
    F = np.array([0.05, 0.3, 4.0])  # m_x, f_y, f_z
    r0 = dyn.residual(q, v, a, u, {}, springs.stiffness, springs.rest_rad)
    r1 = dyn.residual(q, v, a, u, {"left": F}, springs.stiffness, springs.rest_rad)
    plant = dyn.handles.plant
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, q)
    J = foot_wrench_jacobian(dyn.handles, context, "left")
    spatial = np.array([F[0], 0, 0, 0, F[1], F[2]])
    np.testing.assert_allclose(r0 - r1, J.T @ spatial, atol=1e-12)


def test_autodiff_gradient_matches_finite_differences(config, postures, dyn):
    springs = resolve_spring_set(config, postures, mode="linear")
    rng = np.random.default_rng(7)
    x = rng.normal(size=9 * 3 + 6 + 3 + 3)

    def f(x):
        k = dict(springs.stiffness)
        k.update(zip(("ankle_pitch", "knee", "hip_pitch"), x[36:39]))
        return dyn.residual(x[:9], x[9:18], x[18:27], x[27:33], {"left": x[33:36]}, k, springs.rest_rad)

    ad = f(InitializeAutoDiff(x).ravel())
    G = ExtractGradient(ad)
    np.testing.assert_allclose(ExtractValue(ad).ravel(), f(x), atol=1e-12)
    fd = np.array([(f(x + e) - f(x - e)) / 2e-6 for e in np.eye(len(x)) * 1e-6]).T
    assert np.max(np.abs(G - fd)) < 1e-6
