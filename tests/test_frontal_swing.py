"""The passive swing leg relaxed onto its springs and the dynamics in 3D (design.frontal.swing):
what it keeps (both end states, double support), what it reaches (the torque its unpowered joints
still need), and its torques against a second method (the 3D wrench QP's)."""

import numpy as np
import pytest

from biped_drake.design.checks.evaluate import PASSIVE_TORQUE_LIMIT

TARGET_SHARE = 0.005  # of the peak motor torque: what the relaxed swing must reach at each unpowered joint


def test_correction_basis_derivatives_match_finite_differences():
    from biped_drake.design.frontal.swing import _basis

    s = np.linspace(0.0, 1.0, 2001)
    duration = 0.5
    P, dP, ddP = _basis(s, duration, 8)
    t = s * duration
    assert np.max(np.abs(P[[0, -1]])) < 1e-15 and np.max(np.abs(dP[[0, -1]])) < 1e-12, "the ends must not move"
    for k in range(P.shape[1]):
        rate = np.gradient(P[:, k], t, edge_order=2)
        acceleration = np.gradient(dP[:, k], t, edge_order=2)
        assert np.max(np.abs(rate - dP[:, k])) < 1e-4 * max(1.0, np.max(np.abs(dP[:, k]))), f"b_{k}: rate"
        assert np.max(np.abs(acceleration - ddP[:, k])) < 1e-3 * max(1.0, np.max(np.abs(ddP[:, k]))), f"b_{k}: accel"


def test_relaxation_keeps_the_end_states_and_double_support(warm_gait, default_gait3d, ik_path_gait3d):
    """Only SSP's inner samples move, so lift-off, landing, DSP and periodicity are the IK gait's."""
    dsp = warm_gait.phase > 0
    assert np.array_equal(default_gait3d.q[dsp], ik_path_gait3d.q[dsp]), "DSP positions changed"
    assert np.array_equal(default_gait3d.v[dsp], ik_path_gait3d.v[dsp]), "DSP velocities changed"
    ssp = np.flatnonzero(warm_gait.phase == 0)
    for i, where in ((ssp[0], "lift-off (t1)"), (ssp[-1], "landing (t3)")):
        assert np.max(np.abs(default_gait3d.q[i] - ik_path_gait3d.q[i])) < 1e-12, f"{where}: positions moved"
        assert np.max(np.abs(default_gait3d.v[i] - ik_path_gait3d.v[i])) < 1e-9, f"{where}: velocities moved"
    moved = [
        n
        for k, n in enumerate(default_gait3d.joint_names)
        if np.max(np.abs(default_gait3d.joints[:, k] - ik_path_gait3d.joints[:, k])) > 0
    ]
    assert moved and all(n.startswith("right_") for n in moved), f"joints moved: {moved}"
    assert "right_ankle_pitch" not in moved, "the powered swing ankle keeps its path"


@pytest.mark.parametrize("mode", ["semi-active", "powered"])
def test_relaxed_3d_gait_passes_the_evaluator(warm_gait, default_gait3d, config, mode):
    from biped_drake.design.checks.evaluate_3d import evaluate_gait_3d

    r = evaluate_gait_3d(warm_gait, default_gait3d, config, mode)
    assert r.feasible, f"{mode}: the relaxed 3D gait fails '{r.first_failing_check}'"
    margin = config.optimization.zmp_margin_m
    assert r.min_cop_margin_m >= margin - 1e-6, f"{mode}: CoP margin {1e3 * r.min_cop_margin_m:.3f} mm"


def test_unpowered_swing_joints_need_at_most_half_a_percent(warm_gait, default_gait3d, ik_path_gait3d, config):
    """The must-show of the six-motor 3D robot: each unpowered joint of the swing leg needs at most
    0.5 % of the peak motor torque (the IK path needs more; the evaluator's limit is 2 %)."""
    from biped_drake.design.checks.evaluate_3d import evaluate_gait_3d

    info = default_gait3d.info["passive_swing"]
    peak = float(np.max(np.abs(default_gait3d.tau["semi-active"])))
    for joint in info["joints"]:
        share = info["needed_after_Nm"][joint] / peak
        assert share <= TARGET_SHARE, f"SSP, {joint}: needs {100 * share:.3f} % of the peak motor torque"
    relaxed_share = evaluate_gait_3d(warm_gait, default_gait3d, config, "semi-active").max_passive_torque_ratio
    ik_share = evaluate_gait_3d(warm_gait, ik_path_gait3d, config, "semi-active").max_passive_torque_ratio
    assert relaxed_share <= TARGET_SHARE <= PASSIVE_TORQUE_LIMIT, f"evaluator: {100 * relaxed_share:.3f} % of peak"
    assert relaxed_share < ik_share, (
        f"relaxed {100 * relaxed_share:.3f} % is not below the IK path's {100 * ik_share:.3f} %"
    )


def test_relaxation_torques_agree_with_the_wrench_qp(warm_gait, default_gait3d):
    """Two methods: the relaxation's inverse dynamics at the free rows, and the residual the 3D wrench
    QP (`frontal_wrench`) reports for the same motion and springs, per SSP sample."""
    info = default_gait3d.info["passive_swing"]
    ssp = warm_gait.phase == 0
    qp_worst = float(np.max(default_gait3d.residual["semi-active"][ssp]))
    relaxation_worst = max(info["needed_after_Nm"].values())
    assert abs(qp_worst - relaxation_worst) < 1e-9, (
        f"QP {qp_worst:.9f} N*m against the relaxation's {relaxation_worst:.9f}"
    )


def test_relaxed_springs_stay_within_their_bounds(default_gait3d, config):
    from biped_drake.gait3d import ROLL_YAW
    from biped_drake.model.plant import make_biped_plant
    from biped_drake.model.springs import rest_angle

    handles = make_biped_plant(config, dim="3d", springs="none")
    lo, hi = config.springs.stiffness_bounds_Nm_per_rad
    least = min(config.springs.frontal_stiffness_grid_Nm_per_rad)
    for kind in ROLL_YAW:
        k = default_gait3d.springs.stiffness[kind]
        assert max(lo, least) - 1e-9 <= k <= hi + 1e-9, f"{kind}: stiffness {k:.4f} N*m/rad out of bounds"
        for leg in ("left", "right"):
            joint = handles.plant.GetJointByName(f"{leg}_{kind}", handles.model)
            rest = rest_angle(f"{leg}_{kind}", default_gait3d.springs)
            low, high = joint.position_lower_limits()[0], joint.position_upper_limits()[0]
            assert low - 1e-9 <= rest <= high + 1e-9, (
                f"{leg}_{kind}: rest angle {np.degrees(rest):.1f} deg past its limits"
            )
