# Reading: the paper's controller as section VI has it, PD + feedforward alone, without the
# step-to-step balance that the default adds (sim.balance: the stance ankle's torque bias moved
# each step by the pelvis's shortfall against the Gait's advance). The design is the same: the
# balance acts only in simulation. Under +-10 % model error this controller loses some sagittal
# semi-active robots backwards in single support (docs/results.md).
base: ../paper.yaml
controller:
  step_advance_gain_Nm_per_m: 0.0   # N*m per m: no step-to-step correction
