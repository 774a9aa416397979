# The pitch springs forced to multiples of the default optimum's K, the gait re-optimized around
# them (springs.fixed_stiffness): how the semi-active / powered ratio moves when K is not the
# optimum. The optimum (`biped-drake optimize` on configs/paper.yaml, J 0.7965) has K ankle / knee /
# hip = 0.076728 / 1.465801 / 0.024599 N*m/rad; the lists are 0, 0.5, 0.75, 1, 1.25, 1.5 and 2 times it.
# `biped-drake sweep studies/spring_scale.yaml --out results/spring_scale`
base: ../configs/paper.yaml
combine: zip
axes:
  K_scale:
    springs.stiffness_Nm_per_rad.knee: [0.0, 0.732901, 1.099351, 1.465801, 1.832252, 2.198702, 2.931603]
    springs.stiffness_Nm_per_rad.ankle_pitch: [0.0, 0.038364, 0.057546, 0.076728, 0.09591, 0.115092, 0.153455]
    springs.stiffness_Nm_per_rad.hip_pitch: [0.0, 0.0123, 0.018449, 0.024599, 0.030749, 0.036899, 0.049198]
    springs.fixed_stiffness: [true, true, true, true, true, true, true]
stages: [optimize, compare]
steps: 10
