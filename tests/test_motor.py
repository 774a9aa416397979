"""The motor drive (biped_drake.model.motor) against analytic DC-motor cases, and its energy balance over a
walking run checked against the plant's own actuation and joint rates. The compiled actuation against
the rule on floats: tests/test_fast_equals_reference.py."""

import dataclasses as dc

import numpy as np
import pytest
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource
from pydrake.trajectories import PiecewisePolynomial

from biped_drake.model.motor import QUANTITIES, MotorDrive, drive_quantities, supply_limited_torque


def _constants(m):
    return m.torque_constant_Nm_per_A * m.gear_ratio, m.winding_resistance_ohm, m.gearbox_efficiency


def _drive_outputs(motor, u, gain, w):
    """The MotorDrive System's ports for one joint at command u, gain and rate w."""
    builder = DiagramBuilder()
    drive = builder.AddSystem(MotorDrive(motor, v_index=[0], num_positions=1, num_velocities=1))
    for port, value in (("torque_command", [u]), ("enable", [gain]), ("plant_state", [0.0, w])):
        src = builder.AddSystem(ConstantVectorSource(np.array(value, float)))
        builder.Connect(src.get_output_port(), drive.GetInputPort(port))
    diagram = builder.Build()
    context = drive.GetMyContextFromRoot(diagram.CreateDefaultContext())
    log = drive.GetOutputPort("log").Eval(context)
    out = {name: log[k] for k, name in enumerate(QUANTITIES)}
    out["actuation"] = drive.GetOutputPort("actuation").Eval(context)[0]
    return out


def test_stall_current_and_torque(config):
    m = config.motor
    kN, R, eta = _constants(m)
    out = _drive_outputs(m, 100.0, 1.0, 0.0)  # far more than the motor can give, at rest
    assert out["saturated"] == 1.0
    assert out["current"] == pytest.approx(m.supply_voltage_V / R, rel=1e-12), "stall current V/R"
    assert out["voltage"] == pytest.approx(m.supply_voltage_V, rel=1e-12)
    # the AX-12A's published stall: 1.5 N*m at 1.5 A (config.py MotorParams)
    assert out["joint_torque"] == pytest.approx(eta * kN * m.supply_voltage_V / R, rel=1e-12)
    assert out["joint_torque"] == pytest.approx(1.5, rel=2e-3), "datasheet stall torque"
    assert out["current"] == pytest.approx(1.5, rel=1e-12), "datasheet stall current"


def test_no_load_speed(config):
    m = config.motor
    kN, R, eta = _constants(m)
    w0 = m.supply_voltage_V / kN  # rad/s at the joint
    assert w0 * 60 / (2 * np.pi) == pytest.approx(59.0, rel=2e-3), "datasheet no-load speed 59 rpm"
    at = _drive_outputs(m, 100.0, 1.0, w0)
    assert abs(at["joint_torque"]) < 1e-12 and abs(at["current"]) < 1e-12, "no torque at the no-load speed"
    below = _drive_outputs(m, 100.0, 1.0, 0.5 * w0)  # the torque-speed line halfway: half the stall torque
    assert below["joint_torque"] == pytest.approx(0.5 * eta * kN * m.supply_voltage_V / R, rel=1e-12)


def test_zero_current_when_disabled(config):
    for w in (-3.0, 0.0, 2.0):
        out = _drive_outputs(config.motor, 0.0, 0.0, w)
        assert out["current"] == 0.0 and out["supply_power"] == 0.0 and out["joint_torque"] == 0.0, f"w = {w}"
        assert out["actuation"] == 0.0 and out["voltage"] == 0.0, f"w = {w}"


def test_short_brake_when_disabled(config):
    """off_state short: a disabled driver shorts its winding: V = 0, i = -k N w / R, the joint damped
    by (k N)^2 / R (through the plant's joint damping), nothing drawn from the supply."""
    from biped_drake.config import joint_damping

    m = dc.replace(config.motor, off_state="short")
    kN, R, _ = _constants(m)
    out = _drive_outputs(m, 0.0, 0.0, 2.0)
    assert out["voltage"] == 0.0 and out["supply_power"] == 0.0
    assert out["current"] == pytest.approx(-kN * 2.0 / R, rel=1e-12)
    assert out["joint_torque"] == pytest.approx(-(kN**2) / R * 2.0, rel=1e-12)
    assert out["copper_loss"] == pytest.approx(-out["joint_power"], rel=1e-12), "the brake's power heats the winding"
    assert out["actuation"] == 0.0
    c = dc.replace(config, motor=m)
    assert joint_damping(c, False) == pytest.approx(config.robot.joint_damping_Nms_per_rad + kN**2 / R, rel=1e-12)
    assert joint_damping(config, False) == config.robot.joint_damping_Nms_per_rad, "open circuit: mechanical only"


def test_back_emf_damping_at_zero_volts(config):
    m = dc.replace(config.motor, gearbox_efficiency=1.0)  # an ideal gear: zero command is zero volts
    kN, R, _ = _constants(m)
    assert m.back_emf_damping_Nms_per_rad == pytest.approx(kN**2 / R, rel=1e-12)
    out = _drive_outputs(m, 0.0, 1.0, 2.0)
    assert out["voltage"] == pytest.approx(0.0, abs=1e-12), "zero command is a shorted winding"
    assert out["joint_torque"] / 2.0 == pytest.approx(-(kN**2) / R, rel=1e-12), "(k_e N)^2 / R"
    assert out["actuation"] == 0.0, "the damping is the plant's joint damping, not explicit actuation"
    compensated = dc.replace(m, back_emf_compensated=True)
    assert _drive_outputs(compensated, 0.0, 1.0, 2.0)["joint_torque"] == 0.0


def test_drive_types(config):
    m = config.motor
    tau = np.array([0.3, 0.3, -0.2])
    w = np.array([1.0, -4.0, 3.0])  # driving, braking hard, braking
    g = np.ones(3)
    q = {d: drive_quantities(tau, w, g, dc.replace(m, drive=d)) for d in ("pwm", "pwm_regenerative", "linear")}
    vi = q["pwm"]["voltage"] * q["pwm"]["current"]
    assert np.allclose(q["pwm_regenerative"]["supply_power"], vi)
    assert np.allclose(q["pwm"]["supply_power"], np.maximum(vi, 0))
    assert np.allclose(q["linear"]["supply_power"], m.supply_voltage_V * np.abs(q["pwm"]["current"]))
    for d, x in q.items():
        assert np.all(x["gear_loss"] >= -1e-15), f"{d}: the gear made power"
        assert np.all(x["drive_loss"] >= -1e-15) or d == "pwm_regenerative", f"{d}: the drive made power"
    u, cut = supply_limited_torque(np.array([0.2]), np.array([0.0]), np.array([1.0]), m)
    assert not cut[0] and u[0] == 0.2


def test_energy_balance_over_a_walking_run(config, warm_gait):
    """Supply energy = copper loss + mechanical work at the joints + gear loss + drive loss, with the
    mechanical work taken from the plant's side: its actuation input less the driver damping it
    applies (g b_e w), times its joint rates."""
    from biped_drake.analysis.metrics import integrate
    from biped_drake.analysis.walk import run_walking

    walk = run_walking(warm_gait, config, mode="semi-active", steps=1, rest_s=0.0)
    assert not walk.run.fell, walk.run.fall
    log = walk.log
    d, t = log.drive, log.times
    from biped_drake.config import driver_damping_gain

    b_e = config.motor.back_emf_damping_Nms_per_rad
    plant_tau = log.plant_actuation - b_e * driver_damping_gain(config.motor, log.gains) * log.joint_v
    assert np.allclose(plant_tau, d.joint_torque, atol=1e-12), "drive's joint torque vs the plant's"
    supply = float(integrate(t, d.supply_power.sum(axis=1)))
    assert supply > 0.5, f"supply energy {supply:.3f} J over one step"
    for k, name in enumerate(log.joint_names):
        s = float(integrate(t, d.supply_power[:, k]))
        parts = {x: float(integrate(t, getattr(d, x)[:, k])) for x in ("copper_loss", "gear_loss", "drive_loss")}
        parts["joint work"] = float(integrate(t, plant_tau[:, k] * log.joint_v[:, k]))
        assert abs(s - sum(parts.values())) <= 1e-6 * supply, f"{name}: supply {s:.9f} J vs {parts}"
        assert parts["copper_loss"] >= 0 and parts["gear_loss"] >= -1e-12 and parts["drive_loss"] >= -1e-12, name


def _spin_down(config, mu: float, v0, duration_s: float):
    """Joint rates after `duration_s` of the pelvis-held robot (no floor contact, no motor input),
    started at rates v0, with gear friction mu (N*m); and the mass matrix at the start."""
    from pydrake.systems.analysis import Simulator

    from biped_drake.model.plant import AddBipedMultibody

    c = dc.replace(config, robot=dc.replace(config.robot, gear_coulomb_friction_Nm=mu, joint_damping_Nms_per_rad=0.0))
    builder = DiagramBuilder()
    h = AddBipedMultibody(builder, c, dim="fixed", springs="none", pelvis_height_m=1.0)
    plant = h.plant
    assert h.gear_friction == (mu > 0)
    ports = [plant.get_actuation_input_port()] + ([plant.get_desired_state_input_port(h.model)] if mu > 0 else [])
    for port in ports:
        builder.Connect(builder.AddSystem(ConstantVectorSource(np.zeros(port.size()))).get_output_port(), port)
    simulator = Simulator(builder.Build())
    context = plant.GetMyContextFromRoot(simulator.get_mutable_context())
    plant.SetVelocities(context, v0)
    M = plant.CalcMassMatrix(context)
    simulator.AdvanceTo(duration_s)
    return plant.GetVelocities(context), M, h


def test_gear_friction_is_coulomb_friction(config):
    """Dry gear friction mu on every joint changes the joint rates by -M^-1 mu sign(v) dt, against
    the same motion without it (a second method: the mass matrix). mu is small enough that no joint
    stops within dt."""
    rng = np.random.default_rng(0)
    v0 = rng.uniform(1.0, 3.0, 12) * rng.choice([-1.0, 1.0], 12)
    mu, dt = 1e-4, 5e-3
    with_friction, M, h = _spin_down(config, mu, v0, dt)
    without, _, _ = _spin_down(config, 0.0, v0, dt)
    expected = -np.linalg.solve(M, mu * np.sign(v0)) * dt
    err = np.abs(with_friction - without - expected)
    worst = int(np.argmax(err))
    assert err[worst] <= 0.02 * np.max(np.abs(expected)), (
        f"{h.joint_names[worst]}: rate change {with_friction[worst] - without[worst]:.3e} rad/s from gear friction, "
        f"-M^-1 mu sign(v) dt = {expected[worst]:.3e}"
    )


def test_gear_friction_over_a_walking_run(config, warm_gait):
    """With gear friction the plant's net actuation is the drive's actuation plus a friction torque
    of at most mu that never does positive work; supply = copper + gear + drive losses + the net
    work at the joints + the friction loss, per joint, within 1e-6 of the supply energy."""
    from biped_drake.analysis.metrics import integrate
    from biped_drake.analysis.walk import run_walking
    from biped_drake.config import driver_damping_gain

    mu = 0.015
    c = dc.replace(config, robot=dc.replace(config.robot, gear_coulomb_friction_Nm=mu))
    walk = run_walking(warm_gait, c, mode="semi-active", steps=1, rest_s=0.0)
    assert not walk.run.fell, walk.run.fall
    log = walk.log
    f, w, t, d = log.gear_friction_torque, log.joint_v, log.times, log.drive
    assert np.max(np.abs(f)) <= mu * (1 + 1e-9), f"friction torque {np.max(np.abs(f)):.5f} N*m above mu = {mu}"
    assert np.max(np.abs(f)) >= 0.99 * mu, "the gears never slid"
    assert np.all(f * w <= 1e-9), f"gear friction made power: {np.max(f * w):.3e} W"
    assert walk.metrics.gear_friction_loss_J > 0
    b_e = config.motor.back_emf_damping_Nms_per_rad
    motor_tau = log.plant_actuation - b_e * driver_damping_gain(config.motor, log.gains) * w
    supply = float(integrate(t, d.supply_power.sum(axis=1)))
    for k, name in enumerate(log.joint_names):
        s = float(integrate(t, d.supply_power[:, k]))
        parts = {x: float(integrate(t, getattr(d, x)[:, k])) for x in ("copper_loss", "gear_loss", "drive_loss")}
        parts["net joint work"] = float(integrate(t, (motor_tau[:, k] + f[:, k]) * w[:, k]))
        parts["friction loss"] = float(integrate(t, -f[:, k] * w[:, k]))
        assert abs(s - sum(parts.values())) <= 1e-6 * supply, f"{name}: supply {s:.9f} J vs {parts}"


def test_lines_rule_only_where_it_is_the_rule(config):
    """A torque limit above the stall torque (the supply's limit jumps at w = 0 there, the gear's
    efficiency changing with the power's direction), no limit, or a gain outside [0, 1] keeps the
    drive's own rule, fed the trajectory."""
    from biped_drake.model.motor import lines_rule_holds
    from biped_drake.sim.schedule import held_at_steps

    enable = held_at_steps(np.array([[0.0, 1.0], [0.5, 0.2]]), 1e-3)
    assert lines_rule_holds(config.motor, enable, [1.47, 1.47])
    for limit in ([2.0, 1.47], [np.inf, np.inf]):
        assert not lines_rule_holds(config.motor, enable, limit)
    assert not lines_rule_holds(config.motor, held_at_steps(np.array([[1.5, 1.0]]), 1e-3), [1.47, 1.47])
    ramp = PiecewisePolynomial.FirstOrderHold([0.0, 1.0], np.array([[0.0, 1.0]]))
    assert not lines_rule_holds(config.motor, ramp, [1.47])
    drive = MotorDrive(
        config.motor, v_index=[0, 1], num_positions=2, num_velocities=2, effort_limits=[2.0, 2.0], enable=enable
    )
    assert drive.HasOutputPort("enable") and not drive.HasInputPort("enable")
