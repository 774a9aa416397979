"""Gamma_SSP agrees with the plant integrated by a second method; the wrenches of eqs. (7), (9)
balance the robot (the plant's eq. 2 residual). The fast sagittal model against the plant, and the
compiled swing kernel against the numpy model: tests/test_fast_equals_reference.py."""

import copy

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from biped_drake.design.batched.stepmodel import (
    SpringArrays,
    poly_basis,
    poly_eval,
    ssp_powered,
    ssp_rollout,
    ssp_state,
    swing_joints,
)
from biped_drake.design.optimizer.step_models import StepModels
from biped_drake.model.dynamics import SagittalDynamics


@pytest.fixture(scope="module")
def models(config):
    return StepModels(config)


@pytest.fixture(scope="module")
def passive_ankle_models(config):
    """The step models of `optimization.swing_ankle: passive` (configs/readings/passive_swing_ankle.yaml)."""
    config = copy.deepcopy(config)
    config.optimization.swing_ankle = "passive"
    return StepModels(config)


@pytest.mark.parametrize("swing_ankle", ["powered", "passive"])
def test_gamma_ssp_agrees_with_the_plant_integrated_by_radau(config, models, passive_ankle_models, swing_ankle):
    """Stance leg on a polynomial, swing hip and knee free under springs and damping (the swing
    foot held level), or with `optimization.swing_ankle: passive` the swing hip, knee and ankle
    free, the foot's inertia in the plant: our linearly implicit trapezoid on PlanarBiped vs
    scipy's Radau on the plant's eq. (2) (each joint damped as its driver's state says), at rtol
    1e-8: its answer is within 1e-10 of rtol 1e-10's, six orders inside the tolerance checked here."""
    from biped_drake.config import joint_damping

    if swing_ankle == "passive":
        models, config = passive_ankle_models, passive_ankle_models.config
    springs = models.springs("linear", {"ankle_pitch": 0.3, "knee": 1.5, "hip_pitch": 0.6})
    st = models.shooting(springs, (0.6, 0.5, 0.5))
    n = swing_joints(st.model)
    assert n == (3 if swing_ankle == "passive" else 2)
    damping = joint_damping(config, ssp_powered(st.model))
    q1, q3 = st.q1, st.q3
    T = 0.6
    c = np.array([[0.3, -0.2, 0.1, 0.0], [0.2, 0.1, -0.1, 0.05], [-0.1, 0.0, 0.2, 0.1]])[None]
    zero = np.zeros((1, 3))

    def stance(t):
        b = poly_basis(np.atleast_1d(t / T))
        return [x[:, 0] for x in poly_eval(b, q1[None, 3:6], zero, q3[None, 3:6], zero, c, T)]

    sp = SpringArrays.from_spring_set(springs, 1)
    grid = np.linspace(0, T, 601)
    th, thd, thdd = poly_eval(poly_basis(grid / T), q1[None, 3:6], zero, q3[None, 3:6], zero, c, T)
    x0 = np.r_[q1[6 : 6 + n], np.zeros(n)][None]
    ours = ssp_rollout(st.model, th, thd, thdd, x0, np.diff(grid), sp)[0, -1]
    dyn: SagittalDynamics = models.dyn
    k = springs.stiffness
    rest = springs.rest_rad
    rows = [6, 7, 8][:n]

    def rhs(t, x):
        a_th, a_thd, a_thdd = stance(t)
        q, v, frames, J = ssp_state(st.model, a_th, a_thd, x[None])
        q, v = q[0], v[0]

        # plant: solve eq. (2) for the swing joints' accelerations with the stance foot still
        def residual(w):
            a = np.zeros(9)
            a[3:6] = a_thdd[0]
            a[6 : 6 + n] = w
            if n == 2:  # the swing foot kept level
                phidd = -(a_thdd[0, 0] - a_thdd[0, 1] + a_thdd[0, 2])
                a[8] = -(phidd + w[0] - w[1])
            a = st.model.solve_unknown(
                J[0],
                st.model.contact_bias(q[None], v[None], "left", st.model.pb.frames(q[None]))[0],
                a,
                np.array([0, 1, 2]),
            )
            r = dyn.residual(q, v, a, np.zeros(6), {}, k, rest, damping=damping)
            return r[rows], a

        r0, _ = residual(np.zeros(n))
        cols = np.column_stack([residual(e)[0] - r0 for e in np.eye(n)])
        w = np.linalg.solve(cols, -r0)
        return np.r_[x[n:], w]

    ref = solve_ivp(rhs, (0.0, T), x0[0], method="Radau", rtol=1e-8, atol=1e-10).y[:, -1]
    names = ("hip", "knee", "ankle")[:n]
    d_angle, d_rate = np.abs(ours[:n] - ref[:n]), np.abs(ours[n:] - ref[n:])
    i, j = int(np.argmax(d_angle)), int(np.argmax(d_rate))
    assert d_angle[i] < 1e-4, (
        f"SSP, swing ankle {swing_ankle}: swing {names[i]} angle at t3 off the plant's by {d_angle[i]:.2e} rad"
    )
    assert d_rate[j] < 1e-3, (
        f"SSP, swing ankle {swing_ankle}: swing {names[j]} rate at t3 off the plant's by {d_rate[j]:.2e} rad/s"
    )


@pytest.mark.parametrize("swing_ankle", ["powered", "passive"])
def test_wrenches_balance_the_robot(config, models, passive_ankle_models, swing_ankle):
    """In every phase, the plant's eq. (2) residual with our wrenches and torques is zero:
    base rows (total momentum rate) and the unpowered joints (torque-free) to 1e-9, each joint
    damped as its driver's state says; with a passive swing ankle its motor is off in SSP."""
    from biped_drake.config import joint_damping

    if swing_ankle == "passive":
        models, config = passive_ankle_models, passive_ankle_models.config
    springs = models.springs("linear", {"ankle_pitch": 0.3, "knee": 1.0, "hip_pitch": 0.5})
    st = models.shooting(springs, (1.0, 0.5, 0.5))
    x = st.initial_parameters()
    x[:42] += 0.05 * np.random.default_rng(0).standard_normal(42)
    dyn = models.dyn
    for ph in st.phases(x[None]):
        if ph.name == "SSP":
            assert ph.powered[5] == (swing_ankle == "powered"), f"SSP: swing ankle motor on {ph.powered[5]}"
        for i in range(0, len(ph.time), max(1, len(ph.time) // 12)):
            q, v, a = ph.q[0, i], ph.v[0, i], ph.a[0, i]
            u = np.where(ph.powered, ph.tau[0, i], 0.0)
            wrenches = {"left": ph.f_left[0, i]}
            if ph.name != "SSP":
                wrenches["right"] = ph.f_right[0, i]
            damping = joint_damping(config, ph.powered)  # back-EMF damping where the driver is on
            r = dyn.residual(q, v, a, u, wrenches, springs.stiffness, springs.rest_rad, damping=damping)
            assert np.max(np.abs(r)) < 1e-9, (
                f"{ph.name} t = {ph.time[i]:.3f} s, swing ankle {swing_ankle}: eq. (2) residual {np.abs(r).max():.2e}"
                f" at row {int(np.argmax(np.abs(r)))}"
            )


def test_composite_with_zero_k_prime_is_the_linear_step(models):
    """The free-k' and activation layout: k' = 0 gives the linear springs' step exactly (cost and
    every constraint) at any activation angles, and k' and the activation angles read back from
    the parameters are what the springs carry."""
    from biped_drake.model.spring_sizing import with_appended_springs

    linear = models.springs("linear", {"ankle_pitch": 0.3, "knee": 1.0, "hip_pitch": 0.5})
    composite = with_appended_springs(models.config, linear, models.postures)
    st_lin = models.shooting(linear, (1.0, 0.5, 0.5), free_rest_angles=True)
    st_cmp = models.shooting(composite, (1.0, 0.5, 0.5), free_rest_angles=True, free_k_prime=True, free_activation=True)
    x = st_lin.initial_parameters()
    x[:42] += 0.05 * np.random.default_rng(2).standard_normal(42)
    xc = np.r_[x, 0.0, 0.0, 0.0, 0.1, 0.5, -0.2]  # k' = 0 at any activation angles
    J_lin, G_lin, *_ = st_lin.outputs(x[None])
    J_cmp, G_cmp, *_ = st_cmp.outputs(xc[None])
    assert abs(J_lin[0] - J_cmp[0]) < 1e-12 and np.max(np.abs(G_lin - G_cmp)) < 1e-12, "k' = 0 differs from linear"
    xc[-6:-3] = [0.2, 0.4, 0.6]
    s = st_cmp.spring_set(xc)
    assert [s.appended[j].k_prime_Nm_per_rad for j in ("ankle_pitch", "knee", "hip_pitch")] == [0.2, 0.4, 0.6]
    assert [s.appended[j].activation_rad for j in ("ankle_pitch", "knee", "hip_pitch")] == [0.1, 0.5, -0.2]
    assert np.allclose(st_cmp.spring_arrays(xc[None]).k_prime, [[0.2, 0.4, 0.6]])
    assert np.allclose(st_cmp.spring_arrays(xc[None]).activation, [[0.1, 0.5, -0.2]])
    J_eng, *_ = st_cmp.outputs(xc[None])
    assert abs(J_eng[0] - J_cmp[0]) > 1e-6, "engaged appended springs must change the step's cost"
