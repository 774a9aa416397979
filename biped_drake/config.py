"""Typed configuration of the semi-active biped (the paper's numbers plus our assumptions).

Every field states its unit and its source: a table, section or equation of the paper (cited in
docs/paper.md), or "assumption"; the reasons behind them are in docs/config_notes.md, by field.
Configs are YAML files loaded with `pydrake.common.yaml.yaml_load_typed`; `load_config` adds the
checks that name the offending field (unknown key, wrong type, out-of-range value) and raises
`ConfigError`.
"""

import dataclasses as dc
import hashlib
import math
import typing
from pathlib import Path

import numpy as np
import yaml
from pydrake.common.yaml import yaml_dump_typed, yaml_load_typed

from biped_drake.choices import (
    COMMAND_LINE_COSTS,
    COSTS,
    CROSS_ROWS,
    DRIVES,
    FRONTAL_DESIGNS,
    FRONTAL_JOINTS,
    GRADIENTS,
    LEG_JOINTS,
    LEGS,
    MOTOR_STATES,
    OFF_STATES,
    PAPER_SSP_SOLVES,
    PITCH_JOINTS,
    REST_ANGLE_RULES,
    ROW_SCREENINGS,
    SOLVERS,
    SPRING_MODES,
    VARIABLE_SCALINGS,
    ZMP_RULES,
    must_be_one_of,
)


class ConfigError(ValueError):
    """A config value is malformed or out of range; the message names file, field and rule."""


@dc.dataclass
class LinkParams:
    """One link of Table I. Frame at the link's lower joint, x lateral, y forward, z up."""

    length_m: float = 0.1  # m, Table I l_i
    mass_kg: float = 0.25  # kg, Table I m_i
    com_m: list[float] = dc.field(default_factory=lambda: [0.0, -0.01, 0.01])  # m, Table I r_c,i
    inertia_box_m: list[float] = dc.field(
        default_factory=lambda: [0.03, 0.03, 0.06]
    )  # m, box sides (x, y, z) giving the rotational inertia; assumption


@dc.dataclass
class JointRanges:
    """[lower, upper] of each joint type, deg, both legs: the URDF's joint limits."""

    hip_yaw: list[float] = dc.field(default_factory=lambda: [-45.0, 45.0])  # deg; assumption
    hip_roll: list[float] = dc.field(default_factory=lambda: [-45.0, 45.0])  # deg; assumption
    hip_pitch: list[float] = dc.field(default_factory=lambda: [-90.0, 90.0])  # deg; assumption
    knee: list[float] = dc.field(default_factory=lambda: [-5.0, 120.0])  # deg, positive = flexion; assumption
    ankle_pitch: list[float] = dc.field(default_factory=lambda: [-60.0, 60.0])  # deg; assumption
    ankle_roll: list[float] = dc.field(default_factory=lambda: [-45.0, 45.0])  # deg; assumption

    def as_dict(self) -> dict[str, list[float]]:
        return {name: [float(v) for v in getattr(self, name)] for name in LEG_JOINTS}


@dc.dataclass
class RobotParams:
    """Table I of the paper (kinematic and mass data), the rest of the URDF, and joint damping."""

    shank: LinkParams = dc.field(  # Table I, i = 1
        default_factory=lambda: LinkParams(0.1, 0.25, [0.0, -0.01, 0.01], [0.03, 0.03, 0.06])
    )
    thigh: LinkParams = dc.field(  # Table I, i = 2
        default_factory=lambda: LinkParams(0.1, 0.24, [0.0, -0.01, 0.085], [0.03, 0.03, 0.06])
    )
    pelvis: LinkParams = dc.field(  # Table I, i = 3 (length = distance between the hips)
        default_factory=lambda: LinkParams(0.09, 0.19, [0.045, -0.01, 0.025], [0.09, 0.03, 0.03])
    )
    small_link_mass_kg: float = 0.002  # kg, each of the 3 intermediate links per leg; assumption
    small_link_size_m: float = 0.01  # m, side of each intermediate link's uniform cube; assumption
    foot_mass_kg: float = 0.01  # kg, assumption: the paper neglects the foot's weight
    joint_limits_deg: JointRanges = dc.field(default_factory=JointRanges)  # deg, the URDF's joint limits; assumption
    urdf_damping_Nms_per_rad: float = 0.488  # N*m*s/rad, the URDF's joint damping; section V
    urdf: str = ""  # a hand-edited URDF (path or package://biped_drake/ URL); "": made from the config
    joint_damping_Nms_per_rad: float = 0.0165  # N*m*s/rad, mechanical, motor on or off; section V less the back-EMF
    gear_coulomb_friction_Nm: float = 0.0  # N*m at the joint, the gear's dry friction (simulation only); assumption
    gear_friction_slip_rad_per_s: float = 1.0e-3  # rad/s, below it the dry friction acts as viscous; assumption
    sensor_offset_deg: float = 0.0  # deg, each angle sensor's constant offset; 0: calibrated (docs/energy.md)
    sensor_offset_seed: int = 0  # 1, seeds the offsets' signs, one per joint
    gear_backlash_deg: float = 0.0  # deg, the gear's lost motion (whole band); 0: none; study knob (docs/energy.md)


@dc.dataclass
class FootParams:
    """Foot sole and contact. The paper gives no foot data (it neglects the foot)."""

    length_m: float = 0.07  # m, along y; assumption (a small-biped foot)
    width_m: float = 0.07  # m, along x; assumption
    ankle_height_m: float = 0.015  # m, ankle axes above the sole; assumption
    contact_sphere_radius_m: float = 0.002  # m, one sphere at each sole corner; assumption
    sole_thickness_m: float = 0.005  # m, the foot's mass a uniform sole plate this thick; assumption
    mu_static: float = 1.05  # 1, section V (identified on the prototype)
    point_contact_stiffness_N_per_m: float = 1.0e6  # N/m per corner; assumption: a hard floor (docs/paper.md)
    dissipation_time_s: float = 0.01  # s, SAP relaxation time; assumption


@dc.dataclass
class GaitTiming:
    """Posture instants of one step (Fig. 2) and the step length (section V)."""

    t1_s: float = 0.0  # s, posture 1: SSP starts (section V)
    t3_s: float = 0.5  # s, posture 3: swing foot lands, DSP starts (section V)
    t4_s: float = 1.0  # s, posture 4: control passes to the front leg (section V)
    t5_s: float = 1.5  # s, posture 5 = posture 1 with legs exchanged (section V)
    step_length_m: float = 0.08  # m, l_step, the swing foot's travel per step; section V (docs/paper.md)

    @property
    def ankle_separation_m(self) -> float:
        """Distance between the ankles in double support, m: l_step / 2 (the swing foot goes from
        l_step / 2 behind the stance ankle to l_step / 2 in front of it, docs/paper.md)."""
        return 0.5 * self.step_length_m

    @property
    def pelvis_advance_m(self) -> float:
        """How far the robot moves forward per step, m: l_step / 2 (the paper's speed
        l_step / (2 (t5 - t1)), section V)."""
        return 0.5 * self.step_length_m

    @property
    def step_duration_s(self) -> float:
        """Duration of one step t5 - t1 in s (the paper's 'walking cycle', eq. 15)."""
        return self.t5_s - self.t1_s


@dc.dataclass
class TableIIPosture:
    """Active-leg angles of Table II, in degrees as printed ("X/180 rad" read as X deg, docs/paper.md).

    The paper's signs; `model.postures` maps them onto the URDF joints
    (ankle_pitch = theta_1p, knee = theta_2p, hip_pitch = -theta_3p).
    """

    theta1_pitch_deg: float = 0.0  # deg, ankle pitch
    theta2_pitch_deg: float = 0.0  # deg, knee
    theta3_pitch_deg: float = 0.0  # deg, hip pitch
    theta1_roll_deg: float = 0.0  # deg, ankle roll
    theta3_roll_deg: float = 0.0  # deg, hip roll


@dc.dataclass
class PostureParams:
    """Targets and margins of the quasi-static postures 1, 3, 5 (section III-2)."""

    posture1: TableIIPosture = dc.field(  # Table II, posture 1
        default_factory=lambda: TableIIPosture(18.0, 33.1, -20.0, 22.5, 22.5)
    )
    posture3: TableIIPosture = dc.field(  # Table II, posture 3
        default_factory=lambda: TableIIPosture(13.9, 30.8, -0.65, 22.5, 22.5)
    )
    com_margin_m: float = 0.01  # m, COM at least this far inside the active foot; assumption
    min_knee_flexion_deg: float = 30.0  # deg, at postures 1, 3, 5; assumption


@dc.dataclass
class JointValues:
    """One number per joint type, applied to both legs (the springs are physical and tied)."""

    hip_yaw: float = 0.0
    hip_roll: float = 0.0
    hip_pitch: float = 0.0
    knee: float = 0.0
    ankle_pitch: float = 0.0
    ankle_roll: float = 0.0

    def as_dict(self) -> dict[str, float]:
        return {name: float(getattr(self, name)) for name in LEG_JOINTS}


@dc.dataclass
class CompositeParams:
    """Appended springs of eq. (18) on the pitch joints, sized by eq. (19) (section V)."""

    activation_margin_deg: float = 5.0  # deg, activation angle's distance from posture 3; assumption
    activation_angles_deg: dict[str, float] = dc.field(
        default_factory=dict
    )  # deg, per pitch joint, overrides the margin rule
    k_prime_Nm_per_rad: dict[str, float] = dc.field(
        default_factory=dict
    )  # N*m/rad, per pitch joint, overrides eq. (19)


@dc.dataclass
class SpringParams:
    """Torsional springs in parallel with every joint motor (section II, eq. 2)."""

    mode: str = "linear"  # none | linear | composite (eq. 18); section II
    stiffness_Nm_per_rad: JointValues = dc.field(  # N*m/rad, the optimizers' start; assumption
        default_factory=lambda: JointValues(
            hip_yaw=0.5, hip_roll=0.5, hip_pitch=0.5, knee=0.5, ankle_pitch=0.5, ankle_roll=0.5
        )
    )
    rest_angle_rule: str = "average_postures_1_3"  # average_postures_1_3 (section V) | explicit
    rest_angles_deg: JointValues = dc.field(
        default_factory=JointValues
    )  # deg, used by 'explicit' and for the roll and yaw joints
    stiffness_bounds_Nm_per_rad: list[float] = dc.field(
        default_factory=lambda: [0.0, 3.0]
    )  # N*m/rad, K's bounds; section IV, values assumption
    stiffness_grid_points: int = 4  # points per pitch joint on the K grid (section IV); assumption
    frontal_stiffness_grid_Nm_per_rad: list[float] = dc.field(
        default_factory=lambda: [0.2, 0.5, 1.0, 2.0]
    )  # N*m/rad, tried by `frontal` per roll and yaw spring; assumption
    fixed_stiffness: bool = False  # true: K held at stiffness_Nm_per_rad (a study knob); false: optimized (section IV)
    composite: CompositeParams = dc.field(default_factory=CompositeParams)


@dc.dataclass
class MotorParams:
    """DC gearmotor per joint (section VI: 'DC motors with gear reduction'; the paper names none).

    Default: the ROBOTIS Dynamixel AX-12A servo (an assumption: the paper's motors are unknown);
    its datasheet figures and how the fields follow from them: docs/config_notes.md.
    """

    name: str = "ROBOTIS Dynamixel AX-12A (12 V, 254:1)"  # the part, named in reports
    supply_voltage_V: float = 12.0  # V, datasheet nominal
    winding_resistance_ohm: float = 8.0  # ohm, 12 V / 1.5 A stall; datasheet
    torque_constant_Nm_per_A: float = 0.007647  # N*m/A (= V*s/rad) at the motor shaft; datasheet no-load speed
    gear_ratio: float = 254.0  # 1, datasheet
    gearbox_efficiency: float = 0.515  # 1; datasheet stall torque
    no_load_current_A: float = 0.0  # A, drawn while powered and turning; not published
    count_no_load_current: bool = False  # add the no-load current to |I| of a powered motor (metrics)
    standby_current_A: float = 0.0  # A, an enabled driver's own draw; 0: not counted; study knob (docs/energy.md)
    off_state: str = "open"  # open | short: a disabled driver's winding; assumption
    drive: str = "pwm"  # pwm | pwm_regenerative | linear; assumption (docs/energy.md)
    torque_limit_Nm: float = 1.47  # N*m at the joint, the URDF's effort limit; assumption
    speed_limit_rad_per_s: float = 23.0  # rad/s at the joint, the URDF's velocity limit (not enforced); assumption
    back_emf_compensated: bool = False  # true: torque drive, no back-EMF damping | false: voltage drive (section II)

    @property
    def back_emf_damping_Nms_per_rad(self) -> float:
        """Joint damping of the motor's back-EMF while its driver is on, N*m*s/rad:
        (k_t N)^2 / R for an uncompensated voltage drive, 0 when the drive compensates it."""
        if self.back_emf_compensated:
            return 0.0
        return (self.torque_constant_Nm_per_A * self.gear_ratio) ** 2 / self.winding_resistance_ohm


def joint_damping(config: "BipedConfig", powered) -> np.ndarray:
    """Damping a joint feels, N*m*s/rad: mechanical always, plus the motor's back-EMF damping
    where its driver is on (`powered`: bool, bool array or gains 0..1), and everywhere when a
    disabled driver shorts its winding (`motor.off_state: short`)."""
    return config.robot.joint_damping_Nms_per_rad + config.motor.back_emf_damping_Nms_per_rad * driver_damping_gain(
        config.motor, powered
    )


def driver_damping_gain(motor, gain):
    """Share (0..1) of the back-EMF damping b_e a joint feels at driver gain g: g for an open
    circuit when off, 1 when off means a shorted winding."""
    gain = np.asarray(gain, float)
    return np.ones_like(gain) if motor.off_state == "short" else gain


def added_powered_damping(config: "BipedConfig") -> float:
    """N*m*s/rad a joint gains when its driver goes from off to on."""
    return float(joint_damping(config, True) - joint_damping(config, False))


@dc.dataclass
class ControllerParams:
    """PD + feedforward (section VI) and the semi-active hand-over."""

    kp_Nm_per_rad: JointValues = dc.field(  # N*m/rad; assumption (tuned in simulation)
        default_factory=lambda: JointValues(
            hip_yaw=50.0, hip_roll=10.0, hip_pitch=10.0, knee=10.0, ankle_pitch=10.0, ankle_roll=10.0
        )
    )
    kd_Nms_per_rad: JointValues = dc.field(  # N*m*s/rad; assumption
        default_factory=lambda: JointValues(
            hip_yaw=0.5, hip_roll=0.1, hip_pitch=0.1, knee=0.1, ankle_pitch=0.1, ankle_roll=0.1
        )
    )
    handover_fraction_of_cycle: float = 0.015  # 1, section VI: gains cross within 1.5 % of a cycle (one step)
    first_active_leg: str = "left"  # left | right: the leg powered in the first SSP (Fig. 2)
    passive_powered_3d: list[str] = dc.field(
        default_factory=list
    )  # joint kinds whose motors stay on at the passive leg in 3D; []: the paper
    step_advance_gain_Nm_per_m: float = 15.0  # N*m/m, the step-to-step balance's gain; beyond the paper
    stance_ankle_bias_limit_Nm: float = 0.3  # N*m, the balance's bias stays within +-this; assumption
    step_advance_powered: bool = False  # the balance on the powered robot too; assumption


@dc.dataclass
class SimulationParams:
    """Discrete plant (SAP) and the fall detector."""

    time_step_s: float = 1.0e-3  # s, plant update period; assumption
    fall_pelvis_height_m: float = 0.12  # m, pelvis below this is a fall; assumption (hip height ~0.18 m)
    fall_pelvis_roll_deg: float = 30.0  # deg, pelvis roll beyond it is a fall (3D); assumption
    dsp_contact_loss_s: float = 0.05  # s, a foot off the floor this long in double support is a fall; assumption
    fall_check_period_s: float = 0.005  # s, how often the fall detector and the contact clock look; assumption


@dc.dataclass
class PaperProcedureParams:
    """Section IV's sequential procedure (`optimize --method paper`, design.optimizer.paper_procedure): how
    its SSP stage reads the fourth modification."""

    ssp_solve: str = "cross_iteration_then_joint"  # cross_iteration | cross_iteration_then_joint | joint_then_cross_iteration; section IV, Fig. 4's fourth modification
    cross_tolerance_rad: float = 1e-5  # rad, the cross-iteration's stop; section IV ("say, 1e-5")
    cross_rounds: int = 20  # most rounds of the cross-iteration; assumption
    cross_rows: str = "all_but_other"  # all_but_other | nonsliding (section IV as written)


@dc.dataclass
class OptimizationParams:
    """Section IV of the paper."""

    polynomial_order: int = 7  # eq. (16), section V
    samples_per_step: int = 31  # N equally spaced instants in [t1, t5] (section IV); assumption
    ssp_lengthen_factors: list[float] = dc.field(
        default_factory=lambda: [1.0, 2.0, 3.0]
    )  # x (t3 - t1), SSP durations tried, first feasible kept; section IV, values assumption
    swing_clearance_m: float = (
        0.005  # m, swing sole at least this x sin(pi s) up in SSP; eq. (13) made strict, assumption
    )
    solver: str = "snopt"  # snopt | ipopt
    gradients: str = "exact"  # exact (JAX forward-mode AD) | forward_difference
    variable_scaling: str = "cost_curvature"  # cost_curvature | none
    row_screening: str = "slack"  # slack | none
    dsp_lengthen_factors: list[float] = dc.field(
        default_factory=lambda: [1.0, 2.0]
    )  # x (t4 - t3), (t5 - t4), DSP durations tried; section IV, values assumption
    min_normal_force_fraction: float = 0.05  # 1, least share of the weight on each foot in contact; assumption
    zmp_margin_m: float = 0.001  # m, ZMP / CoP kept this far inside (the evaluator checks >= 0); assumption
    integration_step_s: float = 0.01  # s, Gamma_SSP's largest integration step; assumption
    dsp_samples: int = 121  # instants per DSP phase for J and the constraints; assumption
    zmp_rule: str = "per_foot"  # per_foot | support_polygon (section III as written) (docs/paper.md)
    dsp_passive_ankle: str = "passive"  # passive (the paper) | powered
    swing: str = "passive"  # passive (the paper) | powered: every motor on
    swing_ankle: str = "powered"  # powered (the paper's lumped foot) | passive
    cost: str = "torque_squared"  # torque_squared (eq. 15) | electrical | powered_torque_squared
    liftoff_zmp_window_s: float = 0.05  # s, after lift-off the stance CoP is reported, not bounded; assumption
    paper_procedure: PaperProcedureParams = dc.field(default_factory=PaperProcedureParams)


@dc.dataclass
class FrontalParams:
    """The 3D step's frontal plane (footnote 1 of the paper), on the sagittal step."""

    design: str = "optimized"  # optimized (footnote 1) | sway (IK on a lateral sway, the earlier reading)
    solver: str = "ipopt"  # ipopt | snopt; SNOPT's minor iterations are slow on the design's ~6000 rows
    max_iterations: int = 300  # the solver's iterations; from a warm start it is feasible well within; assumption
    cost: str = "electrical"  # electrical (the motors' supply energy, the figure compared) | torque_squared (eq. 15)
    correction_degree: int = 8  # the swing joints' correction polynomials' degree; assumption
    stance_pitch_correction_degree: int = (
        3  # SSP stance pitch corrections' degree (-1: the sagittal step's motion); assumption
    )
    passive_torque_tolerance_Nm: float = 0.003  # N*m, the most an unpowered swing joint may still need; assumption
    table_ii_rolls: bool = False  # the postures' rolls fixed at Table II's, else designed
    dsp_row_stride: int = 2  # DSP instants between the design's rows (every SSP one); assumption
    feet_gap_m: float = 0.005  # m, the swing ankle kept a sole's width and this apart sideways; assumption
    joint_limit_margin_rad: float = 0.02  # rad, the designed joints kept this far inside their limits; assumption
    switched_off_swing: list[str] = dc.field(
        default_factory=lambda: ["ankle_pitch"]
    )  # swing joints unpowered in SSP but not designed passive (their motion the sagittal step's)


@dc.dataclass
class BipedConfig:
    """Everything a run needs; `configs/paper.yaml` is the paper's default."""

    robot: RobotParams = dc.field(default_factory=RobotParams)
    foot: FootParams = dc.field(default_factory=FootParams)
    timing: GaitTiming = dc.field(default_factory=GaitTiming)
    postures: PostureParams = dc.field(default_factory=PostureParams)
    springs: SpringParams = dc.field(default_factory=SpringParams)
    motor: MotorParams = dc.field(default_factory=MotorParams)
    controller: ControllerParams = dc.field(default_factory=ControllerParams)
    simulation: SimulationParams = dc.field(default_factory=SimulationParams)
    optimization: OptimizationParams = dc.field(default_factory=OptimizationParams)
    frontal: FrontalParams = dc.field(default_factory=FrontalParams)

    def hash(self) -> str:
        """Short SHA-256 of the canonical YAML dump; identifies the config in artifacts."""
        return hashlib.sha256(dump_config(self).encode()).hexdigest()[:16]


def default_config_path() -> Path:
    """`configs/paper.yaml` of the source tree, else the copy shipped in the package."""
    source_tree = Path(__file__).resolve().parent.parent / "configs" / "paper.yaml"
    if source_tree.is_file():
        return source_tree
    from importlib import resources

    return Path(str(resources.files("biped_drake.configs") / "paper.yaml"))


def dump_config(config: BipedConfig) -> str:
    return yaml_dump_typed(config)


def load_config(path: str | Path | None = None) -> BipedConfig:
    """Load and validate a YAML config (default: configs/paper.yaml). Raises ConfigError.

    A config may name another as `base: FILE` (relative to itself): its own fields then
    override the base's, section by section (a reading of the paper as a few changed values)."""
    path = Path(path) if path is not None else default_config_path()
    if not path.is_file():
        raise ConfigError(f"{path}: config file not found")
    text = path.read_text()
    return config_from_yaml(text, source=str(path), folder=path.parent)


def _read_raw(text: str, source: str, folder: Path | None, seen: tuple = ()) -> dict:
    """The YAML mapping of a config, its `base` chain merged in."""
    try:
        raw = yaml.safe_load(text)
    except yaml.YAMLError as e:
        raise ConfigError(f"{source}: not valid YAML: {str(e).splitlines()[0]}") from None
    if raw is None:
        raw = {}
    if not isinstance(raw, dict):
        raise ConfigError(f"{source}: top level must be a mapping of sections")
    _resolve_urdf_path(raw, folder)
    if "base" not in raw:
        return raw
    base = raw.pop("base")
    if not isinstance(base, str) or folder is None:
        raise ConfigError(f"{source}: base = {base!r}: expected the path of another config file")
    path = (folder / base).resolve()
    if not path.is_file():
        raise ConfigError(f"{source}: base: {path}: config file not found")
    if path in seen:
        raise ConfigError(f"{source}: base: {path} includes itself")
    return _merge(_read_raw(path.read_text(), str(path), path.parent, seen + (path,)), raw)


def _resolve_urdf_path(raw: dict, folder: Path | None) -> None:
    """robot.urdf as a path relative to the config file that names it, made absolute (a
    package:// URL stays)."""
    robot = raw.get("robot")
    value = robot.get("urdf") if isinstance(robot, dict) else None
    if folder is None or not isinstance(value, str) or not value or value.startswith("package://"):
        return
    if not Path(value).is_absolute():
        robot["urdf"] = str((folder / value).resolve())


def _merge(base: dict, over: dict) -> dict:
    out = dict(base)
    for key, value in over.items():
        out[key] = _merge(out[key], value) if isinstance(value, dict) and isinstance(out.get(key), dict) else value
    return out


def config_from_yaml(text: str, *, source: str = "<string>", folder: Path | None = None) -> BipedConfig:
    raw = _read_raw(text, source, folder)
    if folder is not None:  # what was read, its `base` merged in
        text = yaml.safe_dump(raw, sort_keys=False)
    _check_schema(raw, BipedConfig, "", source)
    try:
        config = yaml_load_typed(schema=BipedConfig, data=text)
    except Exception as e:  # the schema check above should have caught it; keep one line
        raise ConfigError(f"{source}: {str(e).splitlines()[0]}") from None
    validate_config(config, source=source)
    return config


def _check_schema(raw: typing.Any, schema: type, prefix: str, source: str) -> None:
    """Unknown keys and wrong types, with the dotted field name."""
    hints = typing.get_type_hints(schema)
    names = {f.name for f in dc.fields(schema)}
    for key, value in raw.items():
        field = f"{prefix}{key}"
        if key not in names:
            raise ConfigError(f"{source}: {field}: unknown field (known: {', '.join(sorted(names))})")
        _check_type(value, hints[key], field, source)


def _check_type(value: typing.Any, hint: typing.Any, field: str, source: str) -> None:
    def bad(expected: str) -> typing.NoReturn:
        hint_text = ""
        if isinstance(value, str):
            try:
                float(value)
                hint_text = " (YAML reads a number like 5.0e5 as text: write 5.0e+5)"
            except ValueError:
                pass
        raise ConfigError(f"{source}: {field} = {value!r}: expected {expected}{hint_text}")

    origin = typing.get_origin(hint)
    if dc.is_dataclass(hint):
        if not isinstance(value, dict):
            bad(f"a mapping of {hint.__name__} fields")
        _check_schema(value, hint, f"{field}.", source)
    elif hint is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            bad("a number")
        if not math.isfinite(float(value)):
            bad("a finite number")
    elif hint is int:
        if isinstance(value, bool) or not isinstance(value, int):
            bad("an integer")
    elif hint is str:
        if not isinstance(value, str):
            bad("a string")
    elif hint is bool:
        if not isinstance(value, bool):
            bad("true or false")
    elif origin is list:
        (item,) = typing.get_args(hint)
        if not isinstance(value, list):
            bad("a list")
        for i, v in enumerate(value):
            _check_type(v, item, f"{field}[{i}]", source)
    elif origin is dict:
        _, item = typing.get_args(hint)
        if not isinstance(value, dict):
            bad("a mapping")
        for k, v in value.items():
            _check_type(v, item, f"{field}.{k}", source)


class _RangeCheck:
    """The range checks' verdicts on `config` read from `source`: the first violation raises
    ConfigError naming the file, the field and the rule."""

    def __init__(self, config: BipedConfig, source: str):
        self.config, self.source = config, source

    def fail(self, field: str, value: typing.Any, rule: str) -> typing.NoReturn:
        raise ConfigError(f"{self.source}: {field} = {value!r}: {rule}")

    def one_of(self, field: str, value: typing.Any, allowed) -> None:
        if value not in allowed:
            self.fail(field, value, must_be_one_of(allowed))

    def positive(self, field: str, value: float) -> None:
        if not value > 0:
            self.fail(field, value, "must be > 0")

    def positive_fields(self, section: str, names: str) -> None:
        """Each of the space-separated `names` of the config's `section` must be > 0, in turn."""
        for name in names.split():
            self.positive(f"{section}.{name}", getattr(getattr(self.config, section), name))


def _check_robot(config: BipedConfig, check: _RangeCheck) -> None:
    """The `robot` section: the links, joint limits, damping, gear friction and sensor errors."""
    r = config.robot
    for name in ("shank", "thigh", "pelvis"):
        link = getattr(r, name)
        check.positive(f"robot.{name}.length_m", link.length_m)
        check.positive(f"robot.{name}.mass_kg", link.mass_kg)
        if len(link.com_m) != 3:
            check.fail(f"robot.{name}.com_m", link.com_m, "must have 3 entries (x, y, z)")
        if len(link.inertia_box_m) != 3 or min(link.inertia_box_m) <= 0:
            check.fail(f"robot.{name}.inertia_box_m", link.inertia_box_m, "must be 3 sides (x, y, z) > 0")
    check.positive("robot.small_link_mass_kg", r.small_link_mass_kg)
    check.positive("robot.small_link_size_m", r.small_link_size_m)
    check.positive("robot.foot_mass_kg", r.foot_mass_kg)
    for joint, lo_hi in r.joint_limits_deg.as_dict().items():
        if len(lo_hi) != 2 or not -180.0 <= lo_hi[0] < lo_hi[1] <= 180.0:
            check.fail(
                f"robot.joint_limits_deg.{joint}", lo_hi, "must be [lower, upper] with -180 <= lower < upper <= 180"
            )
    if r.urdf_damping_Nms_per_rad < 0:
        check.fail("robot.urdf_damping_Nms_per_rad", r.urdf_damping_Nms_per_rad, "damping must be >= 0")
    if r.urdf.startswith("package://"):
        if not r.urdf.startswith("package://biped_drake/"):
            check.fail("robot.urdf", r.urdf, "a package URL must be package://biped_drake/FILE")
    elif r.urdf and not Path(r.urdf).is_file():
        check.fail("robot.urdf", r.urdf, "URDF file not found")
    if r.joint_damping_Nms_per_rad < 0:
        check.fail("robot.joint_damping_Nms_per_rad", r.joint_damping_Nms_per_rad, "damping must be >= 0")
    if r.gear_coulomb_friction_Nm < 0:
        check.fail("robot.gear_coulomb_friction_Nm", r.gear_coulomb_friction_Nm, "friction torque must be >= 0")
    check.positive("robot.gear_friction_slip_rad_per_s", r.gear_friction_slip_rad_per_s)
    for name in ("sensor_offset_deg", "gear_backlash_deg"):
        value = getattr(r, name)
        if not (np.isfinite(value) and 0 <= value < 90):
            check.fail(f"robot.{name}", value, "must be >= 0 and < 90 deg")
    if r.sensor_offset_seed < 0:
        check.fail("robot.sensor_offset_seed", r.sensor_offset_seed, "seed must be >= 0")


def _check_foot(config: BipedConfig, check: _RangeCheck) -> None:
    """The `foot` section: the sole and its contact."""
    f = config.foot
    check.positive_fields(
        "foot",
        "length_m width_m ankle_height_m contact_sphere_radius_m point_contact_stiffness_N_per_m dissipation_time_s",
    )
    if not f.mu_static > 0:
        check.fail("foot.mu_static", f.mu_static, "friction coefficient must be > 0")
    if f.contact_sphere_radius_m >= f.ankle_height_m:
        check.fail("foot.contact_sphere_radius_m", f.contact_sphere_radius_m, "must be < foot.ankle_height_m")
    check.positive("foot.sole_thickness_m", f.sole_thickness_m)
    if f.sole_thickness_m >= f.ankle_height_m:
        check.fail("foot.sole_thickness_m", f.sole_thickness_m, "must be < foot.ankle_height_m")


def _check_timing(config: BipedConfig, check: _RangeCheck) -> None:
    """The `timing` section: the step's phase times and length."""
    t = config.timing
    if not (t.t1_s < t.t3_s < t.t4_s < t.t5_s):
        check.fail("timing", [t.t1_s, t.t3_s, t.t4_s, t.t5_s], "must satisfy t1_s < t3_s < t4_s < t5_s")
    check.positive("timing.step_length_m", t.step_length_m)


def _check_postures(config: BipedConfig, check: _RangeCheck) -> None:
    """The `postures` section: the postures' COM margin."""
    f = config.foot
    p = config.postures
    if p.com_margin_m < 0:
        check.fail("postures.com_margin_m", p.com_margin_m, "must be >= 0")
    if p.com_margin_m >= f.length_m / 2:
        check.fail("postures.com_margin_m", p.com_margin_m, "must be < half of foot.length_m")


def _check_springs(config: BipedConfig, check: _RangeCheck) -> None:
    """The `springs` section: the spring model, its stiffness bounds and grids, the composite springs."""
    s = config.springs
    check.one_of("springs.mode", s.mode, SPRING_MODES)
    for joint, k in s.stiffness_Nm_per_rad.as_dict().items():
        if k < 0:
            check.fail(f"springs.stiffness_Nm_per_rad.{joint}", k, "stiffness must be >= 0")
    check.one_of("springs.rest_angle_rule", s.rest_angle_rule, REST_ANGLE_RULES)
    lo_hi = s.stiffness_bounds_Nm_per_rad
    if len(lo_hi) != 2 or not (0 <= lo_hi[0] < lo_hi[1]):
        check.fail("springs.stiffness_bounds_Nm_per_rad", lo_hi, "must be [low, high] with 0 <= low < high")
    if s.stiffness_grid_points < 1:
        check.fail("springs.stiffness_grid_points", s.stiffness_grid_points, "must be >= 1")
    lo_k, hi_k = s.stiffness_bounds_Nm_per_rad[0], s.stiffness_bounds_Nm_per_rad[-1]
    if not s.frontal_stiffness_grid_Nm_per_rad or any(
        not (lo_k <= k <= hi_k) or k <= 0 for k in s.frontal_stiffness_grid_Nm_per_rad
    ):
        check.fail(
            "springs.frontal_stiffness_grid_Nm_per_rad",
            s.frontal_stiffness_grid_Nm_per_rad,
            "must be a non-empty list of stiffnesses > 0 within springs.stiffness_bounds_Nm_per_rad",
        )
    c = s.composite
    if c.activation_margin_deg <= 0:
        check.fail("springs.composite.activation_margin_deg", c.activation_margin_deg, "must be > 0")
    for table, name in (
        (c.activation_angles_deg, "activation_angles_deg"),
        (c.k_prime_Nm_per_rad, "k_prime_Nm_per_rad"),
    ):
        for joint, value in table.items():
            if joint not in PITCH_JOINTS:
                check.fail(
                    f"springs.composite.{name}.{joint}", value, f"joint must be one of {', '.join(PITCH_JOINTS)}"
                )
    for joint, value in c.k_prime_Nm_per_rad.items():
        if value < 0:
            check.fail(f"springs.composite.k_prime_Nm_per_rad.{joint}", value, "stiffness must be >= 0")


def _check_motor(config: BipedConfig, check: _RangeCheck) -> None:
    """The `motor` section: the gearmotor and its drive."""
    m = config.motor
    check.positive_fields(
        "motor",
        "supply_voltage_V winding_resistance_ohm torque_constant_Nm_per_A gear_ratio torque_limit_Nm speed_limit_rad_per_s",
    )
    if not 0 < m.gearbox_efficiency <= 1:
        check.fail("motor.gearbox_efficiency", m.gearbox_efficiency, "must be in (0, 1]")
    if m.no_load_current_A < 0:
        check.fail("motor.no_load_current_A", m.no_load_current_A, "must be >= 0")
    if not np.isfinite(m.standby_current_A) or m.standby_current_A < 0:
        check.fail("motor.standby_current_A", m.standby_current_A, "must be >= 0")
    check.one_of("motor.off_state", m.off_state, OFF_STATES)
    check.one_of("motor.drive", m.drive, DRIVES)


def _check_controller(config: BipedConfig, check: _RangeCheck) -> None:
    """The `controller` section: the gains, the hand-over and the legs it powers."""
    t = config.timing
    ctrl = config.controller
    for joint, k in ctrl.kp_Nm_per_rad.as_dict().items():
        if k < 0:
            check.fail(f"controller.kp_Nm_per_rad.{joint}", k, "gain must be >= 0")
    for joint, k in ctrl.kd_Nms_per_rad.as_dict().items():
        if k < 0:
            check.fail(f"controller.kd_Nms_per_rad.{joint}", k, "gain must be >= 0")
    if not 0 < ctrl.handover_fraction_of_cycle < 0.5:
        check.fail("controller.handover_fraction_of_cycle", ctrl.handover_fraction_of_cycle, "must be in (0, 0.5)")
    window = ctrl.handover_fraction_of_cycle * t.step_duration_s
    if window / 2 > min(t.t4_s - t.t3_s, t.t5_s - t.t4_s):
        check.fail(
            "controller.handover_fraction_of_cycle",
            ctrl.handover_fraction_of_cycle,
            "hand-over window must fit inside the double support phase",
        )
    check.one_of("controller.first_active_leg", ctrl.first_active_leg, LEGS)
    if any(k not in FRONTAL_JOINTS for k in ctrl.passive_powered_3d) or len(set(ctrl.passive_powered_3d)) < len(
        ctrl.passive_powered_3d
    ):
        check.fail(
            "controller.passive_powered_3d", ctrl.passive_powered_3d, f"must list distinct kinds of {FRONTAL_JOINTS}"
        )
    for name in ("step_advance_gain_Nm_per_m", "stance_ankle_bias_limit_Nm"):
        value = getattr(ctrl, name)
        if not np.isfinite(value) or value < 0:
            check.fail(f"controller.{name}", value, "must be >= 0")


def _check_simulation(config: BipedConfig, check: _RangeCheck) -> None:
    """The `simulation` section: the plant step and the fall detector."""
    sim = config.simulation
    check.positive("simulation.time_step_s", sim.time_step_s)
    check.positive("simulation.fall_pelvis_height_m", sim.fall_pelvis_height_m)
    if not 0 < sim.fall_pelvis_roll_deg < 90:
        check.fail("simulation.fall_pelvis_roll_deg", sim.fall_pelvis_roll_deg, "must be in (0, 90) deg")
    check.positive("simulation.dsp_contact_loss_s", sim.dsp_contact_loss_s)
    check.positive("simulation.fall_check_period_s", sim.fall_check_period_s)


def _check_optimization(config: BipedConfig, check: _RangeCheck) -> None:
    """The `optimization` section: the step problem, its solver and the paper procedure."""
    o = config.optimization
    if o.polynomial_order < 1:
        check.fail("optimization.polynomial_order", o.polynomial_order, "must be >= 1")
    if o.samples_per_step < 4:
        check.fail("optimization.samples_per_step", o.samples_per_step, "must be >= 4")
    if not o.ssp_lengthen_factors or min(o.ssp_lengthen_factors) < 1.0:
        check.fail(
            "optimization.ssp_lengthen_factors", o.ssp_lengthen_factors, "must be a non-empty list of factors >= 1"
        )
    if o.swing_clearance_m < 0:
        check.fail("optimization.swing_clearance_m", o.swing_clearance_m, "must be >= 0")
    if not 1e-4 <= o.integration_step_s <= 0.02:
        check.fail("optimization.integration_step_s", o.integration_step_s, "must be within [0.0001, 0.02] s")
    if not o.dsp_lengthen_factors or min(o.dsp_lengthen_factors) < 1.0:
        check.fail(
            "optimization.dsp_lengthen_factors", o.dsp_lengthen_factors, "must be a non-empty list of factors >= 1"
        )
    if not 0.0 <= o.min_normal_force_fraction < 0.5:
        check.fail("optimization.min_normal_force_fraction", o.min_normal_force_fraction, "must be within [0, 0.5)")
    if not 0.0 <= o.zmp_margin_m < 0.5 * config.foot.length_m:
        check.fail("optimization.zmp_margin_m", o.zmp_margin_m, "must be >= 0 and less than half the foot length")
    check.one_of("optimization.zmp_rule", o.zmp_rule, ZMP_RULES)
    check.one_of("optimization.cost", o.cost, COSTS)
    for field in ("swing", "swing_ankle", "dsp_passive_ankle"):
        if getattr(o, field) not in MOTOR_STATES:
            check.fail(f"optimization.{field}", getattr(o, field), must_be_one_of(MOTOR_STATES))
    if o.swing == "powered":  # every motor is on: the semi-active step's ankle readings do not apply
        for field, needed in (("dsp_passive_ankle", "passive"), ("swing_ankle", "powered")):
            if getattr(o, field) != needed:
                check.fail(
                    f"optimization.{field}",
                    getattr(o, field),
                    f"must be {needed} with optimization.swing: powered (every motor is on)",
                )
    if o.dsp_samples < 5:
        check.fail("optimization.dsp_samples", o.dsp_samples, "must be >= 5")
    if o.liftoff_zmp_window_s < 0:
        check.fail("optimization.liftoff_zmp_window_s", o.liftoff_zmp_window_s, "must be >= 0")
    check.one_of("optimization.row_screening", o.row_screening, ROW_SCREENINGS)
    check.one_of("optimization.variable_scaling", o.variable_scaling, VARIABLE_SCALINGS)
    check.one_of("optimization.gradients", o.gradients, GRADIENTS)
    check.one_of("optimization.solver", o.solver, SOLVERS)
    pp = o.paper_procedure
    check.one_of("optimization.paper_procedure.ssp_solve", pp.ssp_solve, PAPER_SSP_SOLVES)
    if not pp.cross_tolerance_rad > 0:
        check.fail("optimization.paper_procedure.cross_tolerance_rad", pp.cross_tolerance_rad, "must be > 0")
    if pp.cross_rounds < 1:
        check.fail("optimization.paper_procedure.cross_rounds", pp.cross_rounds, "must be >= 1")
    check.one_of("optimization.paper_procedure.cross_rows", pp.cross_rows, CROSS_ROWS)


def _check_frontal(config: BipedConfig, check: _RangeCheck) -> None:
    """The `frontal` section: the 3D step's frontal design."""
    f = config.frontal
    check.one_of("frontal.design", f.design, FRONTAL_DESIGNS)
    check.one_of("frontal.solver", f.solver, SOLVERS)
    check.one_of("frontal.cost", f.cost, COMMAND_LINE_COSTS)
    if f.max_iterations < 1:
        check.fail("frontal.max_iterations", f.max_iterations, "must be >= 1")
    if not 1 <= f.correction_degree <= 12:
        check.fail("frontal.correction_degree", f.correction_degree, "must be within [1, 12]")
    if not -1 <= f.stance_pitch_correction_degree <= 12:
        check.fail(
            "frontal.stance_pitch_correction_degree", f.stance_pitch_correction_degree, "must be within [-1, 12]"
        )
    check.positive("frontal.passive_torque_tolerance_Nm", f.passive_torque_tolerance_Nm)
    if f.dsp_row_stride < 1:
        check.fail("frontal.dsp_row_stride", f.dsp_row_stride, "must be >= 1")
    if f.feet_gap_m < 0:
        check.fail("frontal.feet_gap_m", f.feet_gap_m, "must be >= 0")
    if not 0 <= f.joint_limit_margin_rad < 0.2:
        check.fail("frontal.joint_limit_margin_rad", f.joint_limit_margin_rad, "must be within [0, 0.2) rad")
    wrong = [k for k in f.switched_off_swing if k not in LEG_JOINTS]
    if wrong:
        check.fail(
            "frontal.switched_off_swing", f.switched_off_swing, f"names {wrong[0]}, not one of {', '.join(LEG_JOINTS)}"
        )


def validate_config(config: BipedConfig, *, source: str = "<config>") -> None:
    """Range checks, section by section; the first violation raises ConfigError naming the field."""
    check = _RangeCheck(config, source)
    for section_check in (
        _check_robot,
        _check_foot,
        _check_timing,
        _check_postures,
        _check_springs,
        _check_motor,
        _check_controller,
        _check_simulation,
        _check_optimization,
        _check_frontal,
    ):
        section_check(config, check)
