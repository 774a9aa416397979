"""The hardware effects of docs/energy.md's study (benchmarks/hardware_effects.py) against cases
with an answer known in advance: the joint sensors' calibration offsets, the gear's backlash (a
dead zone on the PD's position error) and an enabled driver's standby draw."""

import dataclasses as dc

import numpy as np
import pytest

from biped_drake.choices import joint_kind
from biped_drake.config import LEG_JOINTS, LEGS
from biped_drake.model.motor import drive_quantities
from biped_drake.sim.control import PdFeedforwardController, sensor_offsets_rad


def _controller_torque(kp, kd, band, x, xd, ff, q_index):
    nq = nv = len(x) // 2
    controller = PdFeedforwardController(
        kp=kp, kd=kd, q_index=q_index, v_index=q_index, num_positions=nq, num_velocities=nv, dead_band_rad=band
    )
    context = controller.CreateDefaultContext()
    controller.GetInputPort("plant_state").FixValue(context, x)
    controller.GetInputPort("desired_state").FixValue(context, xd)
    controller.GetInputPort("feedforward_torque").FixValue(context, ff)
    return controller.GetOutputPort("torque").Eval(context)


def test_backlash_gives_no_position_torque_inside_its_band_and_kp_beyond_it():
    """Inside the band (|e| <= half of it) the PD's position term is 0, the rate term and the
    feedforward pass; beyond it the torque is Kp (|e| - half band) sign(e); a band of 0 is the
    plain PD to the last bit."""
    rng = np.random.default_rng(3)
    nq, n = 9, 6
    q_index = np.arange(3, 9)
    kp, kd = rng.uniform(1, 20, n), rng.uniform(0.01, 1, n)
    band = np.deg2rad(1.0)  # half of a 2 deg backlash
    x = rng.normal(size=2 * nq)
    ff = rng.normal(size=n)
    v_error = rng.normal(size=n)
    inside = rng.uniform(-0.99, 0.99, n) * band
    outside = np.sign(rng.normal(size=n)) * band * rng.uniform(1.5, 20.0, n)
    for label, e in (("inside", inside), ("outside", outside)):
        xd = np.concatenate([x[q_index] + e, x[nq + q_index] + v_error])
        tau = _controller_torque(kp, kd, band, x, xd, ff, q_index)
        expected = ff + kd * v_error + kp * np.sign(e) * np.maximum(np.abs(e) - band, 0.0)
        for j in range(n):
            assert tau[j] == pytest.approx(expected[j], abs=1e-12), (
                f"joint {j}, error {label} the band ({e[j]:+.4f} rad, half band {band:.4f}): "
                f"{tau[j]:.6f} N*m, expected {expected[j]:.6f}"
            )
        if label == "inside":
            plain = _controller_torque(kp, kd, 0.0, x, xd, ff, q_index)
            assert np.all(np.abs(plain - tau) > 0.5 * kp * np.abs(e)), "the band took no torque away"
    xd = np.concatenate([x[q_index] + outside, x[nq + q_index] + v_error])
    plain = _controller_torque(kp, kd, 0.0, x, xd, ff, q_index)
    np.testing.assert_allclose(plain, ff + kp * outside + kd * v_error, atol=1e-14, err_msg="band 0: not the plain PD")
    kw = dict(kp=kp, kd=kd, q_index=q_index, v_index=q_index, num_positions=nq, num_velocities=nq)
    names = lambda d: {s.get_name() for s in d.GetSystems()}  # noqa: E731
    assert "backlash_band" not in names(PdFeedforwardController(**kw)), "band 0 built the dead zone"
    assert "backlash_band" in names(PdFeedforwardController(**kw, dead_band_rad=band))
    with pytest.raises(ValueError, match="dead_band_rad"):
        _controller_torque(kp, kd, -0.1, x, xd, ff, q_index)


def test_sensor_offsets_are_seeded_signs_of_one_magnitude(config):
    names = [f"{leg}_{kind}" for leg in LEGS for kind in LEG_JOINTS]
    assert not sensor_offsets_rad(config, names).any(), "the default config has offsets"
    c = dc.replace(config, robot=dc.replace(config.robot, sensor_offset_deg=2.0, sensor_offset_seed=5))
    full = sensor_offsets_rad(c, names)
    np.testing.assert_allclose(np.abs(full), np.deg2rad(2.0), rtol=1e-15, err_msg="a joint's offset is not 2 deg")
    assert {-1.0, 1.0} <= set(np.sign(full)), f"seed 5 gave one sign to all 12 joints: {np.sign(full)}"
    pitch = [n for n in names if joint_kind(n) in ("hip_pitch", "knee", "ankle_pitch")]
    by_name = dict(zip(names, full))
    np.testing.assert_array_equal(
        sensor_offsets_rad(c, pitch), [by_name[n] for n in pitch], "a joint's offset depends on the joints listed"
    )
    other = dc.replace(c, robot=dc.replace(c.robot, sensor_offset_seed=6))
    assert (sensor_offsets_rad(other, names) != full).any(), "seeds 5 and 6 gave the same signs"


def test_standby_draw_is_the_supply_voltage_times_its_current_while_enabled(config):
    """Only the supply (and so the drive loss) changes, by V_supply x I_standby where the driver
    is on; nothing where it is off; copper, current and joint power stay; the balance holds."""
    rng = np.random.default_rng(4)
    tau, w = rng.normal(0, 0.5, (50, 6)), rng.normal(0, 2.0, (50, 6))
    gain = (rng.uniform(size=(50, 6)) > 0.4).astype(float)
    base = drive_quantities(tau, w, gain, config.motor)
    motor = dc.replace(config.motor, standby_current_A=0.05)
    with_standby = drive_quantities(tau, w, gain, motor)
    extra = with_standby["supply_power"] - base["supply_power"]
    np.testing.assert_allclose(extra[gain > 0], 12.0 * 0.05, rtol=1e-12, err_msg="enabled: not 0.6 W more")
    np.testing.assert_array_equal(extra[gain == 0], 0.0, "a disabled driver drew standby power")
    for name in ("current", "voltage", "copper_loss", "joint_power", "gear_loss"):
        np.testing.assert_array_equal(with_standby[name], base[name], f"standby changed the {name}")
    q = with_standby
    balance = q["copper_loss"] + q["joint_power"] + q["gear_loss"] + q["drive_loss"]
    np.testing.assert_allclose(q["supply_power"], balance, atol=1e-12, err_msg="energy balance")


def test_calibration_offsets_on_a_standing_robot_give_the_predicted_pd_torque(config, postures):
    """Powered, both feet flat (posture 1, sagittal, no springs), every joint sensor offset by
    +-1 deg. With the feet fixed the six joint angles move only with the pelvis's 3 DOF (columns
    A of the null space of the feet's planar Jacobian). At rest the PD springs (Kp) then settle
    where their energy is least: the joint PD torque is -Kp (delta + A dP), dP = -(A^T Kp A)^-1
    A^T Kp delta, the Kp-weighted part of the offsets the chain cannot follow. Gravity's own
    stiffness (about m g / h = 60 N/m at the pelvis, against some 6000 N/m from the PD) is
    neglected: the bound is 5 % of |Kp delta|. The naive -Kp delta (the offsets fought in full,
    no chain) is outside that bound, and without the offsets the PD torque is 0."""
    from pydrake.multibody.tree import JacobianWrtVariable

    from biped_drake.model.postures import posture_to_q
    from biped_drake.model.statics import static_feedforward
    from biped_drake.sim.control import ConstantReference
    from biped_drake.sim.diagram import build_biped_diagram, make_simulator

    c = dc.replace(config, robot=dc.replace(config.robot, sensor_offset_deg=1.0, sensor_offset_seed=0))

    def stand(cfg):
        refs = {}

        def make_reference(handles):
            q0 = posture_to_q(handles, postures.by_index[1])
            u, _, _ = static_feedforward(handles, q0, springs=None)
            refs.update(q0=q0, u=u)
            return ConstantReference(q0[handles.actuated_position_indices()], u)

        bd = build_biped_diagram(
            cfg, dim="sagittal", springs="none", mode="powered", make_reference=make_reference, num_steps=0
        )
        simulator = make_simulator(bd, refs["q0"], config=cfg)
        simulator.AdvanceTo(2.0)
        u_end = bd.actuation_logger.FindLog(simulator.get_context()).data()[:, -1]
        return bd, refs, u_end - refs["u"]

    bd, refs, pd = stand(c)
    handles = bd.handles
    plant = handles.plant
    names = handles.joint_names
    delta = sensor_offsets_rad(c, names)
    kp = np.array([c.controller.kp_Nm_per_rad.as_dict()[joint_kind(n)] for n in names])
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, refs["q0"])
    rows = []
    for leg in LEGS:
        foot = plant.GetBodyByName(f"{leg}_foot", handles.model).body_frame()
        J = plant.CalcJacobianSpatialVelocity(
            context, JacobianWrtVariable.kV, foot, np.zeros(3), plant.world_frame(), plant.world_frame()
        )
        rows.append(J[[0, 4, 5]])  # the sagittal plane's pitch rate (about x) and y, z velocities
    Jc = np.vstack(rows)
    _, s, vt = np.linalg.svd(Jc)
    null = vt[np.sum(s > 1e-9 * s[0]) :].T
    assert null.shape[1] == 3, f"the feet leave {null.shape[1]} DOF, not the pelvis's 3"
    A = null[handles.actuated_velocity_indices()]
    K = np.diag(kp)
    dP = -np.linalg.solve(A.T @ K @ A, A.T @ K @ delta)
    predicted = -K @ (delta + A @ dP)
    bound = 0.05 * np.linalg.norm(K @ delta)
    for j, name in enumerate(names):
        assert abs(pd[j] - predicted[j]) <= bound, (
            f"{name}: steady PD torque {pd[j]:+.5f} N*m, predicted {predicted[j]:+.5f} (bound {bound:.5f}), "
            f"offset {np.rad2deg(delta[j]):+.1f} deg"
        )
    assert np.linalg.norm(pd - (-K @ delta)) > 2 * bound, "the chain absorbed none of the offsets"
    _, _, calibrated = stand(config)
    assert np.max(np.abs(calibrated)) < 0.05 * bound, f"no offsets, yet PD torque {calibrated} N*m"
