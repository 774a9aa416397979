"""The URDF against Table I, parsed by Drake with no warnings."""

import logging
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import RevoluteJoint

from biped_drake.config import LEG_JOINTS, LEGS
from biped_drake.model.plant import URDF_URL, make_parser, urdf_dir

SMALL_LINKS_PER_LEG = 3  # hip_yaw_link, hip_roll_link, ankle_link


def parse_plant():
    plant = MultibodyPlant(0.0)
    model = make_parser(plant).AddModels(url=URDF_URL)[0]
    plant.Finalize()
    return plant, model


def test_parses_without_warnings(caplog):
    with caplog.at_level(logging.WARNING, logger="drake"):
        parse_plant()
    assert [r.getMessage() for r in caplog.records if r.levelno >= logging.WARNING] == []


def test_loads_through_package_url_from_package_data():
    assert (urdf_dir() / "package.xml").is_file()
    assert (urdf_dir() / "semi_active_biped.urdf").is_file()
    plant = MultibodyPlant(0.0)
    parser = Parser(plant)
    parser.package_map().AddPackageXml(str(urdf_dir() / "package.xml"))
    parser.AddModels(url="package://biped_drake/semi_active_biped.urdf")


def test_twelve_actuated_revolute_joints_with_limits_and_damping():
    plant, model = parse_plant()
    expected = {f"{leg}_{j}" for leg in LEGS for j in LEG_JOINTS}
    actuated = {
        plant.get_joint_actuator(i).joint().name(): plant.get_joint_actuator(i)
        for i in plant.GetJointActuatorIndices(model)
    }
    assert set(actuated) == expected
    for name, actuator in actuated.items():
        joint = plant.GetJointByName(name, model)
        assert isinstance(joint, RevoluteJoint), name
        assert actuator.effort_limit() > 0 and np.isfinite(actuator.effort_limit()), name
        assert np.all(np.isfinite(joint.position_lower_limits())), name
        assert np.all(np.isfinite(joint.position_upper_limits())), name
        assert joint.default_damping() == pytest.approx(0.488, abs=0), f"{name}: damping (section V)"


def test_total_mass_is_table_i_plus_stated_small_masses(config):
    plant, _ = parse_plant()
    r = config.robot
    table_i = 2 * (0.25 + 0.24) + 0.19
    stated = 2 * (SMALL_LINKS_PER_LEG * r.small_link_mass_kg + r.foot_mass_kg)
    total = plant.CalcTotalMass(plant.CreateDefaultContext())
    assert abs(total - (table_i + stated)) < 1e-9, f"total mass {total} kg"


@pytest.mark.parametrize("leg", LEGS)
def test_link_coms_match_table_i_in_the_papers_link_frames(leg):
    """Table I gives r_c from each link's lower joint (z up the link) in the straight pose."""
    plant, model = parse_plant()
    context = plant.CreateDefaultContext()

    def origin(frame):
        return plant.CalcPointsPositions(context, frame, np.zeros(3), plant.world_frame()).ravel()

    def com(body_name):
        body = plant.GetBodyByName(body_name, model)
        return plant.CalcPointsPositions(context, body.body_frame(), body.default_com(), plant.world_frame()).ravel()

    knee = origin(plant.GetJointByName(f"{leg}_knee", model).frame_on_child())
    ankle = origin(plant.GetJointByName(f"{leg}_ankle_pitch", model).frame_on_child())
    left_hip = origin(plant.GetJointByName("left_hip_yaw", model).frame_on_child())
    np.testing.assert_allclose(com(f"{leg}_shank") - ankle, [0, -0.01, 0.01], atol=1e-12, err_msg="shank r_c")
    np.testing.assert_allclose(com(f"{leg}_thigh") - knee, [0, -0.01, 0.085], atol=1e-12, err_msg="thigh r_c")
    np.testing.assert_allclose(com("pelvis") - left_hip, [0.045, -0.01, 0.025], atol=1e-12, err_msg="pelvis r_c")
    np.testing.assert_allclose(knee - ankle, [0, 0, 0.1], atol=1e-12, err_msg="shank length l_1")
    hip = origin(plant.GetJointByName(f"{leg}_hip_pitch", model).frame_on_child())
    np.testing.assert_allclose(hip - knee, [0, 0, 0.1], atol=1e-12, err_msg="thigh length l_2")


def test_urdf_foot_collisions_are_the_default_config_foot(config):
    """The builder registers contact from config.foot; the URDF must not say otherwise."""
    root = ET.parse(urdf_dir() / "semi_active_biped.urdf").getroot()
    f = config.foot
    for leg in LEGS:
        link = root.find(f"link[@name='{leg}_foot']")
        spheres = link.findall("collision")
        assert len(spheres) == 4, leg
        got = sorted(tuple(float(v) for v in c.find("origin").get("xyz").split()) for c in spheres)
        want = sorted(
            (sx * f.width_m / 2, sy * f.length_m / 2, -f.ankle_height_m + f.contact_sphere_radius_m)
            for sx in (-1, 1)
            for sy in (-1, 1)
        )
        np.testing.assert_allclose(got, want, atol=1e-9, err_msg=f"{leg} foot corners")
        radius = {float(c.find("geometry/sphere").get("radius")) for c in spheres}
        assert radius == {f.contact_sphere_radius_m}, leg
