"""The 3D step's joint torques and foot wrenches: eq. (2) on the 3D plant, split per sample by a QP
with friction cones and each foot's CoP in its sole (`_wrench_qp`)."""

from __future__ import annotations

import dataclasses as dc

import numpy as np
from pydrake.multibody.tree import JacobianWrtVariable, MultibodyForces

from biped_drake.choices import STEP_PHASES, joint_kind
from biped_drake.config import LEGS, BipedConfig, joint_damping
from biped_drake.gait import ACTIVE_LEG, Gait
from biped_drake.model.springs import SpringSet, spring_generalized_force


class FrontalError(RuntimeError):
    """The 3D gait cannot be built (a solver failure; see SwayUnreachable)."""


LATERAL_FORCE_COST_N = 5.0  # N: a sideways force of f_z / 5 on a foot costs as much as 1 N*m of torque


@dc.dataclass
class _FootLimits:
    """What a sole can carry (config.foot): friction mu (a hair inside mu_s, so the check holds
    to the solver's tolerance), CoP half-extents less the ZMP margin, ankle height."""

    mu: float
    half_width_m: float
    half_length_m: float
    ankle_height_m: float
    per_foot_cop: bool  # optimization.zmp_rule "per_foot": each foot's CoP in its sole

    def __init__(self, config: BipedConfig):
        f, m = config.foot, config.optimization.zmp_margin_m
        self.per_foot_cop = config.optimization.zmp_rule == "per_foot"
        self.mu = f.mu_static * (1 - 1e-3)
        self.half_width_m, self.half_length_m = f.width_m / 2 - m, f.length_m / 2 - m
        self.ankle_height_m = f.ankle_height_m


SAGITTAL_WRENCH_WEIGHT = 10.0  # a foot's sagittal wrench moved 0.1 N (N*m) off the design costs 1 N*m of torque


LATERAL_MOMENT_WEIGHT = 20.0  # a foot's m_y, m_z: 0.1 N*m on 5 N moves its CoP 2 cm


PASSIVE_TORQUE_WEIGHT = 1000.0  # 0.001 N*m at an unpowered joint costs as much as 1 N*m at a motor


SLACK_COST = 1.0e3  # per N of friction or CoP shortfall (exact penalty: used only where nothing else works)


def _wrench_qp(M, b, n_u, n_r, design, foot: _FootLimits, *, time, phase):
    """min |u|^2 + |W r|^2 + sum_feet |D (F - F_design)|^2 + SLACK_COST s  subject to
    M [u; r; F] = b (u motor torques, r torques at unpowered joints of legs on the floor, W =
    PASSIVE_TORQUE_WEIGHT), each foot's F = [m_x, m_y, m_z, f_x, f_y, f_z] (world, at its ankle)
    in the friction cone mu f_z >= |f_t| and, by the `per_foot` ZMP rule, with its CoP in its
    sole (linear in F), both relaxed by s >= 0 so the QP always has a solution (a shortfall
    shows in the evaluator's friction and ZMP checks, which read F).
    Returns x = [u; r; F...]; FrontalError if the solver fails."""
    from pydrake.solvers import ClarabelSolver, MathematicalProgram

    prog = MathematicalProgram()
    x = prog.NewContinuousVariables(M.shape[1], "x")
    s = prog.NewContinuousVariables(1, "s")[0]
    prog.AddLinearEqualityConstraint(M, b, x)
    prog.AddQuadraticCost(2 * np.eye(n_u), np.zeros(n_u), x[:n_u])
    if n_r:
        prog.AddQuadraticCost(2 * PASSIVE_TORQUE_WEIGHT**2 * np.eye(n_r), np.zeros(n_r), x[n_u : n_u + n_r])
    prog.AddLinearCost(SLACK_COST * s)
    prog.AddBoundingBoxConstraint(0.0, np.inf, s)
    h, cx, cy = foot.ankle_height_m, foot.half_width_m, foot.half_length_m
    for j, F_design in enumerate(design):
        F = x[n_u + n_r + 6 * j : n_u + n_r + 6 * (j + 1)]
        mx, my, mz, fx, fy, fz = F
        fz_design = max(F_design[5], 0.1)
        # a sideways force costs by the friction it uses (f_x / f_z)
        D = np.array(
            [
                SAGITTAL_WRENCH_WEIGHT,
                LATERAL_MOMENT_WEIGHT,
                LATERAL_MOMENT_WEIGHT,
                LATERAL_FORCE_COST_N / fz_design,
                SAGITTAL_WRENCH_WEIGHT,
                SAGITTAL_WRENCH_WEIGHT,
            ]
        )
        prog.AddQuadraticErrorCost(np.diag(D**2), F_design, F)
        prog.AddLinearConstraint(fz + s >= 0)
        # (mu f_z + s, f_x, f_y) in the Lorentz cone
        prog.AddLorentzConeConstraint(
            np.array([[0, 0, 0, 0, 0, foot.mu, 1], [0, 0, 0, 1, 0, 0, 0], [0, 0, 0, 0, 1, 0, 0]], float),
            np.zeros(3),
            np.r_[F, s],
        )
        if not foot.per_foot_cop:
            continue
        # CoP (sideways -(m_y + h f_x) / f_z, forward (m_x - h f_y) / f_z) inside the sole
        prog.AddLinearConstraint(my + h * fx <= cx * fz + s)
        prog.AddLinearConstraint(-(my + h * fx) <= cx * fz + s)
        prog.AddLinearConstraint(mx - h * fy <= cy * fz + s)
        prog.AddLinearConstraint(-(mx - h * fy) <= cy * fz + s)
    result = ClarabelSolver().Solve(prog)
    if not result.is_success():
        raise FrontalError(
            f"3D torques: the wrench QP failed at t = {time:.3f} s ({STEP_PHASES[phase]}): "
            f"{result.get_solution_result()}"
        )
    return result.GetSolution(x)


def motors_on(names, gait: Gait, phase: int, mode: str, swing_powered, passive_powered) -> np.ndarray:
    """(12,) bool: the motors `mode` powers in `phase` (0 SSP, 1 DSP1, 2 DSP2): every one when
    powered; semi-active, the active leg's, the passive leg's kinds in `passive_powered`, in
    double support the Gait's `passive_motors`, and in SSP the swing kinds in `swing_powered`
    (the 3D gait's own choice: the sagittal Gait's swing ankle is one the caller may pass)."""
    if mode == "powered":
        return np.ones(len(names), bool)
    active = ACTIVE_LEG[phase]
    kinds = [joint_kind(n) for n in names]
    on = np.array([n.startswith(active) for n in names])
    held = gait.passive_motors(phase) if phase else ()
    on |= np.array([k in passive_powered or k in held for k in kinds])
    if phase == 0:
        on |= np.array([k in swing_powered for k in kinds])
    return on


def joint_torques_3d(
    handles,
    config: BipedConfig,
    gait: Gait,
    Q,
    V,
    A,
    *,
    mode: str,
    swing_powered,
    passive_powered,
    springs: SpringSet | None = None,
    wrenches=None,
):
    """Eq. (2) in 3D per sample: M a + C v - tau_g + damping - springs = B u + sum J_i^T F_i over
    the feet on the floor, u on that mode's powered motors, solved by `_wrench_qp`: the least
    torque with each foot's wrench near the sagittal gait's (m_x, f_y, f_z at the ankle) and
    little sideways load, inside its friction cone and with its CoP in its sole. In single
    support the motion fixes everything; in double support the split between the feet is free.
    springs: the semi-active robot's (default the Gait's); the powered robot has none.
    wrenches (N, 2, 6): the foot wrenches given (another mode's), the torques then u = the joint
    rows of eq. (2) less sum J_i^T F_i; FrontalError if they do not balance the floating base.
    Returns (torques (N, 12), the torque the motion needs at each unpowered joint beyond its spring
    (N, 12; N*m, zero at a powered one), foot wrenches (N, 2, 6), powered motors (N, 12) bool)."""
    plant = handles.plant
    context = plant.CreateDefaultContext()
    names = handles.joint_names
    B = plant.MakeActuationMatrix()
    jv = np.array([plant.GetJointByName(n, handles.model).velocity_start() for n in names])
    damping = np.zeros(plant.num_velocities())
    damping[jv] = [plant.GetJointByName(n, handles.model).default_damping() for n in names]  # mechanical
    frames = {leg: plant.GetFrameByName(f"{leg}_foot", handles.model) for leg in LEGS}
    sag_rows = np.array([0, 4, 5])  # of [m_x, m_y, m_z, f_x, f_y, f_z]: the sagittal gait's part
    foot = _FootLimits(config)
    leg_of = np.array([0 if n.startswith("left") else 1 for n in names])
    out = np.zeros((len(Q), len(names)))
    needed = np.zeros((len(Q), len(names)))
    wrench = np.zeros((len(Q), 2, 6))
    powered = np.zeros((len(Q), len(names)), bool)
    forces = MultibodyForces(plant)
    for i in range(len(Q)):
        plant.SetPositions(context, Q[i])
        plant.SetVelocities(context, V[i])
        forces.SetZero()
        # CalcInverseDynamics with no applied forces is M a + C v; gravity, damping, springs added here
        b = (
            plant.CalcInverseDynamics(context, A[i], forces)
            - plant.CalcGravityGeneralizedForces(context)
            + damping * V[i]
        )
        if mode == "semi-active":
            b = b - spring_generalized_force(handles, Q[i], springs if springs is not None else gait.springs)
        p = int(gait.phase[i])
        support = ("left",) if p == 0 else ("left", "right")
        on = motors_on(names, gait, p, mode, swing_powered, passive_powered)
        b[jv] += (joint_damping(config, on) - config.robot.joint_damping_Nms_per_rad) * V[i][jv]  # the back-EMF's part
        Js = [
            plant.CalcJacobianSpatialVelocity(
                context, JacobianWrtVariable.kV, frames[leg], np.zeros(3), plant.world_frame(), plant.world_frame()
            )
            for leg in support
        ]
        # an unpowered joint of a leg in the air has neither motor nor floor to balance its row:
        # that row is what the motion would need there (reported), the others are met exactly;
        # an unpowered joint of a leg on the floor gets a penalized torque (reported) should its
        # foot's friction not suffice to hold it on the designed motion
        free = np.array([not on[k] and LEGS[leg_of[k]] not in support for k in range(len(names))])
        held = np.array([not on[k] and LEGS[leg_of[k]] in support for k in range(len(names))])
        rows = np.setdiff1d(np.arange(len(b)), jv[free])
        P = np.zeros((len(b), int(held.sum())))
        P[jv[held], np.arange(held.sum())] = 1.0
        if wrenches is not None:
            r = b - sum(J.T @ wrenches[i, LEGS.index(leg)] for J, leg in zip(Js, support))
            if np.max(np.abs(r[:6])) > 1e-6:
                raise FrontalError(
                    f"3D torques: the wrenches given leave the base {np.max(np.abs(r[:6])):.2e} out of balance "
                    f"at t = {gait.time[i]:.3f} s ({STEP_PHASES[p]})"
                )
            out[i, on], powered[i] = r[jv][on], on
            needed[i] = np.where(on, 0.0, r[jv])
            wrench[i] = wrenches[i]
            continue
        M = np.hstack([B[:, on], P] + [J.T for J in Js])
        design = [np.zeros(6) for _ in support]
        for d, leg in zip(design, support):
            d[sag_rows] = gait.wrench(leg)[i]
        n_u, n_r = int(on.sum()), int(held.sum())
        x = _wrench_qp(M[rows], b[rows], n_u, n_r, design, foot, time=gait.time[i], phase=p)
        out[i, on] = x[:n_u]
        powered[i] = on
        x_motors = x.copy()
        x_motors[n_u : n_u + n_r] = 0.0
        needed[i] = (M @ x_motors - b)[jv]  # the passive torques the motion needs (the base's rows hold exactly)
        for j, leg in enumerate(support):
            wrench[i, LEGS.index(leg)] = x[n_u + n_r + 6 * j : n_u + n_r + 6 * (j + 1)]
    return out, needed, wrench, powered
