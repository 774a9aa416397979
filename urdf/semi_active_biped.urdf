<?xml version="1.0"?>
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
<robot name="semi_active_biped">
  <material name="pelvis_blue"><color rgba="0.20 0.35 0.70 1"/></material>
  <material name="left_orange"><color rgba="0.90 0.50 0.15 1"/></material>
  <material name="right_green"><color rgba="0.25 0.65 0.35 1"/></material>
  <material name="joint_grey"><color rgba="0.35 0.35 0.35 1"/></material>
  <material name="foot_dark"><color rgba="0.15 0.15 0.15 1"/></material>

  <link name="pelvis">
    <!-- frame: midpoint of the two hip joints, robot.pelvis.length_m = 0.09 m apart. -->
    <inertial>
      <!-- mass: robot.pelvis.mass_kg -->
      <!-- origin (COM): robot.pelvis.com_m from the left hip joint, at x = -length_m / 2: x = com_m[0] - length_m / 2 -->
      <!-- inertia: a uniform box robot.pelvis.inertia_box_m -->
      <origin xyz="0 -0.01 0.025" rpy="0 0 0"/>
      <mass value="0.19"/>
      <inertia ixx="2.850000e-05" ixy="0" ixz="0" iyy="1.425000e-04" iyz="0" izz="1.425000e-04"/>
    </inertial>
    <visual>
      <origin xyz="0 -0.01 0.025" rpy="0 0 0"/>
      <geometry><box size="0.09 0.03 0.03"/></geometry>
      <material name="pelvis_blue"/>
    </visual>
  </link>

  <!-- ================= left leg ================= -->
  <link name="left_hip_yaw_link">
    <inertial>
      <!-- mass: robot.small_link_mass_kg, a near-massless intermediate link (the paper lumps it into the links of Table I); keeps the mass matrix well conditioned -->
      <!-- origin (COM): at the joint axis -->
      <!-- inertia: a uniform cube of side robot.small_link_size_m -->
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.002"/>
      <inertia ixx="3.333333e-08" ixy="0" ixz="0" iyy="3.333333e-08" iyz="0" izz="3.333333e-08"/>
    </inertial>
  </link>
  <joint name="left_hip_yaw" type="revolute">
    <!-- origin: hip at x = -robot.pelvis.length_m / 2 -->
    <!-- limits: robot.joint_limits_deg.hip_yaw; effort, velocity, damping: see header -->
    <origin xyz="-0.045 0 0" rpy="0 0 0"/>
    <parent link="pelvis"/>
    <child link="left_hip_yaw_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.785398" upper="0.785398" effort="1.47" velocity="23.0"/>
    <dynamics damping="0.488" friction="0"/>
  </joint>
  <transmission name="left_hip_yaw_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="left_hip_yaw">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="left_hip_yaw_motor">
      <!-- the gearbox is in the motor model (config); torque here is at the joint -->
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <link name="left_hip_roll_link">
    <inertial>
      <!-- mass: robot.small_link_mass_kg, a near-massless intermediate link (the paper lumps it into the links of Table I); keeps the mass matrix well conditioned -->
      <!-- origin (COM): at the joint axis -->
      <!-- inertia: a uniform cube of side robot.small_link_size_m -->
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.002"/>
      <inertia ixx="3.333333e-08" ixy="0" ixz="0" iyy="3.333333e-08" iyz="0" izz="3.333333e-08"/>
    </inertial>
  </link>
  <joint name="left_hip_roll" type="revolute">
    <!-- origin: hip yaw, roll and pitch axes intersect (Fig. 1 schematic) -->
    <!-- limits: robot.joint_limits_deg.hip_roll; effort, velocity, damping: see header -->
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="left_hip_yaw_link"/>
    <child link="left_hip_roll_link"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.785398" upper="0.785398" effort="1.47" velocity="23.0"/>
    <dynamics damping="0.488" friction="0"/>
  </joint>
  <transmission name="left_hip_roll_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="left_hip_roll">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="left_hip_roll_motor">
      <!-- the gearbox is in the motor model (config); torque here is at the joint -->
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <link name="left_thigh">
    <inertial>
      <!-- mass: robot.thigh.mass_kg -->
      <!-- origin (COM): robot.thigh.com_m from the knee, which is robot.thigh.length_m below: z = com_m[2] - length_m -->
      <!-- inertia: a uniform box robot.thigh.inertia_box_m -->
      <origin xyz="0 -0.01 -0.015" rpy="0 0 0"/>
      <mass value="0.24"/>
      <inertia ixx="9.000000e-05" ixy="0" ixz="0" iyy="9.000000e-05" iyz="0" izz="3.600000e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.05" rpy="0 0 0"/>
      <geometry><cylinder length="0.1" radius="0.008"/></geometry>
      <material name="left_orange"/>
    </visual>
    <visual>
      <origin xyz="0 -0.01 -0.015" rpy="0 0 0"/>
      <geometry><box size="0.03 0.03 0.04"/></geometry>
      <material name="left_orange"/>
    </visual>
  </link>
  <joint name="left_hip_pitch" type="revolute">
    <!-- origin: hip axes intersect -->
    <!-- limits: robot.joint_limits_deg.hip_pitch; effort, velocity, damping: see header -->
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="left_hip_roll_link"/>
    <child link="left_thigh"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.570796" upper="1.570796" effort="1.47" velocity="23.0"/>
    <dynamics damping="0.488" friction="0"/>
  </joint>
  <transmission name="left_hip_pitch_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="left_hip_pitch">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="left_hip_pitch_motor">
      <!-- the gearbox is in the motor model (config); torque here is at the joint -->
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <link name="left_shank">
    <inertial>
      <!-- mass: robot.shank.mass_kg -->
      <!-- origin (COM): robot.shank.com_m from the ankle, which is robot.shank.length_m below: z = com_m[2] - length_m -->
      <!-- inertia: a uniform box robot.shank.inertia_box_m -->
      <origin xyz="0 -0.01 -0.09" rpy="0 0 0"/>
      <mass value="0.25"/>
      <inertia ixx="9.375000e-05" ixy="0" ixz="0" iyy="9.375000e-05" iyz="0" izz="3.750000e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.05" rpy="0 0 0"/>
      <geometry><cylinder length="0.1" radius="0.007"/></geometry>
      <material name="left_orange"/>
    </visual>
    <visual>
      <origin xyz="0 -0.01 -0.085" rpy="0 0 0"/>
      <geometry><box size="0.03 0.03 0.03"/></geometry>
      <material name="left_orange"/>
    </visual>
  </link>
  <joint name="left_knee" type="revolute">
    <!-- origin: robot.thigh.length_m below the hip -->
    <!-- limits: robot.joint_limits_deg.knee; effort, velocity, damping: see header -->
    <origin xyz="0 0 -0.1" rpy="0 0 0"/>
    <parent link="left_thigh"/>
    <child link="left_shank"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.087266" upper="2.094395" effort="1.47" velocity="23.0"/>
    <dynamics damping="0.488" friction="0"/>
  </joint>
  <transmission name="left_knee_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="left_knee">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="left_knee_motor">
      <!-- the gearbox is in the motor model (config); torque here is at the joint -->
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <link name="left_ankle_link">
    <inertial>
      <!-- mass: robot.small_link_mass_kg, a near-massless intermediate link (the paper lumps it into the links of Table I); keeps the mass matrix well conditioned -->
      <!-- origin (COM): at the joint axis -->
      <!-- inertia: a uniform cube of side robot.small_link_size_m -->
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.002"/>
      <inertia ixx="3.333333e-08" ixy="0" ixz="0" iyy="3.333333e-08" iyz="0" izz="3.333333e-08"/>
    </inertial>
  </link>
  <joint name="left_ankle_pitch" type="revolute">
    <!-- origin: robot.shank.length_m below the knee -->
    <!-- limits: robot.joint_limits_deg.ankle_pitch; effort, velocity, damping: see header -->
    <origin xyz="0 0 -0.1" rpy="0 0 0"/>
    <parent link="left_shank"/>
    <child link="left_ankle_link"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.047198" upper="1.047198" effort="1.47" velocity="23.0"/>
    <dynamics damping="0.488" friction="0"/>
  </joint>
  <transmission name="left_ankle_pitch_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="left_ankle_pitch">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="left_ankle_pitch_motor">
      <!-- the gearbox is in the motor model (config); torque here is at the joint -->
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <link name="left_foot">
    <!-- frame: the ankle joints' common point; the sole is foot.ankle_height_m below it.
         Sole foot.length_m (y) x foot.width_m (x). -->
    <inertial>
      <!-- mass: robot.foot_mass_kg -->
      <!-- origin (COM): the sole plate's centre, foot.sole_thickness_m thick -->
      <!-- inertia: the uniform sole plate -->
      <origin xyz="0 0 -0.0125" rpy="0 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="4.104167e-06" ixy="0" ixz="0" iyy="4.104167e-06" iyz="0" izz="8.166667e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.0125" rpy="0 0 0"/>
      <geometry><box size="0.07 0.07 0.005"/></geometry>
      <material name="foot_dark"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.0075" rpy="0 0 0"/>
      <geometry><box size="0.012 0.012 0.01"/></geometry>
      <material name="joint_grey"/>
    </visual>
    <collision name="left_foot_corner_0">
      <!-- sole corner sphere of radius foot.contact_sphere_radius_m (4 point contacts per foot) -->
      <origin xyz="-0.035 -0.035 -0.013" rpy="0 0 0"/>
      <geometry><sphere radius="0.002"/></geometry>
    </collision>
    <collision name="left_foot_corner_1">
      <!-- sole corner sphere of radius foot.contact_sphere_radius_m (4 point contacts per foot) -->
      <origin xyz="0.035 -0.035 -0.013" rpy="0 0 0"/>
      <geometry><sphere radius="0.002"/></geometry>
    </collision>
    <collision name="left_foot_corner_2">
      <!-- sole corner sphere of radius foot.contact_sphere_radius_m (4 point contacts per foot) -->
      <origin xyz="-0.035 0.035 -0.013" rpy="0 0 0"/>
      <geometry><sphere radius="0.002"/></geometry>
    </collision>
    <collision name="left_foot_corner_3">
      <!-- sole corner sphere of radius foot.contact_sphere_radius_m (4 point contacts per foot) -->
      <origin xyz="0.035 0.035 -0.013" rpy="0 0 0"/>
      <geometry><sphere radius="0.002"/></geometry>
    </collision>
  </link>
  <joint name="left_ankle_roll" type="revolute">
    <!-- origin: ankle pitch and roll axes intersect -->
    <!-- limits: robot.joint_limits_deg.ankle_roll; effort, velocity, damping: see header -->
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="left_ankle_link"/>
    <child link="left_foot"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.785398" upper="0.785398" effort="1.47" velocity="23.0"/>
    <dynamics damping="0.488" friction="0"/>
  </joint>
  <transmission name="left_ankle_roll_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="left_ankle_roll">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="left_ankle_roll_motor">
      <!-- the gearbox is in the motor model (config); torque here is at the joint -->
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <!-- ================= right leg ================= -->
  <link name="right_hip_yaw_link">
    <inertial>
      <!-- mass: robot.small_link_mass_kg, a near-massless intermediate link (the paper lumps it into the links of Table I); keeps the mass matrix well conditioned -->
      <!-- origin (COM): at the joint axis -->
      <!-- inertia: a uniform cube of side robot.small_link_size_m -->
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.002"/>
      <inertia ixx="3.333333e-08" ixy="0" ixz="0" iyy="3.333333e-08" iyz="0" izz="3.333333e-08"/>
    </inertial>
  </link>
  <joint name="right_hip_yaw" type="revolute">
    <!-- origin: hip at x = +robot.pelvis.length_m / 2 -->
    <!-- limits: robot.joint_limits_deg.hip_yaw; effort, velocity, damping: see header -->
    <origin xyz="0.045 0 0" rpy="0 0 0"/>
    <parent link="pelvis"/>
    <child link="right_hip_yaw_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.785398" upper="0.785398" effort="1.47" velocity="23.0"/>
    <dynamics damping="0.488" friction="0"/>
  </joint>
  <transmission name="right_hip_yaw_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="right_hip_yaw">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="right_hip_yaw_motor">
      <!-- the gearbox is in the motor model (config); torque here is at the joint -->
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <link name="right_hip_roll_link">
    <inertial>
      <!-- mass: robot.small_link_mass_kg, a near-massless intermediate link (the paper lumps it into the links of Table I); keeps the mass matrix well conditioned -->
      <!-- origin (COM): at the joint axis -->
      <!-- inertia: a uniform cube of side robot.small_link_size_m -->
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.002"/>
      <inertia ixx="3.333333e-08" ixy="0" ixz="0" iyy="3.333333e-08" iyz="0" izz="3.333333e-08"/>
    </inertial>
  </link>
  <joint name="right_hip_roll" type="revolute">
    <!-- origin: hip yaw, roll and pitch axes intersect (Fig. 1 schematic) -->
    <!-- limits: robot.joint_limits_deg.hip_roll; effort, velocity, damping: see header -->
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="right_hip_yaw_link"/>
    <child link="right_hip_roll_link"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.785398" upper="0.785398" effort="1.47" velocity="23.0"/>
    <dynamics damping="0.488" friction="0"/>
  </joint>
  <transmission name="right_hip_roll_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="right_hip_roll">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="right_hip_roll_motor">
      <!-- the gearbox is in the motor model (config); torque here is at the joint -->
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <link name="right_thigh">
    <inertial>
      <!-- mass: robot.thigh.mass_kg -->
      <!-- origin (COM): robot.thigh.com_m from the knee, which is robot.thigh.length_m below: z = com_m[2] - length_m -->
      <!-- inertia: a uniform box robot.thigh.inertia_box_m -->
      <origin xyz="0 -0.01 -0.015" rpy="0 0 0"/>
      <mass value="0.24"/>
      <inertia ixx="9.000000e-05" ixy="0" ixz="0" iyy="9.000000e-05" iyz="0" izz="3.600000e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.05" rpy="0 0 0"/>
      <geometry><cylinder length="0.1" radius="0.008"/></geometry>
      <material name="right_green"/>
    </visual>
    <visual>
      <origin xyz="0 -0.01 -0.015" rpy="0 0 0"/>
      <geometry><box size="0.03 0.03 0.04"/></geometry>
      <material name="right_green"/>
    </visual>
  </link>
  <joint name="right_hip_pitch" type="revolute">
    <!-- origin: hip axes intersect -->
    <!-- limits: robot.joint_limits_deg.hip_pitch; effort, velocity, damping: see header -->
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="right_hip_roll_link"/>
    <child link="right_thigh"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.570796" upper="1.570796" effort="1.47" velocity="23.0"/>
    <dynamics damping="0.488" friction="0"/>
  </joint>
  <transmission name="right_hip_pitch_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="right_hip_pitch">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="right_hip_pitch_motor">
      <!-- the gearbox is in the motor model (config); torque here is at the joint -->
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <link name="right_shank">
    <inertial>
      <!-- mass: robot.shank.mass_kg -->
      <!-- origin (COM): robot.shank.com_m from the ankle, which is robot.shank.length_m below: z = com_m[2] - length_m -->
      <!-- inertia: a uniform box robot.shank.inertia_box_m -->
      <origin xyz="0 -0.01 -0.09" rpy="0 0 0"/>
      <mass value="0.25"/>
      <inertia ixx="9.375000e-05" ixy="0" ixz="0" iyy="9.375000e-05" iyz="0" izz="3.750000e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.05" rpy="0 0 0"/>
      <geometry><cylinder length="0.1" radius="0.007"/></geometry>
      <material name="right_green"/>
    </visual>
    <visual>
      <origin xyz="0 -0.01 -0.085" rpy="0 0 0"/>
      <geometry><box size="0.03 0.03 0.03"/></geometry>
      <material name="right_green"/>
    </visual>
  </link>
  <joint name="right_knee" type="revolute">
    <!-- origin: robot.thigh.length_m below the hip -->
    <!-- limits: robot.joint_limits_deg.knee; effort, velocity, damping: see header -->
    <origin xyz="0 0 -0.1" rpy="0 0 0"/>
    <parent link="right_thigh"/>
    <child link="right_shank"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.087266" upper="2.094395" effort="1.47" velocity="23.0"/>
    <dynamics damping="0.488" friction="0"/>
  </joint>
  <transmission name="right_knee_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="right_knee">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="right_knee_motor">
      <!-- the gearbox is in the motor model (config); torque here is at the joint -->
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <link name="right_ankle_link">
    <inertial>
      <!-- mass: robot.small_link_mass_kg, a near-massless intermediate link (the paper lumps it into the links of Table I); keeps the mass matrix well conditioned -->
      <!-- origin (COM): at the joint axis -->
      <!-- inertia: a uniform cube of side robot.small_link_size_m -->
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.002"/>
      <inertia ixx="3.333333e-08" ixy="0" ixz="0" iyy="3.333333e-08" iyz="0" izz="3.333333e-08"/>
    </inertial>
  </link>
  <joint name="right_ankle_pitch" type="revolute">
    <!-- origin: robot.shank.length_m below the knee -->
    <!-- limits: robot.joint_limits_deg.ankle_pitch; effort, velocity, damping: see header -->
    <origin xyz="0 0 -0.1" rpy="0 0 0"/>
    <parent link="right_shank"/>
    <child link="right_ankle_link"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.047198" upper="1.047198" effort="1.47" velocity="23.0"/>
    <dynamics damping="0.488" friction="0"/>
  </joint>
  <transmission name="right_ankle_pitch_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="right_ankle_pitch">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="right_ankle_pitch_motor">
      <!-- the gearbox is in the motor model (config); torque here is at the joint -->
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <link name="right_foot">
    <!-- frame: the ankle joints' common point; the sole is foot.ankle_height_m below it.
         Sole foot.length_m (y) x foot.width_m (x). -->
    <inertial>
      <!-- mass: robot.foot_mass_kg -->
      <!-- origin (COM): the sole plate's centre, foot.sole_thickness_m thick -->
      <!-- inertia: the uniform sole plate -->
      <origin xyz="0 0 -0.0125" rpy="0 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="4.104167e-06" ixy="0" ixz="0" iyy="4.104167e-06" iyz="0" izz="8.166667e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.0125" rpy="0 0 0"/>
      <geometry><box size="0.07 0.07 0.005"/></geometry>
      <material name="foot_dark"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.0075" rpy="0 0 0"/>
      <geometry><box size="0.012 0.012 0.01"/></geometry>
      <material name="joint_grey"/>
    </visual>
    <collision name="right_foot_corner_0">
      <!-- sole corner sphere of radius foot.contact_sphere_radius_m (4 point contacts per foot) -->
      <origin xyz="-0.035 -0.035 -0.013" rpy="0 0 0"/>
      <geometry><sphere radius="0.002"/></geometry>
    </collision>
    <collision name="right_foot_corner_1">
      <!-- sole corner sphere of radius foot.contact_sphere_radius_m (4 point contacts per foot) -->
      <origin xyz="0.035 -0.035 -0.013" rpy="0 0 0"/>
      <geometry><sphere radius="0.002"/></geometry>
    </collision>
    <collision name="right_foot_corner_2">
      <!-- sole corner sphere of radius foot.contact_sphere_radius_m (4 point contacts per foot) -->
      <origin xyz="-0.035 0.035 -0.013" rpy="0 0 0"/>
      <geometry><sphere radius="0.002"/></geometry>
    </collision>
    <collision name="right_foot_corner_3">
      <!-- sole corner sphere of radius foot.contact_sphere_radius_m (4 point contacts per foot) -->
      <origin xyz="0.035 0.035 -0.013" rpy="0 0 0"/>
      <geometry><sphere radius="0.002"/></geometry>
    </collision>
  </link>
  <joint name="right_ankle_roll" type="revolute">
    <!-- origin: ankle pitch and roll axes intersect -->
    <!-- limits: robot.joint_limits_deg.ankle_roll; effort, velocity, damping: see header -->
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="right_ankle_link"/>
    <child link="right_foot"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.785398" upper="0.785398" effort="1.47" velocity="23.0"/>
    <dynamics damping="0.488" friction="0"/>
  </joint>
  <transmission name="right_ankle_roll_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="right_ankle_roll">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="right_ankle_roll_motor">
      <!-- the gearbox is in the motor model (config); torque here is at the joint -->
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
</robot>
