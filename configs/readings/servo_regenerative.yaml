# Reading: the default servo on a regenerative H-bridge, which returns braking power to the supply
# (V i < 0 counts negative). Same dynamics as the default: only the energy accounting differs.
base: ../paper.yaml
motor:
  drive: pwm_regenerative       # supply power V i, either sign
