# The pitch springs forced to multiples of the default optimum's K, the gait re-optimized around
# them (springs.fixed_stiffness): how the semi-active / powered ratio moves when K is not the
# optimum. The optimum (`biped-drake optimize` on configs/paper.yaml, J 0.8174) has K ankle / knee /
# hip = 0.070628 / 1.488470 / 0.022165 N*m/rad; the lists are 0, 0.5, 0.75, 1, 1.25, 1.5 and 2 times it.
# `biped-drake sweep studies/spring_scale.yaml --out results/spring_scale`
base: ../configs/paper.yaml
combine: zip
axes:
  K_scale:
    springs.stiffness_Nm_per_rad.knee: [0.0, 0.744235, 1.116352, 1.488470, 1.860587, 2.232704, 2.976939]
    springs.stiffness_Nm_per_rad.ankle_pitch: [0.0, 0.035314, 0.052971, 0.070628, 0.088285, 0.105942, 0.141256]
    springs.stiffness_Nm_per_rad.hip_pitch: [0.0, 0.011083, 0.016624, 0.022165, 0.027707, 0.033248, 0.044331]
    springs.fixed_stiffness: [true, true, true, true, true, true, true]
stages: [optimize, compare]
steps: 10
