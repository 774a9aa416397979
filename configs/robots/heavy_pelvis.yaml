# The paper's robot with a pelvis 30 % heavier: Table I's m_3 = 0.19 kg x 1.3 = 0.247 kg. Held: its
# COM (Table I r_c,3), its length and its inertia box (so its inertia grows with the mass), and
# every other link. `biped-drake optimize --config configs/robots/heavy_pelvis.yaml`
base: ../paper.yaml
robot:
  pelvis:
    mass_kg: 0.247              # kg, 1.3 x Table I m_3
