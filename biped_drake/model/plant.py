"""The one model builder: URDF + what the URDF cannot say (springs, damping, base, contact).

Joint sign convention (the URDF's, used in every module):
  hip_pitch   +x axis, positive = flexion (thigh swings forward);
  knee        -x axis, positive = flexion (shank swings backward);
  ankle_pitch +x axis, positive = dorsiflexion (shank leans forward over a flat foot);
  hip_roll, ankle_roll about +y (forward), hip_yaw about +z.
Absolute pitch about +x along one leg (sagittal): pitch_pelvis = pitch_foot - ankle_pitch + knee - hip_pitch.

Dimensions (`dim`):
  "3d"       free-floating pelvis, all 12 joints;
  "sagittal" pelvis on a planar joint (world y, z translation, pitch about x); the roll and yaw
             joints are welded at zero (the paper's decoupled sagittal dynamics, section II);
  "fixed"    pelvis welded to the world at a given height (tests and analysis).
"""

from __future__ import annotations

import dataclasses as dc
import hashlib
from importlib import resources
from pathlib import Path

import numpy as np
from pydrake.geometry import AddContactMaterial, Box, ProximityProperties, SceneGraph, Sphere
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import (
    AddMultibodyPlant,
    CoulombFriction,
    MultibodyPlant,
    MultibodyPlantConfig,
)
from pydrake.multibody.tree import (
    FixedOffsetFrame,
    ModelInstanceIndex,
    PdControllerGains,
    PlanarJoint,
    RevoluteSpring,
    WeldJoint,
)
from pydrake.systems.framework import DiagramBuilder

from biped_drake.choices import FRONTAL_JOINTS, PLANT_DIMS, SPRING_MODES, SPRUNG_MODES, joint_kind
from biped_drake.config import LEG_JOINTS, LEGS, PITCH_JOINTS, BipedConfig
from biped_drake.model.springs import rest_angle
from biped_drake.model.urdf import urdf_text

PACKAGE_NAME = "biped_drake"
URDF_URL = "package://biped_drake/semi_active_biped.urdf"
SAGITTAL_HELD_JOINTS = FRONTAL_JOINTS
# The builder re-registers the feet's contact geometry from config.foot (the URDF's collision
# spheres are the same for the URDF made from the config; a hand-edited one's are replaced).
_FOOT_CORNERS = ((-1, -1), (1, -1), (-1, 1), (1, 1))


class ModelError(ValueError):
    """The model cannot be built as asked (bad dim, URDF and config disagree, ...)."""


def joint_name(leg: str, joint: str) -> str:
    return f"{leg}_{joint}"


def urdf_dir() -> Path:
    """Folder holding semi_active_biped.urdf and package.xml (installed or source tree)."""
    try:
        path = Path(str(resources.files("biped_drake.urdf")))
        if (path / "package.xml").is_file():
            return path
    except ModuleNotFoundError:
        pass
    return Path(__file__).resolve().parent.parent / "urdf"


def add_robot_model(plant: MultibodyPlant, config: BipedConfig) -> ModelInstanceIndex:
    """The robot parsed into `plant`: from the URDF the config makes (`model.urdf.urdf_text`), or
    from the hand-edited file `robot.urdf` names, which must agree with the config's Table I
    (`check_urdf_matches_config`); ModelError naming robot.urdf if it cannot be read or disagrees."""
    parser = make_parser(plant)
    source = config.robot.urdf
    if not source:
        return parser.AddModelsFromString(urdf_text(config), "urdf")[0]
    try:
        if source.startswith("package://"):
            model = parser.AddModels(url=source)[0]
        else:
            model = parser.AddModels(file_name=source)[0]
        check_urdf_matches_config(plant, model, config)
    except (RuntimeError, ModelError) as e:
        raise ModelError(f"robot.urdf = {source!r}: {str(e).strip().splitlines()[0]}") from None
    return model


def parsed_urdf(config: BipedConfig) -> tuple[str, BipedHandles]:
    """The URDF the config's numbers make (not robot.urdf's file) and the 3D plant Drake parses
    from it (a ModelError if it cannot)."""
    made = dc.replace(config, robot=dc.replace(config.robot, urdf=""))
    return urdf_text(made), make_biped_plant(made, dim="3d")


def robot_hash(config: BipedConfig) -> str:
    """Short SHA-256 of the robot's URDF text (the config's, or robot.urdf's file): which robot a
    Gait was designed on."""
    source = config.robot.urdf
    if not source:
        text = urdf_text(config)
    elif source.startswith("package://"):
        text = (urdf_dir() / source.split("/", 3)[3]).read_text()
    else:
        text = Path(source).read_text()
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def make_parser(plant: MultibodyPlant) -> Parser:
    parser = Parser(plant)
    package_map = parser.package_map()
    if not package_map.Contains(PACKAGE_NAME):
        package_map.AddPackageXml(str(urdf_dir() / "package.xml"))
    return parser


@dc.dataclass
class BipedHandles:
    """What the builder made: the plant, its model instance and the joint/actuator maps."""

    plant: MultibodyPlant
    scene_graph: SceneGraph | None
    model: ModelInstanceIndex
    dim: str
    springs: str
    joint_names: list[str]  # the joints that move (sagittal: 6 pitch joints), actuator order
    actuator_legs: np.ndarray  # per actuator: 0 = left, 1 = right
    composite_spring: object | None = None  # the CompositeSpring system, when springs == composite
    gear_friction: bool = False  # the plant has a gear-friction actuator after the motors (`add_gear_friction`)

    @property
    def num_actuators(self) -> int:
        return len(self.joint_names)

    def joint(self, name: str):
        return self.plant.GetJointByName(name, self.model)

    def actuated_position_indices(self) -> np.ndarray:
        """Index into q of each actuated joint, in actuator order."""
        return np.array([self.joint(n).position_start() for n in self.joint_names])

    def effort_limits(self) -> np.ndarray:
        """Motor torque limit of each actuator (URDF effort), N*m."""
        plant = self.plant
        return np.array([plant.get_joint_actuator(i).effort_limit() for i in motor_actuators(self)])

    def actuated_velocity_indices(self) -> np.ndarray:
        return np.array([self.joint(n).velocity_start() for n in self.joint_names])


def AddBipedMultibody(
    builder: DiagramBuilder,
    config: BipedConfig,
    *,
    dim: str = "3d",
    springs: str | None = None,
    spring_set=None,
    time_step: float | None = None,
    pelvis_height_m: float | None = None,
) -> BipedHandles:
    """Add the biped to `builder`: discrete SAP plant + scene graph, ground, springs; finalized.

    `springs` defaults to config.springs.mode; `spring_set` (a `model.springs.SpringSet`, from
    `spring_sizing.resolve_spring_set` or a Gait) is required unless springs is "none".
    `time_step` 0 gives a continuous plant (tests).
    `pelvis_height_m` places the welded pelvis of dim "fixed" (default: feet just on the floor).
    """
    from biped_drake.model.springs import CompositeSpring

    springs = springs or config.springs.mode
    if springs not in SPRING_MODES:
        raise ModelError(f"springs = {springs!r}: must be one of {', '.join(SPRING_MODES)}")
    dt = config.simulation.time_step_s if time_step is None else time_step
    plant_config = MultibodyPlantConfig(
        time_step=dt,
        contact_model="point",
        discrete_contact_approximation="sap" if dt > 0 else "",
    )
    plant, scene_graph = AddMultibodyPlant(plant_config, builder)
    biped = dict(dim=dim, springs=springs, spring_set=spring_set, pelvis_height_m=pelvis_height_m)
    handles = _finalized_biped(plant, config, biped, scene_graph=scene_graph, gear_friction=True)
    if springs == "composite":
        spring = builder.AddNamedSystem(
            "composite_spring",
            CompositeSpring(
                plant,
                handles.model,
                spring_set,
                joints=[j for j in handles.joint_names if joint_kind(j) in PITCH_JOINTS],
            ),
        )
        builder.Connect(plant.get_state_output_port(), spring.get_input_port())
        builder.Connect(spring.get_output_port(), plant.get_applied_generalized_force_input_port())
        handles.composite_spring = spring
    return handles


def make_biped_plant(
    config: BipedConfig,
    *,
    dim: str = "sagittal",
    springs: str = "none",
    spring_set=None,
    time_step: float = 0.0,
    pelvis_height_m: float | None = None,
) -> BipedHandles:
    """A finalized plant on its own (no diagram) for analysis: IK, dynamics, statics.

    Composite springs are not part of such a plant (they are a System); analysis code adds
    their torque through `springs.spring_generalized_force`.
    """
    if springs == "composite":
        raise ModelError("make_biped_plant: composite springs need a diagram; use AddBipedMultibody")
    plant = MultibodyPlant(time_step)
    biped = dict(dim=dim, springs=springs, spring_set=spring_set, pelvis_height_m=pelvis_height_m)
    return _finalized_biped(plant, config, biped, scene_graph=None, gear_friction=False)


def _finalized_biped(plant, config: BipedConfig, biped: dict, *, scene_graph, gear_friction: bool) -> BipedHandles:
    """The biped added to `plant` (`biped`: add_biped_to_plant's dim, springs, spring_set and
    pelvis_height_m, the spring set checked first), with `gear_friction` the gear friction's
    actuators, then the plant finalized and its actuator order checked."""
    _check_spring_set(biped["springs"], biped["spring_set"])
    handles = add_biped_to_plant(plant, config, scene_graph=scene_graph, **biped)
    if gear_friction and config.robot.gear_coulomb_friction_Nm > 0:
        add_gear_friction(plant, handles, config)
    plant.Finalize()
    check_actuator_order(handles)
    return handles


def add_gear_friction(plant: MultibodyPlant, handles: BipedHandles, config: BipedConfig) -> None:
    """Each actuated joint's dry gear friction (robot.gear_coulomb_friction_Nm, mu), as a second
    actuator of the joint that the plant controls itself: PD gains (0, mu / w_s) towards zero
    rate, saturated at mu. SAP integrates that implicitly, so the torque is -mu sign(w) while
    the joint slides and holds it still below mu; w_s = robot.gear_friction_slip_rad_per_s.
    The same torque fed back through the actuation input would be explicit, and unstable on the
    light foot. Its desired state is zero (`build_biped_diagram`); its actuation input is zero."""
    r = config.robot
    mu = r.gear_coulomb_friction_Nm
    for name in handles.joint_names:
        actuator = plant.AddJointActuator(f"{name}_gear_friction", handles.joint(name), effort_limit=mu)
        actuator.set_controller_gains(PdControllerGains(p=0.0, d=mu / r.gear_friction_slip_rad_per_s))
    handles.gear_friction = True


def motor_actuators(handles: BipedHandles) -> list:
    """The motors' actuator indices (the URDF's `*_motor`), without the gear-friction ones."""
    plant = handles.plant
    return [
        i for i in plant.GetJointActuatorIndices(handles.model) if plant.get_joint_actuator(i).name().endswith("_motor")
    ]


def _check_spring_set(springs: str, spring_set) -> None:
    if springs != "none" and spring_set is None:
        raise ModelError(f"springs = {springs!r} needs a spring_set (model.spring_sizing.resolve_spring_set)")


def check_actuator_order(handles: BipedHandles) -> None:
    """The motors of the finalized plant drive `handles.joint_names`, in that order (the gear-friction
    actuators, added after the URDF's, follow: the actuation input is [motors; gear friction])."""
    plant = handles.plant
    motors = motor_actuators(handles)
    got = [plant.get_joint_actuator(i).joint().name() for i in motors]
    if got != handles.joint_names:
        raise ModelError(f"actuator order {got} differs from the joint order {handles.joint_names}")


def add_biped_to_plant(
    plant: MultibodyPlant,
    config: BipedConfig,
    *,
    dim: str,
    springs: str,
    spring_set=None,
    scene_graph: SceneGraph | None = None,
    pelvis_height_m: float | None = None,
) -> BipedHandles:
    """Parse the URDF into an unfinalized `plant` and add base, damping, contact and springs."""
    if dim not in PLANT_DIMS:
        raise ModelError(f"dim = {dim!r}: must be one of {', '.join(PLANT_DIMS)}")
    model = add_robot_model(plant, config)
    for leg in LEGS:
        for j in LEG_JOINTS:
            plant.GetJointByName(joint_name(leg, j), model).set_default_damping(config.robot.joint_damping_Nms_per_rad)

    pelvis = plant.GetBodyByName("pelvis", model)
    if dim == "sagittal":
        _hold_frontal_joints(plant, model)
        R_WF = RotationMatrix(np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]))
        F = plant.AddFrame(FixedOffsetFrame("sagittal_plane_F", plant.world_frame(), RigidTransform(R_WF)))
        M = plant.AddFrame(FixedOffsetFrame("sagittal_plane_M", pelvis.body_frame(), RigidTransform(R_WF)))
        plant.AddJoint(PlanarJoint("pelvis_sagittal", F, M))
    elif dim == "fixed":
        z = nominal_pelvis_height(config) if pelvis_height_m is None else pelvis_height_m
        plant.WeldFrames(plant.world_frame(), pelvis.body_frame(), RigidTransform([0, 0, z]))

    if scene_graph is not None:
        _register_contact(plant, scene_graph, model, config)

    moving = [
        joint_name(leg, j) for leg in LEGS for j in LEG_JOINTS if not (dim == "sagittal" and j in SAGITTAL_HELD_JOINTS)
    ]
    actuated = moving  # URDF transmission order; verified after Finalize (check_actuator_order)
    if springs in SPRUNG_MODES:
        for name in actuated:
            j = joint_kind(name)
            if springs == "composite" and j in PITCH_JOINTS:
                continue  # eq. (18) springs come from the CompositeSpring system
            k = spring_set.stiffness[j]
            if k > 0:
                plant.AddForceElement(
                    RevoluteSpring(plant.GetJointByName(name, model), rest_angle(name, spring_set), k)
                )
    legs = np.array([0 if n.startswith("left_") else 1 for n in actuated])
    return BipedHandles(
        plant=plant,
        scene_graph=scene_graph,
        model=model,
        dim=dim,
        springs=springs,
        joint_names=actuated,
        actuator_legs=legs,
    )


def _hold_frontal_joints(plant: MultibodyPlant, model: ModelInstanceIndex) -> None:
    """Replace the roll and yaw joints by welds at zero angle (sagittal model)."""
    for leg in LEGS:
        for j in SAGITTAL_HELD_JOINTS:
            joint = plant.GetJointByName(joint_name(leg, j), model)
            parent, child = joint.frame_on_parent(), joint.frame_on_child()
            actuator = plant.GetJointActuatorByName(f"{leg}_{j}_motor", model)
            plant.RemoveJointActuator(actuator)
            plant.RemoveJoint(joint)
            plant.AddJoint(WeldJoint(f"{leg}_{j}_held", parent, child, RigidTransform()))


def _register_contact(
    plant: MultibodyPlant, scene_graph: SceneGraph, model: ModelInstanceIndex, config: BipedConfig
) -> None:
    """Ground half-space and the foot corner spheres, all from config.foot."""
    foot = config.foot
    friction = CoulombFriction(foot.mu_static, foot.mu_static)

    def props() -> ProximityProperties:
        p = ProximityProperties()
        AddContactMaterial(
            dissipation=None, point_stiffness=foot.point_contact_stiffness_N_per_m, friction=friction, properties=p
        )
        p.AddProperty("material", "relaxation_time", foot.dissipation_time_s)
        return p

    source = plant.get_source_id()
    for leg in LEGS:
        body = plant.GetBodyByName(f"{leg}_foot", model)
        for gid in plant.GetCollisionGeometriesForBody(body):
            scene_graph.RemoveGeometry(source, gid)
        for i, (sx, sy) in enumerate(_FOOT_CORNERS):
            X = RigidTransform(
                [sx * foot.width_m / 2, sy * foot.length_m / 2, -foot.ankle_height_m + foot.contact_sphere_radius_m]
            )
            plant.RegisterCollisionGeometry(
                body, X, Sphere(foot.contact_sphere_radius_m), f"{leg}_foot_corner_{i}", props()
            )
    # the floor: a 20 m x 20 m x 1 m box with its top face at z = 0
    X_floor = RigidTransform([0, 0, -0.5])
    plant.RegisterCollisionGeometry(plant.world_body(), X_floor, Box(20.0, 20.0, 1.0), "ground", props())
    plant.RegisterVisualGeometry(
        plant.world_body(), X_floor, Box(20.0, 20.0, 1.0), "ground_visual", np.array([0.85, 0.85, 0.8, 1.0])
    )


def nominal_pelvis_height(config: BipedConfig) -> float:
    """Hip height of the straight-legged robot standing on flat feet, m."""
    r = config.robot
    return r.shank.length_m + r.thigh.length_m + config.foot.ankle_height_m


def check_urdf_matches_config(plant: MultibodyPlant, model: ModelInstanceIndex, config: BipedConfig) -> None:
    """The URDF carries Table I; the config restates it. A mismatch is a ModelError."""
    r = config.robot
    expect = {
        "pelvis": (r.pelvis.mass_kg, [r.pelvis.com_m[0] - r.pelvis.length_m / 2, r.pelvis.com_m[1], r.pelvis.com_m[2]]),
    }
    for leg in LEGS:
        expect[f"{leg}_thigh"] = (
            r.thigh.mass_kg,
            [r.thigh.com_m[0], r.thigh.com_m[1], r.thigh.com_m[2] - r.thigh.length_m],
        )
        expect[f"{leg}_shank"] = (
            r.shank.mass_kg,
            [r.shank.com_m[0], r.shank.com_m[1], r.shank.com_m[2] - r.shank.length_m],
        )
        expect[f"{leg}_foot"] = (r.foot_mass_kg, None)
        for small in ("hip_yaw_link", "hip_roll_link", "ankle_link"):
            expect[f"{leg}_{small}"] = (r.small_link_mass_kg, None)
    for body_name, (mass, com) in expect.items():
        body = plant.GetBodyByName(body_name, model)
        if abs(body.default_mass() - mass) > 1e-12:
            raise ModelError(
                f"config and URDF disagree on the mass of {body_name}: "
                f"{mass} kg in the config, {body.default_mass()} kg in the URDF"
            )
        if com is not None:
            got = body.default_com()
            if np.max(np.abs(got - com)) > 1e-12:
                raise ModelError(
                    f"config and URDF disagree on the COM of {body_name}: "
                    f"{com} vs {list(got)} m (link frame at the upper joint)"
                )
    lengths = {"knee": r.thigh.length_m, "ankle_pitch": r.shank.length_m}
    for leg in LEGS:
        for j, length in lengths.items():
            joint = plant.GetJointByName(joint_name(leg, j), model)
            z = joint.frame_on_parent().GetFixedPoseInBodyFrame().translation()[2]
            if abs(-z - length) > 1e-12:
                raise ModelError(
                    f"config and URDF disagree on the link above {leg}_{j}: "
                    f"{length} m in the config, {-z} m in the URDF"
                )
        hip = plant.GetJointByName(joint_name(leg, "hip_yaw"), model)
        x = hip.frame_on_parent().GetFixedPoseInBodyFrame().translation()[0]
        if abs(abs(x) * 2 - r.pelvis.length_m) > 1e-12:
            raise ModelError(
                f"config and URDF disagree on the pelvis length: "
                f"{r.pelvis.length_m} m in the config, {abs(x) * 2} m in the URDF"
            )
