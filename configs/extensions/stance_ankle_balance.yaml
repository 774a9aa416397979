# Beyond the paper: balance from the active leg, a step-to-step correction (sim.balance). At each
# step's start the pelvis's advance over the last step is set against the Gait's; the stance
# ankle's torque bias moves by K times the shortfall (within +-0.3 N*m), and the stance leg, the
# powered one, adds it to its ankle pitch through the next single support. The passive leg stays
# unpowered. Under +-10 % model error the paper's controller loses the sagittal semi-active robot
# backwards in SSP after 3 to 10 steps (docs/results.md).
base: ../paper.yaml
controller:
  step_advance_gain_Nm_per_m: 15.0   # N*m per m; assumption (tuned: a 1 cm shortfall moves the bias 0.15 N*m; 5 saved 4 of the 6 falls, 15 all)
