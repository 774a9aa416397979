# Reading: the mechanical-damping reading (0.488 N*m*s/rad on every joint, torque drives) with
# section III's ZMP rule as written: only the ZMP of both feet in the support polygon, each foot's
# own centre of pressure unchecked. A step exists, but its double support needs wrenches a flat
# foot cannot make (a foot's CoP far outside its sole): the energy study shows it, flagged.
base: mechanical_damping.yaml
optimization:
  zmp_rule: support_polygon     # section III as written (the default is per_foot)
