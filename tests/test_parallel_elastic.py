"""The parallel-elastic powered robot (design.optimizer.parallel_elastic): its fitted springs against a second
method (the inverse dynamics of design.checks.energy) and against their neighbours, and its walk with
every motor on."""

import numpy as np
import pytest


@pytest.fixture(scope="module")
def fitted(config, warm_gait):
    from biped_drake.design.optimizer.parallel_elastic import parallel_elastic_springs

    return parallel_elastic_springs(warm_gait, config)


def _J(gait, config, springs):
    from biped_drake.design.checks.energy import step_energy
    from biped_drake.design.optimizer.parallel_elastic import parallel_elastic_gait

    return step_energy(parallel_elastic_gait(gait, config, springs), config, mode="semi-active")


def test_the_fit_is_the_inverse_dynamics_effort(config, warm_gait, fitted):
    """The J the least squares reports (sum over kinds) is the designed step's int |u|^2 dt that
    `step_energy` gets from eq. (2) with those springs and every driver on, and its commands are
    the Gait's own (the model residual)."""
    springs, fit = fitted
    energy = _J(warm_gait, config, springs)
    J_fit = sum(f["J_with"] for f in fit.values())
    assert energy["model_residual_Nm"] < 1e-9, (
        f"the parallel-elastic commands are not eq. (2)'s: {energy['model_residual_Nm']:.2e}"
    )
    assert abs(J_fit - energy["J_tau"]) < 1e-9 * energy["J_tau"], (
        f"fit J {J_fit} against step_energy's {energy['J_tau']}"
    )


def test_the_fitted_springs_are_a_least_effort_point(config, warm_gait, fitted):
    """Moving any kind's stiffness or rest angle from the fit, by 2 % or 0.02 rad each way, raises J
    (a fit inside its stiffness bounds is the unconstrained minimum), and no spring is worse than
    none at all."""
    import dataclasses as dc

    springs, fit = fitted
    J0 = _J(warm_gait, config, springs)["J_tau"]
    for kind in springs.stiffness:
        for field, step in (("stiffness", 0.02 * springs.stiffness[kind]), ("rest_rad", 0.02)):
            for sign in (-1, 1):
                moved = dict(getattr(springs, field))
                moved[kind] += sign * step
                J = _J(warm_gait, config, dc.replace(springs, **{field: moved}))["J_tau"]
                assert J > J0, f"{kind} {field} {'-' if sign < 0 else '+'}{step:.3g}: J {J} <= the fit's {J0}"
        assert fit[kind]["J_with"] <= fit[kind]["J_without"] + 1e-12, f"{kind}: the spring raises J"


def test_the_parallel_elastic_robot_walks_with_every_motor_on(config, warm_gait, fitted):
    """One step (SSP, DSP1, DSP2) in semi-active mode: its selector keeps all six motors on in every phase (the Gait
    powers every joint), the plant carries the fitted springs, and it does not fall."""
    from biped_drake.analysis.walk import run_walking
    from biped_drake.design.optimizer.parallel_elastic import parallel_elastic_gait

    springs, _ = fitted
    gait = parallel_elastic_gait(warm_gait, config, springs)
    walk = run_walking(gait, config, mode="semi-active", steps=1)
    assert not walk.run.fell, f"the parallel-elastic robot fell: {walk.run.fall}"
    on = walk.metrics.motors_on_per_phase
    assert on == {"SSP": 6, "DSP1": 6, "DSP2": 6}, on
    assert np.any(np.abs(walk.log.spring_torque) > 1e-3), "no spring torque in the walk"


def test_the_balance_is_off_on_a_gait_that_powers_every_joint(config, warm_gait, fitted):
    """The step-to-step balance is the semi-active robot's: a Gait with every motor on walks without
    it in either mode, as the powered robot does (`controller.step_advance_powered` off)."""
    from biped_drake.design.optimizer.parallel_elastic import parallel_elastic_gait
    from biped_drake.sim.walking import gait_timing, stance_balance

    gait = parallel_elastic_gait(warm_gait, config, fitted[0])
    timing = gait_timing(gait, config.timing.step_length_m)
    assert stance_balance(gait, config, timing, 4, "semi-active") is None, "balance on a robot with every motor on"
    assert stance_balance(warm_gait, config, timing, 4, "semi-active") is not None, (
        "no balance on the semi-active robot"
    )
