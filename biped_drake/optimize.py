"""Optimal gaits and spring constants (section IV): the paper's procedure and a simultaneous one.

Both minimise J = integral of |tau_powered|^2 dt (eq. 15) over one step under the constraints of
section III, on the same sagittal dynamics and the same transcription (`transcription.py`):
  collocation: every phase, the active joints and the spring constants in one program;
  paper:       7th-order polynomial active joints per phase, K on a grid point by point, the
               phases solved one after another, the SSP hip and the other joints cross-iterated,
               ZMP checked after the solve and the failing phase lengthened.
Powered joints: the active leg's pitch joints and, while its foot is in the air, the swing
ankle (`SEMI_ACTIVE_PASSIVE_POWERED`): a light foot on a damped ankle spring cannot turn
from lift-off to a flat landing by itself (README, "passive ankle").
"""

from __future__ import annotations

import dataclasses as dc
import math
import time

import numpy as np

from .config import PITCH_JOINTS, BipedConfig
from .dynamics import SagittalDynamics
from .gait import Gait
from .postures import solve_postures
from .springs import SpringSet, resolve_spring_set, with_appended_springs
from .transcription import StepTranscription, TranscriptionOptions, step_phases

SEMI_ACTIVE_PASSIVE_POWERED = ("ankle_pitch",)
METHODS = ("collocation", "paper")
SOLVERS = ("snopt", "ipopt")


class OptimizationError(RuntimeError):
    """No feasible gait; the message names the failing constraint. `gait` holds the best try."""

    def __init__(self, message: str, gait: Gait | None = None):
        super().__init__(message)
        self.gait = gait


@dc.dataclass
class StepProblem:
    """Everything both methods share: the model, the postures, the springs as configured."""

    config: BipedConfig
    dyn: SagittalDynamics
    postures: object
    springs: SpringSet

    @classmethod
    def make(cls, config: BipedConfig, spring_mode: str = "linear") -> "StepProblem":
        postures = solve_postures(config)
        dyn = SagittalDynamics(config)
        springs = resolve_spring_set(config, postures, mode="linear")
        springs.mode = spring_mode
        return cls(config, dyn, postures, springs)

    @property
    def foot_y(self) -> dict:
        return {"left": 0.0, "right": self.config.timing.ankle_separation_m}

    def posture_q(self, index: int) -> np.ndarray:
        return self.postures.q_sagittal(index)


def _smooth(s):
    return s * s * (3 - 2 * s)


def initial_guess(problem: StepProblem, tr: StepTranscription, rng: np.random.Generator | None = None,
                  noise: float = 0.0) -> np.ndarray:
    """Joint angles blended between the postures (swing knee bent mid-SSP), weight on the feet."""
    prog = tr.prog
    guess = np.zeros(prog.num_vars())
    dyn = problem.dyn
    q1, q3, q5 = problem.posture_q(1), problem.posture_q(3), problem.posture_q(5)
    weight = dyn.mass * 9.81
    knee = dyn.q_index["right_knee"]
    hip = dyn.q_index["right_hip_pitch"]
    for pv in tr.vars:
        spec = pv.spec
        t = spec.knot_times()
        s = (t - spec.t_start) / (spec.t_end - spec.t_start)
        if spec.name == "SSP":
            qa, qb = q1, q3
        elif spec.name == "DSP1":
            qa, qb = q3, 0.5 * (q3 + q5)
        else:
            qa, qb = 0.5 * (q3 + q5), q5
        Q = qa + _smooth(s)[:, None] * (qb - qa)
        if spec.name == "SSP":
            Q[:, knee] += 0.7 * np.sin(np.pi * s)
            Q[:, hip] += 0.25 * np.sin(np.pi * s)
        if rng is not None and noise > 0:
            Q[1:-1] += noise * rng.standard_normal(Q[1:-1].shape)
        V = np.gradient(Q, t, axis=0)
        A = np.gradient(V, t, axis=0)
        prog.SetDecisionVariableValueInVector(pv.q, Q, guess)
        prog.SetDecisionVariableValueInVector(pv.v, V, guess)
        prog.SetDecisionVariableValueInVector(pv.a, A, guess)
        share = {leg: 1.0 / len(spec.contacts) for leg in spec.contacts}
        for leg in spec.contacts:
            f = np.tile([0.0, 0.0, weight * share[leg]], (spec.intervals + 1, 1))
            prog.SetDecisionVariableValueInVector(pv.f[leg], f, guess)
            prog.SetDecisionVariableValueInVector(pv.fm[leg], f[:-1], guess)
    if tr.K is not None:
        lo, hi = problem.config.springs.stiffness_bounds_Nm_per_rad
        k0 = np.full(3, 0.5 * (lo + hi))
        if rng is not None and noise > 0:
            k0 = np.clip(k0 + (hi - lo) * 0.25 * rng.standard_normal(3), lo, hi)
        prog.SetDecisionVariableValueInVector(tr.K, k0, guess)
    if tr.rest is not None:
        prog.SetDecisionVariableValueInVector(tr.rest, [problem.springs.rest_rad[j] for j in PITCH_JOINTS], guess)
    return guess


def gait_from_solution(problem: StepProblem, tr: StepTranscription, result, *, springs: SpringSet,
                       info: dict) -> Gait:
    """Knot arrays of the solved transcription as a Gait (sagittal, left leg active first)."""
    dyn = problem.dyn
    times, phases, Q, V, A, U, WL, WR = [], [], [], [], [], [], [], []
    for i, pv in enumerate(tr.vars):
        spec = pv.spec
        t = spec.knot_times()
        u = np.zeros((len(t), len(dyn.joint_names)))
        if len(spec.powered):
            u[:, list(spec.powered)] = result.GetSolution(pv.u)
        zero = np.zeros((len(t), 3))
        times.append(t)
        phases.append(np.full(len(t), i))
        Q.append(result.GetSolution(pv.q))
        V.append(result.GetSolution(pv.v))
        A.append(result.GetSolution(pv.a))
        U.append(u)
        WL.append(result.GetSolution(pv.f["left"]) if "left" in pv.f else zero)
        WR.append(result.GetSolution(pv.f["right"]) if "right" in pv.f else zero)
    powered = np.zeros((3, len(dyn.joint_names)), dtype=bool)
    for i, pv in enumerate(tr.vars):
        powered[i, list(pv.spec.powered)] = True
    phase_times = np.array([tr.vars[0].spec.t_start, tr.vars[1].spec.t_start, tr.vars[2].spec.t_start,
                            tr.vars[2].spec.t_end])
    return Gait(time=np.concatenate(times), phase=np.concatenate(phases), q=np.vstack(Q), v=np.vstack(V),
                a=np.vstack(A), tau=np.vstack(U), wrench_left=np.vstack(WL), wrench_right=np.vstack(WR),
                phase_times=phase_times, powered=powered, springs=springs, info=info)


def solved_springs(problem: StepProblem, tr: StepTranscription, result, base: SpringSet) -> SpringSet:
    s = SpringSet(base.mode, dict(base.stiffness), dict(base.rest_rad), dict(base.appended))
    if tr.K is not None:
        for j, k in zip(PITCH_JOINTS, result.GetSolution(tr.K)):
            s.stiffness[j] = float(k)
    if tr.rest is not None:
        for j, r in zip(PITCH_JOINTS, result.GetSolution(tr.rest)):
            s.rest_rad[j] = float(r)
    return s


def phase_costs(tr: StepTranscription, result) -> dict:
    return {pv.spec.name: float(sum(result.EvalBinding(b)[0] for b in pv.cost_terms)) for pv in tr.vars}


def _with_appended(problem: StepProblem, springs: SpringSet) -> SpringSet:
    """Composite springs: k' by eq. (19) for the given linear K (section V)."""
    return with_appended_springs(problem.config, springs, problem.postures)


def optimize_collocation(config: BipedConfig, *, solver: str | None = None, spring_mode: str = "linear",
                         seed: int = 0, starts: int = 1, free_rest_angles: bool = False,
                         intervals=None, warm_start: Gait | None = None, progress=None,
                         foot_acceleration: bool = False) -> Gait:
    """The whole step in one program; spring constants (and rest angles) as decision variables.

    Durations: the SSP lasts (t3 - t1) x each of `optimization.ssp_lengthen_factors` in turn
    (the DSP durations stay) until a solve succeeds. Multi-start: start 0 is the posture blend,
    starts 1.. add N(0, 0.05 rad) noise drawn from `seed`. Composite springs (section V): the
    linear optimum first, then k' by eq. (19) and a re-solve with the appended springs.
    Raises OptimizationError (with the best infeasible gait) when nothing succeeds.
    """
    if spring_mode not in ("linear", "composite"):
        raise ValueError(f"spring_mode = {spring_mode!r}: must be linear or composite")
    solver = solver or config.optimization.solver
    intervals = tuple(intervals or config.optimization.intervals)
    start_time = time.perf_counter()
    problem = StepProblem.make(config, "linear")
    t = config.timing
    tried = []
    gait = None
    for factor in config.optimization.ssp_lengthen_factors:
        durations = ((t.t3_s - t.t1_s) * factor, t.t4_s - t.t3_s, t.t5_s - t.t4_s)
        gait = _collocation_solve(problem, problem.springs, solver=solver, seed=seed, starts=starts,
                                  free_rest_angles=free_rest_angles, intervals=intervals, durations=durations,
                                  warm_start=warm_start, progress=progress, foot_acceleration=foot_acceleration)
        tried.append({"ssp_s": durations[0], "success": gait.info["solver_success"],
                      "J": gait.info["J_optimizer"]})
        if gait.info["solver_success"]:
            break
    if gait.info["solver_success"] and spring_mode == "composite":
        composite = _with_appended(problem, gait.springs)
        gait = _collocation_solve(problem, composite, solver=solver, seed=seed, starts=1,
                                  free_rest_angles=False, intervals=intervals, durations=durations,
                                  warm_start=gait, progress=progress)
    gait.info.update({"method": "collocation", "solver": solver, "seed": seed, "starts": starts,
                      "spring_mode": spring_mode, "wall_time_s": time.perf_counter() - start_time,
                      "config_hash": config.hash(), "intervals": list(intervals),
                      "free_rest_angles": free_rest_angles, "durations_s": list(durations),
                      "durations_tried": tried})
    return gait


def _collocation_solve(problem: StepProblem, springs: SpringSet, *, solver, seed, starts, free_rest_angles,
                       intervals, durations, warm_start, progress, restarts: int = 2,
                       foot_acceleration: bool = False) -> Gait:
    config = problem.config
    phases = step_phases(config, problem.dyn, durations=durations, intervals=intervals,
                         passive_powered=SEMI_ACTIVE_PASSIVE_POWERED)
    rng = np.random.default_rng(seed)
    best = None
    options = TranscriptionOptions(free_rest_angles=free_rest_angles,
                                   clearance_m=config.optimization.swing_clearance_m,
                                   foot_acceleration=foot_acceleration,
                                   contact_scheme=config.optimization.contact_scheme)
    for start in range(starts):
        tr = _at_rest_between_postures(problem, phases, springs, options)
        if warm_start is not None and start == 0:
            guess = guess_from_gait(tr, warm_start)
        else:
            guess = initial_guess(problem, tr, rng if start > 0 else None, noise=0.05)
        result = tr.solve(solver, guess)
        violation = _violation(tr, result)
        for _ in range(restarts):  # a warm restart often clears a small residual infeasibility
            if result.is_success():
                break
            again = tr.solve(solver, result.GetSolution())
            again_violation = _violation(tr, again)
            if again.is_success() or again_violation < violation:
                result, violation = again, again_violation
        cost = result.get_optimal_cost() if result.is_success() else math.inf
        if progress is not None:
            progress(start, cost, result.is_success())
        if best is None or cost < best[0] or (math.isinf(cost) and math.isinf(best[0]) and violation < best[3]):
            best = (cost, tr, result, violation)
    cost, tr, result, violation = best
    solved = solved_springs(problem, tr, result, springs)
    info = {"J_optimizer": float(result.get_optimal_cost()), "J_phases_optimizer": phase_costs(tr, result),
            "solver_success": bool(result.is_success()), "solver_status": result.get_solution_result().name,
            "max_constraint_violation": float(violation)}
    return gait_from_solution(problem, tr, result, springs=solved, info=info)


def _at_rest_between_postures(problem: StepProblem, phases, springs: SpringSet,
                              options: TranscriptionOptions) -> StepTranscription:
    """The step's program with postures 1, 3 and 5 fixed at rest at t1, t3 and t5."""
    tr = StepTranscription(problem.dyn, problem.config, phases, springs=springs, options=options,
                           foot_y=problem.foot_y, fixed_knots=[(0, 0), (0, -1), (2, -1)])
    for phase, knot, posture in ((0, 0, 1), (0, -1, 3), (2, -1, 5)):
        tr.fix_state(phase, knot, problem.posture_q(posture), np.zeros(problem.dyn.nv))
    return tr


def _violation(tr: StepTranscription, result) -> float:
    worst = 0.0
    x = result.GetSolution()
    for binding in tr.prog.GetAllConstraints():
        value = binding.evaluator().Eval(x[tr.prog.FindDecisionVariableIndices(binding.variables())])
        lo, hi = binding.evaluator().lower_bound(), binding.evaluator().upper_bound()
        worst = max(worst, float(np.max(np.maximum(lo - value, 0.0), initial=0.0)),
                    float(np.max(np.maximum(value - hi, 0.0), initial=0.0)))
    return worst


def guess_from_gait(tr: StepTranscription, gait: Gait) -> np.ndarray:
    """Warm start: sample a Gait at the transcription's knots (and its K, rest angles)."""
    prog = tr.prog
    guess = np.zeros(prog.num_vars())
    for i, pv in enumerate(tr.vars):
        spec = pv.spec
        samples = [gait.sample(t) for t in spec.knot_times()]
        Q = np.array([s[1] for s in samples])
        V = np.array([s[2] for s in samples])
        A = np.array([s[3] for s in samples])
        prog.SetDecisionVariableValueInVector(pv.q, Q, guess)
        prog.SetDecisionVariableValueInVector(pv.v, V, guess)
        prog.SetDecisionVariableValueInVector(pv.a, A, guess)
        idx = gait.phase_slice(min(i, 2))
        for leg in spec.contacts:
            w = gait.wrench(leg)[idx]
            f = np.array([np.interp(spec.knot_times(), gait.time[idx], w[:, c]) for c in range(3)]).T
            prog.SetDecisionVariableValueInVector(pv.f[leg], f, guess)
            mids = 0.5 * (spec.knot_times()[:-1] + spec.knot_times()[1:])
            fm = np.array([np.interp(mids, gait.time[idx], w[:, c]) for c in range(3)]).T
            prog.SetDecisionVariableValueInVector(pv.fm[leg], fm, guess)
        tau = gait.tau[idx]
        if len(spec.powered):
            u = np.array([np.interp(spec.knot_times(), gait.time[idx], tau[:, j]) for j in spec.powered]).T
            prog.SetDecisionVariableValueInVector(pv.u, u, guess)
            mids = 0.5 * (spec.knot_times()[:-1] + spec.knot_times()[1:])
            um = np.array([np.interp(mids, gait.time[idx], tau[:, j]) for j in spec.powered]).T
            prog.SetDecisionVariableValueInVector(pv.um, um, guess)
    if tr.K is not None:
        prog.SetDecisionVariableValueInVector(tr.K, [gait.springs.stiffness[j] for j in PITCH_JOINTS], guess)
    if tr.rest is not None:
        prog.SetDecisionVariableValueInVector(tr.rest, [gait.springs.rest_rad[j] for j in PITCH_JOINTS], guess)
    return guess


def optimize_powered(config: BipedConfig, *, solver: str | None = None, warm_start: Gait | None = None,
                     intervals=None, durations=None, major_iterations: int = 300) -> Gait:
    """Baseline b: the powered robot's own optimal step. No springs (K = 0), every motor on in
    every phase, the same postures, timing and constraints as the semi-active step; eq. (2) with
    each joint's damping with its driver on; J = integral of |tau|^2 over all six joints. A Drake
    MathematicalProgram (Hermite-Simpson, `StepTranscription`), warm-started from `warm_start` (the
    semi-active optimum) when given. Returns the Gait; info["solver_success"] says if it solved."""
    from .transcription import all_powered

    solver = solver or config.optimization.solver
    t = config.timing
    durations = durations or (t.t3_s - t.t1_s, t.t4_s - t.t3_s, t.t5_s - t.t4_s)
    intervals = tuple(intervals or config.optimization.intervals)
    problem = StepProblem.make(config, "linear")
    springs = problem.springs.removed()
    phases = all_powered(config, step_phases(config, problem.dyn, durations=durations, intervals=intervals))
    o = config.optimization
    # the semi-active step's margins (shooting.py): CoP 1 mm inside, 0.95 mu, 5 % of the weight per foot
    options = TranscriptionOptions(spring_variables=False, free_rest_angles=False, clearance_m=o.swing_clearance_m,
                                   contact_scheme=o.contact_scheme, cop_margin_m=o.zmp_margin_m, friction_margin=0.95,
                                   min_normal_force_N=o.min_normal_force_fraction * problem.dyn.mass * 9.81)
    start = time.perf_counter()
    tr = _at_rest_between_postures(problem, phases, springs, options)
    if warm_start is not None:  # its motion on the spring-less robot, every motor on: dynamically consistent
        from .config import added_powered_damping
        start_gait = dc.replace(warm_start.powered_version(), tau=warm_start.powered_torque(added_powered_damping(config)))
        guess = guess_from_gait(tr, start_gait)
    else:
        guess = initial_guess(problem, tr, None, noise=0.0)
    result = tr.solve(solver, guess, major_iterations=major_iterations)
    info = {"method": "powered_optimum", "solver": solver, "J_optimizer": float(result.get_optimal_cost()),
            "J_phases_optimizer": phase_costs(tr, result), "solver_success": bool(result.is_success()),
            "solver_status": result.get_solution_result().name, "max_constraint_violation": _violation(tr, result),
            "durations_s": list(durations), "intervals": list(intervals), "wall_time_s": time.perf_counter() - start,
            "mass_kg": float(problem.dyn.mass), "config_hash": config.hash(), "spring_mode": "none"}
    return gait_from_solution(problem, tr, result, springs=springs, info=info)
