"""The springs a config asks for: the linear set with its rest angles (section V: the average of
postures 1 and 3), and the appended springs of eq. (18) sized by eq. (19) from the statics."""

from __future__ import annotations

import math

from biped_drake.config import PITCH_JOINTS, BipedConfig
from biped_drake.model.springs import AppendedSpring, SpringSet, SpringSizingError


def resolve_spring_set(config: BipedConfig, postures=None, *, mode: str | None = None) -> SpringSet:
    """Numbers for every spring from the config (and the postures, for the section V rules)."""
    s = config.springs
    mode = mode or s.mode
    stiffness = s.stiffness_Nm_per_rad.as_dict()
    rest = {j: math.radians(v) for j, v in s.rest_angles_deg.as_dict().items()}
    if s.rest_angle_rule == "average_postures_1_3" or mode == "composite":
        if postures is None:
            from biped_drake.model.postures import solve_postures

            postures = solve_postures(config)
    if s.rest_angle_rule == "average_postures_1_3":
        # section V: rest angle = mean of the active leg's angle at postures 1 and 3
        for j in PITCH_JOINTS:
            rest[j] = 0.5 * (postures.active_angle(1, j) + postures.active_angle(3, j))
    springs = SpringSet(mode=mode, stiffness=stiffness, rest_rad=rest)
    return with_appended_springs(config, springs, postures) if mode == "composite" else springs


def k_prime_upper_bounds(config: BipedConfig, postures) -> dict[str, float]:
    """The largest appended stiffness k' (N*m/rad) per pitch joint the optimizer may choose: the
    motor's torque limit over the stance leg's travel of that joint from posture 1 to posture 3,
    k'_max = tau_limit / |theta(posture 1) - theta(posture 3)| (the active leg's angles).

    Why: in single support the stance joint moves from posture 1 to posture 3, and the appended
    spring may engage anywhere in that travel (its activation angle is free). At k'_max the
    spring engaged at one end and compressed over the whole travel pushes with the motor's whole
    torque at the other, so a stiffer one could leave the motor unable to drive the stance joint
    through the step against it (gravity's help ignored: the rule holds whichever side it loads).
    The bound is the motor's and the posture's, not the linear springs' K bounds, which section IV
    sets for a spring that acts over every angle."""
    tau = config.motor.torque_limit_Nm
    out = {}
    for j in PITCH_JOINTS:
        travel = abs(postures.active_angle(1, j) - postures.active_angle(3, j))
        if travel < 1e-9:
            raise SpringSizingError(f"{j}: postures 1 and 3 give the stance joint no travel; no k' bound from it")
        out[j] = tau / travel
    return out


def with_appended_springs(config: BipedConfig, linear: SpringSet, postures) -> SpringSet:
    """The composite springs of section V: `linear`'s k and rest angles plus k' by eq. (19)."""
    out = SpringSet("composite", dict(linear.stiffness), dict(linear.rest_rad))
    out.appended = size_appended_springs(config, out, postures)
    return out


def size_appended_springs(config: BipedConfig, springs: SpringSet, postures) -> dict[str, AppendedSpring]:
    """Eq. (19): k' so that the composite springs alone hold the robot still at posture 3.

    k' = (g_a + k (q3 - rest)) / (q_act - q3), g_a the active-leg gravity torque (the paper's
    left-hand-side sign) with the active foot holding the robot and the swing foot unloaded.
    The activation angle q_act lies `activation_margin_deg` from q3 on the side the load
    pushes the joint (so the appended spring is compressed at posture 3) unless given.
    """
    from biped_drake.model.statics import active_leg_gravity_torque

    c = config.springs.composite
    g_a = active_leg_gravity_torque(config, postures.q_sagittal(3), active_leg=postures.active_leg)
    out = {}
    for j in PITCH_JOINTS:
        q3 = postures.active_angle(3, j)
        load = g_a[j] + springs.stiffness[j] * (q3 - springs.rest_rad[j])
        if j in c.activation_angles_deg:
            q_act = math.radians(c.activation_angles_deg[j])
        else:
            side_of_load = -1.0 if load > 0 else 1.0
            q_act = q3 - side_of_load * math.radians(c.activation_margin_deg)
        if abs(q_act - q3) < 1e-9:
            raise SpringSizingError(f"springs.composite: {j} activation angle equals its posture-3 angle")
        side = 1 if q3 > q_act else -1
        if j in c.k_prime_Nm_per_rad:
            k_prime = float(c.k_prime_Nm_per_rad[j])
        else:
            k_prime = load / (q_act - q3)  # eq. (19)
            if k_prime < 0:
                raise SpringSizingError(
                    f"springs.composite.activation_angles_deg.{j}: eq. (19) gives k' = {k_prime:.4g} N*m/rad < 0; "
                    f"put the activation angle on the other side of posture 3 ({math.degrees(q3):.2f} deg)"
                )
        out[j] = AppendedSpring(k_prime, q_act, side)
    return out
