"""The paper's procedure (section IV, Fig. 4): K on a grid, point by point; for each K the phases
solved one after another (SSP, then DSP1 from its end state, then DSP2), ZMP relaxed; the SSP falls
back to the hip / other-joints cross-iteration when the joint solve fails; the lowest J is kept;
then ZMP is checked and the failing phase lengthened; composite springs: k' by eq. (19) for the
optimal K and the phases re-solved."""

from __future__ import annotations

import itertools
import math
import time

import numpy as np

from biped_drake.config import PITCH_JOINTS, BipedConfig
from biped_drake.design.engine import (
    FEASIBLE,
    Engine,
    StepOptimizationError,
    _phase_violation,
    measure,
    solve_subset,
    zmp_failing_phases,
)
from biped_drake.design.shooting import StepShooting
from biped_drake.model.spring_sizing import with_appended_springs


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
        x2, _, _ = solve_subset(st, x2, rest, ("SSP",), solver=solver, enforce_zmp=False, drop=("posture 3",))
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
    x, _, _ = solve_subset(
        st, x, np.r_[L.columns(L.dsp2), L.columns(L.dsp2_ankle)], ("DSP2",), solver=solver, enforce_zmp=False
    )
    return x, info


def optimize_paper(
    config: BipedConfig,
    *,
    solver: str | None = None,
    spring_mode: str = "linear",
    engine: Engine | None = None,
    log=print,
    progress: bool = True,
    free_rest_angles: bool = False,
):
    """Section IV as written: K on the grid point by point (lowest J kept), rest angles by section
    V's rule, phases in sequence with ZMP relaxed, then the ZMP check and lengthening of the
    failing phase (re-solved at the best K), then composite springs by eq. (19).
    free_rest_angles: the same procedure with the rest angles solved in the SSP stage (with the
    swing they shape) instead of the rule (on configs/paper.yaml it finds no step either, README).
    progress: a bar over each K grid on stderr; `log`'s lines print clear of it."""
    from tqdm import tqdm

    from biped_drake.progress import between_bars

    log = between_bars(log) if progress else log
    solver = solver or config.optimization.solver
    eng = engine or Engine(config)
    o, t, s = config.optimization, config.timing, config.springs
    base = (t.t3_s - t.t1_s, t.t4_s - t.t3_s, t.t5_s - t.t4_s)
    k_lo, k_hi = s.stiffness_bounds_Nm_per_rad
    values = np.linspace(k_lo, k_hi, s.stiffness_grid_points)
    grid = list(itertools.product(values, repeat=3))
    if s.fixed_stiffness:  # one grid point: the config's K (springs.fixed_stiffness)
        grid = [tuple(s.stiffness_Nm_per_rad.as_dict()[j] for j in PITCH_JOINTS)]
    start_time = time.perf_counter()
    tried = []
    i_ssp, i_dsp = 0, 0
    best = None
    while best is None:
        durations = (
            base[0] * o.ssp_lengthen_factors[i_ssp],
            base[1] * o.dsp_lengthen_factors[i_dsp],
            base[2] * o.dsp_lengthen_factors[i_dsp],
        )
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
        tried.append(
            {
                "durations_s": list(durations),
                "grid_points": len(grid),
                "feasible_points": len(feasible),
                "J": min((m.J for m in feasible), default=None),
            }
        )
        log(
            f"  durations {durations[0]:.2f}/{durations[1]:.2f}/{durations[2]:.2f} s: {len(feasible)} of "
            f"{len(grid)} K points feasible with ZMP relaxed"
        )
        if not feasible:
            if i_ssp + 1 < len(o.ssp_lengthen_factors):
                i_ssp += 1
                continue
            worst = min(candidates, key=lambda m: m.violation)
            worst.info = {"method": "paper", "durations_tried": tried, "free_rest_angles": free_rest_angles}
            raise StepOptimizationError(
                f"paper method: no K on the grid gives a step on the lengthening schedule; "
                f"least-violating constraint '{worst.worst}' by {worst.violation:.3g}",
                worst,
            )
        chosen = min(feasible, key=lambda m: m.J)
        failing = zmp_failing_phases(chosen.shooting, chosen.x)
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
            chosen.info = {"method": "paper", "durations_tried": tried, "free_rest_angles": free_rest_angles}
            raise StepOptimizationError(
                f"paper method: ZMP still fails in {', '.join(failing)} at the longest durations", chosen
            )
        grid = [
            tuple(chosen.shooting.spring_set(chosen.x).stiffness[j] for j in PITCH_JOINTS)
        ]  # re-solve at the best K
    if spring_mode == "composite":
        composite = with_appended_springs(config, best.shooting.spring_set(best.x), eng.postures)
        st = eng.shooting(composite, best.shooting.durations, free_rest_angles=free_rest_angles)
        x, _ = _paper_phases(st, best.x, solver=solver, log=log)
        best = measure(st, x, enforce_zmp=True)
    best.info = {
        "method": "paper",
        "solver": solver,
        "spring_mode": spring_mode,
        "durations_tried": tried,
        "free_rest_angles": free_rest_angles,
        "wall_time_s": time.perf_counter() - start_time,
        "config_hash": config.hash(),
        "grid_values_Nm_per_rad": [float(v) for v in values],
    }
    if best.violation > FEASIBLE:
        raise StepOptimizationError(f"paper method: '{best.worst}' violated by {best.violation:.3g}", best)
    return best
