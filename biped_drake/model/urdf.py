"""The robot's URDF made from the config: `urdf_text(config)`, the text every plant is parsed from
(`model.plant`), and `biped-drake urdf` writes. Its numbers are the config's (robot, foot, motor):
Table I's lengths, masses and COMs, the links' inertia boxes, the joint limits, the motors' effort
and velocity limits. Its structure (link, joint and actuator names, order, axes, the foot's four
corner spheres) is fixed here. For configs/paper.yaml it is urdf/semi_active_biped.urdf, byte for
byte (tests/test_urdf.py).

Numbers are written to 12 significant digits (a float sum such as 0.085 - 0.1 as -0.015), joint
limits in rad to 6 decimals and inertias to 7 significant digits, as the committed file has them.
The visual shapes are drawn in Meshcat only: no model reads them.
"""

from __future__ import annotations

import math

from biped_drake.config import LEGS, BipedConfig

# the joint chain of one leg: (joint, parent link, child link, axis), from the pelvis down
_CHAIN = (
    ("hip_yaw", "pelvis", "hip_yaw_link", "0 0 1"),
    ("hip_roll", "hip_yaw_link", "hip_roll_link", "0 1 0"),
    ("hip_pitch", "hip_roll_link", "thigh", "1 0 0"),
    ("knee", "thigh", "shank", "-1 0 0"),
    ("ankle_pitch", "shank", "ankle_link", "1 0 0"),
    ("ankle_roll", "ankle_link", "foot", "0 1 0"),
)
_MATERIALS = (
    ("pelvis_blue", "0.20 0.35 0.70 1"),
    ("left_orange", "0.90 0.50 0.15 1"),
    ("right_green", "0.25 0.65 0.35 1"),
    ("joint_grey", "0.35 0.35 0.35 1"),
    ("foot_dark", "0.15 0.15 0.15 1"),
)
_LEG_MATERIAL = {"left": "left_orange", "right": "right_green"}
# visual only, m: the thigh's and shank's bar radii, their motor blocks, the ankle block
_THIGH_BAR_RADIUS, _SHANK_BAR_RADIUS = 0.008, 0.007
_THIGH_BLOCK, _SHANK_BLOCK = (0.03, 0.03, 0.04), (0.03, 0.03, 0.03)
_ANKLE_BLOCK_SIDE = 0.012

_HEADER = """<?xml version="1.0"?>
<!--
  semi_active_biped.urdf: the 12-DOF biped of "Optimal Design and Implementation of an
  Energy-Efficient, Semi-Active Biped", made by `biped-drake urdf` from a config
  (biped_drake/model/urdf.py). Each number is the config field named beside it; the fields'
  units and sources: docs/config.md. urdf/semi_active_biped.urdf is configs/paper.yaml's.

  Frames: x lateral (to the robot's right), y forward, z up (the paper's Fig. 3).
  Zero configuration: legs straight and vertical, feet flat, pelvis level.
  Link frames of thigh and shank sit at their upper joint; Table I gives each centre of mass
  from the link's LOWER joint (z along the link, up), so the COM offsets below are
  Table I's r_c re-expressed from the upper joint: z_here = r_cz - l_i.

  Joint sign convention (documented in biped_drake/model/plant.py, used everywhere):
    hip_pitch   axis +x : positive = flexion (thigh swings forward)
    knee        axis -x : positive = flexion (shank swings backward)
    ankle_pitch axis +x : positive = dorsiflexion (shank leans forward over a flat foot)
    hip_roll, ankle_roll axis +y; hip_yaw axis +z.
  Springs, the floating base or sagittal constraint, and contact parameters are added by
  biped_drake.model.plant.AddBipedMultibody from the config.
  Joint limits: robot.joint_limits_deg. Effort and velocity limits: motor.torque_limit_Nm,
  motor.speed_limit_rad_per_s. Joint damping: robot.urdf_damping_Nms_per_rad, which
  AddBipedMultibody replaces with the config's mechanical damping, adding the motors'
  back-EMF damping while their drivers are on.
-->
"""


def _n(x: float) -> str:
    """A number as the URDF writes it: 12 significant digits, shortest form, zero as 0."""
    v = float(f"{float(x):.12g}")
    return "0" if v == 0 else repr(v)


def _xyz(v) -> str:
    return " ".join(_n(c) for c in v)


def _box_inertia(mass: float, sides) -> tuple[float, float, float]:
    """(ixx, iyy, izz) of a uniform box of `mass` (kg) and `sides` (x, y, z, m) about its centre, kg*m^2."""
    x, y, z = (float(s) for s in sides)
    return mass * (y * y + z * z) / 12, mass * (x * x + z * z) / 12, mass * (x * x + y * y) / 12


def _inertial(comments, com, mass, sides) -> list[str]:
    ixx, iyy, izz = _box_inertia(mass, sides)
    return [
        "    <inertial>",
        *(f"      <!-- {c} -->" for c in comments),
        f'      <origin xyz="{_xyz(com)}" rpy="0 0 0"/>',
        f'      <mass value="{_n(mass)}"/>',
        f'      <inertia ixx="{ixx:.6e}" ixy="0" ixz="0" iyy="{iyy:.6e}" iyz="0" izz="{izz:.6e}"/>',
        "    </inertial>",
    ]


def _visual(xyz, geometry: str, material: str) -> list[str]:
    return [
        "    <visual>",
        f'      <origin xyz="{_xyz(xyz)}" rpy="0 0 0"/>',
        f"      <geometry>{geometry}</geometry>",
        f'      <material name="{material}"/>',
        "    </visual>",
    ]


def _box(sides) -> str:
    return f'<box size="{_xyz(sides)}"/>'


def _pelvis(config: BipedConfig) -> list[str]:
    p = config.robot.pelvis
    com = [p.com_m[0] - p.length_m / 2, p.com_m[1], p.com_m[2]]
    return [
        '  <link name="pelvis">',
        f"    <!-- frame: midpoint of the two hip joints, robot.pelvis.length_m = {_n(p.length_m)} m apart. -->",
        *_inertial(
            [
                "mass: robot.pelvis.mass_kg",
                "origin (COM): robot.pelvis.com_m from the left hip joint, at x = -length_m / 2: x = com_m[0] - length_m / 2",
                "inertia: a uniform box robot.pelvis.inertia_box_m",
            ],
            com,
            p.mass_kg,
            p.inertia_box_m,
        ),
        *_visual(com, _box(p.inertia_box_m), "pelvis_blue"),
        "  </link>",
    ]


def _small_link(config: BipedConfig, name: str) -> list[str]:
    r = config.robot
    return [
        f'  <link name="{name}">',
        *_inertial(
            [
                "mass: robot.small_link_mass_kg, a near-massless intermediate link (the paper lumps it into the links of Table I); keeps the mass matrix well conditioned",
                "origin (COM): at the joint axis",
                "inertia: a uniform cube of side robot.small_link_size_m",
            ],
            [0, 0, 0],
            r.small_link_mass_kg,
            [r.small_link_size_m] * 3,
        ),
        "  </link>",
    ]


def _bar_link(config: BipedConfig, leg: str, name: str) -> list[str]:
    """Thigh or shank: frame at its upper joint, Table I's COM re-expressed from there."""
    link = getattr(config.robot, name)
    lower = {"thigh": "knee", "shank": "ankle"}[name]
    com = [link.com_m[0], link.com_m[1], link.com_m[2] - link.length_m]
    material = _LEG_MATERIAL[leg]
    if name == "thigh":
        radius, block, block_at = _THIGH_BAR_RADIUS, _THIGH_BLOCK, com
    else:  # the shank's block stands on the ankle
        radius, block = _SHANK_BAR_RADIUS, _SHANK_BLOCK
        block_at = [com[0], com[1], -link.length_m + block[2] / 2]
    return [
        f'  <link name="{leg}_{name}">',
        *_inertial(
            [
                f"mass: robot.{name}.mass_kg",
                f"origin (COM): robot.{name}.com_m from the {lower}, which is robot.{name}.length_m below: z = com_m[2] - length_m",
                f"inertia: a uniform box robot.{name}.inertia_box_m",
            ],
            com,
            link.mass_kg,
            link.inertia_box_m,
        ),
        *_visual(
            [0, 0, -link.length_m / 2], f'<cylinder length="{_n(link.length_m)}" radius="{_n(radius)}"/>', material
        ),
        *_visual(block_at, _box(block), material),
        "  </link>",
    ]


def _foot(config: BipedConfig, leg: str) -> list[str]:
    f, r = config.foot, config.robot
    plate_z = -(f.ankle_height_m - f.sole_thickness_m / 2)
    plate = [f.width_m, f.length_m, f.sole_thickness_m]
    z = -f.ankle_height_m + f.contact_sphere_radius_m
    out = [
        f'  <link name="{leg}_foot">',
        "    <!-- frame: the ankle joints' common point; the sole is foot.ankle_height_m below it.",
        "         Sole foot.length_m (y) x foot.width_m (x). -->",
        *_inertial(
            [
                "mass: robot.foot_mass_kg",
                "origin (COM): the sole plate's centre, foot.sole_thickness_m thick",
                "inertia: the uniform sole plate",
            ],
            [0, 0, plate_z],
            r.foot_mass_kg,
            plate,
        ),
        *_visual([0, 0, plate_z], _box(plate), "foot_dark"),
        *_visual(
            [0, 0, -f.ankle_height_m / 2],
            _box([_ANKLE_BLOCK_SIDE, _ANKLE_BLOCK_SIDE, f.ankle_height_m - f.sole_thickness_m]),
            "joint_grey",
        ),
    ]
    for i, (sx, sy) in enumerate(((-1, -1), (1, -1), (-1, 1), (1, 1))):
        out += [
            f'    <collision name="{leg}_foot_corner_{i}">',
            "      <!-- sole corner sphere of radius foot.contact_sphere_radius_m (4 point contacts per foot) -->",
            f'      <origin xyz="{_xyz([sx * f.width_m / 2, sy * f.length_m / 2, z])}" rpy="0 0 0"/>',
            f'      <geometry><sphere radius="{_n(f.contact_sphere_radius_m)}"/></geometry>',
            "    </collision>",
        ]
    return out + ["  </link>"]


def _joint(config: BipedConfig, leg: str, joint: str, parent: str, child: str, axis: str) -> list[str]:
    r, m = config.robot, config.motor
    where = {
        "hip_yaw": (
            [(-1 if leg == "left" else 1) * r.pelvis.length_m / 2, 0, 0],
            f"hip at x = {'-' if leg == 'left' else '+'}robot.pelvis.length_m / 2",
        ),
        "hip_roll": ([0, 0, 0], "hip yaw, roll and pitch axes intersect (Fig. 1 schematic)"),
        "hip_pitch": ([0, 0, 0], "hip axes intersect"),
        "knee": ([0, 0, -r.thigh.length_m], "robot.thigh.length_m below the hip"),
        "ankle_pitch": ([0, 0, -r.shank.length_m], "robot.shank.length_m below the knee"),
        "ankle_roll": ([0, 0, 0], "ankle pitch and roll axes intersect"),
    }
    xyz, why = where[joint]
    lo, hi = (math.radians(d) for d in getattr(r.joint_limits_deg, joint))
    name = f"{leg}_{joint}"
    link = {p: (p if p == "pelvis" else f"{leg}_{p}") for p in (parent, child)}
    return [
        f'  <joint name="{name}" type="revolute">',
        f"    <!-- origin: {why} -->",
        f"    <!-- limits: robot.joint_limits_deg.{joint}; effort, velocity, damping: see header -->",
        f'    <origin xyz="{_xyz(xyz)}" rpy="0 0 0"/>',
        f'    <parent link="{link[parent]}"/>',
        f'    <child link="{link[child]}"/>',
        f'    <axis xyz="{axis}"/>',
        f'    <limit lower="{lo:.6f}" upper="{hi:.6f}" effort="{_n(m.torque_limit_Nm)}" velocity="{_n(m.speed_limit_rad_per_s)}"/>',
        f'    <dynamics damping="{_n(r.urdf_damping_Nms_per_rad)}" friction="0"/>',
        "  </joint>",
        f'  <transmission name="{name}_transmission">',
        "    <type>transmission_interface/SimpleTransmission</type>",
        f'    <joint name="{name}">',
        "      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>",
        "    </joint>",
        f'    <actuator name="{name}_motor">',
        "      <!-- the gearbox is in the motor model (config); torque here is at the joint -->",
        "      <mechanicalReduction>1</mechanicalReduction>",
        "    </actuator>",
        "  </transmission>",
    ]


def urdf_text(config: BipedConfig) -> str:
    """The robot's URDF from `config` (robot, foot, motor; `robot.urdf` is not read)."""
    out = [_HEADER.rstrip("\n"), '<robot name="semi_active_biped">']
    out += [f'  <material name="{name}"><color rgba="{rgba}"/></material>' for name, rgba in _MATERIALS]
    out += ["", *_pelvis(config), ""]
    for leg in LEGS:
        out.append(f"  <!-- ================= {leg} leg ================= -->")
        for joint, parent, child, axis in _CHAIN:
            if child in ("thigh", "shank"):
                out += _bar_link(config, leg, child)
            elif child == "foot":
                out += _foot(config, leg)
            else:
                out += _small_link(config, f"{leg}_{child}")
            out += _joint(config, leg, joint, parent, child, axis)
    out.append("</robot>")
    return "\n".join(out) + "\n"
