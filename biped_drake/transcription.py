"""Direct transcription of a semi-active step (one MathematicalProgram per call).

Hermite-Simpson collocation in second-order form: each phase has knots (q, v, a) and interval
midpoints; q and v are cubic Hermite curves, and eq. (2) (`SagittalDynamics.residual`) holds
at every knot and midpoint with the phase's contact wrenches and only the powered joints'
torques (the unpowered joints get exactly zero). Phases meet at shared instants with q and v
equal (eqs. 10-11); a may jump where the contact set changes.

Used by both optimizers: `collocation` (all phases and the spring constants in one program)
and `paper` (polynomial active joints, one phase at a time, K fixed on a grid).
"""

from __future__ import annotations

import dataclasses as dc
import math

import numpy as np
from pydrake.solvers import IpoptSolver, MathematicalProgram, SnoptSolver, SolverOptions

from .config import PITCH_JOINTS, BipedConfig, joint_damping
from .dynamics import SagittalDynamics


@dc.dataclass
class PhaseSpec:
    """One phase of the step: its time span, contacts, powered joints (actuator indices)."""

    name: str  # SSP | DSP1 | DSP2
    t_start: float
    t_end: float
    intervals: int
    contacts: tuple  # legs whose foot is on the ground
    powered: tuple  # actuator indices whose motor is on
    active_leg: str
    swing_leg: str | None = None  # SSP: the leg in the air
    damping: np.ndarray | None = None  # per actuator, N*m*s/rad: what each joint feels (back-EMF where on)

    @property
    def h(self) -> float:
        return (self.t_end - self.t_start) / self.intervals

    def knot_times(self) -> np.ndarray:
        return np.linspace(self.t_start, self.t_end, self.intervals + 1)


def step_phases(config: BipedConfig, dyn: SagittalDynamics, *, durations=None, intervals=(12, 6, 6),
                active_leg: str = "left", passive_powered=("ankle_pitch",)) -> list[PhaseSpec]:
    """SSP, DSP1, DSP2 of one step with `active_leg` active until t4 (Fig. 2)."""
    t = config.timing
    d_ssp, d_dsp1, d_dsp2 = durations or (t.t3_s - t.t1_s, t.t4_s - t.t3_s, t.t5_s - t.t4_s)
    other = "right" if active_leg == "left" else "left"
    leg_of = {i: n.split("_", 1)[0] for i, n in enumerate(dyn.joint_names)}
    kind_of = {i: n.split("_", 1)[1] for i, n in enumerate(dyn.joint_names)}
    active = tuple(i for i in leg_of if leg_of[i] == active_leg)
    front = tuple(i for i in leg_of if leg_of[i] == other)
    swing_powered = tuple(i for i in front if kind_of[i] in passive_powered)
    t3 = t.t1_s + d_ssp
    t4 = t3 + d_dsp1
    t5 = t4 + d_dsp2
    n = len(dyn.joint_names)

    def damping(powered):  # mechanical always, the back-EMF's where the driver is on
        return joint_damping(config, np.isin(np.arange(n), powered))

    ssp = tuple(sorted(active + swing_powered))
    return [
        PhaseSpec("SSP", t.t1_s, t3, intervals[0], (active_leg,), ssp, active_leg, swing_leg=other,
                  damping=damping(ssp)),
        PhaseSpec("DSP1", t3, t4, intervals[1], (active_leg, other), active, active_leg, damping=damping(active)),
        PhaseSpec("DSP2", t4, t5, intervals[2], (active_leg, other), front, other, damping=damping(front)),
    ]


def all_powered(config: BipedConfig, phases: list[PhaseSpec]) -> list[PhaseSpec]:
    """The same phases with every motor on (the powered robot's own optimum, baseline b)."""
    n = len(phases[0].damping)
    every = tuple(range(n))
    return [dc.replace(p, powered=every, damping=joint_damping(config, np.ones(n, bool))) for p in phases]


@dc.dataclass
class PhaseVars:
    spec: PhaseSpec
    q: np.ndarray  # (n+1, nq) decision variables
    v: np.ndarray
    a: np.ndarray
    u: np.ndarray  # (n+1, n_powered)
    um: np.ndarray  # (n, n_powered)
    f: dict  # leg -> (n+1, 3)
    fm: dict  # leg -> (n, 3)
    cost_terms: list = dc.field(default_factory=list)
    smoothing_terms: list = dc.field(default_factory=list)


def hermite_mid(qk, vk, ak, qk1, vk1, ak1, h):
    """Midpoint (q_m, v_m, a_m) of the cubic Hermite curves through the knots."""
    qm = 0.5 * (qk + qk1) + h / 8.0 * (vk - vk1)
    vm = 0.5 * (vk + vk1) + h / 8.0 * (ak - ak1)
    am = 1.5 * (vk1 - vk) / h - 0.25 * (ak + ak1)
    return qm, vm, am


@dc.dataclass
class TranscriptionOptions:
    enforce_zmp: bool = True  # per-foot centre of pressure inside the sole
    cop_margin_m: float = 0.005  # m, CoP kept this far inside the sole edges
    clearance_m: float = 0.005  # m, swing sole height >= clearance * sin(pi s) in SSP
    friction_margin: float = 0.95  # |f_t| <= margin * mu * f_n
    min_normal_force_N: float = 0.0
    spring_variables: bool = True  # K of the pitch joints as decision variables
    free_rest_angles: bool = False
    foot_acceleration: bool = False  # also hold the contact feet's acceleration at zero at the knots
    # "position": contact feet fixed at knots and midpoints (positions only);
    # "posa": fixed in position, velocity and acceleration at the knots, with velocity-correction
    # slacks gamma at the midpoints (Posa, Kuindersma, Tedrake 2016) so the set stays regular
    contact_scheme: str = "position"
    max_acceleration: float = np.inf  # bound on every knot acceleration (rad/s^2, m/s^2)
    jerk_weight: float = 0.0  # cost weight on (a_{k+1} - a_k)^2 h, N^2*m^2*s^5/rad^2; off by default (experimental)
    torque_limit_scale: float = 1.0  # motor torque bound = scale x URDF effort limit


class StepTranscription:
    """Build the program for a list of consecutive phases; see the module docstring."""

    def __init__(self, dyn: SagittalDynamics, config: BipedConfig, phases: list[PhaseSpec], *,
                 springs, options: TranscriptionOptions, foot_y: dict, fixed_knots=()):
        """`fixed_knots`: (phase, knot) pairs whose q and v the caller will fix (`fix_state`)."""
        self.dyn = dyn
        self.fixed_knots = {(p, k if k >= 0 else phases[p].intervals + 1 + k) for p, k in fixed_knots}
        self.foot_y = dict(foot_y)  # leg -> y of its ankle while that foot is on the ground, m
        self.config = config
        self.phases = phases
        self.springs = springs  # SpringSet: fixed values (and rest angles, appended springs)
        self.options = options
        self.prog = MathematicalProgram()
        prog = self.prog
        nq, nv = dyn.nq, dyn.nv
        lo, hi = config.springs.stiffness_bounds_Nm_per_rad
        if options.spring_variables:
            self.K = prog.NewContinuousVariables(len(PITCH_JOINTS), "K")
            prog.AddBoundingBoxConstraint(lo, hi, self.K)
        else:
            self.K = None
        if options.free_rest_angles:
            self.rest = prog.NewContinuousVariables(len(PITCH_JOINTS), "rest")
            prog.AddBoundingBoxConstraint(-math.pi / 2, math.pi / 2, self.rest)
        else:
            self.rest = None
        self.vars: list[PhaseVars] = []
        plant = dyn.handles.plant
        q_lo, q_hi = plant.GetPositionLowerLimits(), plant.GetPositionUpperLimits()
        q_lo = np.where(np.isfinite(q_lo), q_lo, -10.0)
        q_hi = np.where(np.isfinite(q_hi), q_hi, 10.0)
        effort = dyn.handles.effort_limits() * options.torque_limit_scale
        for spec in phases:
            n = spec.intervals
            np_ = len(spec.powered)
            pv = PhaseVars(
                spec,
                prog.NewContinuousVariables(n + 1, nq, f"q_{spec.name}"),
                prog.NewContinuousVariables(n + 1, nv, f"v_{spec.name}"),
                prog.NewContinuousVariables(n + 1, nv, f"a_{spec.name}"),
                prog.NewContinuousVariables(n + 1, np_, f"u_{spec.name}"),
                prog.NewContinuousVariables(n, np_, f"um_{spec.name}"),
                {leg: prog.NewContinuousVariables(n + 1, 3, f"f_{leg}_{spec.name}") for leg in spec.contacts},
                {leg: prog.NewContinuousVariables(n, 3, f"fm_{leg}_{spec.name}") for leg in spec.contacts},
            )
            self.vars.append(pv)
            for k in range(n + 1):
                prog.AddBoundingBoxConstraint(q_lo, q_hi, pv.q[k])
                if np.isfinite(options.max_acceleration):
                    prog.AddBoundingBoxConstraint(-options.max_acceleration, options.max_acceleration, pv.a[k])
            lim = effort[list(spec.powered)]
            for row in list(pv.u) + list(pv.um):
                prog.AddBoundingBoxConstraint(-lim, lim, row)
            self._add_phase(pv)
        for a, b in zip(self.vars[:-1], self.vars[1:]):  # continuity (10)-(11)
            prog.AddLinearEqualityConstraint(a.q[-1] - b.q[0], np.zeros(nq))
            prog.AddLinearEqualityConstraint(a.v[-1] - b.v[0], np.zeros(nv))

    # --- pieces ---------------------------------------------------------------------------------
    def _spring_args(self, K, rest):
        k = dict(self.springs.stiffness)
        r = dict(self.springs.rest_rad)
        if K is not None:
            for i, j in enumerate(PITCH_JOINTS):
                k[j] = K[i]
        if rest is not None:
            for i, j in enumerate(PITCH_JOINTS):
                r[j] = rest[i]
        return k, r

    def _extra_vars(self):
        out = []
        if self.K is not None:
            out.append(self.K)
        if self.rest is not None:
            out.append(self.rest)
        return out

    def _split_extra(self, x):
        K = rest = None
        i = 0
        if self.K is not None:
            K = x[i:i + 3]
            i += 3
        if self.rest is not None:
            rest = x[i:i + 3]
        return K, rest

    def _full_u(self, spec: PhaseSpec, up):
        u = np.zeros(len(self.dyn.joint_names), dtype=up.dtype)
        if len(spec.powered):
            u[list(spec.powered)] = up
        return u

    def _add_phase(self, pv: PhaseVars) -> None:
        prog, dyn, spec = self.prog, self.dyn, pv.spec
        phase_index = len(self.vars) - 1
        nq, nv = dyn.nq, dyn.nv
        n, h = spec.intervals, spec.h
        np_ = len(spec.powered)
        legs = list(spec.contacts)
        extra = self._extra_vars()
        appended = self.springs.appended if self.springs.mode == "composite" else None

        def residual_with(q, v, a, tail):
            """eq. (2) at (q, v, a); tail = [powered torques, wrenches by contact leg, K, rest]."""
            up, i = tail[:np_], np_
            wrenches = {}
            for leg in legs:
                wrenches[leg] = tail[i:i + 3]
                i += 3
            k, r = self._spring_args(*self._split_extra(tail[i:]))
            return dyn.residual(q, v, a, self._full_u(spec, up), wrenches, k, r, appended, damping=spec.damping)

        def knot_residual(x):
            return residual_with(x[:nq], x[nq:nq + nv], x[nq + nv:nq + 2 * nv], x[nq + 2 * nv:])

        def mid_residual(x):
            qm, vm, am = hermite_mid(*(x[i * nq:(i + 1) * nq] for i in range(6)), h)
            return residual_with(qm, vm, am, x[6 * nq:])

        zeros = np.zeros(nv)
        for k in range(n + 1):
            xs = [pv.q[k], pv.v[k], pv.a[k], pv.u[k]] + [pv.f[leg][k] for leg in legs] + extra
            prog.AddConstraint(knot_residual, zeros, zeros, np.concatenate(xs),
                               description=f"{spec.name} dynamics knot {k}")
        for k in range(n):
            xs = [pv.q[k], pv.v[k], pv.a[k], pv.q[k + 1], pv.v[k + 1], pv.a[k + 1], pv.um[k]] + \
                 [pv.fm[leg][k] for leg in legs] + extra
            prog.AddConstraint(mid_residual, zeros, zeros, np.concatenate(xs),
                               description=f"{spec.name} dynamics mid {k}")
            # Hermite-Simpson q-defect: the q-cubic's midpoint slope equals the v-cubic's value
            qm_slope = 1.5 * (pv.q[k + 1] - pv.q[k]) / h - 0.25 * (pv.v[k] + pv.v[k + 1])
            vm = 0.5 * (pv.v[k] + pv.v[k + 1]) + h / 8.0 * (pv.a[k] - pv.a[k + 1])
            if self.options.contact_scheme == "posa" and legs:
                gamma = prog.NewContinuousVariables(3 * len(legs), f"gamma_{spec.name}_{k}")

                def q_defect(x):
                    qk, vk, ak = x[:nq], x[nq:2 * nq], x[2 * nq:3 * nq]
                    qk1, vk1, ak1 = x[3 * nq:4 * nq], x[4 * nq:5 * nq], x[5 * nq:6 * nq]
                    g = x[6 * nq:]
                    qm, vmid, _ = hermite_mid(qk, vk, ak, qk1, vk1, ak1, h)
                    slope = 1.5 * (qk1 - qk) / h - 0.25 * (vk + vk1)
                    correction = sum(dyn.foot_jacobian(qm, leg).T @ g[3 * i:3 * i + 3] for i, leg in enumerate(legs))
                    return slope - vmid - correction
                prog.AddConstraint(q_defect, np.zeros(nq), np.zeros(nq),
                                   np.concatenate([pv.q[k], pv.v[k], pv.a[k], pv.q[k + 1], pv.v[k + 1], pv.a[k + 1], gamma]),
                                   description=f"{spec.name} q-defect mid {k}")
            else:
                prog.AddLinearEqualityConstraint(qm_slope - vm, np.zeros(nq))
        # feet on the ground stay put (no slip), flat
        for leg in legs:
            target = self.foot_target(leg)
            posa = self.options.contact_scheme == "posa"
            for k in range(n + 1):
                implied = (phase_index, k) in self.fixed_knots or (k == 0 and phase_index > 0)
                if not (posa and implied):
                    prog.AddConstraint(lambda q, leg=leg: dyn.foot_pose(q, leg), target, target, pv.q[k],
                                       description=f"{spec.name} {leg} foot fixed knot {k}")
                if posa:
                    rows = slice(3, 6) if implied else slice(0, 6)
                    prog.AddConstraint(
                        lambda x, leg=leg, rows=rows: dyn.foot_motion(x[:nq], x[nq:nq + nv], x[nq + nv:], leg)[rows],
                        np.zeros(rows.stop - rows.start), np.zeros(rows.stop - rows.start),
                        np.concatenate([pv.q[k], pv.v[k], pv.a[k]]), description=f"{spec.name} {leg} foot still knot {k}")
                elif self.options.foot_acceleration:
                    prog.AddConstraint(
                        lambda x, leg=leg: dyn.foot_motion(x[:nq], x[nq:nq + nv], x[nq + nv:], leg)[3:],
                        np.zeros(3), np.zeros(3), np.concatenate([pv.q[k], pv.v[k], pv.a[k]]),
                        description=f"{spec.name} {leg} foot acceleration knot {k}")
            for k in range(n if not posa else 0):
                def mid_pose(x, leg=leg):
                    qm = 0.5 * (x[:nq] + x[2 * nq:3 * nq]) + h / 8.0 * (x[nq:2 * nq] - x[3 * nq:])
                    return dyn.foot_pose(qm, leg)
                prog.AddConstraint(mid_pose, target, target,
                                   np.concatenate([pv.q[k], pv.v[k], pv.q[k + 1], pv.v[k + 1]]),
                                   description=f"{spec.name} {leg} foot fixed mid {k}")
            for rows in (pv.f[leg], pv.fm[leg]):
                for w in rows:
                    self._add_contact_wrench(w, leg)
        if spec.swing_leg is not None:  # clearance (13), strictly inside (t1, t3)
            c = self.options.clearance_m
            for k in range(1, n):
                s = math.sin(math.pi * k / n)
                prog.AddConstraint(lambda q: dyn.sole_heights(q, spec.swing_leg), [c * s] * 2, [np.inf] * 2,
                                   pv.q[k], description=f"SSP clearance knot {k}")
            for k in range(n):
                s = math.sin(math.pi * (k + 0.5) / n)

                def mid_heights(x):
                    qm = 0.5 * (x[:nq] + x[2 * nq:3 * nq]) + h / 8.0 * (x[nq:2 * nq] - x[3 * nq:])
                    return dyn.sole_heights(qm, spec.swing_leg)
                prog.AddConstraint(mid_heights, [c * s] * 2, [np.inf] * 2,
                                   np.concatenate([pv.q[k], pv.v[k], pv.q[k + 1], pv.v[k + 1]]),
                                   description=f"SSP clearance mid {k}")
        # smoothness: a small cost on the change of acceleration between knots. In double
        # support the closed chain leaves the knot accelerations free to zig-zag (the foot
        # wrenches absorb them); this removes that freedom without changing the optimum much.
        w_jerk = self.options.jerk_weight
        if w_jerk > 0:
            for k in range(n):
                diff = np.concatenate([pv.a[k + 1], pv.a[k]])
                Q = np.block([[np.eye(nv), -np.eye(nv)], [-np.eye(nv), np.eye(nv)]]) * (2.0 * w_jerk * h)
                pv.smoothing_terms.append(prog.AddQuadraticCost(Q, np.zeros(2 * nv), diff))
        # cost: J = integral of |tau_powered|^2 (eq. 15), Simpson's rule per interval
        if np_:
            for k in range(n):
                for x, w in ((pv.u[k], h / 6.0), (pv.um[k], 4.0 * h / 6.0), (pv.u[k + 1], h / 6.0)):
                    binding = prog.AddQuadraticCost(2.0 * w * np.eye(np_), np.zeros(np_), x)
                    pv.cost_terms.append(binding)

    def _add_contact_wrench(self, w, leg: str) -> None:
        """Friction (14), unilateral normal force, centre of pressure inside the sole."""
        prog, o = self.prog, self.options
        mu = self.config.foot.mu_static * o.friction_margin
        mx, fy, fz = w[0], w[1], w[2]
        prog.AddLinearConstraint(fz >= o.min_normal_force_N)
        prog.AddLinearConstraint(fy - mu * fz <= 0)
        prog.AddLinearConstraint(-fy - mu * fz <= 0)
        if o.enforce_zmp:
            half = self.dyn.foot_half_length - o.cop_margin_m
            ha = self.dyn.ankle_height
            # CoP offset from the ankle: (m_x - h_a f_y) / f_z within [-half, half]
            prog.AddLinearConstraint(mx - ha * fy - half * fz <= 0)
            prog.AddLinearConstraint(-(mx - ha * fy) - half * fz <= 0)

    def foot_target(self, leg: str) -> np.ndarray:
        """(y, z, sin pitch) of a foot on the ground: ankle height above the floor, flat."""
        return np.array([self.foot_y[leg], self.dyn.ankle_height, 0.0])

    # --- boundary conditions -----------------------------------------------------------------
    def fix_state(self, phase_index: int, knot: int, q: np.ndarray, v: np.ndarray | None = None) -> None:
        pv = self.vars[phase_index]
        self.prog.AddLinearEqualityConstraint(np.eye(self.dyn.nq), q, pv.q[knot])
        if v is not None:
            self.prog.AddLinearEqualityConstraint(np.eye(self.dyn.nv), v, pv.v[knot])

    # --- solving -------------------------------------------------------------------------------
    def solve(self, solver: str, guess: np.ndarray | None = None, *, major_iterations: int = 3000):
        if solver not in _SOLVER_OPTIONS:
            raise ValueError(f"solver = {solver!r}: must be snopt or ipopt")
        make, options = _SOLVER_OPTIONS[solver]
        s = make()
        opts = SolverOptions()
        for name, value in options(major_iterations).items():
            opts.SetOption(s.solver_id(), name, value)
        return s.Solve(self.prog, guess, opts)


_SOLVER_OPTIONS = {
    "snopt": (SnoptSolver, lambda iterations: {
        "Major iterations limit": iterations, "Major optimality tolerance": 1e-6,
        "Major feasibility tolerance": 1e-7, "Iterations limit": 1000000}),
    "ipopt": (IpoptSolver, lambda iterations: {
        "max_iter": iterations, "tol": 1e-8, "constr_viol_tol": 1e-9, "print_level": 0}),
}
