"""GaitSchedule, SemiActiveSelector and PdFeedforwardController, evaluated as Drake systems."""

import numpy as np
import pytest

from biped_drake.sim.control import (
    ConstantReference,
    PdFeedforwardController,
    SelectorSchedule,
    SemiActiveSelector,
    handover_gains,
)
from biped_drake.sim.schedule import BOTH, LEFT, RIGHT, GaitSchedule, Phase

LEGS12 = np.array([0] * 6 + [1] * 6)


def eval_schedule(schedule, t):
    context = schedule.CreateDefaultContext()
    context.SetTime(t)
    return tuple(
        schedule.GetOutputPort(n).Eval(context)[0] for n in ("fsm", "active_leg", "step_index", "time_in_step")
    )


@pytest.mark.parametrize(
    "t, phase, leg, step",
    [
        (0.0, Phase.SSP, LEFT, 0),
        (0.25, Phase.SSP, LEFT, 0),
        (0.5, Phase.DSP1, LEFT, 0),
        (0.75, Phase.DSP1, LEFT, 0),
        (1.0, Phase.DSP2, RIGHT, 0),  # control passes to the front (right) leg at t4
        (1.25, Phase.DSP2, RIGHT, 0),
        (1.5, Phase.SSP, RIGHT, 1),  # posture 5 = posture 1 with the legs exchanged
        (2.0, Phase.DSP1, RIGHT, 1),
        (2.5, Phase.DSP2, LEFT, 1),
        (3.0, Phase.SSP, LEFT, 2),
        (4.5, Phase.STAND, BOTH, 3),  # after the last step
    ],
)
def test_schedule_phases(config, t, phase, leg, step):
    schedule = GaitSchedule(config.timing, num_steps=3, first_leg="left")
    fsm, active, k, tau = eval_schedule(schedule, t)
    assert (fsm, active, k) == (phase, leg, step), f"t = {t} s"
    if phase != Phase.STAND:
        assert tau == pytest.approx(t - 1.5 * step, abs=1e-12), f"t = {t} s: time in step"


def test_schedule_legs_swap_every_step(config):
    schedule = GaitSchedule(config.timing, num_steps=6, first_leg="right")
    ssp_legs = [eval_schedule(schedule, 0.1 + 1.5 * k)[1] for k in range(6)]
    assert ssp_legs == [RIGHT, LEFT, RIGHT, LEFT, RIGHT, LEFT]


def make_selector(config, mode="semi-active"):
    return SemiActiveSelector(LEGS12, config, mode=mode)


def eval_selector(selector, fsm, leg, tau, u):
    context = selector.CreateDefaultContext()
    selector.GetInputPort("torque_command").FixValue(context, u)
    selector.GetInputPort("fsm").FixValue(context, [float(fsm)])
    selector.GetInputPort("active_leg").FixValue(context, [float(leg)])
    selector.GetInputPort("time_in_step").FixValue(context, [tau])
    return selector.GetOutputPort("actuation").Eval(context), selector.GetOutputPort("leg_gains").Eval(context)


def gains_along_a_step(config):
    """Gains on a 1 ms grid over the step and a 2 us grid within 20 ms of t4."""
    schedule = GaitSchedule(config.timing, num_steps=1)
    selector = make_selector(config)
    t4 = config.timing.t4_s
    times = np.union1d(np.arange(0.0, 1.5, 1e-3), np.arange(t4 - 0.02, t4 + 0.02, 2e-6))
    gains = []
    for t in times:
        fsm, leg, _, tau = eval_schedule(schedule, t)
        gains.append(eval_selector(selector, fsm, leg, tau, np.ones(12))[1])
    return times, np.array(gains)


def test_selector_gains_sum_to_one_and_are_binary_outside_the_window(config):
    times, gains = gains_along_a_step(config)
    np.testing.assert_allclose(gains.sum(axis=1), 1.0, atol=1e-12, err_msg="left + right gain")
    blending = np.any((gains > 0) & (gains < 1), axis=1)
    assert set(np.unique(gains[~blending])) <= {0.0, 1.0}
    width = times[blending][-1] - times[blending][0]
    window = config.controller.handover_fraction_of_cycle * config.timing.step_duration_s
    assert window == pytest.approx(0.0225)  # 1.5 % of a 1.5 s cycle
    assert abs(width - window) < 5e-6, f"blend lasts {width:.6f} s, want {window} s"
    centre = 0.5 * (times[blending][0] + times[blending][-1])
    assert centre == pytest.approx(config.timing.t4_s, abs=5e-6), "window centred on t4"
    before = times < config.timing.t4_s - window / 2
    after = times > config.timing.t4_s + window / 2
    assert np.all(gains[before] == [1.0, 0.0]) and np.all(gains[after] == [0.0, 1.0])


def test_selector_scales_the_legs(config):
    selector = make_selector(config)
    u = np.arange(1.0, 13.0)
    out, _ = eval_selector(selector, Phase.SSP, LEFT, 0.2, u)
    np.testing.assert_array_equal(out, np.concatenate([u[:6], np.zeros(6)]))
    out, _ = eval_selector(selector, Phase.DSP2, RIGHT, 1.2, u)
    np.testing.assert_array_equal(out, np.concatenate([np.zeros(6), u[6:]]))
    mid = config.timing.t4_s
    out, gains = eval_selector(selector, Phase.DSP2, RIGHT, mid, u)
    np.testing.assert_allclose(gains, [0.5, 0.5], atol=1e-12)
    np.testing.assert_allclose(out, 0.5 * u, atol=1e-12)


def test_selector_powered_passes_everything(config):
    selector = make_selector(config, mode="powered")
    u = np.linspace(-1, 1, 12)
    for fsm, leg, tau in ((Phase.SSP, LEFT, 0.1), (Phase.DSP2, RIGHT, 1.0), (Phase.DSP1, LEFT, 0.7)):
        out, _ = eval_selector(selector, fsm, leg, tau, u)
        np.testing.assert_array_equal(out, u)


def test_selector_saturates_at_the_motor_limit(config):
    selector = SemiActiveSelector(LEGS12, config, mode="powered", effort_limits=np.full(12, 1.47))
    out, _ = eval_selector(selector, Phase.SSP, LEFT, 0.1, np.full(12, 3.0))
    np.testing.assert_array_equal(out, np.full(12, 1.47))


def test_handover_gains_reject_nothing_in_stand(config):
    np.testing.assert_array_equal(handover_gains(0.0, BOTH, Phase.STAND, timing=config.timing, window_s=0.02), [1, 1])


def test_controller_equals_its_formula():
    rng = np.random.default_rng(1)
    nq, nv, n = 9, 9, 6
    q_index = np.array([3, 4, 5, 6, 7, 8])
    kp, kd = rng.uniform(1, 20, n), rng.uniform(0.01, 1, n)
    controller = PdFeedforwardController(
        kp=kp, kd=kd, q_index=q_index, v_index=q_index, num_positions=nq, num_velocities=nv
    )
    context = controller.CreateDefaultContext()
    x = rng.normal(size=nq + nv)
    xd = rng.normal(size=2 * n)
    ff = rng.normal(size=n)
    controller.GetInputPort("plant_state").FixValue(context, x)
    controller.GetInputPort("desired_state").FixValue(context, xd)
    controller.GetInputPort("feedforward_torque").FixValue(context, ff)
    out = controller.GetOutputPort("torque").Eval(context)
    expected = ff + kp * (xd[:n] - x[q_index]) + kd * (xd[n:] - x[nq + q_index])
    np.testing.assert_allclose(out, expected, atol=1e-14)


def test_constant_reference_outputs():
    ref = ConstantReference([0.1, 0.2], [1.0, 2.0])
    context = ref.CreateDefaultContext()
    np.testing.assert_array_equal(ref.GetOutputPort("desired_state").Eval(context), [0.1, 0.2, 0, 0])
    np.testing.assert_array_equal(ref.GetOutputPort("feedforward_torque").Eval(context), [1.0, 2.0])


@pytest.mark.parametrize("mode", ["semi-active", "powered"])
def test_reference_trajectory_is_the_sampled_one(config, warm_gait, mode):
    """GaitReference (a TrajectorySource built once) equals GaitSampler at every plant step of three
    steps and of the rest after them, to 1e-12."""
    from biped_drake.model.plant import make_biped_plant
    from biped_drake.sim.reference import GaitReference

    h = make_biped_plant(config, dim="sagittal", springs="none")
    dt = config.simulation.time_step_s
    ref = GaitReference(warm_gait, h.joint_names, num_steps=3, mode=mode, time_step_s=dt)
    context = ref.CreateDefaultContext()
    for i in range(0, round(3 * warm_gait.step_duration / dt) + 400, 7):
        t = i * dt
        context.SetTime(t)
        got = np.r_[
            ref.GetOutputPort("desired_state").Eval(context), ref.GetOutputPort("feedforward_torque").Eval(context)
        ]
        err = np.max(np.abs(got - ref.sampler.at(t)))
        assert err < 1e-12, f"t = {t:.4f} s: the reference trajectory is off the Gait's sample by {err:.2e}"


def test_tabulated_gains_are_the_scheduled_ones(config):
    """The selector's gains tabulated at the plant's steps equal the ones it reads from the
    GaitSchedule's ports, at every step of two walking steps and between steps."""
    from pydrake.systems.framework import DiagramBuilder

    legs = np.array([0, 0, 0, 1, 1, 1])
    swing = np.array([False, False, True, False, False, True])
    dt = config.simulation.time_step_s
    kw = dict(mode="semi-active", swing_powered=swing)
    tabulated = SemiActiveSelector(
        legs, config, schedule=SelectorSchedule(num_steps=2, first_leg=0, time_step_s=dt), **kw
    )
    builder = DiagramBuilder()
    schedule = builder.AddSystem(GaitSchedule(config.timing, num_steps=2))
    plain = builder.AddSystem(SemiActiveSelector(legs, config, **kw))
    for name in ("fsm", "active_leg", "time_in_step"):
        builder.Connect(schedule.GetOutputPort(name), plain.GetInputPort(name))
    diagram = builder.Build()
    root = diagram.CreateDefaultContext()
    context = tabulated.CreateDefaultContext()
    for t in [i * dt for i in range(0, round(2 * config.timing.step_duration_s / dt))]:
        root.SetTime(t)
        context.SetTime(t)
        want = plain.joint_gains(plain.GetMyContextFromRoot(root))
        if abs(round(t / dt) * dt - t) < 1e-9:
            got = tabulated.joint_gains(context)
            assert np.array_equal(got, want), f"t = {t:.4f} s: tabulated {got} vs scheduled {want}"
