# Reading: section V's identified 0.488 N*m*s/rad is mechanical friction at every joint, motor on
# or off, and the motors are gearmotors on torque (current) drives that cancel their back-EMF.
# On it the passive leg is damped as hard as the active one; with each foot's CoP held in its sole
# no semi-active step exists at the paper's timing (docs/paper.md, docs/results.md).
base: ../paper.yaml
robot:
  joint_damping_Nms_per_rad: 0.488  # N*m*s/rad, section V (identified on the prototype), all mechanical
motor:                          # Pololu 4845 (47:1 25D HP 12 V gearmotor); assumption: paper names none
  name: "Pololu 4845: 47:1 Metal Gearmotor 25Dx67L mm HP 12V"
  supply_voltage_V: 12.0        # V, datasheet
  winding_resistance_ohm: 2.4   # ohm, 12 V / 5.0 A stall current (datasheet)
  torque_constant_Nm_per_A: 0.01045  # N*m/A at the motor, from 220 rpm, 0.3 A no-load at 12 V
  gear_ratio: 46.85             # 1, datasheet
  gearbox_efficiency: 0.64      # 1, from the 15 kg*cm (1.47 N*m) stall torque
  no_load_current_A: 0.3        # A, datasheet
  back_emf_compensated: true    # a torque drive: no electrical damping
