"""The paper's procedure (section IV, Fig. 4): K on a grid, point by point (each point on a Dask
worker when a client is given); for each K the phases solved one after another (SSP, then DSP1
from its end state, then DSP2), ZMP relaxed; the SSP by the fourth modification, the hip's
coefficients for the posture-3 constraint cross-iterated with the other joints' for the
clearance (`optimization.paper_procedure` says how it is read); the lowest J is kept; then ZMP
is checked and the failing phase lengthened; composite springs: k' by eq. (19) for the optimal
K and the phases re-solved."""

from __future__ import annotations

import itertools
import math
import time

import numpy as np

from biped_drake.config import PITCH_JOINTS, BipedConfig
from biped_drake.design.optimizer.shooting import StepShooting
from biped_drake.design.optimizer.step_models import (
    FEASIBLE,
    StepModels,
    StepOptimizationError,
    solution_at,
    zmp_failing_phases,
)
from biped_drake.design.optimizer.subset import solve_subset
from biped_drake.model.spring_sizing import with_appended_springs

POSTURE_ROW = "posture 3"  # the SSP's end-posture equality ('SSP: swing leg at posture 3 (angle, rate)')
CLEARANCE_ROW = "clearance"  # 'SSP: swing foot clearance'
# rows outside "non-sliding" (normal force, friction) that the `nonsliding` reading drops in both parts
NOT_NONSLIDING = ("torque limit",)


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


def active_leg_angles(st: StepShooting, x) -> np.ndarray:
    """theta_a_SSP(t): the active (left) leg's hip, knee and ankle on the SSP grid (rad)."""
    return st.phases(np.asarray(x, float)[None])[0].q[0, :, 3:6]


def cross_iterate(st: StepShooting, x, *, solver):
    """Section IV's fourth modification: A_SSP = [A_bar; a], a the hip's coefficients. Part 1,
    A_bar given: a for the posture-3 constraint and the non-sliding ones; part 2, a given:
    A_bar (and the rest angles when free) for the clearance and the non-sliding ones; each
    minimizing the SSP's J, ZMP relaxed. Cross-iterated until the 2-norm of the change of
    theta_a_SSP(t) between the two parts is below `cross_tolerance_rad`, at most `cross_rounds`
    rounds. Returns (x, info): of the two parts' last answers the one that violates the SSP's
    constraints least; info: rounds, the last change (rad), converged, its SSP violation and
    constraint."""
    p = st.config.optimization.paper_procedure
    L = st.layout
    ssp = L.columns(L.ssp)
    hip = ssp[0:4]  # left hip_pitch coefficients (joint order hip, knee, ankle; 4 bumps each)
    others = np.r_[ssp[4:], L.columns(L.rest)]
    extra = NOT_NONSLIDING if p.cross_rows == "nonsliding" else ()
    x_b = np.array(x, float)
    change, converged, rounds, parts = math.inf, False, 0, [x_b]
    for rounds in range(1, p.cross_rounds + 1):
        x_a, _, _ = solve_subset(st, x_b, hip, ("SSP",), solver=solver, enforce_zmp=False, drop=(CLEARANCE_ROW, *extra))
        x_b, _, _ = solve_subset(
            st, x_a, others, ("SSP",), solver=solver, enforce_zmp=False, drop=(POSTURE_ROW, *extra)
        )
        change = float(np.linalg.norm(active_leg_angles(st, x_b) - active_leg_angles(st, x_a)))
        parts = [x_a, x_b]
        if change < p.cross_tolerance_rad:
            converged = True
            break
    scored = [(phase_violation(st, xi, "SSP"), xi) for xi in parts]
    (v, worst), best = min(scored, key=lambda s: s[0][0])
    info = {"rounds": rounds, "last_change_rad": change, "converged": converged, "violation": v, "worst": worst}
    return best, info


def _joint_ssp(st: StepShooting, x, *, solver):
    """Every SSP coefficient (and the rest angles when free) in one solve, ZMP relaxed."""
    L = st.layout
    free = np.r_[L.columns(L.ssp), L.columns(L.rest)]
    x1, _, _ = solve_subset(st, x, free, ("SSP",), solver=solver, enforce_zmp=False)
    return x1, phase_violation(st, x1, "SSP")


def _paper_ssp(st: StepShooting, x, *, solver, log):
    """The SSP alone (ZMP relaxed), by `optimization.paper_procedure.ssp_solve`: the
    cross-iteration (Fig. 4), optionally followed or preceded by the joint solve. Returns
    (x, info): the path taken, the cross-iteration's record, and the SSP's violation."""
    how = st.config.optimization.paper_procedure.ssp_solve
    info = {"ssp_solve": how, "joint_solve": None, "cross_iteration": None}
    if how == "joint_then_cross_iteration":
        x1, (v, worst) = _joint_ssp(st, x, solver=solver)
        info["joint_solve"] = {"violation": v, "worst": worst}
        if v > FEASIBLE:
            x2, cross = cross_iterate(st, x, solver=solver)
            info["cross_iteration"] = cross
            if cross["violation"] < v:
                x1, v, worst = x2, cross["violation"], cross["worst"]
    else:
        x1, cross = cross_iterate(st, x, solver=solver)
        info["cross_iteration"] = cross
        v, worst = cross["violation"], cross["worst"]
        if how == "cross_iteration_then_joint" and v > FEASIBLE:
            x2, (v2, worst2) = _joint_ssp(st, x1, solver=solver)
            info["joint_solve"] = {"violation": v2, "worst": worst2}
            if v2 < v:
                x1, v, worst = x2, v2, worst2
    c = info["cross_iteration"]
    if c is not None:
        log(
            f"    SSP cross-iteration: {c['rounds']} rounds, last change {c['last_change_rad']:.2e} rad "
            f"({'converged' if c['converged'] else 'not converged'}), SSP violation {c['violation']:.2e}"
            + (f" ({c['worst']})" if c["violation"] > 0 else "")
        )
    info.update({"ssp_violation": v, "ssp_worst": worst})
    return x1, info


def _paper_phases(st: StepShooting, x, *, solver, log):
    """SSP, then DSP1 from its end state, then DSP2 from DSP1's (section IV, third modification)."""
    L = st.layout
    x, info = _paper_ssp(st, x, solver=solver, log=log)
    d1 = np.r_[L.columns(L.dsp1), L.columns(L.t4_state), L.columns(L.dsp1_ankle)]
    x, _, _ = solve_subset(st, x, d1, ("DSP1",), solver=solver, enforce_zmp=False)
    x, _, _ = solve_subset(
        st, x, np.r_[L.columns(L.dsp2), L.columns(L.dsp2_ankle)], ("DSP2",), solver=solver, enforce_zmp=False
    )
    return x, info


def solve_k_point(models: StepModels, k, durations, free_rest_angles: bool, solver: str) -> dict:
    """One K grid point: the three phases in sequence from the default guess; plain numbers."""
    start = time.perf_counter()
    st = models.shooting(
        models.springs("linear", dict(zip(PITCH_JOINTS, k))), durations, free_rest_angles=free_rest_angles
    )
    x, info = _paper_phases(st, st.initial_parameters(), solver=solver, log=lambda m: None)
    return {
        "K": [float(v) for v in k],
        "x": [float(v) for v in x],
        "ssp": info,
        "wall_time_s": time.perf_counter() - start,
    }


_WORKER_MODELS: dict[str, StepModels] = {}  # a worker process's StepModels, by config YAML (built once each)


def solve_grid_point(config_yaml: str, k, durations, free_rest_angles: bool, solver: str) -> dict:
    """`solve_k_point` on a Dask worker: the config from its canonical YAML (`config.dump_config`)."""
    from biped_drake.config import config_from_yaml

    if config_yaml not in _WORKER_MODELS:
        _WORKER_MODELS[config_yaml] = StepModels(config_from_yaml(config_yaml, source="paper K grid point"))
    return solve_k_point(_WORKER_MODELS[config_yaml], k, durations, free_rest_angles, solver)


def grid_candidates(models: StepModels, grid, durations, *, free_rest_angles, solver, client=None, bar=None) -> list:
    """Every K of `grid` solved at `durations`, in grid order: in this process, or on the Dask
    `client`'s workers (one point a task). Returns [(StepSolution with ZMP relaxed, point record)]."""
    if client is None:
        records = []
        for k in grid:
            records.append(solve_k_point(models, k, durations, free_rest_angles, solver))
            _tick(bar, records[-1])
    else:
        from distributed import as_completed

        from biped_drake.config import dump_config

        text = dump_config(models.config)
        futures = [
            client.submit(solve_grid_point, text, tuple(k), tuple(durations), free_rest_angles, solver, pure=False)
            for k in grid
        ]
        for future in as_completed(futures):
            _tick(bar, future.result())
        records = [f.result() for f in futures]
    out = []
    for r in records:
        st = models.shooting(
            models.springs("linear", dict(zip(PITCH_JOINTS, r["K"]))), durations, free_rest_angles=free_rest_angles
        )
        out.append((solution_at(st, np.asarray(r["x"]), enforce_zmp=False), r))
    return out


def _tick(bar, record):
    if bar is not None:
        v = record["ssp"]["ssp_violation"]
        bar.set_postfix(K="/".join(f"{k:.2g}" for k in record["K"]), ssp_viol=f"{v:.1e}")
        bar.update(1)


def stiffness_grid(springs) -> tuple[np.ndarray, list[tuple]]:
    """Section IV's K grid of the springs section: the values (N*m/rad) each pitch joint takes,
    `stiffness_grid_points` across `stiffness_bounds_Nm_per_rad`, and the grid's (ankle, knee,
    hip) points; one point, the config's K, with `fixed_stiffness`."""
    k_lo, k_hi = springs.stiffness_bounds_Nm_per_rad
    values = np.linspace(k_lo, k_hi, springs.stiffness_grid_points)
    grid = list(itertools.product(values, repeat=3))
    if springs.fixed_stiffness:
        grid = [tuple(springs.stiffness_Nm_per_rad.as_dict()[j] for j in PITCH_JOINTS)]
    return values, grid


def _grid_record(durations, pairs, feasible, ssp_ok: int) -> dict:
    """What one pass over the K grid at `durations` (s) records: the points and how many were
    feasible (with the ZMP relaxed, and in the SSP alone), the least J, and each point's K, J,
    worst constraint, SSP stage and wall time."""
    return {
        "durations_s": list(durations),
        "grid_points": len(pairs),
        "feasible_points": len(feasible),
        "ssp_feasible_points": int(ssp_ok),
        "J": min((m.J for m in feasible), default=None),
        "points": [
            {
                "K_Nm_per_rad": r["K"],
                "J": m.J,
                "violation": m.violation,
                "worst": m.worst,
                "ssp": r["ssp"],
                "wall_time_s": r["wall_time_s"],
            }
            for m, r in pairs
        ],
    }


def optimize_paper(
    config: BipedConfig,
    *,
    solver: str | None = None,
    spring_mode: str = "linear",
    models: StepModels | None = None,
    log=print,
    progress: bool = True,
    free_rest_angles: bool = False,
    client=None,
):
    """Section IV as written: K on the grid point by point (lowest J kept), rest angles by section
    V's rule, phases in sequence with ZMP relaxed, then the ZMP check and lengthening of the
    failing phase (re-solved at the best K), then composite springs by eq. (19).
    free_rest_angles: the same procedure with the rest angles solved in the SSP stage (with the
    swing they shape) instead of the rule. client: a distributed.Client whose workers solve the
    grid's points (None: one after another in this process); the same points either way.
    progress: a bar over each K grid on stderr; `log`'s lines print clear of it.
    Raises StepOptimizationError with the least-violating point (its info: the durations tried,
    the grid's points, the wall time)."""
    from tqdm import tqdm

    from biped_drake.progress import between_bars

    log = between_bars(log) if progress else log
    solver = solver or config.optimization.solver
    models = models or StepModels(config)
    o, t, s = config.optimization, config.timing, config.springs
    base = (t.t3_s - t.t1_s, t.t4_s - t.t3_s, t.t5_s - t.t4_s)
    values, grid = stiffness_grid(s)
    start_time = time.perf_counter()
    tried = []
    i_ssp, i_dsp = 0, 0
    best = None

    def info(**more):
        return {
            "method": "paper",
            "solver": solver,
            "spring_mode": spring_mode,
            "durations_tried": tried,
            "free_rest_angles": free_rest_angles,
            "paper_procedure": dict(vars(o.paper_procedure)),
            "workers": None if client is None else len(client.scheduler_info().get("workers", {})),
            "wall_time_s": time.perf_counter() - start_time,
            "config_hash": config.hash(),
            "grid_values_Nm_per_rad": [float(v) for v in values],
        } | more

    while best is None:
        durations = (
            base[0] * o.ssp_lengthen_factors[i_ssp],
            base[1] * o.dsp_lengthen_factors[i_dsp],
            base[2] * o.dsp_lengthen_factors[i_dsp],
        )
        bar = tqdm(total=len(grid), desc=f"K grid, SSP {durations[0]:.2f} s", disable=not progress, unit="K")
        pairs = grid_candidates(
            models, grid, durations, free_rest_angles=free_rest_angles, solver=solver, client=client, bar=bar
        )
        bar.close()
        candidates = [m for m, _ in pairs]
        feasible = [m for m in candidates if m.violation <= FEASIBLE]
        ssp_ok = sum(r["ssp"]["ssp_violation"] <= FEASIBLE for _, r in pairs)
        tried.append(_grid_record(durations, pairs, feasible, ssp_ok))
        log(
            f"  durations {durations[0]:.2f}/{durations[1]:.2f}/{durations[2]:.2f} s: {len(feasible)} of "
            f"{len(grid)} K points feasible with ZMP relaxed ({ssp_ok} with the SSP's constraints met) "
            f"[{time.perf_counter() - start_time:.0f} s]"
        )
        if not feasible:
            if i_ssp + 1 < len(o.ssp_lengthen_factors):
                i_ssp += 1
                continue
            worst = min(candidates, key=lambda m: m.violation)
            worst.info = info()
            raise StepOptimizationError(
                f"paper method: no K on the grid gives a step on the lengthening schedule; "
                f"least-violating constraint '{worst.worst}' by {worst.violation:.3g} at K "
                f"{_k_text(worst)}",
                worst,
            )
        chosen = min(feasible, key=lambda m: m.J)
        failing = zmp_failing_phases(chosen.shooting, chosen.x)
        tried[-1]["zmp_failing_phases"] = failing
        if failing:  # the binding row with the ZMP enforced
            with_zmp = solution_at(chosen.shooting, chosen.x, enforce_zmp=True)
            tried[-1] |= {"zmp_worst": with_zmp.worst, "zmp_violation": with_zmp.violation}
        log(
            f"  lowest J = {chosen.J:.4g} at K = {chosen.shooting.spring_set(chosen.x).stiffness}; ZMP fails in "
            f"{failing or 'no phase'}"
        )
        if not failing:
            best = chosen
            break
        if "SSP" in failing and i_ssp + 1 < len(o.ssp_lengthen_factors):
            i_ssp += 1
        elif i_dsp + 1 < len(o.dsp_lengthen_factors):
            i_dsp += 1
        else:
            with_zmp.info = info()
            raise StepOptimizationError(
                f"paper method: ZMP still fails in {', '.join(failing)} at the longest durations; "
                f"'{with_zmp.worst}' by {with_zmp.violation:.3g} at K {_k_text(with_zmp)}",
                with_zmp,
            )
        grid = [
            tuple(chosen.shooting.spring_set(chosen.x).stiffness[j] for j in PITCH_JOINTS)
        ]  # re-solve at the best K
    if spring_mode == "composite":
        composite = with_appended_springs(config, best.shooting.spring_set(best.x), models.postures)
        st = models.shooting(composite, best.shooting.durations, free_rest_angles=free_rest_angles)
        x, _ = _paper_phases(st, best.x, solver=solver, log=log)
        best = solution_at(st, x, enforce_zmp=True)
    best.info = info()
    if best.violation > FEASIBLE:
        raise StepOptimizationError(f"paper method: '{best.worst}' violated by {best.violation:.3g}", best)
    return best


def _k_text(sol) -> str:
    k = sol.shooting.spring_set(sol.x).stiffness
    return ", ".join(f"{j} {k[j]:.3g}" for j in PITCH_JOINTS) + " N*m/rad"
