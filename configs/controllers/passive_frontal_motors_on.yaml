# Reading: the 3D robot whose passive leg keeps its hip yaw, hip roll and ankle roll motors on,
# position-controlled like the active leg's. The paper's robot has them off; this reading
# measures what the three extra motors cost and what they buy (docs/results.md).
# The frontal springs are then sized for the motors they lighten, not for the swing they carry
# (design.frontal.springs.design_frontal_springs).
base: ../paper.yaml
controller:
  passive_powered_3d: [hip_yaw, hip_roll, ankle_roll]
