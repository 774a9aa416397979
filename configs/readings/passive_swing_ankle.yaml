# Reading: the swing ankle a third passive joint of the swing. In single support the swing leg's
# ankle pitch motor is off too: the swing hip, knee and ankle ride their springs (each K and rest
# angle of ankle_pitch, knee, hip_pitch tied between the legs, as in the paper's reading) and
# their drivers-off damping, with the foot's own inertia in the dynamics, and the foot lands flat
# at posture 3 (the ankle's angle and rate join the posture-3 rows). The swing foot's heel and toe
# each keep the swing clearance. 3 of 6 sagittal motors on in SSP (the stance leg's), as the paper's
# robot has half its joints unactuated. Everything else is configs/paper.yaml's.
base: ../paper.yaml
optimization:
  swing_ankle: passive          # the swing ankle passive in SSP, landing flat at posture 3
