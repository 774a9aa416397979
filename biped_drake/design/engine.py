"""Optimal semi-active steps on the shooting model: the paper's procedure and a simultaneous one.

paper (section IV, Fig. 4): K on a grid, point by point; for each K the phases are solved one
after another (SSP, then DSP1 from its end state, then DSP2), ZMP relaxed; the SSP falls back
to the hip / other-joints cross-iteration when the joint solve fails; the lowest J is kept;
then ZMP is checked and the failing phase lengthened; composite springs: k' by eq. (19) for
the optimal K and the phases re-solved.
simultaneous: every phase, K (and optionally the rest angles) in one program with ZMP
enforced, warm-started from the paper result or from a sequential solve; multi-start by seed.
"""

from __future__ import annotations

import dataclasses as dc
import math

import numpy as np

from biped_drake.choices import MODES
from biped_drake.config import PITCH_JOINTS, BipedConfig
from biped_drake.design.nlp import BatchedProblem, Outputs
from biped_drake.design.planar import PlanarBiped
from biped_drake.design.shooting import StepShooting
from biped_drake.model.arrays import trapezoid
from biped_drake.model.dynamics import SagittalDynamics
from biped_drake.model.plant import robot_hash
from biped_drake.model.postures import solve_postures
from biped_drake.model.spring_sizing import k_prime_upper_bounds, resolve_spring_set, with_appended_springs
from biped_drake.model.springs import SpringSet

PHASES = ("SSP", "DSP1", "DSP2")


class StepOptimizationError(RuntimeError):
    """No feasible step; `best` holds the least-violating parameters and their shooting setup."""

    def __init__(self, message, best=None):
        super().__init__(message)
        self.best = best


@dc.dataclass
class StepSolution:
    shooting: StepShooting
    x: np.ndarray
    J: float
    J_phases: dict
    violation: float
    worst: str
    info: dict = dc.field(default_factory=dict)


class Engine:
    """Model, postures and springs for one config (built once, shared by every solve)."""

    def __init__(self, config: BipedConfig):
        self.config = config
        self.dyn = SagittalDynamics(config)
        self.planar = PlanarBiped(self.dyn.handles)
        self.postures = solve_postures(config)
        self.effort = self.dyn.handles.effort_limits()
        self.exact_steps = {}  # design.exact programs of this config's shootings (StepShooting.exact_step)

    def springs(self, mode: str, stiffness=None) -> SpringSet:
        s = resolve_spring_set(self.config, self.postures, mode="linear")
        if stiffness is not None:
            s.stiffness.update(stiffness)
        return with_appended_springs(self.config, s, self.postures) if mode == "composite" else s

    def shooting(
        self, springs: SpringSet, durations, free_rest_angles=False, free_k_prime=False, free_activation=False
    ) -> StepShooting:
        return StepShooting(
            self.config,
            self.planar,
            self.postures,
            springs,
            durations=durations,
            effort_limits=self.effort,
            free_rest_angles=free_rest_angles,
            free_k_prime=free_k_prime,
            free_activation=free_activation,
            exact_steps=self.exact_steps,
        )


def measure(st: StepShooting, x, *, enforce_zmp=True) -> StepSolution:
    J, G, lo, hi, names = st.outputs(x[None], enforce_zmp=enforce_zmp)
    bad = np.maximum(lo - G[0], G[0] - hi)
    i = int(np.argmax(bad))
    phases = st.phases(x[None])
    J_phases = {}
    for ph in phases:
        e = np.sum(ph.tau[0][..., ph.powered] ** 2, axis=-1)
        J_phases[ph.name] = float(trapezoid(e, ph.time))
    return StepSolution(st, np.array(x, float), float(J[0]), J_phases, float(max(bad[i], 0.0)), names[i])


def solve_subset(
    st: StepShooting, x, free, phase_prefixes, *, solver="snopt", enforce_zmp=True, drop=(), cost_phases=None
):
    """Optimize x[free] with the constraints whose name starts with one of `phase_prefixes`
    (and does not contain any of `drop`); cost J of `cost_phases` (default: those phases).

    With `optimization.row_screening: slack` the solver sees only the rows that can bind (see
    `screened_rows`); every row is checked at its answer, the violated ones (and their
    neighbours) join, and it solves again from there, up to SCREENING_ROUNDS times, then on
    every row. Returns (x, the last solver result, Work: the evaluations of all rounds)."""
    x = np.array(x, float)
    _, G0, lo, hi, names = st.outputs(x[None], enforce_zmp=enforce_zmp)
    keep = np.array([n.split(":")[0] in phase_prefixes and not any(d in n for d in drop) for n in names])
    cost_phases = cost_phases or phase_prefixes
    free = np.asarray(free)
    work = Work()
    rows = keep & screened_rows(G0[0], lo, hi, names) if st.config.optimization.row_screening == "slack" else keep
    scale = variable_scale(st, x, free) if st.config.optimization.variable_scaling == "cost_curvature" else None
    for round_ in range(SCREENING_ROUNDS + 1):
        x_new, result, prob = _solve_rows(st, x, free, rows, lo, hi, cost_phases, solver, enforce_zmp, scale)
        work.evaluations += prob.evaluations
        work.rounds += 1
        if rows.sum() == keep.sum():
            break
        G = st.outputs(x_new[None], enforce_zmp=enforce_zmp)[1][0]
        violated = keep & ~rows & ((G < lo - SCREENING_TOLERANCE) | (G > hi + SCREENING_TOLERANCE))
        if not violated.any() and result.is_success():
            break
        if violated.any():  # from its answer, the violated rows and their neighbours added
            x = x_new
            rows = keep if round_ + 1 == SCREENING_ROUNDS else rows | (_neighbours(violated, names) & keep)
        else:  # a failed solve with every dropped row met: again from the same start, on every row
            rows = keep
    return x_new, result, work


@dc.dataclass
class Work:
    """What a solve cost: value-and-gradient evaluations over its screening rounds."""

    evaluations: int = 0
    rounds: int = 0


SCREENING_ROUNDS = 4  # re-solves with the violated rows added, before one on every row
SCREENING_TOLERANCE = 1e-7  # a dropped row this far past its bound joins the problem (its unit)
SCREENING_NEIGHBOURS = 4  # grid instants either side of a kept row, kept too (the binding set moves)
# slack (g - lower bound) below which an inequality row is kept, by constraint kind, in its unit;
# measured on the default start: with these, 740 of 2818 rows and one re-solve
SCREENING_SLACK = {
    "torque limit": 0.9,  # N*m
    "normal force": 3.0,  # N
    "friction": 3.0,  # N
    "centre of pressure": 0.15,  # N*m
    "ZMP in the support polygon": 0.15,  # N*m
    "passive leg reach": 0.03,  # of the leg's length
    "swing foot clearance": 0.01,  # m
}


def screened_rows(g, lo, hi, names) -> np.ndarray:
    """The rows that can bind near g: every equality, and every inequality within its kind's
    SCREENING_SLACK of its bound, with SCREENING_NEIGHBOURS instants either side."""
    limit = np.array([next((v for k, v in SCREENING_SLACK.items() if n.endswith(k)), np.inf) for n in names])
    slack = np.minimum(g - lo, hi - g)
    near = (lo == hi) | (slack < limit)
    return _neighbours(near, names)


def _neighbours(mask, names) -> np.ndarray:
    """mask widened by SCREENING_NEIGHBOURS rows either side within rows of the same name."""
    out = mask.copy()
    same = np.array(names, dtype=object)
    for shift in range(1, SCREENING_NEIGHBOURS + 1):
        out[:-shift] |= mask[shift:] & (same[:-shift] == same[shift:])
        out[shift:] |= mask[:-shift] & (same[shift:] == same[:-shift])
    return out


CURVATURE_FLOOR = 0.05  # x the median: a variable the cost barely sees is scaled as if it had this curvature


def variable_scale(st: StepShooting, x, free) -> np.ndarray:
    """The solver's scale of x[free] (x = scale * y): the cost's Gauss-Newton curvature at x
    (`StepShooting.cost_curvature`, raised to CURVATURE_FLOOR x its median) the same along every
    y, their geometric mean, so that SNOPT's first Hessian guess, the identity, fits it."""
    curvature = st.cost_curvature(x)[free]
    floor = CURVATURE_FLOOR * np.median(curvature)
    if not floor > 0:  # the cost does not see most variables: leave them unscaled
        return np.ones(len(free))
    scale = 1.0 / np.sqrt(np.maximum(curvature, floor))
    return scale / np.exp(np.mean(np.log(scale)))


def _solve_rows(st, x, free, rows, lo, hi, cost_phases, solver, enforce_zmp, scale=None):
    """One solve of x[free] on the constraint rows `rows` (bool mask over st.outputs' rows),
    the solver's variables scaled by `scale` (see `variable_scale`)."""

    def evaluate(Xs):
        X = np.tile(x, (Xs.shape[0], 1))
        X[:, free] = Xs
        phases = st.phases(X)
        J = np.zeros(X.shape[0])
        for ph in phases:
            if ph.name in cost_phases:
                e = st.cost_rate(ph)
                J += trapezoid(e, ph.time)
        G = st.constraints_from_phases(phases, enforce_zmp=enforce_zmp)[1]
        return Outputs(J, G[:, rows])

    jacobian = None
    if st.config.optimization.gradients == "exact":
        exact = st.exact_step()
        in_cost = np.array([name in cost_phases for name in PHASES])

        def jacobian(xs):
            X = x.copy()
            X[free] = xs
            J, g, dJ, dg = exact(X, st.zmp_margin)
            return J[in_cost].sum(), dJ[in_cost][:, free].sum(axis=0), g[rows], dg[rows][:, free]

    x_lo, x_hi = bounds(st)
    prob = BatchedProblem(
        evaluate,
        len(free),
        lo[rows],
        hi[rows],
        x_lo=x_lo[free],
        x_hi=x_hi[free],
        jacobian=jacobian,
        variable_scale=scale,
    )
    result = prob.solve(x[free], solver)
    x_new = x.copy()
    x_new[free] = prob.solution(result)
    return x_new, result, prob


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


def gait_from_shooting(st: StepShooting, x, info: dict):
    """The solved step as a Gait artifact (every grid instant of every phase)."""
    from biped_drake.gait import Gait

    phases = st.phases(np.asarray(x, float)[None])
    cat = lambda f: np.concatenate([f(ph) for ph in phases])  # noqa: E731
    return Gait(
        time=cat(lambda p: p.time),
        phase=cat(lambda p: np.full(len(p.time), PHASES.index(p.name))),
        q=cat(lambda p: p.q[0]),
        v=cat(lambda p: p.v[0]),
        a=cat(lambda p: p.a[0]),
        tau=cat(lambda p: np.where(p.powered, p.tau[0], 0.0)),
        wrench_left=cat(lambda p: p.f_left[0]),
        wrench_right=cat(lambda p: p.f_right[0]),
        phase_times=np.array([0.0, st.durations[0], st.durations[0] + st.durations[1], sum(st.durations)]),
        powered=np.array([p.powered for p in phases]),
        springs=st.spring_set(x),
        info=dict(info),
    )


FEASIBLE = 1e-5  # largest constraint violation accepted from the solver (N, N*m, rad, m); the
# evaluator then checks the physical limits, which the optimizer keeps with margins (0.95 mu, ...)


def solve_all_parameters(st: StepShooting, x, *, solver, enforce_zmp, restarts=2):
    """All parameters at once; warm restarts (up to `restarts`) while a small violation is left."""
    free = np.arange(st.layout.size)
    x, result, prob = solve_subset(st, x, free, PHASES, solver=solver, enforce_zmp=enforce_zmp)
    n = prob.evaluations
    m = measure(st, x, enforce_zmp=enforce_zmp)
    for _ in range(restarts):
        if m.violation <= FEASIBLE or m.violation > 1e-2:
            break
        again, _, prob = solve_subset(st, x, free, PHASES, solver=solver, enforce_zmp=enforce_zmp)
        n += prob.evaluations
        m2 = measure(st, again, enforce_zmp=enforce_zmp)
        if m2.violation < m.violation:
            x, m = again, m2
    return x, m, n


ZMP_HOMOTOPY_M = (-0.03, -0.02, -0.01, -0.005, 0.0)  # m, CoP margins on the way to the config's


def solve_zmp_enforced(st: StepShooting, x, *, solver):
    """ZMP enforced from a ZMP-relaxed step: directly, and if that fails, by homotopy on the CoP
    margin (the CoPs first allowed 3 cm outside their soles, then drawn in step by step to
    `optimization.zmp_margin_m`); a jump from far outside lands SNOPT in a poor infeasible
    point (measured: 'SSP: swing leg at posture 3' short by 0.015, J 2.95 against 0.63 relaxed).
    Returns (x, measure, evaluations, path: the margins used)."""
    final, m, n = solve_all_parameters(st, x, solver=solver, enforce_zmp=True)
    if m.violation <= FEASIBLE:
        return final, m, n, [st.zmp_margin]
    target = st.zmp_margin
    path = [h for h in ZMP_HOMOTOPY_M if h < target] + [target]
    try:
        for margin in path:
            st.zmp_margin = margin
            x, m, k = solve_all_parameters(st, x, solver=solver, enforce_zmp=True)
            n += k
            if m.violation > FEASIBLE:
                break
    finally:
        st.zmp_margin = target
    return x, measure(st, x), n, path


def zmp_failing_phases(st: StepShooting, x) -> list[str]:
    """Phases whose ZMP / centre-of-pressure constraints fail at x (ZMP relaxed solutions)."""
    _, G, lo, hi, names = st.outputs(x[None], enforce_zmp=True)
    bad = np.maximum(lo - G[0], G[0] - hi) > 1e-7
    return sorted({n.split(":")[0] for n, b in zip(names, bad) if b and ("ZMP" in n or "centre of pressure" in n)})


WARM_START_SCHEMA = "biped_drake.warm_start/1"


def load_warm_start(path):
    """A Gait (.npz) with stored parameters, or a warm-start YAML; dict(parameters, durations_s)."""
    from pathlib import Path

    import yaml

    from biped_drake.gait import Gait, GaitFileError

    path = Path(path)
    if path.suffix in (".yaml", ".yml"):
        if not path.is_file():
            raise GaitFileError(f"{path}: warm-start file not found")
        try:
            doc = yaml.safe_load(path.read_text())
        except yaml.YAMLError as e:
            raise GaitFileError(f"{path}: not YAML ({e})") from None
        if isinstance(doc, dict) and doc.get("schema") == WARM_START_SCHEMA:
            return {"parameters": doc["parameters"], "durations_s": doc["durations_s"]}
        path = path.with_suffix(".npz")
    gait = Gait.load(path)
    if "parameters" not in gait.info:
        raise GaitFileError(f"{path}: this gait stores no optimizer parameters to start from")
    return {"parameters": gait.info["parameters"], "durations_s": gait.info["durations_s"]}


def save_warm_start(gait, path, *, config_path: str, note: str):
    """Write a Gait's optimizer parameters and durations as a warm-start YAML (atomic)."""
    import yaml

    from biped_drake.io import write_atomic

    info = gait.info
    doc = {
        "schema": WARM_START_SCHEMA,
        "note": note,
        "config": config_path,
        "spring_mode": info["spring_mode"],
        "free_rest_angles": info["free_rest_angles"],
        "J": float(info["J"]),
        "durations_s": [float(d) for d in info["durations_s"]],
        "parameters": [round(float(v), 12) for v in info["parameters"]],
    }
    return write_atomic(path, yaml.safe_dump(doc, sort_keys=False, width=100))


def closest_index(factors, f):
    """The index of the entry of `factors` nearest to `f`."""
    return int(np.argmin([abs(a - f) for a in factors]))


def solution_gait(sol: StepSolution, eng: Engine, *, evaluate: bool = True):
    """The Gait artifact of a solution: arrays, parameters, J, springs and the evaluator's report."""
    from biped_drake.design.evaluate import evaluate_gait, public

    st = sol.shooting
    info = dict(sol.info)
    info.update(
        {
            "J": sol.J,
            "J_phases": sol.J_phases,
            "max_constraint_violation": sol.violation,
            "durations_s": list(st.durations),
            "parameters": [float(v) for v in sol.x],
            "mass_kg": float(eng.planar.mass),
            "robot_hash": robot_hash(eng.config),
            "postures_vs_table_ii_deg": eng.postures.table_ii_difference_deg(),
        }
    )
    gait = gait_from_shooting(st, sol.x, info)
    if evaluate:
        report = evaluate_gait(gait, eng.config, dyn=eng.dyn)
        gait.info["evaluation"] = public(report)
        gait.info["evaluation_powered"] = public(evaluate_gait(gait, eng.config, dyn=eng.dyn, mode="powered"))
    from biped_drake.design.energy import step_energy

    gait.info["cost"] = eng.config.optimization.cost
    gait.info["step_energy"] = {
        mode: {
            k: v
            for k, v in step_energy(gait, eng.config, mode=mode, dyn=eng.dyn).items()
            if k in ("J_tau", "supply_J", "copper_J", "mechanical_abs_J", "drive")
        }
        for mode in MODES
    }
    return gait


# --- the paper's procedure (section IV, Fig. 4) -----------------------------------------------
def phase_violation(st: StepShooting, x, phase: str, *, enforce_zmp=False) -> tuple[float, str]:
    """(violation, row): the largest constraint violation at x among the rows of `phase` and that
    row's name; (0.0, "") when `phase` has no rows."""
    _, G, lo, hi, names = st.outputs(x[None], enforce_zmp=enforce_zmp)
    bad = np.maximum(lo - G[0], G[0] - hi)
    mask = np.array([n.split(":")[0] == phase for n in names])
    if not mask.any():
        return 0.0, ""
    i = int(np.argmax(np.where(mask, bad, -np.inf)))
    return float(max(bad[i], 0.0)), names[i]
