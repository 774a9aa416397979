"""Postures 1, 3, 5 satisfy their constraints, checked by forward kinematics on the 3D plant."""

import math
from copy import deepcopy

import pytest

from biped_drake.model.plant import make_biped_plant
from biped_drake.model.postures import PostureError, posture_to_q, solve_postures


@pytest.fixture(scope="module")
def plant3d(config):
    return make_biped_plant(config, dim="3d", springs="none")


@pytest.mark.parametrize("index, rear, front", [(1, -1, 0), (3, 0, 1), (5, 0, 1)])
def test_feet_flat_on_the_floor_half_l_step_apart(config, postures, plant3d, index, rear, front):
    """The ankles l_step / 2 apart at postures 1, 3, 5 (l_step is the swing foot's travel)."""
    s = config.timing.step_length_m / 2
    rear_y, front_y = rear * s, front * s
    plant = plant3d.plant
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, posture_to_q(plant3d, postures.by_index[index]))
    ys = []
    for leg in ("left", "right"):
        X = plant.EvalBodyPoseInWorld(context, plant.GetBodyByName(f"{leg}_foot"))
        assert X.translation()[2] == pytest.approx(config.foot.ankle_height_m, abs=1e-6), (
            f"posture {index}: {leg} ankle height"
        )
        angle = X.rotation().ToAngleAxis().angle()
        assert angle < 1e-6, f"posture {index}: {leg} foot tilted by {angle:.2e} rad"
        ys.append(X.translation()[1])
    assert sorted(ys) == pytest.approx([rear_y, front_y], abs=1e-6), f"posture {index}: feet at {ys}"


@pytest.mark.parametrize("index, support", [(1, "left"), (3, "left"), (5, "right")])
def test_com_over_the_active_foot(config, postures, plant3d, index, support):
    plant = plant3d.plant
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, posture_to_q(plant3d, postures.by_index[index]))
    com = plant.CalcCenterOfMassPositionInWorld(context)
    foot = plant.EvalBodyPoseInWorld(context, plant.GetBodyByName(f"{support}_foot")).translation()
    half = config.foot.length_m / 2 - config.postures.com_margin_m
    assert abs(com[1] - foot[1]) <= half + 1e-6, (
        f"posture {index}: COM {com[1] - foot[1]:+.4f} m from the {support} ankle"
    )


def test_posture5_is_posture1_mirrored(config, postures):
    """Periodicity: the legs exchanged, the pelvis l_step / 2 further on (the swing foot went l_step)."""
    p1, p5 = postures.by_index[1], postures.by_index[5]
    for j in ("hip_pitch", "knee", "ankle_pitch"):
        assert p5.joints[f"right_{j}"] == p1.joints[f"left_{j}"]
        assert p5.joints[f"left_{j}"] == p1.joints[f"right_{j}"]
    assert p5.base_y_m - p1.base_y_m == pytest.approx(config.timing.step_length_m / 2)


def test_knees_stay_bent(config, postures):
    low = math.radians(config.postures.min_knee_flexion_deg)
    for index, p in postures.by_index.items():
        for leg in ("left", "right"):
            assert p.joints[f"{leg}_knee"] >= low - 1e-7, f"posture {index}: {leg} knee"


def test_difference_to_table_ii_is_reported(postures):
    diff = postures.table_ii_difference_deg()
    assert set(diff) == {"posture1", "posture3"}
    # Table II's posture 1 cannot span 8 cm with these legs: the IK has to move away from it
    assert max(abs(v) for v in diff["posture1"].values()) > 1.0


def test_unreachable_step_names_the_posture(config):
    c = deepcopy(config)
    c.timing.step_length_m = 0.5
    with pytest.raises(PostureError, match=r"^posture 1 .*unreachable.*step_length_m = 0.5"):
        solve_postures(c)


@pytest.mark.parametrize(
    "text, field",
    [
        ("robot: {joint_limits_deg: {ankle_pitch: [-5.0, 5.0]}}", "robot.joint_limits_deg.ankle_pitch"),
        ("timing: {step_length_m: 0.5}", "foot.length_m"),
    ],
)
def test_a_robot_that_cannot_stand_names_the_field(text, field):
    """A joint limit the posture needs beyond, or a sole too short to hold the COM over it."""
    from biped_drake.config import config_from_yaml

    with pytest.raises(PostureError) as info:
        solve_postures(config_from_yaml(text))
    assert field in str(info.value) and "\n" not in str(info.value), str(info.value)
