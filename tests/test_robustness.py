"""Model error reaches the plant and only the plant: a deviation of ones is the nominal walk to the
bit, the walk's feet carry a heavier pelvis, its plant has the scaled springs; the Monte Carlo is
reproducible by seed."""

import dataclasses as dc

import numpy as np

from biped_drake.analysis.walk import run_walking
from biped_drake.sim.deviation import BODIES, RobotDeviation, sample_deviation


def test_a_deviation_of_ones_is_the_nominal_walk(config, warm_gait):
    nominal = run_walking(warm_gait, config, mode="semi-active", steps=1, rest_s=0.0)
    same = RobotDeviation(
        config=config, mass_scale={b: 1.0 for b in BODIES}, spring_scale={"knee": 1.0}, joint_error_rad=np.zeros(6)
    )
    walk = run_walking(warm_gait, config, mode="semi-active", steps=1, rest_s=0.0, deviation=same)
    assert np.array_equal(nominal.log.q, walk.log.q), "a deviation of ones changed the walk"
    assert walk.metrics.electrical_energy_J == nominal.metrics.electrical_energy_J


def test_the_plant_gets_the_deviation(config, warm_gait):
    """What the walk's own plant had, not what the deviation's helper would set: the feet carry
    the heavier pelvis's weight (the mean of the logged vertical contact forces over a step, N,
    against the nominal walk's), the plant's knee springs are half as stiff (its RevoluteSpring
    force elements), and the joints start off by the error."""
    from pydrake.multibody.tree import ForceElementIndex, RevoluteSpring

    heavy = RobotDeviation(
        config=config, mass_scale={"pelvis": 2.0}, spring_scale={"knee": 0.5}, joint_error_rad=np.full(6, 0.01)
    )
    deviated = run_walking(warm_gait, config, mode="semi-active", steps=1, rest_s=0.0, deviation=heavy)
    log, bd = deviated.log, deviated.diagram
    nominal = run_walking(warm_gait, config, mode="semi-active", steps=1, rest_s=0.0).log
    plant = bd.handles.plant
    pelvis = plant.GetBodyByName("pelvis", bd.handles.model).default_mass()
    g = float(np.linalg.norm(plant.gravity_field().gravity_vector()))
    load = lambda walk: float(np.mean(walk.feet[:, 2] + walk.feet[:, 8]))  # left and right f_z, N
    extra = (load(log) - load(nominal)) / (pelvis * g)
    assert abs(extra - 1.0) < 0.05, f"the feet carry {extra:.3f} of the added pelvis weight, not all of it"
    k, rest = warm_gait.springs.stiffness["knee"], warm_gait.springs.rest_rad["knee"]
    springs = [plant.get_force_element(ForceElementIndex(i)) for i in range(plant.num_force_elements())]
    knees = [s for s in springs if isinstance(s, RevoluteSpring) and s.joint().name().endswith("_knee")]
    assert len(knees) == 2 and all(s.default_stiffness() == 0.5 * k for s in knees), "the plant's knee springs"
    knee = [i for i, n in enumerate(log.joint_names) if n.endswith("_knee")]
    expected = 0.5 * k * (log.joint_q[:, knee] - rest)  # the log's sign: K (theta - rest), eq. (2)
    assert np.allclose(log.spring_torque[:, knee], expected, atol=1e-12), "the logged knee springs"
    start = log.joint_q[0] - nominal.joint_q[0]
    assert np.allclose(start, 0.01, atol=1e-12), f"the joints' start error: {start}"


def test_samples_are_reproducible_and_within_the_fraction(config):
    a = sample_deviation(config, 0.1, np.random.default_rng([0, 3]), num_joints=6)
    b = sample_deviation(config, 0.1, np.random.default_rng([0, 3]), num_joints=6)
    assert a.mass_scale == b.mass_scale and np.array_equal(a.joint_error_rad, b.joint_error_rad)
    assert all(0.9 <= s <= 1.1 for s in a.mass_scale.values()), a.mass_scale
    ratio = a.config.robot.joint_damping_Nms_per_rad / config.robot.joint_damping_Nms_per_rad
    assert 0.9 <= ratio <= 1.1 and ratio != 1.0
    assert dc.replace(a.config, robot=config.robot, motor=config.motor, foot=config.foot) == config, (
        "a sample changed more than the robot, motor and foot"
    )


def test_sensor_noise_reaches_the_controller_only(config, warm_gait):
    """With encoder noise the controller measures the plant's state plus the noise, drawn with its
    stated deviations on the actuated joints only; the drive (physics) keeps the true rates."""
    import pytest

    from biped_drake.sim.deviation import RobotDeviation
    from biped_drake.sim.walking import simulate_walking

    deviation = RobotDeviation(config=config, angle_noise_rad=0.002, rate_noise_rad_per_s=0.05, noise_seed=(7,))
    log, run, bd = simulate_walking(warm_gait, config, steps=1, deviation=deviation, rest_s=0.0)
    assert not run.fell, run.fall
    h = bd.handles
    trajectory = deviation.sensor_noise(h, duration_s=1.5, time_step_s=config.simulation.time_step_s)
    rows = np.array([trajectory.value(t).ravel() for t in np.arange(0.0, 1.5, 1e-3)])
    qi, vi = h.actuated_position_indices(), h.plant.num_positions() + h.actuated_velocity_indices()
    assert np.std(rows[:, qi]) == pytest.approx(0.002, rel=0.05), "angle noise deviation"
    assert np.std(rows[:, vi]) == pytest.approx(0.05, rel=0.05), "rate noise deviation"
    others = np.setdiff1d(np.arange(rows.shape[1]), np.r_[qi, vi])
    assert np.all(rows[:, others] == 0.0), "noise on a state the encoders do not measure"
    context = bd.diagram.CreateDefaultContext()
    context.SetTime(0.5)
    x = h.plant.GetPositionsAndVelocities(bd.plant_context(context))
    measured = bd.diagram.GetSubsystemByName("measured_state")
    seen = measured.get_output_port().Eval(measured.GetMyContextFromRoot(context))
    assert np.allclose(seen - x, trajectory.value(0.5).ravel(), atol=1e-15), "controller's state = plant + noise"
    drive = bd.drive
    rates = drive.GetOutputPort("command_gain_rate").Eval(drive.GetMyContextFromRoot(context))[-len(vi) :]
    assert np.array_equal(rates, x[vi]), "the drive's joint rates are the true ones"
    nominal, _, _ = simulate_walking(warm_gait, config, steps=1, rest_s=0.0)
    assert not np.array_equal(nominal.q, log.q), "the noise changed nothing"


def test_stance_ankle_balance_is_its_rule(config, warm_gait):
    """The step-to-step correction on a robot that never advances (a fixed measured state): at each
    step's start the bias grows by K L (L the Gait's advance per step) up to its limit, and in SSP it
    is the stance (active) leg's ankle pitch torque; zero at every other joint and in double support."""
    from pydrake.systems.analysis import Simulator

    from biped_drake.model.plant import make_biped_plant
    from biped_drake.sim.balance import StanceAnkleBalance, forward_position_index
    from biped_drake.sim.walking import gait_timing

    h = make_biped_plant(config, dim="sagittal", springs="none")
    assert forward_position_index(h) == 0, "sagittal: the planar joint's first coordinate"
    h3 = make_biped_plant(config, dim="3d", springs="none")
    assert forward_position_index(h3) == 5, "3D: the floating base's y"
    timing = gait_timing(warm_gait, config.timing.step_length_m)
    K, limit, dt = 2.0, 0.2, config.simulation.time_step_s
    system = StanceAnkleBalance(h, warm_gait, timing, num_steps=4, gain_Nm_per_m=K, limit_Nm=limit, time_step_s=dt)
    simulator = Simulator(system)
    context = simulator.get_mutable_context()
    system.GetInputPort("plant_state").FixValue(context, np.zeros(h.plant.num_positions() + h.plant.num_velocities()))
    L = float(warm_gait.q[-1, 0] - warm_gait.q[0, 0])
    names = list(h.joint_names)
    T, ssp = timing.step_duration_s, timing.t3_s - timing.t1_s
    for k, leg in enumerate(("left", "right", "left", "right")):
        simulator.AdvanceTo(k * T + 0.5 * ssp)
        out = system.GetOutputPort("torque").Eval(context)
        expected = np.zeros(len(names))
        expected[names.index(f"{leg}_ankle_pitch")] = min(k * K * L, limit)
        assert np.allclose(out, expected, atol=1e-12), f"step {k} SSP ({leg} stance): {out} against {expected}"
        simulator.AdvanceTo(k * T + ssp + 0.1)  # DSP1
        assert not np.any(system.GetOutputPort("torque").Eval(context)), f"step {k}: a balance torque in DSP1"


def test_stance_ankle_balance_is_for_the_semi_active_robot_unless_asked(config, warm_gait):
    """The powered robot walks without the step-to-step correction by default (its tracked swing
    leg sets its step; docs/results.md); `controller.step_advance_powered` puts it back."""
    import dataclasses as dc

    from biped_drake.sim.walking import gait_timing, stance_balance

    timing = gait_timing(warm_gait, config.timing.step_length_m)
    assert config.controller.step_advance_gain_Nm_per_m > 0, "the default config has the balance"
    assert stance_balance(warm_gait, config, timing, 4, "semi-active") is not None, "semi-active: no balance"
    assert stance_balance(warm_gait, config, timing, 4, "powered") is None, "powered: the balance is on"
    both = dc.replace(config, controller=dc.replace(config.controller, step_advance_powered=True))
    assert stance_balance(warm_gait, both, timing, 4, "powered") is not None, "step_advance_powered ignored"
