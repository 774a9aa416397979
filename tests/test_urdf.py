"""The URDF against Table I, parsed by Drake with no warnings; the URDF made from the config
(`model.urdf.urdf_text`) is the committed one for the default config, and follows any other."""

import logging
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import RevoluteJoint

from biped_drake.config import LEG_JOINTS, LEGS, config_from_yaml
from biped_drake.model.plant import URDF_URL, ModelError, make_biped_plant, make_parser, urdf_dir
from biped_drake.model.urdf import urdf_text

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
    """The builder registers contact from config.foot; the committed URDF says the same."""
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


def test_committed_urdf_is_the_default_configs_byte_for_byte(config):
    assert urdf_text(config) == (urdf_dir() / "semi_active_biped.urdf").read_text(), (
        "urdf/semi_active_biped.urdf differs from configs/paper.yaml's: "
        "`biped-drake urdf --out urdf/semi_active_biped.urdf`"
    )


def _numbers(plant, model) -> dict:
    """Every body's mass, COM and rotational inertia, every joint's frames, axis, limits and
    damping, every actuator's joint and effort limit, exactly as the plant holds them."""
    out = {}
    for i in plant.GetBodyIndices(model):
        b = plant.get_body(i)
        inertia = b.default_spatial_inertia().CalcRotationalInertia().CopyToFullMatrix3()  # about the body origin
        out[f"body {b.name()}"] = (b.default_mass(), list(b.default_com()), inertia.tolist())
    for i in plant.GetJointIndices(model):
        j = plant.get_joint(i)
        out[f"joint {j.name()}"] = (
            j.type_name(),
            j.parent_body().name(),
            j.child_body().name(),
            j.frame_on_parent().GetFixedPoseInBodyFrame().GetAsMatrix4().tolist(),
            j.frame_on_child().GetFixedPoseInBodyFrame().GetAsMatrix4().tolist(),
            list(j.revolute_axis()) if hasattr(j, "revolute_axis") else None,
            list(j.position_lower_limits()),
            list(j.position_upper_limits()),
            list(j.velocity_lower_limits()),
            list(j.velocity_upper_limits()),
            list(j.default_damping_vector()),
        )
    for i in plant.GetJointActuatorIndices(model):
        a = plant.get_joint_actuator(i)
        out[f"actuator {a.name()}"] = (a.joint().name(), a.effort_limit())
    return out


def test_generated_and_committed_urdf_build_the_same_plant(config):
    committed = _numbers(*parse_plant())
    plant = MultibodyPlant(0.0)
    model = make_parser(plant).AddModelsFromString(urdf_text(config), "urdf")[0]
    plant.Finalize()
    generated = _numbers(plant, model)
    assert list(generated) == list(committed), "names or order differ"
    assert len(committed) == 13 + 12 + 1 + 12, len(committed)  # bodies, joints, the free pelvis's, actuators
    differ = [k for k in committed if committed[k] != generated[k]]
    assert not differ, differ


ROBOT = """
robot:
  pelvis: {mass_kg: 0.3, com_m: [0.04, -0.02, 0.03], inertia_box_m: [0.1, 0.04, 0.03]}
  thigh: {length_m: 0.12, com_m: [0.0, -0.01, 0.1]}
  shank: {length_m: 0.11}
  joint_limits_deg: {knee: [-2.0, 110.0]}
foot: {ankle_height_m: 0.02, sole_thickness_m: 0.004}
motor: {torque_limit_Nm: 1.5}
"""


def test_the_plant_follows_the_configs_robot(config):
    """Another robot's numbers reach the plant every command builds; the check the hand-edited
    URDF goes through passes on it."""
    from biped_drake.model.plant import check_urdf_matches_config

    c = config_from_yaml(ROBOT)
    h = make_biped_plant(c, dim="3d")
    plant, model = h.plant, h.model
    check_urdf_matches_config(plant, model, c)
    pelvis = plant.GetBodyByName("pelvis", model)
    assert pelvis.default_mass() == 0.3
    np.testing.assert_allclose(pelvis.default_com(), [0.04 - 0.045, -0.02, 0.03], atol=1e-12)
    M = pelvis.default_spatial_inertia()
    inertia = M.Shift(M.get_com()).CalcRotationalInertia().get_moments()  # about the COM
    np.testing.assert_allclose(inertia, 0.3 / 12 * np.array([0.04**2 + 0.03**2, 0.1**2 + 0.03**2, 0.1**2 + 0.04**2]))
    knee = plant.GetJointByName("left_knee", model)
    assert knee.frame_on_parent().GetFixedPoseInBodyFrame().translation()[2] == pytest.approx(-0.12, abs=1e-12)
    np.testing.assert_allclose(
        [knee.position_lower_limits()[0], knee.position_upper_limits()[0]], np.radians([-2, 110]), atol=1e-6
    )
    np.testing.assert_allclose(h.effort_limits(), 1.5)
    foot = plant.GetBodyByName("left_foot", model)
    np.testing.assert_allclose(foot.default_com(), [0, 0, -0.018], atol=1e-12)
    total = plant.CalcTotalMass(plant.CreateDefaultContext())
    assert total == pytest.approx(0.3 + 2 * (0.24 + 0.25 + 3 * 0.002 + 0.01), abs=1e-12)


def test_a_hand_edited_urdf_is_checked_against_the_config(tmp_path, config):
    """robot.urdf names a URDF file: it is the plant's, if it agrees with the config's Table I."""
    same = config_from_yaml("robot: {urdf: package://biped_drake/semi_active_biped.urdf}")
    h = make_biped_plant(same, dim="3d")
    assert _numbers(h.plant, h.model) == _numbers(*_generated_3d(config))
    heavier = config_from_yaml("robot: {urdf: package://biped_drake/semi_active_biped.urdf, pelvis: {mass_kg: 0.25}}")
    with pytest.raises(ModelError, match=r"^robot.urdf = .*disagree on the mass of pelvis"):
        make_biped_plant(heavier)
    edited = tmp_path / "heavy.urdf"
    edited.write_text(urdf_text(config).replace('<mass value="0.19"/>', '<mass value="0.25"/>'))
    (tmp_path / "heavy.yaml").write_text("robot:\n  urdf: heavy.urdf\n  pelvis: {mass_kg: 0.25}\n")
    from biped_drake.config import load_config

    c = load_config(tmp_path / "heavy.yaml")
    assert c.robot.urdf == str(edited.resolve()), "a relative robot.urdf is the config file's neighbour"
    assert make_biped_plant(c).plant.GetBodyByName("pelvis").default_mass() == 0.25


def _generated_3d(config):
    h = make_biped_plant(config, dim="3d")
    return h.plant, h.model
