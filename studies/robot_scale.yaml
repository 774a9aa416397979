# The robot's own numbers on a grid: the pelvis at 1 and 1.3 times Table I's m_3 (0.19 kg) by the
# thighs at 1 and 1.1 times Table I's l_2 (0.1 m); each point's step re-optimized from the default
# guess on the URDF made from its config, and walked 10 steps in the sagittal plane.
# Scaled: the pelvis's mass (its COM, length and inertia box held, so its inertia grows with the
# mass); the thigh's length, with its COM's height above the knee and its inertia box's length (its
# mass and its COM's x, y held). Held: the shank, the small links, the foot, the motors, the
# springs' bounds, the timing and Table II. The corners are configs/paper.yaml and
# configs/robots/heavy_pelvis.yaml, long_thighs.yaml.
# `biped-drake sweep studies/robot_scale.yaml --out results/robot_scale`
base: ../configs/paper.yaml
combine: grid
axes:
  pelvis_mass:
    robot.pelvis.mass_kg: [0.19, 0.247]
  thigh_length:
    robot.thigh.length_m: [0.1, 0.11]
    robot.thigh.com_m: [[0.0, -0.01, 0.085], [0.0, -0.01, 0.0935]]
    robot.thigh.inertia_box_m: [[0.03, 0.03, 0.06], [0.03, 0.03, 0.066]]
stages: [optimize, compare]
steps: 10
