# The damping readings x the SSP duration: which reading of section V's 0.488 N*m*s/rad has a step,
# at which timing, and what it costs. `biped-drake sweep studies/damping_timing.yaml --out results/damping_timing`
base: ../configs/paper.yaml
combine: grid
axes:
  damping:  # zipped: each reading is a mechanical part plus a drive that does or does not damp
    robot.joint_damping_Nms_per_rad: [0.0165, 0.0165, 0.488]  # servo back-EMF (default) | torque drive | all mechanical
    motor.back_emf_compensated: [false, true, true]
  ssp_s:  # the SSP from the paper's 0.5 s, DSP1 and DSP2 kept at 0.5 s each
    timing.t3_s: [0.5, 0.75, 1.0]
    timing.t4_s: [1.0, 1.25, 1.5]
    timing.t5_s: [1.5, 1.75, 2.0]
stages: [optimize, compare]
steps: 10
