# Reading: baseline (b), the powered robot's own optimal gait. No springs (every pitch K held at 0)
# and every motor on in every phase: the swing hip and knee follow 7th-order polynomials from
# posture 1 to posture 3, as the active leg does, and in double support the feet share the load so
# that the six motors' torques are the least-norm ones (the closed chain is underdetermined with
# every motor on). J is the integral of |tau|^2 over all six motors. The semi-active step's other
# readings are untouched: this is the robot the semi-active one is compared with (docs/energy.md).
base: ../paper.yaml
springs:
  fixed_stiffness: true         # the pitch springs' K held at the values below
  stiffness_Nm_per_rad:         # N*m/rad: no springs on the powered robot
    hip_yaw: 0.0
    hip_roll: 0.0
    hip_pitch: 0.0
    knee: 0.0
    ankle_pitch: 0.0
    ankle_roll: 0.0
optimization:
  swing: powered                # every motor on, the swing leg's polynomials, the least-norm DSP split
