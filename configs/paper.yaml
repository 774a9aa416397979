# The paper's biped, as read in docs/paper.md. Units: SI (m, kg, s, N*m), angles in degrees where
# the field name says _deg. Each value: its unit and source (table, section or equation of the
# paper, or "assumption"); the reasons: docs/config_notes.md. Schema and checks: biped_drake/config.py.
robot:
  shank:                        # Table I, i = 1 (frame at the ankle, x lateral, y forward, z up)
    length_m: 0.1               # m, Table I l_1
    mass_kg: 0.25               # kg, Table I m_1
    com_m: [0.0, -0.01, 0.01]   # m, Table I r_c,1 from the ankle
    inertia_box_m: [0.03, 0.03, 0.06]  # m, a uniform box of m_1 about the COM; assumption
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
  small_link_mass_kg: 0.002     # kg, each intermediate link; assumption
  small_link_size_m: 0.01       # m, each intermediate link's cube side; assumption
  foot_mass_kg: 0.01            # kg, assumption: the paper neglects the foot's weight
  joint_limits_deg:             # deg, [lower, upper], both legs, the URDF's limits; assumption
    hip_yaw: [-45.0, 45.0]
    hip_roll: [-45.0, 45.0]
    hip_pitch: [-90.0, 90.0]
    knee: [-5.0, 120.0]         # positive = flexion
    ankle_pitch: [-60.0, 60.0]
    ankle_roll: [-45.0, 45.0]
  urdf_damping_Nms_per_rad: 0.488  # N*m*s/rad, the URDF's joint damping; section V
  joint_damping_Nms_per_rad: 0.0165  # N*m*s/rad, mechanical; section V less the back-EMF
  gear_coulomb_friction_Nm: 0.0  # N*m, the gear's dry friction; assumption
  gear_friction_slip_rad_per_s: 0.001  # rad/s, below it dry friction is viscous; assumption
  sensor_offset_deg: 0.0        # deg, each angle sensor's offset; 0: calibrated
  sensor_offset_seed: 0         # 1, seeds the offsets' signs
  gear_backlash_deg: 0.0        # deg, the gear's lost motion; 0: none
  urdf: ""                      # "": made from this config | a hand-edited URDF (path or package:// URL)

foot:
  length_m: 0.07                # m, along y; assumption
  width_m: 0.07                 # m, along x; assumption
  ankle_height_m: 0.015         # m, ankle axes above the sole; assumption
  contact_sphere_radius_m: 0.002  # m, a contact sphere at each sole corner; assumption
  sole_thickness_m: 0.005       # m, the foot's mass a uniform plate this thick; assumption
  mu_static: 1.05               # 1, section V
  point_contact_stiffness_N_per_m: 1000000.0  # N/m per corner; assumption: a hard floor
  dissipation_time_s: 0.01      # s, SAP relaxation time; assumption

timing:
  t1_s: 0.0                     # s, posture 1, section V
  t3_s: 0.5                     # s, posture 3, section V
  t4_s: 1.0                     # s, posture 4 (control hand-over), section V
  t5_s: 1.5                     # s, posture 5, section V
  step_length_m: 0.08           # m, l_step, the swing foot's travel per step; section V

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
  min_knee_flexion_deg: 30.0    # deg, knees bent at least this much at postures 1, 3, 5; assumption

springs:
  mode: linear                  # none | linear | composite (eq. 18)
  stiffness_Nm_per_rad:         # N*m/rad, both legs equal, the optimizers' start; assumption
    hip_yaw: 0.5
    hip_roll: 0.5
    hip_pitch: 0.5
    knee: 0.5
    ankle_pitch: 0.5
    ankle_roll: 0.5
  rest_angle_rule: average_postures_1_3  # section V: pitch rest = mean of postures 1 and 3 | explicit
  rest_angles_deg:              # deg; all joints with 'explicit', roll and yaw joints always
    hip_yaw: 0.0
    hip_roll: 0.0
    hip_pitch: 0.0
    knee: 0.0
    ankle_pitch: 0.0
    ankle_roll: 0.0
  stiffness_bounds_Nm_per_rad: [0.0, 3.0]  # N*m/rad, K's bounds; section IV, values assumption
  stiffness_grid_points: 4      # points per pitch joint on the K grid, section IV; assumption
  frontal_stiffness_grid_Nm_per_rad: [0.2, 0.5, 1.0, 2.0]  # N*m/rad, tried by `frontal`; assumption
  fixed_stiffness: false        # true: K held at stiffness_Nm_per_rad | false: optimized (section IV)
  composite:                    # eq. (18)-(19), pitch joints only
    activation_margin_deg: 5.0  # deg, activation angle's distance from posture 3; assumption
    activation_angles_deg: {}   # deg, explicit per pitch joint (overrides the margin rule)
    k_prime_Nm_per_rad: {}      # N*m/rad, explicit per pitch joint (overrides eq. 19)

motor:                          # ROBOTIS Dynamixel AX-12A servo (the paper names none; assumption), its datasheet at 12 V
  name: "ROBOTIS Dynamixel AX-12A (12 V, 254:1)"
  supply_voltage_V: 12.0        # V, datasheet
  winding_resistance_ohm: 8.0   # ohm, 12 V / 1.5 A stall; datasheet
  torque_constant_Nm_per_A: 0.007647  # N*m/A at the motor shaft; datasheet no-load speed
  gear_ratio: 254.0             # 1, datasheet
  gearbox_efficiency: 0.515     # 1; datasheet stall torque
  no_load_current_A: 0.0        # A, not published
  count_no_load_current: false  # add the no-load current to a powered motor's (metrics)
  standby_current_A: 0.0        # A, an enabled driver's own draw; 0: not counted
  off_state: open               # open | short: a disabled driver's winding; assumption
  drive: pwm                    # pwm | pwm_regenerative | linear; assumption (docs/energy.md)
  torque_limit_Nm: 1.47         # N*m at the joint, the URDF's effort limit; assumption
  speed_limit_rad_per_s: 23.0   # rad/s, the URDF's velocity limit (not enforced); assumption
  back_emf_compensated: false   # false: a voltage drive, its back-EMF damping the joint while on (section II)

controller:                     # PD + feedforward, section VI
  kp_Nm_per_rad:                # N*m/rad; assumption (tuned in simulation)
    hip_yaw: 50.0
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
  handover_fraction_of_cycle: 0.015  # 1, section VI
  first_active_leg: left        # left | right, Fig. 2
  passive_powered_3d: []        # joint kinds on at the passive leg in 3D; []: the paper
  step_advance_gain_Nm_per_m: 15.0  # N*m/m, the step-to-step balance's gain; beyond the paper
  stance_ankle_bias_limit_Nm: 0.3  # N*m, the balance's bias limit; assumption

simulation:
  time_step_s: 0.001            # s, discrete SAP plant; assumption
  fall_pelvis_height_m: 0.12    # m, pelvis lower than this is a fall; assumption
  fall_pelvis_roll_deg: 30.0    # deg, pelvis tilted sideways beyond this is a fall (3D); assumption
  dsp_contact_loss_s: 0.05     # s, a foot off the floor this long in DSP is a fall; assumption
  fall_check_period_s: 0.005    # s, how often the fall detector looks; assumption

optimization:
  polynomial_order: 7           # eq. (16), section V
  samples_per_step: 31          # N instants in [t1, t5], section IV; assumption
  ssp_lengthen_factors: [1.0, 2.0, 3.0]  # x (t3 - t1), SSP durations tried; section IV, values assumption
  dsp_lengthen_factors: [1.0, 2.0]  # x (t4 - t3), (t5 - t4), DSP durations tried; section IV
  min_normal_force_fraction: 0.05  # 1, least share of the weight on each foot in contact; assumption
  zmp_margin_m: 0.001           # m, ZMP / CoP kept this far inside; assumption
  swing_clearance_m: 0.005      # m, swing sole >= this x sin(pi s) in SSP (eq. 13 made strict); assumption
  solver: snopt                 # snopt | ipopt
  gradients: exact              # exact (JAX forward-mode AD) | forward_difference
  row_screening: slack          # slack | none
  variable_scaling: cost_curvature  # cost_curvature | none
  integration_step_s: 0.01      # s, Gamma_SSP's largest integration step; assumption
  dsp_samples: 121              # instants per DSP phase; assumption
  zmp_rule: per_foot            # per_foot | support_polygon (section III as written)
  dsp_passive_ankle: passive    # passive (the paper) | powered
  swing: passive                # passive (the paper) | powered: every motor on
  swing_ankle: powered          # powered (the paper's lumped foot) | passive
  cost: torque_squared          # torque_squared (eq. 15) | electrical | powered_torque_squared
  liftoff_zmp_window_s: 0.05    # s, stance CoP reported, not bounded, after lift-off; assumption
  paper_procedure:              # optimize --method paper (section IV, Fig. 4)
    ssp_solve: cross_iteration_then_joint  # section IV, Fig. 4's fourth modification
    cross_tolerance_rad: 1.0e-5 # rad, the cross-iteration's stop; section IV ("say, 1e-5")
    cross_rounds: 20            # most rounds of the cross-iteration; assumption
    cross_rows: all_but_other   # all_but_other | nonsliding (section IV as written)
frontal:                        # the 3D step's frontal plane, footnote 1 (docs/design.md)
  design: optimized             # optimized (footnote 1) | sway (IK on a searched sway, the earlier reading)
  solver: ipopt                 # ipopt | snopt: SNOPT's minor iterations are slow on the design's ~6000 rows
  max_iterations: 300           # the solver's iterations; from a warm start it is feasible well within; assumption
  cost: electrical              # electrical (the motors' supply energy, the figure compared) | torque_squared (eq. 15)
  correction_degree: 8          # the swing joints' correction polynomials; assumption
  stance_pitch_correction_degree: 3  # SSP stance pitch joints corrected (a joint design; -1: the sagittal step's); assumption
  passive_torque_tolerance_Nm: 0.003  # N*m, most an unpowered swing joint may still need (eq. 5); assumption
  table_ii_rolls: false         # true: the postures' rolls fixed at Table II's
  dsp_row_stride: 2             # DSP instants between the design's rows; assumption
  feet_gap_m: 0.005             # m, swing ankle kept a sole's width and this apart sideways; assumption
  joint_limit_margin_rad: 0.02  # rad, designed joints this far inside their limits; assumption
  switched_off_swing: [ankle_pitch]  # unpowered in SSP, motion the sagittal swing's: a passive one stubs the toe (docs/results.md)
