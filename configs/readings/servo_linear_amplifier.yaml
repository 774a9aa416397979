# Reading: the default servo (configs/paper.yaml), driven by a linear power amplifier whose supply
# pays V_supply |i| (the amplifiers common on dSPACE rigs of the paper's time). Same dynamics as
# the default: only the energy accounting differs.
base: ../paper.yaml
motor:
  drive: linear                 # the supply draws 12 V x |i| whatever the motor's voltage
