"""The passive swing leg in 3D: its unpowered joints moved off the inverse-kinematics path onto
the motion their springs and the dynamics make in single support.

The 3D gait's joints come from inverse kinematics on a sagittal step whose swing was integrated
in the plane, so a leg rolled sideways in the air needs a little torque at its unpowered joints to
follow them (the residual of eq. (2) at those rows). Here each such joint j gets a correction

    dq_j(t) = s^2 (1 - s)^2 sum_k c_jk b_k(s),   s = (t - t1) / (t3 - t1),  b_k Bernstein polynomials,

which keeps its angle and rate at lift-off (t1) and landing (t3), so the double-support phases and
the step's periodicity are untouched. The coefficients and the passive leg's frontal springs
named in `spring_kinds` (stiffness and rest angle, both legs alike, rest angles mirrored) minimize
the largest torque r those joints still need at any SSP sample, subject to each corner of the
swing sole staying no lower than min(the sole's lowest corner on the IK path, the clearance rule
`optimization.swing_clearance_m` sin(pi s)), a stiffness within the bounds and no softer than the
frontal grid's least, and a rest angle inside both legs' joint limits. Levenberg-Marquardt on the
largest torque: each iteration linearizes r and the corners by forward differences and solves one
convex QP (Clarabel), min t + mu dx' D dx subject to |r + J dx| <= t; a step that does not lower
the largest torque, or breaks the clearance, is retried with mu ten times larger.
"""

from __future__ import annotations

import dataclasses as dc
import math

import numpy as np
from pydrake.multibody.tree import MultibodyForces

from biped_drake.choices import LEGS
from biped_drake.config import BipedConfig, joint_damping
from biped_drake.design.frontal.wrench import FrontalError
from biped_drake.gait import ACTIVE_LEG, Gait
from biped_drake.model.springs import SpringSet, rest_sign, spring_generalized_force

CORRECTION_DEGREE = 8  # degree of each joint's correction polynomial (beyond its s^2 (1 - s)^2 factor)
DIFFERENCE_STEP = 1e-6  # rad (N*m/rad for a stiffness): forward-difference step of the linearization
ITERATIONS = 30  # linearizations at most
MU_START, MU_MIN = 1e-2, 1e-9  # Levenberg-Marquardt damping: first, least
CLEARANCE_TOLERANCE_M = 1e-6  # m: a step may take the sole this far below its floor (the linearization's error)
RELATIVE_TOLERANCE = 1e-3  # stop when an accepted step lowers the largest torque by less than this share


@dc.dataclass(frozen=True)
class SwingRelaxation:
    """What `relax_passive_swing` changed: the relaxed motion, the springs, and per free joint the
    largest torque its motion needs (N*m) before and after, and the largest correction (deg)."""

    q: np.ndarray
    v: np.ndarray
    vdot: np.ndarray
    springs: SpringSet
    spring_kinds: tuple[str, ...]  # the springs designed with the motion
    joints: tuple[str, ...]
    needed_before_Nm: dict
    needed_after_Nm: dict
    correction_deg: dict
    iterations: int

    def to_json(self) -> dict:
        kinds = self.spring_kinds
        return {
            "joints": list(self.joints),
            "needed_before_Nm": self.needed_before_Nm,
            "needed_after_Nm": self.needed_after_Nm,
            "correction_deg": self.correction_deg,
            "iterations": self.iterations,
            "springs_Nm_per_rad": {k: self.springs.stiffness[k] for k in kinds},
            "rest_angles_deg": {k: math.degrees(self.springs.rest_rad[k]) for k in kinds},
        }


def _basis(s: np.ndarray, duration: float, degree: int):
    """(n, degree + 1) values, first and second time derivatives of s^2 (1 - s)^2 b_k(s), b_k the
    Bernstein polynomials of `degree` (well conditioned on [0, 1])."""
    from math import comb

    w = s**2 * (1 - s) ** 2
    dw = 2 * s * (1 - s) ** 2 - 2 * s**2 * (1 - s)
    ddw = 2 * (1 - s) ** 2 - 8 * s * (1 - s) + 2 * s**2
    P, dP, ddP = [], [], []
    for k in range(degree + 1):
        # b = C s^k (1 - s)^(n - k); its derivatives by the product rule on u = s^k, z = (1 - s)^(n - k)
        n_k, c = degree - k, comb(degree, k)
        u, du, ddu = s**k, k * s ** max(k - 1, 0), k * (k - 1) * s ** max(k - 2, 0)
        z, dz, ddz = (1 - s) ** n_k, -n_k * (1 - s) ** max(n_k - 1, 0), n_k * (n_k - 1) * (1 - s) ** max(n_k - 2, 0)
        m, dm, ddm = c * u * z, c * (du * z + u * dz), c * (ddu * z + 2 * du * dz + u * ddz)
        P.append(w * m)
        dP.append((dw * m + w * dm) / duration)
        ddP.append((ddw * m + 2 * dw * dm + w * ddm) / duration**2)
    return np.array(P).T, np.array(dP).T, np.array(ddP).T


class _SwingProblem:
    """The relaxation's unknowns x: each free joint's correction coefficients (a row of degree + 1
    per joint), then per spring kind its stiffness (N*m/rad) and rest angle (rad); and what x
    gives: the motion, the springs, the torque the free joints still need, the sole's corners."""

    def __init__(self, handles, config, gait, Q, V, A, springs, powered, kinds, degree):
        plant = handles.plant
        self.plant, self.handles, self.springs = plant, handles, springs
        self.Q, self.V, self.A = Q, V, A
        self.kinds = kinds
        self.context = plant.CreateDefaultContext()
        self.forces = MultibodyForces(plant)
        self.names = names = list(handles.joint_names)
        self.jq = np.array([plant.GetJointByName(n, handles.model).position_start() for n in names])
        self.jv = np.array([plant.GetJointByName(n, handles.model).velocity_start() for n in names])
        self.ssp = ssp = np.flatnonzero(gait.phase == 0)
        swing = "right" if ACTIVE_LEG[0] == "left" else "left"
        self.free = free = [k for k in range(len(names)) if names[k].startswith(swing) and not powered[ssp[0], k]]
        if any(bool(powered[i, k]) for i in ssp for k in free):
            raise ValueError("relax_passive_swing: the swing leg's motors must stay off or on through single support")
        self.mechanical = np.zeros(plant.num_velocities())
        self.mechanical[self.jv] = [plant.GetJointByName(n, handles.model).default_damping() for n in names]
        self.back_emf = joint_damping(config, powered[ssp[0]]) - config.robot.joint_damping_Nms_per_rad
        t1, t3 = (float(t) for t in gait.phase_times[:2])
        self.s = (gait.time[ssp] - t1) / (t3 - t1)
        self.P, self.dP, self.ddP = _basis(self.s, t3 - t1, degree)
        self.degree = degree
        self.foot = plant.GetFrameByName(f"{swing}_foot", handles.model)
        f = config.foot
        self.sole = np.array(
            [[sx * f.width_m / 2, sy * f.length_m / 2, -f.ankle_height_m] for sx in (-1, 1) for sy in (-1, 1)]
        ).T
        self.n_c = len(free) * (degree + 1)

    def start(self) -> np.ndarray:
        """x with no correction and the springs as given."""
        x = np.zeros(self.n_c + 2 * len(self.kinds))
        for i, k in enumerate(self.kinds):
            x[self.n_c + 2 * i], x[self.n_c + 2 * i + 1] = self.springs.stiffness[k], self.springs.rest_rad[k]
        return x

    def motion(self, x):
        """The 3D gait's (q, v, vdot) with the free joints' corrections of x added in SSP."""
        C = x[: self.n_c].reshape(len(self.free), self.degree + 1)
        q, v, a = self.Q.copy(), self.V.copy(), self.A.copy()
        for j, k in enumerate(self.free):
            q[self.ssp, self.jq[k]] += self.P @ C[j]
            v[self.ssp, self.jv[k]] += self.dP @ C[j]
            a[self.ssp, self.jv[k]] += self.ddP @ C[j]
        return q, v, a

    def spring_set(self, x) -> SpringSet:
        """The springs with the stiffness and rest angle of x for each spring kind."""
        extra = x[self.n_c :]
        kinds = self.kinds
        return dc.replace(
            self.springs,
            stiffness=self.springs.stiffness | {k: float(extra[2 * i]) for i, k in enumerate(kinds)},
            rest_rad=self.springs.rest_rad | {k: float(extra[2 * i + 1]) for i, k in enumerate(kinds)},
        )

    def needed(self, x):
        """(n_ssp, n_free) N*m: the torque each free joint's motion needs beyond its spring and damping."""
        plant, context, forces, jv = self.plant, self.context, self.forces, self.jv
        q, v, a = self.motion(x)
        spring = self.spring_set(x)
        out = np.zeros((len(self.ssp), len(self.free)))
        for r, i in enumerate(self.ssp):
            plant.SetPositions(context, q[i])
            plant.SetVelocities(context, v[i])
            forces.SetZero()
            b = plant.CalcInverseDynamics(context, a[i], forces) - plant.CalcGravityGeneralizedForces(context)
            b += self.mechanical * v[i] - spring_generalized_force(self.handles, q[i], spring)
            b[jv] += self.back_emf * v[i][jv]
            out[r] = -b[jv[self.free]]
        return out

    def corners(self, x):
        """(n_ssp, 4) m: the heights of the swing sole's corners (only the correction moves them)."""
        plant, context = self.plant, self.context
        q, _, _ = self.motion(x)
        out = np.zeros((len(self.ssp), self.sole.shape[1]))
        for r, i in enumerate(self.ssp):
            plant.SetPositions(context, q[i])
            out[r] = plant.CalcPointsPositions(context, self.foot, self.sole, plant.world_frame())[2]
        return out


def _spring_bounds(handles, config: BipedConfig, kinds) -> tuple[float, float, dict]:
    """The designed springs' bounds: the least and largest stiffness (N*m/rad), and per kind the
    range (rad) of a rest angle (the left leg's; the right's mirrored) inside both legs' limits."""
    plant = handles.plant
    lo_k, hi_k = config.springs.stiffness_bounds_Nm_per_rad
    # no softer than the frontal search's least stiffness: a passive yaw on no spring is held by
    # nothing in the air (docs/results.md: it turns, and the walk falls)
    lo_k = max(lo_k, min(config.springs.frontal_stiffness_grid_Nm_per_rad))
    rest_range = {}
    for kind in kinds:
        limits = []
        for leg in LEGS:
            joint = plant.GetJointByName(f"{leg}_{kind}", handles.model)
            lo, hi = float(joint.position_lower_limits()[0]), float(joint.position_upper_limits()[0])
            sign = rest_sign(f"{leg}_{kind}")
            limits.append(sorted((sign * lo, sign * hi)))
        rest_range[kind] = (max(lim[0] for lim in limits), min(lim[1] for lim in limits))
    return lo_k, hi_k, rest_range


def _damped_minimax_step(J, rn, Jc, corner_room, mu, x, n_c, kinds, bounds):
    """One Levenberg-Marquardt step dx of the largest torque: min t + mu dx' D dx subject to
    |rn + J dx| <= t, the sole's corners raised by at least `corner_room` (Jc dx), and the springs
    inside `bounds` (`_spring_bounds`). FrontalError if the QP fails."""
    from pydrake.solvers import ClarabelSolver, MathematicalProgram

    lo_k, hi_k, rest_range = bounds
    prog = MathematicalProgram()
    dx = prog.NewContinuousVariables(len(x), "dx")
    t = prog.NewContinuousVariables(1, "t")[0]
    D = np.diag(np.sum(J**2, axis=0) / len(rn) + 1e-12)
    prog.AddLinearCost(t)
    prog.AddQuadraticCost(2 * mu * D, np.zeros(len(x)), dx)
    ones = np.ones((len(rn), 1))
    prog.AddLinearConstraint(np.hstack([J, -ones]), np.full(len(rn), -np.inf), -rn, np.r_[dx, t])
    prog.AddLinearConstraint(np.hstack([J, ones]), -rn, np.full(len(rn), np.inf), np.r_[dx, t])
    prog.AddLinearConstraint(Jc, corner_room, np.full(corner_room.size, np.inf), dx)
    for i, kind in enumerate(kinds):
        c = n_c + 2 * i
        prog.AddBoundingBoxConstraint(lo_k - x[c], hi_k - x[c], dx[c])
        prog.AddBoundingBoxConstraint(rest_range[kind][0] - x[c + 1], rest_range[kind][1] - x[c + 1], dx[c + 1])
    result = ClarabelSolver().Solve(prog)
    if not result.is_success():
        raise FrontalError(f"3D passive swing: the relaxation's QP failed ({result.get_solution_result()})")
    return result.GetSolution(dx)


def relax_passive_swing(
    handles,
    config: BipedConfig,
    gait: Gait,
    Q: np.ndarray,
    V: np.ndarray,
    A: np.ndarray,
    springs: SpringSet,
    powered: np.ndarray,
    *,
    spring_kinds=("hip_yaw",),
    degree: int = CORRECTION_DEGREE,
) -> SwingRelaxation:
    """The SSP motion of the swing leg's unpowered joints (`powered`: (N, 12) bool, the
    semi-active robot's motors on) relaxed onto their springs and the dynamics (module docstring).
    Q (N, 19), V, A (N, 18) the 3D gait on the 3D plant of `handles`; springs the semi-active
    robot's; spring_kinds the frontal springs designed with the motion (within
    `springs.stiffness_bounds_Nm_per_rad`). FrontalError if a QP fails."""
    kinds = tuple(spring_kinds)
    problem = _SwingProblem(handles, config, gait, Q, V, A, springs, powered, kinds, degree)
    bounds = _spring_bounds(handles, config, kinds)
    n_c, corners, needed = problem.n_c, problem.corners, problem.needed
    x = problem.start()
    floor = np.minimum(corners(x).min(axis=1), config.optimization.swing_clearance_m * np.sin(np.pi * problem.s))
    inner = (problem.s > 0) & (problem.s < 1)  # the ends do not move
    floor = np.repeat(floor[inner], problem.sole.shape[1])  # each corner of an inner sample above its floor
    r0 = needed(x)
    before = r0.copy()
    unit = max(float(np.max(np.abs(r0))), 1e-12)  # N*m: the QP's torques in units of the largest at the start
    worst = float(np.max(np.abs(r0))) / unit
    iterations, mu = 0, MU_START
    for iterations in range(1, ITERATIONS + 1):
        J = np.zeros((r0.size, len(x)))
        corner0 = corners(x)[inner].ravel()
        Jc = np.zeros((corner0.size, len(x)))
        for c in range(len(x)):
            e = np.zeros(len(x))
            e[c] = DIFFERENCE_STEP
            J[:, c] = (needed(x + e) - r0).ravel() / (unit * DIFFERENCE_STEP)
            if c < n_c:
                Jc[:, c] = (corners(x + e)[inner].ravel() - corner0) / DIFFERENCE_STEP
        dx = _damped_minimax_step(J, r0.ravel() / unit, Jc, floor - corner0, mu, x, n_c, kinds, bounds)
        trial = x + dx
        r_trial = needed(trial)
        trial_worst = float(np.max(np.abs(r_trial))) / unit
        if trial_worst >= worst or np.any(corners(trial)[inner].ravel() - floor < -CLEARANCE_TOLERANCE_M):
            mu *= 10.0  # a shorter step next
            continue
        mu = max(mu / 3.0, MU_MIN)
        gain = (worst - trial_worst) / worst
        x, r0, worst = trial, r_trial, trial_worst
        if gain < RELATIVE_TOLERANCE:
            break
    q, v, a = problem.motion(x)
    free, jq = problem.free, problem.jq
    joints = tuple(problem.names[k] for k in free)
    corrections = q[np.ix_(problem.ssp, jq[free])] - Q[np.ix_(problem.ssp, jq[free])]
    return SwingRelaxation(
        q,
        v,
        a,
        problem.spring_set(x),
        kinds,
        joints,
        dict(zip(joints, np.max(np.abs(before), axis=0).tolist())),
        dict(zip(joints, np.max(np.abs(r0), axis=0).tolist())),
        dict(zip(joints, np.degrees(np.max(np.abs(corrections), axis=0)).tolist())),
        iterations,
    )


def relaxation_summary(record: dict) -> str:
    """One line from `SwingRelaxation.to_json()`: per free joint, the most it needs on the IK path
    and relaxed (N*m)."""
    pairs = ", ".join(
        f"{j} {record['needed_before_Nm'][j]:.4f} -> {record['needed_after_Nm'][j]:.4f}" for j in record["joints"]
    )
    return f"passive swing (dynamics): the most its unpowered joints need, N*m, IK path -> relaxed: {pairs}"
