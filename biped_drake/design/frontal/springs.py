"""The frontal springs of the 3D gait: their rest angles designed on the 3D motion (the spring
carries the passive swing leg, or lightens a motor), their stiffness searched on a grid."""

from __future__ import annotations

import dataclasses as dc

import numpy as np

from biped_drake.choices import joint_kind
from biped_drake.gait3d import ROLL_YAW
from biped_drake.model.springs import SpringSet, rest_angle, rest_sign

FRONTAL_SPRING_GROUPS = (("hip_roll", "ankle_roll"), ("hip_yaw",))  # searched jointly within a group: the two
# roll springs share the frontal moment of a leg on the floor, the yaw spring barely moves J


MARGIN_TOLERANCE_M = 1e-6  # m: a margin this close to the optimizer's is met (the wrench QP's tolerance)


def optimize_frontal_springs(springs: SpringSet, kinds, grid, design, attempt, *, progress=False):
    """The roll and yaw stiffnesses of least semi-active int u^2 dt whose 3D gait passes the 3D
    evaluator with the optimizer's ZMP margin on the ZMP and on each foot's CoP (the margin the
    wrench QP keeps where a flat foot can make the wrench): every combination of `grid` (N*m/rad) for the roll springs, then the yaw spring
    along `grid` (`FRONTAL_SPRING_GROUPS`), for the joint kinds in `kinds`, from `springs` (whose
    stiffness stands if nothing passes). `design(springs)` gives the springs with their rest
    angles designed at that stiffness, `attempt(springs)` (J, passes, first failing check).
    Returns (springs, the table of tries [{stiffness, J, feasible, failing}])."""
    import itertools

    from tqdm import tqdm

    tried = {}

    def run(candidate):
        key = tuple(round(candidate.stiffness[k], 9) for k in ROLL_YAW)
        if key not in tried:
            tried[key] = (candidate, *attempt(candidate))
        return tried[key]

    groups = [tuple(k for k in group if k in kinds) for group in FRONTAL_SPRING_GROUPS]
    groups = [g for g in groups if g]
    best = run(springs)
    bar = tqdm(total=sum(len(grid) ** len(g) for g in groups), desc="frontal springs", unit="try", disable=not progress)
    for group in groups:
        for values in itertools.product(grid, repeat=len(group)):
            bar.update()
            stiffness = best[0].stiffness | {k: float(v) for k, v in zip(group, values)}
            candidate, J, ok, _ = run(design(dc.replace(best[0], stiffness=stiffness)))
            if ok and (not best[2] or J < best[1]):
                best = (candidate, J, ok, None)
    bar.close()
    table = [
        {"stiffness_Nm_per_rad": dict(zip(ROLL_YAW, key)), "J": J, "feasible": ok, "failing": why}
        for key, (_, J, ok, why) in sorted(tried.items())
    ]
    return best[0], table


def design_frontal_springs(
    springs: SpringSet,
    names,
    joints,
    tau_without,
    powered,
    time,
    bounds,
    *,
    needed_without=None,
    in_air=None,
) -> SpringSet:
    """`springs` with the roll and yaw springs (both legs equal, rest angles mirrored) designed on
    the 3D motion, per joint kind:
    - where a joint of that kind is unpowered with its leg in the air (the passive swing leg), the
      spring carries it: at the given stiffness k, the rest angle that makes k (q - rest) the
      torque the swing needs there, in the least-squares sense over those samples;
    - otherwise the motor carries the joint, and the spring lightens it: with the rest angle
      kept, the motor gives u = u0 + k (q - rest), u0 the torque without the spring, so
          k = -int u0 (q - rest) dt / int (q - rest)^2 dt
      over the samples where that motor is on, within the stiffness bounds (N*m/rad).
    names (12,), joints (N, 12) rad, tau_without (N, 12) N*m with no roll or yaw spring, powered
    (N, 12) bool, time (N,) s; needed_without (N, 12) N*m the torque the motion needs at each
    unpowered joint with no roll or yaw spring, in_air (N, 12) bool."""
    stiffness, rest = dict(springs.stiffness), dict(springs.rest_rad)
    lo, hi = bounds
    dt = np.gradient(time)
    for kind in ROLL_YAW:
        cols = [i for i, n in enumerate(names) if joint_kind(n) == kind]
        carried = (
            (~powered[:, cols]) & in_air[:, cols] if in_air is not None else np.zeros((len(time), len(cols)), bool)
        )
        if carried.any() and stiffness[kind] > 0:
            mirror = np.array([rest_sign(names[i]) for i in cols])
            # k (q - rest_joint) = needed, rest_joint = mirror * rest
            target = mirror * (joints[:, cols] - needed_without[:, cols] / stiffness[kind])
            w = dt[:, None] * carried
            rest[kind] = float(np.sum(w * target) / np.sum(w))
            continue
        bare = dc.replace(springs, rest_rad=rest)
        rest_j = np.array([rest_angle(names[i], bare) for i in cols])
        d = (joints[:, cols] - rest_j) * powered[:, cols]
        num = -np.trapezoid(np.sum(tau_without[:, cols] * d, axis=1), time)
        den = np.trapezoid(np.sum(d * d, axis=1), time)
        stiffness[kind] = float(np.clip(num / den, lo, hi)) if den > 0 else float(lo)
    return dc.replace(springs, stiffness=stiffness, rest_rad=rest)
