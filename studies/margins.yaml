# The optimizer's margins as design knobs: what a larger ZMP margin and normal-force floor buy in
# survival under model error (+-10 %, encoder noise), and what they cost in J. Each point
# optimizes its own gait from the default guess, walks it (compare), then walks 10 perturbed
# robots 20 steps in each mode (samples seeded [0, i], the same robots at every point).
# The default is zmp_margin_m 0.001 m and min_normal_force_fraction 0.05; the foot is 9 cm long.
# `biped-drake sweep studies/margins.yaml --out results/margins`
base: ../configs/paper.yaml
combine: grid
axes:
  zmp_margin:
    optimization.zmp_margin_m: [0.001, 0.004, 0.008]
  normal_force_floor:
    optimization.min_normal_force_fraction: [0.05, 0.15]
stages: [optimize, compare, robustness]
steps: 10
robustness: {samples: 10, perturb: 0.1, seed: 0, steps: 20, modes: [semi-active, powered]}
