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
import itertools
import math
import time

import numpy as np

from .config import PITCH_JOINTS, BipedConfig
from .dynamics import SagittalDynamics
from .nlp import BatchedProblem, Outputs
from .planar import PlanarBiped
from .postures import solve_postures
from .shooting import StepShooting
from .springs import SpringSet, resolve_spring_set, with_appended_springs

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

    def springs(self, mode: str, stiffness=None) -> SpringSet:
        s = resolve_spring_set(self.config, self.postures, mode="linear")
        if stiffness is not None:
            s.stiffness.update(stiffness)
        return with_appended_springs(self.config, s, self.postures) if mode == "composite" else s

    def shooting(self, springs: SpringSet, durations, free_rest_angles=False, free_k_prime=False,
                 free_activation=False) -> StepShooting:
        return StepShooting(self.config, self.planar, self.postures, springs, durations=durations,
                            effort_limits=self.effort, free_rest_angles=free_rest_angles,
                            free_k_prime=free_k_prime, free_activation=free_activation)


def measure(st: StepShooting, x, *, enforce_zmp=True) -> StepSolution:
    J, G, lo, hi, names = st.outputs(x[None], enforce_zmp=enforce_zmp)
    bad = np.maximum(lo - G[0], G[0] - hi)
    i = int(np.argmax(bad))
    phases = st.phases(x[None])
    J_phases = {}
    for ph in phases:
        e = np.sum(ph.tau[0][..., ph.powered] ** 2, axis=-1)
        J_phases[ph.name] = float(np.sum(0.5 * (e[1:] + e[:-1]) * np.diff(ph.time)))
    return StepSolution(st, np.array(x, float), float(J[0]), J_phases, float(max(bad[i], 0.0)), names[i])


def solve_subset(st: StepShooting, x, free, phase_prefixes, *, solver="snopt", enforce_zmp=True,
                 drop=(), cost_phases=None):
    """Optimize x[free] with the constraints whose name starts with one of `phase_prefixes`
    (and does not contain any of `drop`); cost J of `cost_phases` (default: those phases)."""
    x = np.array(x, float)
    _, _, lo, hi, names = st.outputs(x[None], enforce_zmp=enforce_zmp)
    keep = np.array([n.split(":")[0] in phase_prefixes and not any(d in n for d in drop) for n in names])
    cost_phases = cost_phases or phase_prefixes
    free = np.asarray(free)

    def evaluate(Xs):
        X = np.tile(x, (Xs.shape[0], 1))
        X[:, free] = Xs
        phases = st.phases(X)
        J = np.zeros(X.shape[0])
        for ph in phases:
            if ph.name in cost_phases:
                e = st.cost_rate(ph)
                J += np.sum(0.5 * (e[:, 1:] + e[:, :-1]) * np.diff(ph.time), axis=-1)
        G = st.constraints_from_phases(phases, enforce_zmp=enforce_zmp)[1]
        return Outputs(J, G[:, keep])

    x_lo, x_hi = bounds(st)
    prob = BatchedProblem(evaluate, len(free), lo[keep], hi[keep], x_lo=x_lo[free], x_hi=x_hi[free])
    result = prob.solve(x[free], solver)
    x_new = x.copy()
    x_new[free] = result.GetSolution(prob.x)
    return x_new, result, prob


def bounds(st: StepShooting):
    L = st.layout
    lo = np.full(L.size, -8.0)
    hi = np.full(L.size, 8.0)
    lo[L.t4_state] = np.r_[np.full(3, -2.0), np.full(3, -5.0)]
    hi[L.t4_state] = np.r_[np.full(3, 2.0), np.full(3, 5.0)]
    k_lo, k_hi = st.config.springs.stiffness_bounds_Nm_per_rad
    lo[L.k], hi[L.k] = k_lo, k_hi
    if L.rest is not None:
        lo[L.rest], hi[L.rest] = -math.pi / 2, math.pi / 2
    if L.k_prime is not None:  # appended springs: the same stiffness range as the linear ones
        lo[L.k_prime], hi[L.k_prime] = k_lo, k_hi
    if L.activation is not None:
        lo[L.activation], hi[L.activation] = -math.pi / 2, math.pi / 2
    return lo, hi


def gait_from_shooting(st: StepShooting, x, info: dict):
    """The solved step as a Gait artifact (every grid instant of every phase)."""
    from .gait import Gait

    phases = st.phases(np.asarray(x, float)[None])
    cat = lambda f: np.concatenate([f(ph) for ph in phases])  # noqa: E731
    return Gait(time=cat(lambda p: p.time), phase=cat(lambda p: np.full(len(p.time), PHASES.index(p.name))),
                q=cat(lambda p: p.q[0]), v=cat(lambda p: p.v[0]), a=cat(lambda p: p.a[0]),
                tau=cat(lambda p: np.where(p.powered, p.tau[0], 0.0)),
                wrench_left=cat(lambda p: p.f_left[0]), wrench_right=cat(lambda p: p.f_right[0]),
                phase_times=np.array([0.0, st.durations[0], st.durations[0] + st.durations[1], sum(st.durations)]),
                powered=np.array([p.powered for p in phases]), springs=st.spring_set(x), info=dict(info))


FEASIBLE = 1e-5  # largest constraint violation accepted from the solver (N, N*m, rad, m); the
# evaluator then checks the physical limits, which the optimizer keeps with margins (0.95 mu, ...)


def _solve_all(st: StepShooting, x, *, solver, enforce_zmp, restarts=2):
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


def _solve_enforced(st: StepShooting, x, *, solver):
    """ZMP enforced from a ZMP-relaxed step: directly, and if that fails, by homotopy on the CoP
    margin (the CoPs first allowed 3 cm outside their soles, then drawn in step by step to
    `optimization.zmp_margin_m`); a jump from far outside lands SNOPT in a poor infeasible
    point (measured: 'SSP: swing leg at posture 3' short by 0.015, J 2.95 against 0.63 relaxed).
    Returns (x, measure, evaluations, path: the margins used)."""
    final, m, n = _solve_all(st, x, solver=solver, enforce_zmp=True)
    if m.violation <= FEASIBLE:
        return final, m, n, [st.zmp_margin]
    target = st.zmp_margin
    path = [h for h in ZMP_HOMOTOPY_M if h < target] + [target]
    try:
        for margin in path:
            st.zmp_margin = margin
            x, m, k = _solve_all(st, x, solver=solver, enforce_zmp=True)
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


def optimize_simultaneous(config: BipedConfig, *, solver: str | None = None, spring_mode: str = "linear",
                          free_rest_angles: bool = True, seed: int = 0, starts: int = 1, warm_start=None,
                          engine: Engine | None = None, log=print):
    """Whole step, K (and rest angles) in one program, ZMP enforced; returns a StepSolution.

    Durations follow section IV's rule: start from the config's, lengthen the SSP (next
    `ssp_lengthen_factors`) when no step satisfies the other constraints, and the phase whose
    ZMP fails (SSP or both DSPs, `dsp_lengthen_factors`) when only ZMP fails. `warm_start`: a
    Gait (its stored parameters and durations are the start). Raises StepOptimizationError.
    """
    solver = solver or config.optimization.solver
    eng = engine or Engine(config)
    o, t = config.optimization, config.timing
    base = (t.t3_s - t.t1_s, t.t4_s - t.t3_s, t.t5_s - t.t4_s)
    springs = eng.springs("linear")
    start_time = time.perf_counter()
    tried = []
    rng = np.random.default_rng(seed)
    i_ssp, i_dsp = 0, 0
    x = None
    if warm_start is not None:
        info = warm_start if isinstance(warm_start, dict) else warm_start.info
        x = np.asarray(info["parameters"], float)
        d = info["durations_s"]
        i_ssp = _closest(o.ssp_lengthen_factors, d[0] / base[0])
        i_dsp = _closest(o.dsp_lengthen_factors, d[1] / base[1])
    best = None
    evaluations = 0
    while True:
        durations = (base[0] * o.ssp_lengthen_factors[i_ssp], base[1] * o.dsp_lengthen_factors[i_dsp],
                     base[2] * o.dsp_lengthen_factors[i_dsp])
        st = eng.shooting(springs, durations, free_rest_angles=free_rest_angles)
        if x is None or len(x) != st.layout.size:
            x0 = st.initial_parameters()
            if x is not None:
                x0[:min(len(x), 45)] = x[:min(len(x), 45)]
            x = x0
        results = []
        for start in range(starts):
            xs = x.copy()
            if start > 0:
                xs[:42] += 0.05 * rng.standard_normal(42)
            if warm_start is not None and start == 0 and not tried:
                # a warm start that already meets the ZMP goes straight to the full problem
                direct, m2, n2 = _solve_all(st, xs, solver=solver, enforce_zmp=True)
                evaluations += n2
                log(f"  durations {durations[0]:.2f}/{durations[1]:.2f}/{durations[2]:.2f} s, warm start: "
                    f"J = {m2.J:.4g}, worst violation {m2.violation:.2e} ({m2.worst}) "
                    f"[{n2} evaluations, {time.perf_counter() - start_time:.0f} s]")
                if m2.violation <= FEASIBLE:
                    results.append((m2, m2))
                    continue
            relaxed, m1, n1 = _solve_all(st, xs, solver=solver, enforce_zmp=False)
            evaluations += n1
            log(f"  durations {durations[0]:.2f}/{durations[1]:.2f}/{durations[2]:.2f} s, start {start}: "
                f"ZMP relaxed J = {m1.J:.4g}, worst violation {m1.violation:.2e} ({m1.worst}) "
                f"[{n1} evaluations, {time.perf_counter() - start_time:.0f} s]")
            if m1.violation > FEASIBLE:
                results.append((m1, None))
                continue
            final, m2, n2, path = _solve_enforced(st, relaxed, solver=solver)
            evaluations += n2
            how = "" if len(path) == 1 else f" (CoP margin homotopy {', '.join(f'{1e3 * h:g}' for h in path)} mm)"
            log(f"  ... ZMP enforced{how} J = {m2.J:.4g}, worst violation {m2.violation:.2e} ({m2.worst}) "
                f"[{n2} evaluations, {time.perf_counter() - start_time:.0f} s]")
            results.append((m1, m2))
        ok = [m2 for _, m2 in results if m2 is not None and m2.violation <= FEASIBLE]
        tried.append({"durations_s": list(durations), "feasible": bool(ok),
                      "J": min((m.J for m in ok), default=None)})
        if ok:
            best = min(ok, key=lambda m: m.J)
            break
        relaxed_ok = [m1 for m1, _ in results if m1.violation <= FEASIBLE]
        if relaxed_ok:  # only the ZMP fails: lengthen the failing phase(s)
            x = relaxed_ok[0].x
            failing = zmp_failing_phases(st, x)
            if "SSP" in failing and i_ssp + 1 < len(o.ssp_lengthen_factors):
                i_ssp += 1
            elif i_dsp + 1 < len(o.dsp_lengthen_factors):
                i_dsp += 1
            elif i_ssp + 1 < len(o.ssp_lengthen_factors):
                i_ssp += 1
            else:
                break
        else:
            # no step at all: the next SSP starts afresh (this one's parameters are polynomial
            # coefficients in normalized time, a poor start for another duration: measured
            # 1164 evaluations from them at SSP 1.0 s against 188 from the default guess)
            x = None
            if i_ssp + 1 < len(o.ssp_lengthen_factors):
                i_ssp += 1
            else:
                break
    wall = time.perf_counter() - start_time
    info = {"method": "simultaneous", "solver": solver, "seed": seed, "starts": starts,
            "spring_mode": spring_mode, "free_rest_angles": free_rest_angles, "durations_tried": tried,
            "wall_time_s": wall, "evaluations": evaluations, "config_hash": config.hash()}
    if best is None:
        enforced = [m2 for _, m2 in results if m2 is not None]
        worst = min(enforced or [m1 for m1, _ in results], key=lambda m: m.violation)
        worst.info = info
        raise StepOptimizationError(
            f"no feasible step within the lengthening schedule: worst constraint '{worst.worst}' "
            f"violated by {worst.violation:.3g}", worst)
    if spring_mode == "composite":
        info["linear_J"] = best.J
        best, info["composite_starts"] = _composite_resolve(eng, best, solver=solver, log=log)
    best.info = info
    best.info["wall_time_s"] = time.perf_counter() - start_time
    return best


WARM_START_SCHEMA = "biped_drake.warm_start/1"


def load_warm_start(path):
    """A Gait (.npz) with stored parameters, or a warm-start YAML; dict(parameters, durations_s)."""
    from pathlib import Path

    import yaml

    from .gait import Gait, GaitFileError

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

    from .io import write_atomic

    info = gait.info
    doc = {"schema": WARM_START_SCHEMA, "note": note, "config": config_path, "spring_mode": info["spring_mode"],
           "free_rest_angles": info["free_rest_angles"], "J": float(info["J"]),
           "durations_s": [float(d) for d in info["durations_s"]],
           "parameters": [round(float(v), 12) for v in info["parameters"]]}
    return write_atomic(path, yaml.safe_dump(doc, sort_keys=False, width=100))


def _closest(factors, f):
    return int(np.argmin([abs(a - f) for a in factors]))


def _composite_resolve(eng: Engine, sol: StepSolution, *, solver, log):
    """Section V, simultaneously: appended springs added to the linear optimum and every number
    re-optimized at once (trajectories, K, rest angles, k' within the stiffness bounds and the
    activation angles). Starts: k' and activation by eq. (19) with the activation 5 deg from
    posture 3 (the paper's sizing); k' = 0 (the linear optimum itself, so composite J <= linear
    J by construction); and k' = 0.5 N*m/rad at those activation angles (so the optimizer sees
    the appended springs engaged). The lowest feasible J is kept."""
    st0 = sol.shooting
    composite = with_appended_springs(eng.config, st0.spring_set(sol.x), eng.postures)
    st = eng.shooting(composite, st0.durations, free_rest_angles=st0.layout.rest is not None, free_k_prime=True,
                      free_activation=True)
    L = st.layout
    free = np.arange(L.size)
    start = st.initial_parameters()
    start[:len(sol.x)] = sol.x
    lo, hi = bounds(st)
    results, records = [], []
    for label, kp in (("eq. (19)", np.clip(start[L.k_prime], lo[L.k_prime], hi[L.k_prime])),
                      ("k' = 0", np.zeros(3)), ("k' = 0.5", np.full(3, 0.5))):
        x = start.copy()
        x[L.k_prime] = kp
        x, result, prob = solve_subset(st, x, free, PHASES, solver=solver, enforce_zmp=True)
        m = measure(st, x)
        log(f"  composite springs, start {label}: J = {m.J:.4g}, k' = {np.round(x[L.k_prime], 3).tolist()} N*m/rad, "
            f"activation {np.round(np.degrees(x[L.activation]), 1).tolist()} deg, worst violation {m.violation:.2e} "
            f"({m.worst}) [{prob.evaluations} evaluations]")
        results.append(m)
        records.append({"start": label, "J": m.J, "k_prime_Nm_per_rad": [float(v) for v in x[L.k_prime]],
                        "activation_deg": [float(v) for v in np.degrees(x[L.activation])],
                        "worst_violation": m.violation, "worst_constraint": m.worst})
    ok = [m for m in results if m.violation <= FEASIBLE]
    if not ok:
        m = min(results, key=lambda r: r.violation)
        raise StepOptimizationError(f"composite re-solve infeasible: '{m.worst}' violated by {m.violation:.3g}", m)
    return min(ok, key=lambda r: r.J), records


def solution_gait(sol: StepSolution, eng: Engine, *, evaluate: bool = True):
    """The Gait artifact of a solution: arrays, parameters, J, springs and the evaluator's report."""
    from .evaluate import evaluate_gait, public

    st = sol.shooting
    info = dict(sol.info)
    info.update({"J": sol.J, "J_phases": sol.J_phases, "max_constraint_violation": sol.violation,
                 "durations_s": list(st.durations), "parameters": [float(v) for v in sol.x],
                 "mass_kg": float(eng.planar.mass), "postures_vs_table_ii_deg": eng.postures.table_ii_difference_deg()})
    gait = gait_from_shooting(st, sol.x, info)
    if evaluate:
        report = evaluate_gait(gait, eng.config, dyn=eng.dyn)
        gait.info["evaluation"] = public(report)
        gait.info["evaluation_powered"] = public(evaluate_gait(gait, eng.config, dyn=eng.dyn, mode="powered"))
    from .energy import step_energy
    gait.info["cost"] = eng.config.optimization.cost
    gait.info["step_energy"] = {mode: {k: v for k, v in step_energy(gait, eng.config, mode=mode, dyn=eng.dyn).items()
                                       if k in ("J_tau", "supply_J", "copper_J", "mechanical_abs_J", "drive")}
                                for mode in ("semi-active", "powered")}
    return gait


# --- the paper's procedure (section IV, Fig. 4) -----------------------------------------------
def _phase_violation(st: StepShooting, x, phase: str, *, enforce_zmp=False) -> tuple[float, str]:
    _, G, lo, hi, names = st.outputs(x[None], enforce_zmp=enforce_zmp)
    bad = np.maximum(lo - G[0], G[0] - hi)
    mask = np.array([n.split(":")[0] == phase for n in names])
    if not mask.any():
        return 0.0, ""
    i = int(np.argmax(np.where(mask, bad, -np.inf)))
    return float(max(bad[i], 0.0)), names[i]


def _paper_ssp(st: StepShooting, x, *, solver, log):
    """SSP alone (ZMP relaxed); if SNOPT fails, the paper's hip / other-joints cross-iteration."""
    L = st.layout
    ssp = np.arange(L.size)[L.ssp]
    first = ssp if L.rest is None else np.r_[ssp, np.arange(L.size)[L.rest]]  # rest angles set with the swing
    x1, _, _ = solve_subset(st, x, first, ("SSP",), solver=solver, enforce_zmp=False)
    v, worst = _phase_violation(st, x1, "SSP")
    if v <= FEASIBLE:
        return x1, {"cross_iterations": 0}
    hip = ssp[0:4]  # left hip_pitch coefficients (joint order hip, knee, ankle)
    rest = ssp[4:]
    x2 = x.copy()
    previous = None
    for it in range(1, 11):
        # part 1: the hip, with the posture and non-sliding constraints
        x2, _, _ = solve_subset(st, x2, hip, ("SSP",), solver=solver, enforce_zmp=False, drop=("clearance",))
        # part 2: the other joints, with the clearance and non-sliding constraints
        x2, _, _ = solve_subset(st, x2, rest, ("SSP",), solver=solver, enforce_zmp=False,
                                drop=("posture 3",))
        theta = st.phases(x2[None])[0].q[0, :, 3:6]
        change = math.inf if previous is None else float(np.linalg.norm(theta - previous))
        previous = theta
        if change < 1e-5:
            break
    v2, _ = _phase_violation(st, x2, "SSP")
    log(f"    SSP cross-iteration: {it} rounds, last change {change:.2e}, violation {v2:.2e}")
    return (x2 if v2 < v else x1), {"cross_iterations": it}


def _paper_phases(st: StepShooting, x, *, solver, log):
    """SSP, then DSP1 from its end state, then DSP2 from DSP1's (section IV, third modification)."""
    L = st.layout
    x, info = _paper_ssp(st, x, solver=solver, log=log)
    d1 = np.r_[L.columns(L.dsp1), L.columns(L.t4_state), L.columns(L.dsp1_ankle)]
    x, _, _ = solve_subset(st, x, d1, ("DSP1",), solver=solver, enforce_zmp=False)
    x, _, _ = solve_subset(st, x, np.r_[L.columns(L.dsp2), L.columns(L.dsp2_ankle)], ("DSP2",), solver=solver,
                           enforce_zmp=False)
    return x, info


def optimize_paper(config: BipedConfig, *, solver: str | None = None, spring_mode: str = "linear",
                   engine: Engine | None = None, log=print, progress: bool = True, free_rest_angles: bool = False):
    """Section IV as written: K on the grid point by point (lowest J kept), rest angles by section
    V's rule, phases in sequence with ZMP relaxed, then the ZMP check and lengthening of the
    failing phase (re-solved at the best K), then composite springs by eq. (19).
    free_rest_angles: the same procedure with the rest angles solved in the SSP stage (with the
    swing they shape) instead of the rule (on configs/paper.yaml it finds no step either, README)."""
    from tqdm import tqdm

    solver = solver or config.optimization.solver
    eng = engine or Engine(config)
    o, t, s = config.optimization, config.timing, config.springs
    base = (t.t3_s - t.t1_s, t.t4_s - t.t3_s, t.t5_s - t.t4_s)
    k_lo, k_hi = s.stiffness_bounds_Nm_per_rad
    values = np.linspace(k_lo, k_hi, s.stiffness_grid_points)
    grid = list(itertools.product(values, repeat=3))
    start_time = time.perf_counter()
    tried = []
    i_ssp, i_dsp = 0, 0
    best = None
    while best is None:
        durations = (base[0] * o.ssp_lengthen_factors[i_ssp], base[1] * o.dsp_lengthen_factors[i_dsp],
                     base[2] * o.dsp_lengthen_factors[i_dsp])
        candidates = []
        bar = tqdm(grid, desc=f"K grid, SSP {durations[0]:.2f} s", disable=not progress, unit="K")
        for k in bar:
            springs = eng.springs("linear", dict(zip(PITCH_JOINTS, k)))
            st = eng.shooting(springs, durations, free_rest_angles=free_rest_angles)
            x, info = _paper_phases(st, st.initial_parameters(), solver=solver, log=lambda m: None)
            m = measure(st, x, enforce_zmp=False)
            candidates.append(m)
            bar.set_postfix(J=f"{m.J:.3g}", viol=f"{m.violation:.1e}")
        feasible = [m for m in candidates if m.violation <= FEASIBLE]
        tried.append({"durations_s": list(durations), "grid_points": len(grid), "feasible_points": len(feasible),
                      "J": min((m.J for m in feasible), default=None)})
        log(f"  durations {durations[0]:.2f}/{durations[1]:.2f}/{durations[2]:.2f} s: {len(feasible)} of "
            f"{len(grid)} K points feasible with ZMP relaxed")
        if not feasible:
            if i_ssp + 1 < len(o.ssp_lengthen_factors):
                i_ssp += 1
                continue
            worst = min(candidates, key=lambda m: m.violation)
            worst.info = {"method": "paper", "durations_tried": tried, "free_rest_angles": free_rest_angles}
            raise StepOptimizationError(f"paper method: no K on the grid gives a step on the lengthening schedule; "
                                        f"least-violating constraint '{worst.worst}' by {worst.violation:.3g}", worst)
        chosen = min(feasible, key=lambda m: m.J)
        failing = zmp_failing_phases(chosen.shooting, chosen.x)
        log(f"  lowest J = {chosen.J:.4g} at K = {chosen.shooting.spring_set(chosen.x).stiffness}; ZMP fails in "
            f"{failing or 'no phase'}")
        if not failing:
            best = chosen
            break
        if "SSP" in failing and i_ssp + 1 < len(o.ssp_lengthen_factors):
            i_ssp += 1
        elif i_dsp + 1 < len(o.dsp_lengthen_factors):
            i_dsp += 1
        else:
            chosen.info = {"method": "paper", "durations_tried": tried, "free_rest_angles": free_rest_angles}
            raise StepOptimizationError(f"paper method: ZMP still fails in {', '.join(failing)} at the longest "
                                        f"durations", chosen)
        grid = [tuple(chosen.shooting.spring_set(chosen.x).stiffness[j] for j in PITCH_JOINTS)]  # re-solve at the best K
    if spring_mode == "composite":
        composite = with_appended_springs(config, best.shooting.spring_set(best.x), eng.postures)
        st = eng.shooting(composite, best.shooting.durations, free_rest_angles=free_rest_angles)
        x, _ = _paper_phases(st, best.x, solver=solver, log=log)
        best = measure(st, x, enforce_zmp=True)
    best.info = {"method": "paper", "solver": solver, "spring_mode": spring_mode, "durations_tried": tried,
                 "free_rest_angles": free_rest_angles,
                 "wall_time_s": time.perf_counter() - start_time, "config_hash": config.hash(),
                 "grid_values_Nm_per_rad": [float(v) for v in values]}
    if best.violation > FEASIBLE:
        raise StepOptimizationError(f"paper method: '{best.worst}' violated by {best.violation:.3g}", best)
    return best
