"""Baseline (b), the powered robot's own optimal gait (`optimization.swing: powered`,
configs/readings/powered_optimum.yaml): solved from its committed warm start, its double-support
torques are the least-norm split of the plant's own eq. (2), and the evaluator passes its step."""

from pathlib import Path

import numpy as np
import pytest

from biped_drake.config import ConfigError, joint_damping, load_config

ROOT = Path(__file__).resolve().parent.parent
READING = ROOT / "configs" / "readings" / "powered_optimum.yaml"
WARM_START = ROOT / "configs" / "warm_starts" / "powered_optimum.yaml"
JOINTS = ("left hip", "left knee", "left ankle", "right hip", "right knee", "right ankle")


@pytest.fixture(scope="module")
def powered():
    """(config, step models, Gait) of the powered optimum, re-solved from the warm start with forward
    differences (no programs to compile)."""
    from biped_drake.design.optimizer.simultaneous import optimize_simultaneous
    from biped_drake.design.optimizer.solution import solution_gait
    from biped_drake.design.optimizer.step_models import StepModels
    from biped_drake.design.optimizer.warm_start import load_warm_start

    config = load_config(READING)
    config.optimization.gradients = "forward_difference"
    models = StepModels(config)
    sol = optimize_simultaneous(config, warm_start=load_warm_start(WARM_START), models=models, log=lambda m: None)
    return config, models, solution_gait(sol, models, evaluate=False)


def test_double_support_torques_are_the_least_norm_split(powered):
    """At every 10th knot of DSP1 and DSP2: the six motor torques and both feet's wrenches equal the
    least-|tau|^2 solution of Drake's eq. (2) residual with both feet's wrench (numpy lstsq over the
    null space of the base rows), to 1e-8 N*m and 1e-8 N (the planar model is Drake's to 1e-9)."""
    config, models, gait = powered
    dyn = models.dyn
    damping = joint_damping(config, np.ones(6, bool))
    s = gait.springs
    worst_tau, worst_f = 0.0, 0.0
    for p, name in ((1, "DSP1"), (2, "DSP2")):
        for i in gait.phase_slice(p)[::10]:
            q, v, a = gait.q[i], gait.v[i], gait.a[i]
            r0 = dyn.residual(q, v, a, np.zeros(6), {}, s.stiffness, s.rest_rad, None, damping=damping)
            G = np.hstack([dyn.foot_jacobian(q, leg).T for leg in ("left", "right")])  # (9, 6)
            F0, *_ = np.linalg.lstsq(G[:3], r0[:3], rcond=None)
            N = np.linalg.svd(G[:3])[2][3:].T  # the base rows' null space: the feet's internal force
            y, *_ = np.linalg.lstsq(G[3:] @ N, r0[3:] - G[3:] @ F0, rcond=None)
            F = F0 + N @ y
            tau = r0[3:] - G[3:] @ F
            d_tau = np.abs(tau - gait.tau[i])
            j = int(np.argmax(d_tau))
            assert d_tau[j] < 1e-8, (
                f"{name} t = {gait.time[i]:.3f} s, {JOINTS[j]}: torque off the least-norm by {d_tau[j]:.2e} N*m"
            )
            for k, leg in enumerate(("left", "right")):
                d_f = float(np.max(np.abs(F[3 * k : 3 * k + 3] - gait.wrench(leg)[i])))
                assert d_f < 1e-8, f"{name} t = {gait.time[i]:.3f} s: {leg} foot's wrench off by {d_f:.2e}"
                worst_f = max(worst_f, d_f)
            worst_tau = max(worst_tau, float(d_tau[j]))
    # the split is not a trivial one: both legs carry torque in double support
    for p, name in ((1, "DSP1"), (2, "DSP2")):
        idx = gait.phase_slice(p)
        for leg, cols in (("left", slice(0, 3)), ("right", slice(3, 6))):
            peak = float(np.max(np.abs(gait.tau[idx, cols])))
            assert peak > 1e-3, f"{name}: the {leg} leg's motors carry no torque ({peak:.1e} N*m)"


def test_the_evaluator_passes_the_powered_step(powered):
    """Every motor on in every phase, the swing hip and knee driven (torque above 1 mN*m), and
    the evaluator's checks (CoP in each sole between knots, friction, torque limits, clearance,
    periodicity) pass with the springs removed and every motor on."""
    from biped_drake.design.checks.evaluate import evaluate_gait

    config, models, gait = powered
    assert gait.powered.all(), f"motors off: {gait.powered}"
    assert all(k == 0.0 for k in gait.springs.stiffness.values()), gait.springs.stiffness
    ssp = gait.phase_slice(0)
    for col, joint in ((3, "right hip"), (4, "right knee")):
        peak = float(np.max(np.abs(gait.tau[ssp, col])))
        assert peak > 1e-3, f"SSP {joint}: the swing is not driven ({peak:.1e} N*m)"
    report = evaluate_gait(gait, config, dyn=models.dyn, mode="powered")
    assert report.feasible, f"evaluator: failing {report.failing_checks}; CoP {report.min_cop_margin_by_foot_m}"
    assert report.max_active_torque_Nm <= min(models.effort), f"peak torque {report.max_active_torque_Nm:.3f} N*m"


def test_swing_field_is_checked():
    from biped_drake.config import validate_config

    config = load_config(READING)
    config.optimization.swing = "free"
    with pytest.raises(ConfigError, match="optimization.swing"):
        validate_config(config)


def test_the_paper_procedure_refuses_a_powered_swing(tmp_path, capsys):
    """Section IV's procedure grids K and solves the passive swing phase by phase: the CLI names the
    field and the method that solves a powered swing, and writes nothing."""
    from biped_drake.cli import main

    rc = main(["optimize", "--config", str(READING), "--method", "paper", "--out", str(tmp_path)])
    err = capsys.readouterr().err
    assert rc != 0 and "optimization.swing" in err and "simultaneous" in err, (rc, err)
    assert not list(tmp_path.iterdir()), list(tmp_path.iterdir())
