"""Pushes (sim.push): the horizontal momentum a push gives a robot in the air is its impulse; a
hard enough push makes the walking robot fall; bad push specs are one clear error."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import TrajectorySource

from biped_drake.sim.push import DIRECTIONS, Push, PushError


@pytest.mark.parametrize("dim, direction", [("sagittal", "forward"), ("sagittal", "backward"), ("3d", "left")])
def test_push_gives_its_impulse_as_momentum(config, dim, direction):
    """A robot held up in the air (no contact, no actuation): after the push its horizontal linear
    momentum is the impulse, in the push's direction (gravity acts only vertically)."""
    from biped_drake.model.plant import make_biped_plant

    handles = make_biped_plant(config, dim=dim, springs="none", time_step=0.0)
    plant = handles.plant
    push = Push(0.3, direction=direction, step=0, phase="ssp")
    t0 = push.start_s(config.timing)
    builder = DiagramBuilder()
    builder.AddSystem(plant)
    source = builder.AddSystem(TrajectorySource(push.generalized_force(handles, config.timing, end_s=2.0)))
    builder.Connect(source.get_output_port(), plant.get_applied_generalized_force_input_port())
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = plant.GetMyMutableContextFromRoot(simulator.get_mutable_context())
    plant.get_actuation_input_port().FixValue(context, np.zeros(plant.num_actuators()))
    simulator.get_mutable_integrator().set_target_accuracy(1e-8)
    momentum = []
    for t in (t0 - 0.01, t0 + push.duration_s + 0.02):
        simulator.AdvanceTo(t)
        momentum.append(plant.CalcSpatialMomentumInWorldAboutPoint(context, np.zeros(3)).translational())
    gained = momentum[1] - momentum[0]
    fx, fy = DIRECTIONS[direction]
    expected = 0.3 * np.array([fx, fy])
    assert np.allclose(gained[:2], expected, atol=1e-6), (
        f"{dim} {direction}: horizontal momentum gained {gained[:2]} N*s, pushed {expected} N*s"
    )


def test_a_hard_push_fells_the_walker(config, warm_gait):
    """Pushed forward hard in single support, the robot falls in or after the pushed step, never
    before it; unpushed it walks (tests/test_walking)."""
    from biped_drake.sim.walking import simulate_walking

    _, run, _ = simulate_walking(warm_gait, config, steps=4, push=Push(2.0, step=1), log_period_s=0.05)
    assert run.fell, "a 2 N*s push (20 N for 0.1 s) did not fell the robot"
    assert run.fall.step >= 1 and run.fall.t >= Push(2.0, step=1).start_s(run.timing), run.fall


@pytest.mark.parametrize(
    "spec, words",
    [
        ("garbage", "expected IMPULSE@PHASE"),
        ("0.4@walk", "expected IMPULSE@PHASE"),
        ("-1@ssp", "must be a number >= 0"),
        ("1e999@ssp", "must be a number >= 0"),
    ],
)
def test_bad_push_spec_names_the_problem(spec, words):
    with pytest.raises(PushError, match=words):
        Push.parse(spec)


def test_sideways_push_needs_3d_and_the_walk(config):
    from biped_drake.model.plant import make_biped_plant

    handles = make_biped_plant(config, dim="sagittal", springs="none")
    with pytest.raises(PushError, match="3D model"):
        Push(0.1, direction="left").generalized_force(handles, config.timing, end_s=10.0)
    with pytest.raises(PushError, match="past the walk"):
        Push(0.1, step=5).generalized_force(handles, config.timing, end_s=3.0)
