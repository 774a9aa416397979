# The paper's robot with thighs 10 % longer: Table I's l_2 = 0.1 m x 1.1 = 0.11 m, the thigh
# stretched along its length: its COM's height above the knee (Table I r_c,2 z = 0.085 m) and its
# inertia box's length (0.06 m) scaled by 1.1 too. Held: the thigh's mass (Table I m_2) and its
# COM's x, y, and every other link. `biped-drake optimize --config configs/robots/long_thighs.yaml`
base: ../paper.yaml
robot:
  thigh:
    length_m: 0.11              # m, 1.1 x Table I l_2
    com_m: [0.0, -0.01, 0.0935]  # m, Table I r_c,2 with z x 1.1, from the knee
    inertia_box_m: [0.03, 0.03, 0.066]  # m, the default box with its length x 1.1
