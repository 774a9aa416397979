# The pitch springs forced to multiples of the default optimum's K, the gait re-optimized around
# them (springs.fixed_stiffness): how the semi-active / powered ratio moves when K is not the
# optimum. The optimum (`biped-drake optimize` on configs/paper.yaml, J 0.7973) has K ankle / knee /
# hip = 0.078188 / 1.461100 / 0.024789 N*m/rad; the lists are 0, 0.5, 0.75, 1, 1.25, 1.5 and 2 times it.
# `biped-drake sweep studies/spring_scale.yaml --out results/spring_scale`
base: ../configs/paper.yaml
combine: zip
axes:
  K_scale:
    springs.stiffness_Nm_per_rad.knee: [0.0, 0.73055, 1.095825, 1.4611, 1.826375, 2.19165, 2.9222]
    springs.stiffness_Nm_per_rad.ankle_pitch: [0.0, 0.039094, 0.058641, 0.078188, 0.097736, 0.117283, 0.156377]
    springs.stiffness_Nm_per_rad.hip_pitch: [0.0, 0.012394, 0.018591, 0.024789, 0.030986, 0.037183, 0.049577]
    springs.fixed_stiffness: [true, true, true, true, true, true, true]
stages: [optimize, compare]
steps: 10
