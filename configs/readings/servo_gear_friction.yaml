# Reading: the default servo with the gear's dry (Coulomb) friction, which acts motor on or off.
# The AX-12A's datasheet gives no friction figure; 0.015 N*m at the joint is 1 % of its 1.5 N*m
# stall torque (assumption: a small spur train's breakaway torque, of the order of its no-load
# loss). The design (eq. 2) does not see it: the evaluator and optimizer keep the viscous part only,
# so this reading measures how the walk and its energy move when the real gear has it.
base: ../paper.yaml
robot:
  gear_coulomb_friction_Nm: 0.015   # N*m, assumption (see above)
