"""The box bounds of a step's parameters."""

from __future__ import annotations

import math

import numpy as np

from biped_drake.config import PITCH_JOINTS
from biped_drake.design.optimizer.shooting import StepShooting
from biped_drake.model.spring_sizing import k_prime_upper_bounds


def bounds(st: StepShooting):
    L = st.layout
    lo = np.full(L.size, -8.0)
    hi = np.full(L.size, 8.0)
    lo[L.t4_state] = np.r_[np.full(3, -2.0), np.full(3, -5.0)]
    hi[L.t4_state] = np.r_[np.full(3, 2.0), np.full(3, 5.0)]
    k_lo, k_hi = st.config.springs.stiffness_bounds_Nm_per_rad
    lo[L.k], hi[L.k] = k_lo, k_hi
    if st.config.springs.fixed_stiffness:  # K held at the config's (springs.fixed_stiffness)
        lo[L.k] = hi[L.k] = [st.config.springs.stiffness_Nm_per_rad.as_dict()[j] for j in PITCH_JOINTS]
    if L.rest is not None:
        lo[L.rest], hi[L.rest] = -math.pi / 2, math.pi / 2
    if L.k_prime is not None:  # appended springs: 0 up to the motor's torque over the stance travel
        lo[L.k_prime] = 0.0
        hi[L.k_prime] = [k_prime_upper_bounds(st.config, st.postures)[j] for j in PITCH_JOINTS]
    if L.activation is not None:
        lo[L.activation], hi[L.activation] = -math.pi / 2, math.pi / 2
    return lo, hi
