# Reading: the default servo on a torque (current) drive that cancels its back-EMF: no electrical
# damping on either leg, only the gear's 0.0165 N*m*s/rad (docs/paper.md). The passive leg swings as
# freely as in the servo reading, but the active leg is not damped either: section V's identified
# 0.488 is then not explained, so this is a bound, not the prototype.
base: ../paper.yaml
motor:
  back_emf_compensated: true    # torque drive: (k_t N)^2 / R does not reach the joint
