# Beyond the paper: balance from the active leg. In single support the stance leg, which is the
# powered one, adds k (v - v_ref) to its ankle pitch torque, v the pelvis's measured forward speed
# and v_ref the Gait's (sim.balance). The passive leg stays unpowered. Under +-10 % model error
# the paper's controller loses the sagittal semi-active robot backwards in SSP after 3 to 10 steps
# (docs/results.md); this term holds its speed to the gait's.
base: ../paper.yaml
controller:
  stance_ankle_speed_gain_Nms_per_m: 2.0   # N*m per m/s; assumption (tuned: a 0.05 m/s lag gives 0.1 N*m, a fifteenth of the stall torque)
