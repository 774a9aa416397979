# The paper's biped ("Optimal Design and Implementation of an Energy-Efficient, Semi-Active
# Biped"), as read in docs/paper.md. Units: SI (m, kg, s, N*m), angles in degrees where the
# field name says _deg. Each value: its unit and source (Table/section/eq. of the paper, or
# "assumption" with why). Schema and checks: biped_drake/config.py.
robot:
  shank:                        # Table I, i = 1 (frame at the ankle, x lateral, y forward, z up)
    length_m: 0.1               # m, Table I l_1
    mass_kg: 0.25               # kg, Table I m_1
    com_m: [0.0, -0.01, 0.01]   # m, Table I r_c,1 from the ankle
    inertia_box_m: [0.03, 0.03, 0.06]  # m, its inertia: a uniform box of m_1 about the COM; assumption (no inertias in the paper)
  thigh:                        # Table I, i = 2 (frame at the knee)
    length_m: 0.1               # m, Table I l_2
    mass_kg: 0.24               # kg, Table I m_2
    com_m: [0.0, -0.01, 0.085]  # m, Table I r_c,2 from the knee
    inertia_box_m: [0.03, 0.03, 0.06]  # m, a uniform box of m_2 about the COM; assumption
  pelvis:                       # Table I, i = 3 (frame at the left hip; length = hip to hip)
    length_m: 0.09              # m, Table I l_3
    mass_kg: 0.19               # kg, Table I m_3
    com_m: [0.045, -0.01, 0.025]  # m, Table I r_c,3 from the left hip
    inertia_box_m: [0.09, 0.03, 0.03]  # m, a uniform box of m_3 about the COM, hip to hip; assumption
  small_link_mass_kg: 0.002     # kg, assumption: each intermediate (yaw, roll, ankle) link
  small_link_size_m: 0.01       # m, each intermediate link a uniform cube of this side (its inertia); assumption
  foot_mass_kg: 0.01            # kg, assumption: the paper neglects the foot's weight
  joint_limits_deg:             # deg, [lower, upper], both legs (the URDF's limits; IK keeps postures within them); assumption
    hip_yaw: [-45.0, 45.0]
    hip_roll: [-45.0, 45.0]
    hip_pitch: [-90.0, 90.0]
    knee: [-5.0, 120.0]         # positive = flexion: a knee does not hyperextend far
    ankle_pitch: [-60.0, 60.0]
    ankle_roll: [-45.0, 45.0]
  urdf_damping_Nms_per_rad: 0.488  # N*m*s/rad, the URDF's <dynamics damping> for a tool that reads it alone: section V's identified value (the builder sets the plant's from the line below and the motor)
  joint_damping_Nms_per_rad: 0.0165  # N*m*s/rad, mechanical (gears, bearings), motor on or off: section V's identified 0.488 less the servo's back-EMF 0.4715 (motor: below; docs/paper.md)
  gear_coulomb_friction_Nm: 0.0  # N*m, the gear's dry friction: no published figure (configs/readings/servo_gear_friction.yaml assumes one)
  gear_friction_slip_rad_per_s: 0.001  # rad/s, below this the dry friction is viscous (implicit in the plant); assumption
  sensor_offset_deg: 0.0        # deg, each joint sensor's constant calibration offset, its sign per joint seeded below; 0: calibrated (the design's assumption; docs/energy.md's hardware effects)
  sensor_offset_seed: 0         # 1, seeds the offsets' signs
  gear_backlash_deg: 0.0        # deg, the gear's lost motion, a dead zone of +-half of it on the PD's position error; 0: none (the AX-12A publishes no figure)
  urdf: ""                      # "": the URDF made from this config (`biped-drake urdf`) | a hand-edited URDF (path relative to this file, or package://biped_drake/FILE), checked against the numbers above

foot:
  length_m: 0.07                # m, along y; assumption (not in the paper)
  width_m: 0.07                 # m, along x; assumption (a 5 cm sole cannot hold the 3D robot sideways, README)
  ankle_height_m: 0.015         # m, ankle axes above the sole; assumption
  contact_sphere_radius_m: 0.002  # m, a contact sphere at each sole corner; assumption
  sole_thickness_m: 0.005       # m, the foot's mass a uniform sole plate this thick (its inertia, its COM at the plate's centre); assumption
  mu_static: 1.05               # 1, section V
  point_contact_stiffness_N_per_m: 1000000.0  # N/m per corner; assumption: a hard floor, as the design's rigid one (at 1e5 the loaded stance foot rocked 0.9 deg and the passive swing landed shorter each step: 3D semi-active 2.48 cm/s; at 1e6 2.54, at 3e6 no gain; README)
  dissipation_time_s: 0.01      # s, SAP relaxation time; assumption

timing:
  t1_s: 0.0                     # s, posture 1, section V
  t3_s: 0.5                     # s, posture 3, section V
  t4_s: 1.0                     # s, posture 4 (control hand-over), section V
  t5_s: 1.5                     # s, posture 5, section V
  step_length_m: 0.08           # m, l_step, section V: the swing foot's travel per step (4 cm behind the stance ankle to 4 cm in front); the ankles are l_step/2 apart in DSP and the pelvis advances l_step/2 per step (docs/paper.md)

postures:
  posture1:                     # Table II posture 1, degrees (printed "X/180", unit rad)
    theta1_pitch_deg: 18.0
    theta2_pitch_deg: 33.1
    theta3_pitch_deg: -20.0
    theta1_roll_deg: 22.5
    theta3_roll_deg: 22.5
  posture3:                     # Table II posture 3, degrees
    theta1_pitch_deg: 13.9
    theta2_pitch_deg: 30.8
    theta3_pitch_deg: -0.65
    theta1_roll_deg: 22.5
    theta3_roll_deg: 22.5
  com_margin_m: 0.01            # m, COM this far inside the active sole at postures 1, 3; assumption
  min_knee_flexion_deg: 30.0    # deg, knees bent at least this much at postures 1, 3, 5; assumption (README: passive swing)

springs:
  mode: linear                  # none | linear | composite (eq. 18)
  stiffness_Nm_per_rad:         # N*m/rad, both legs equal; the pitch joints' the optimizer's start, the roll and yaw joints' `frontal`'s start
    hip_yaw: 0.5                # the least-J grid point `frontal` finds on the default step (docs/results.md)
    hip_roll: 0.5               # likewise
    hip_pitch: 0.5
    knee: 0.5
    ankle_pitch: 0.5
    ankle_roll: 0.5             # likewise
  rest_angle_rule: average_postures_1_3  # section V: pitch rest = mean of postures 1 and 3 | explicit
  rest_angles_deg:              # deg; all joints with 'explicit', roll and yaw joints always
    hip_yaw: 0.0
    hip_roll: 0.0
    hip_pitch: 0.0
    knee: 0.0
    ankle_pitch: 0.0
    ankle_roll: 0.0
  stiffness_bounds_Nm_per_rad: [0.0, 3.0]  # N*m/rad, K bounds of section IV; assumption (not given)
  stiffness_grid_points: 4      # points per pitch joint on the K grid, section IV; assumption
  frontal_stiffness_grid_Nm_per_rad: [0.2, 0.5, 1.0, 2.0]  # N*m/rad, what `frontal` tries for each roll and yaw spring the passive leg rides; assumption
  fixed_stiffness: false        # true: the optimizer holds the pitch K at stiffness_Nm_per_rad (studies/spring_scale.yaml)
  composite:                    # eq. (18)-(19), pitch joints only
    activation_margin_deg: 5.0  # deg, activation angle this far from posture 3 on the loaded side; assumption (2 deg gives a k' so stiff that posture 1 needs more than the motor stall torque)
    activation_angles_deg: {}   # deg, explicit per pitch joint (overrides the margin rule)
    k_prime_Nm_per_rad: {}      # N*m/rad, explicit per pitch joint (overrides eq. 19)

motor:                          # ROBOTIS Dynamixel AX-12A servo (the paper names none; assumption). Its 12 V figures (ROBOTIS e-Manual): stall 1.5 N*m at 1.5 A, no-load 59 rpm, 254:1 gear
  name: "ROBOTIS Dynamixel AX-12A (12 V, 254:1)"
  supply_voltage_V: 12.0        # V, e-Manual (recommended 11.1 V, 12 V rated figures)
  winding_resistance_ohm: 8.0   # ohm, 12 V / 1.5 A stall current
  torque_constant_Nm_per_A: 0.007647  # N*m/A at the motor: k_e N = 12 V / (59 rpm = 6.18 rad/s) = 1.942 V*s/rad, / 254
  gear_ratio: 254.0             # 1, e-Manual
  gearbox_efficiency: 0.515     # 1, 1.5 N*m / (1.942 N*m/A * 1.5 A) at stall
  no_load_current_A: 0.0        # A, not published (and not counted: count_no_load_current false)
  count_no_load_current: false  # add the no-load current to a powered motor's current in the energy metrics
  standby_current_A: 0.0        # A, an enabled driver's own supply draw (V_supply x this); 0: not counted (docs/energy.md's hardware effects)
  off_state: open               # a disabled driver is an open circuit (the AX-12A's torque-off) | short (short-brake: the back-EMF damping stays)
  drive: pwm                    # pwm: the AX-12A's own H-bridge, which returns nothing to the supply | pwm_regenerative | linear (supply pays 12 V x |i|); biped_drake/motor.py
  torque_limit_Nm: 1.47         # N*m at the joint, the URDF's effort limit (motors cut there; the design bounds |tau| by it): the stall torque (15 kg*cm) of the earlier default motor, a Pololu 4845; assumption (the AX-12A stalls at 1.5)
  speed_limit_rad_per_s: 23.0   # rad/s, the URDF's velocity limit (not enforced): the Pololu 4845's no-load 220 rpm
  back_emf_compensated: false   # the servo's driver sets a voltage: its back-EMF damps the joint by (k_t N)^2 / R = 1.942^2 / 8 = 0.4715 N*m*s/rad while on, nothing when off (docs/paper.md: that is section V's identified 0.488)

controller:                     # PD + feedforward, section VI
  kp_Nm_per_rad:                # N*m/rad; assumption (tuned in simulation)
    hip_yaw: 50.0               # 3D: at 10 the semi-active robot's heading drifted 3 deg per step (README)
    hip_roll: 10.0
    hip_pitch: 10.0
    knee: 10.0
    ankle_pitch: 10.0
    ankle_roll: 10.0
  kd_Nms_per_rad:               # N*m*s/rad; assumption
    hip_yaw: 0.5
    hip_roll: 0.1
    hip_pitch: 0.1
    knee: 0.1
    ankle_pitch: 0.1
    ankle_roll: 0.1
  handover_fraction_of_cycle: 0.015  # 1, section VI: 1.5 % of a cycle (one step, 1.5 s)
  first_active_leg: left        # left | right, Fig. 2
  passive_powered_3d: []        # 3D: the passive leg's motors kept on (hip_yaw, hip_roll, ankle_roll); none: its roll and yaw ride their springs, whose rest angles carry the swing leg (design.frontal)
  step_advance_gain_Nm_per_m: 15.0  # N*m per m, beyond the paper: the step-to-step balance (sim.balance); assumption (tuned: a 1 cm shortfall moves the stance ankle's bias 0.15 N*m); 0: the paper's PD + feedforward alone (configs/controllers/paper_pd_feedforward.yaml)
  stance_ankle_bias_limit_Nm: 0.3  # N*m; assumption (a fifth of the stall torque)

simulation:
  time_step_s: 0.001            # s, discrete SAP plant; assumption
  fall_pelvis_height_m: 0.12    # m, pelvis lower than this is a fall; assumption
  fall_pelvis_roll_deg: 30.0    # deg, pelvis tilted sideways beyond this is a fall (3D); assumption
  dsp_contact_loss_s: 0.05     # s, a foot off the floor this long in double support is a fall; assumption (brief lifts at hand-over are 5-10 ms)
  fall_check_period_s: 0.005    # s, the fall detector looks every 5 plant steps; assumption (a fall takes tens of ms)

optimization:
  polynomial_order: 7           # eq. (16), section V
  samples_per_step: 31          # N instants in [t1, t5], section IV; assumption
  ssp_lengthen_factors: [1.0, 2.0, 3.0]  # SSP durations tried (x 0.5 s) until feasible; section IV's lengthening rule
  dsp_lengthen_factors: [1.0, 2.0]  # DSP1, DSP2 durations tried (x 0.5 s) when their ZMP fails; section IV
  min_normal_force_fraction: 0.05  # each foot in contact carries >= 5 % of the weight; assumption (margin for the simulation)
  zmp_margin_m: 0.001           # m, ZMP / CoP kept 1 mm inside in the optimizer; assumption
  swing_clearance_m: 0.005      # m, swing sole >= this x sin(pi s) in SSP (eq. 13 made strict); assumption
  solver: snopt                 # snopt | ipopt (both in the drake wheel)
  gradients: exact              # exact: forward-mode AD of the step model (JAX, compiled once per step setup) | forward_difference: step 1e-6 in one batched call
  row_screening: slack          # slack: only rows near their bounds in the solver, the rest checked at each answer and added when violated | none: every row
  variable_scaling: cost_curvature  # cost_curvature: the solver's variables scaled by the cost's Gauss-Newton curvature at each solve's start | none
  integration_step_s: 0.01      # s, largest Gamma_SSP step (0.5 ms after lift-off, growing); assumption
  dsp_samples: 121              # instants per DSP phase (J, constraints); assumption (at 61 the rear foot's CoP dipped 2.6 mm below its margin between knots as it unloaded before t5, README)
  zmp_rule: per_foot            # per_foot: each loaded foot's CoP in its own sole (a flat foot can make no other wrench), which keeps the ZMP of both (section III) in the polygon too | support_polygon: section III's ZMP alone
  dsp_passive_ankle: passive    # passive (the paper: the passive leg's motors all off) | powered: its ankle pitch motor on in DSP, to hold that foot's CoP in its sole where the ankle's spring and damping cannot (counted in J and the energy; README)
  swing: passive                # passive (the paper: the swing leg rides its springs, the passive leg torque-free in DSP) | powered: every motor on, the swing hip and knee eq. (16) polynomials, the DSP split the least-norm torques (baseline b: configs/readings/powered_optimum.yaml)
  swing_ankle: powered          # powered: the swing ankle motor holds the swing foot level in SSP | passive: the swing ankle a third passive joint of the swing, landing flat at posture 3 (configs/readings/passive_swing_ankle.yaml)
  cost: torque_squared          # torque_squared: eq. (15), the integral of |tau_a|^2 | electrical: the step's supply energy through the drive model (--cost)
  liftoff_zmp_window_s: 0.05    # s, stance CoP reported but not bounded this long after lift-off (README); assumption
  paper_procedure:              # optimize --method paper (section IV, Fig. 4)
    ssp_solve: cross_iteration_then_joint  # the SSP: the hip / other-joints cross-iteration (the fourth modification), then every SSP coefficient at once when it is left infeasible | cross_iteration | joint_then_cross_iteration
    cross_tolerance_rad: 1.0e-5 # rad, 2-norm of the change of theta_a_SSP(t) between the two parts; section IV ("say, 1e-5")
    cross_rounds: 20            # most rounds of the cross-iteration; assumption
    cross_rows: all_but_other   # each part keeps every SSP constraint but the other's (torque limit too) | nonsliding: its own and the non-sliding ones, as section IV writes
