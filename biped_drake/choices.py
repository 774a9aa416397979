"""The allowed values of the package's choices, each spelled out once: the config's checks, the
command line's `choices=`, the builders' and the walks' argument checks all read them here. It
imports nothing, so every stage may import it (tests/test_layout.py counts it in the config stage)."""

# --- how the robot is driven and modelled --------------------------------------------------------
# a walk's or a designed step's drive: springs with the passive leg's motors off, or every motor on and no springs
MODES = ("semi-active", "powered")
# the modes as the keys of a summary (metrics.json, --json): semi_active, powered (`mode_key`)
MODE_KEYS = ("semi_active", "powered")
# the walking model: the sagittal plant (its frontal joints held) or the full 3D one
DIMS = ("sagittal", "3d")
# the plant builder's models: those of DIMS and the pelvis welded to the world
PLANT_DIMS = ("3d", "sagittal", "fixed")
# the joint springs: none, linear (section II), or composite: linear with the appended ones (eq. 18)
SPRING_MODES = ("none", "linear", "composite")
# the spring rest angles' rule: the average of postures 1 and 3 (section V), or the config's
REST_ANGLE_RULES = ("average_postures_1_3", "explicit")
# the spring models with springs, those the optimizer designs: SPRING_MODES but none
SPRUNG_MODES = ("linear", "composite")
# the motor drive: an H-bridge, an H-bridge returning braking power, a linear amplifier
DRIVES = ("pwm", "pwm_regenerative", "linear")
# a disabled motor driver: an open circuit, or the winding shorted (short-brake)
OFF_STATES = ("open", "short")
# a joint's motor in a phase: off (its spring and damping alone), or on
MOTOR_STATES = ("passive", "powered")
# the phases of a step (Fig. 2), in their order: the integers of a Gait's `phase` index them
STEP_PHASES = ("SSP", "DSP1", "DSP2")
# a push's direction on the walking robot (sim.push)
PUSH_DIRECTIONS = ("forward", "backward", "left", "right")

# --- the optimizer -------------------------------------------------------------------------------
# the optimization methods: every phase in one program, or section IV's procedure
METHODS = ("simultaneous", "paper")
# the NLP solvers
SOLVERS = ("snopt", "ipopt")
# the spring rest angles: decision variables, or section V's rule
REST_ANGLE_CHOICES = ("free", "rule")
# the 3D gait's roll and yaw springs: stiffness and rest angles designed, rest angles alone, or the config's
FRONTAL_DESIGNS = ("optimized", "sway")
# how the 3D step's frontal plane is made: optimized (footnote 1) or the sway builder (IK on a sway)
FRONTAL_SPRING_CHOICES = ("optimized", "designed", "config")
# the 3D swing leg's unpowered joints: relaxed onto their springs and the dynamics (design.frontal.swing), or the IK path
PASSIVE_SWING_CHOICES = ("dynamics", "kinematics")
# the objectives: |tau_a|^2 (eq. 15), the step's supply energy, |tau|^2 of all six motors with no springs
COSTS = ("torque_squared", "electrical", "powered_torque_squared")
# the objectives `biped-drake optimize --cost` offers
COMMAND_LINE_COSTS = ("torque_squared", "electrical")
# the solver's derivatives: forward differences, or forward-mode AD (JAX)
GRADIENTS = ("forward_difference", "exact")
# section IV's procedure, its SSP stage: the cross-iteration alone, then the joint solve, or the joint solve first
PAPER_SSP_SOLVES = ("cross_iteration", "cross_iteration_then_joint", "joint_then_cross_iteration")
# section IV's procedure, the cross-iteration's rows: all but the other part's, or the non-sliding ones (as written)
CROSS_ROWS = ("all_but_other", "nonsliding")
# the constraint rows the solver sees: every one, or only those near their bounds
ROW_SCREENINGS = ("none", "slack")
# the solver's variables as they are, or scaled by the cost's curvature
VARIABLE_SCALINGS = ("none", "cost_curvature")
# the ZMP constraint: the ZMP in the support polygon, or each loaded foot's CoP in its own sole
ZMP_RULES = ("support_polygon", "per_foot")

# --- the legs and their joints -------------------------------------------------------------------
# the legs, the first word of a joint's name (`left_knee`)
LEGS = ("left", "right")
# the joint kinds of a leg, a joint's name without its leg
LEG_JOINTS = ("hip_yaw", "hip_roll", "hip_pitch", "knee", "ankle_pitch", "ankle_roll")
# the sagittal joint kinds, those the paper springs
PITCH_JOINTS = ("ankle_pitch", "knee", "hip_pitch")
# the joint kinds out of the sagittal plane
FRONTAL_JOINTS = ("hip_yaw", "hip_roll", "ankle_roll")


def joint_kind(name: str) -> str:
    """The kind of the joint `name`, its name without the leg (`left_hip_pitch` -> `hip_pitch`); a
    kind is returned as it is."""
    leg, _, kind = name.partition("_")
    return kind if leg in LEGS else name


def mode_key(mode: str) -> str:
    """A mode's key in a summary (`semi-active` -> `semi_active`), the MODE_KEYS entry of MODES'."""
    return MODE_KEYS[MODES.index(mode)]


def key_mode(key: str) -> str:
    """The mode of a summary's key (`semi_active` -> `semi-active`)."""
    return MODES[MODE_KEYS.index(key)]


def must_be_one_of(values) -> str:
    """A check's message for a value outside `values`: 'must be a or b', 'must be one of a, b, c'."""
    if len(values) == 2:
        return f"must be {values[0]} or {values[1]}"
    return f"must be one of {', '.join(values)}"
