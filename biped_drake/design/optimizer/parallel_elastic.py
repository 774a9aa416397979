"""The parallel-elastic powered robot: the semi-active step's motion with every motor on and springs
of its own, fitted to that motion.

With every driver on, a joint's command is u = w + k (theta - rest), w the command with no
spring (`Gait.powered_torque`: it includes the back-EMF b_e theta_dot that a driver that is on
must overcome). u is linear in (k, -k rest), so the springs of least J = int sum u^2 dt over one step,
per joint kind (both legs share a kind's spring, and its rest angle, as the semi-active robot's
do), are a linear least-squares fit, with k held to `springs.stiffness_bounds_Nm_per_rad`. The
motion, the ground wrenches and the double-support split stay the Gait's: only which motors are
on and what the springs carry change. It separates what the springs save from what switching
the passive leg off saves (docs/energy.md).
"""

from __future__ import annotations

import dataclasses as dc
import math

import numpy as np

from biped_drake.choices import PITCH_JOINTS, joint_kind
from biped_drake.config import BipedConfig, added_powered_damping
from biped_drake.gait import JOINT_ORDER, Gait
from biped_drake.model.springs import SpringSet, spring_torque


def _knot_weights(gait: Gait) -> np.ndarray:
    """(N,) trapezoid weights, s: sum(weights * x) is int x dt over the step, each phase on its own
    grid (a phase boundary's two knots each carry their phase's half interval)."""
    w = np.zeros(len(gait.time))
    for p in range(3):
        idx = np.flatnonzero(gait.phase == p)
        h = np.diff(gait.time[idx])
        w[idx[:-1]] += 0.5 * h
        w[idx[1:]] += 0.5 * h
    return w


def parallel_elastic_springs(gait: Gait, config: BipedConfig) -> tuple[SpringSet, dict]:
    """The linear springs of least int sum u^2 dt (u the commands) on `gait`'s motion with every
    driver on (module docstring); returns (springs, fit): fit per kind has k (N*m/rad), rest
    (rad), and J of that kind's two joints without and with the spring (N^2*m^2*s)."""
    bare = gait.powered_torque(added_powered_damping(config))  # the commands with no spring, every driver on
    weights = _knot_weights(gait)
    lo, hi = config.springs.stiffness_bounds_Nm_per_rad[0], config.springs.stiffness_bounds_Nm_per_rad[-1]
    stiffness, rest, fit = {}, {}, {}
    for kind in PITCH_JOINTS:
        cols = [i for i, n in enumerate(JOINT_ORDER) if n.endswith(kind)]
        w = np.concatenate([bare[:, i] for i in cols])
        theta = np.concatenate([gait.q[:, 3 + i] for i in cols])
        sw = np.sqrt(np.tile(weights, len(cols)))
        # u = w + a theta + c with a = k, c = -k rest: least squares of sqrt(weight) u
        (a, c), *_ = np.linalg.lstsq(np.stack([theta * sw, sw], axis=1), -w * sw, rcond=None)
        if not lo <= a <= hi:  # the bound is active: the best offset for that k
            a = float(np.clip(a, lo, hi))
            c = float(-np.sum(sw**2 * (w + a * theta)) / np.sum(sw**2))
        stiffness[kind] = float(a)
        rest[kind] = float(-c / a) if a > 0 else float(gait.springs.rest_rad[kind])
        fit[kind] = {
            "k_Nm_per_rad": stiffness[kind],
            "rest_rad": rest[kind],
            "J_without": float(np.sum(sw**2 * w**2)),
            "J_with": float(np.sum(sw**2 * (w + a * theta + (c if a > 0 else 0.0)) ** 2)),
        }
    return SpringSet("linear", stiffness, rest, {}), fit


def parallel_elastic_gait(gait: Gait, config: BipedConfig, springs: SpringSet | None = None) -> Gait:
    """`gait`'s motion with every motor on and `springs` in parallel (default: the fitted
    `parallel_elastic_springs`): the commands are `Gait.powered_torque` (the springs removed, the
    drivers' back-EMF added where `gait` had them off) plus the new springs' torques. Walked in
    semi-active mode, its selector keeps every motor on, since the Gait powers every joint."""
    fit = None
    if springs is None:
        springs, fit = parallel_elastic_springs(gait, config)
    tau = gait.powered_torque(added_powered_damping(config))
    if springs.mode != "none":
        kinds = [joint_kind(n) for n in JOINT_ORDER]
        tau = tau + np.stack([spring_torque(k, gait.q[:, 3 + i], springs) for i, k in enumerate(kinds)], axis=1)
    info = dict(gait.info) | {
        "method": f"parallel-elastic from {gait.info.get('method', 'a gait')}",
        "parallel_elastic": {
            "springs": springs.as_summary(),
            "fit": fit,
            "rest_deg": {k: math.degrees(r) for k, r in springs.rest_rad.items()},
        },
    }
    return dc.replace(gait, tau=tau, powered=np.ones_like(gait.powered), springs=springs, info=info)
