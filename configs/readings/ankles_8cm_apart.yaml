# Reading: l_step = 8 cm is the distance between the ankles in double support (docs/paper.md, our
# readings). In this project's terms that is a swing-foot travel of 16 cm: the pelvis advances
# 8 cm per step, twice the paper's speed l_step / (2 (t5 - t1)), and Table II's posture 3 is out
# of the 0.2 m leg's reach (docs/paper.md).
base: ../paper.yaml
timing:
  step_length_m: 0.16           # m, swing-foot travel; the ankles 8 cm apart in DSP
