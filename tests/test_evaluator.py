"""The independent evaluator flags hand-made gaits that break section III's constraints."""

import numpy as np
import pytest

from biped_drake.design.checks.evaluate import evaluate_gait, solve_sample
from biped_drake.gait import Gait
from biped_drake.model.dynamics import SagittalDynamics
from biped_drake.model.spring_sizing import resolve_spring_set


@pytest.fixture(scope="module")
def dyn(config):
    return SagittalDynamics(config)


def frozen_gait(config, postures, q):
    """Every knot of every phase at configuration q, at rest."""
    t = np.concatenate([np.linspace(0, 0.5, 4), np.linspace(0.5, 1.0, 3), np.linspace(1.0, 1.5, 3)])
    n = len(t)
    powered = np.zeros((3, 6), dtype=bool)
    powered[0, [0, 1, 2, 5]] = True  # SSP: left leg + swing ankle
    powered[1, [0, 1, 2]] = True
    powered[2, [3, 4, 5]] = True
    return Gait(
        time=t,
        phase=np.array([0] * 4 + [1] * 3 + [2] * 3),
        q=np.tile(q, (n, 1)),
        v=np.zeros((n, 9)),
        a=np.zeros((n, 9)),
        tau=np.zeros((n, 6)),
        wrench_left=np.zeros((n, 3)),
        wrench_right=np.zeros((n, 3)),
        phase_times=np.array([0.0, 0.5, 1.0, 1.5]),
        powered=powered,
        springs=resolve_spring_set(config, postures, mode="linear"),
    )


def test_standing_still_is_not_a_step(config, postures, dyn):
    report = evaluate_gait(frozen_gait(config, postures, postures.q_sagittal(1)), config, dyn=dyn)
    assert not report.feasible
    fails = set(report.failing_checks)
    assert "clearance" in fails, report  # the swing foot never leaves the floor
    assert "periodicity" in fails, report  # posture 1 is not posture 5
    assert "passive_torque" in fails, report  # gravity on the unpowered swing hip and knee
    assert report.min_clearance_m == pytest.approx(0.0, abs=1e-6)
    # the gait ends in posture 1, where posture 5 (built by postures.py) was due
    q1, q5 = postures.q_sagittal(1), postures.q_sagittal(5)
    assert report.periodicity_error == pytest.approx(np.max(np.abs(q1 - q5)), abs=1e-9)
    assert report.max_continuity_error == 0.0 and report.max_posture_speed == 0.0


def test_speed_at_a_posture_is_flagged(config, postures, dyn):
    gait = frozen_gait(config, postures, postures.q_sagittal(1))
    gait.v[0, 3] = 0.2
    report = evaluate_gait(gait, config, dyn=dyn, oversample=2)
    assert report.max_posture_speed == pytest.approx(0.2)
    assert "posture_speed" in report.failing_checks


def test_double_support_statics_match_the_static_solver(config, postures, dyn):
    """In DSP at rest the evaluator's wrenches carry the weight, and no passive torque is left."""
    gait = frozen_gait(config, postures, postures.q_sagittal(1))
    u, wrenches, passive = solve_sample(dyn, gait, 1, postures.q_sagittal(1), np.zeros(9), np.zeros(9))
    assert sum(w[2] for w in wrenches.values()) == pytest.approx(dyn.mass * 9.81, rel=1e-9)
    assert np.max(np.abs(passive)) < 1e-9


def test_the_report_to_json_is_the_gait_files_evaluation(config, postures, dyn):
    """GaitEvaluation.to_json(): the keys a Gait's info["evaluation"] holds, in their order, without the rows."""
    report = evaluate_gait(frozen_gait(config, postures, postures.q_sagittal(1)), config, dyn=dyn, oversample=2)
    assert list(report.to_json()) == [
        "mode",
        "samples",
        "oversample",
        "interpolation",
        "max_passive_torque_Nm",
        "max_active_torque_Nm",
        "max_passive_torque_ratio",
        "min_clearance_m",
        "max_friction_ratio",
        "min_normal_force_N",
        "min_zmp_margin_m",
        "liftoff_window_s",
        "liftoff_min_zmp_margin_m",
        "liftoff_zmp_outside_s",
        "worst_passive_torque_at",
        "zmp_rule",
        "min_cop_margin_m",
        "min_cop_margin_by_foot_m",
        "max_stance_foot_drift",
        "max_contact_acceleration_projected",
        "max_continuity_error",
        "max_posture_speed",
        "periodicity_error",
        "J",
        "J_phases",
        "feasible",
        "first_failing_check",
        "failing_checks",
    ]
    assert len(report.rows) == report.samples
