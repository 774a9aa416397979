"""The simultaneous method: every phase, K (and optionally the rest angles) in one program with ZMP
enforced, warm-started from a sequential solve; the phases lengthened while no step is feasible."""

from __future__ import annotations

import copy
import sys
import time

import numpy as np

from biped_drake.config import BipedConfig
from biped_drake.design.optimizer.composite import composite_resolve
from biped_drake.design.optimizer.step_models import FEASIBLE, StepModels, StepOptimizationError, zmp_failing_phases
from biped_drake.design.optimizer.steplayout import Layout
from biped_drake.design.optimizer.subset import solve_all_parameters, solve_zmp_enforced


def optimize_simultaneous(
    config: BipedConfig,
    *,
    solver: str | None = None,
    spring_mode: str = "linear",
    free_rest_angles: bool = True,
    seed: int = 0,
    starts: int = 1,
    warm_start=None,
    models: StepModels | None = None,
    log=print,
):
    """Whole step, K (and rest angles) in one program, ZMP enforced; returns a StepSolution.

    Durations follow section IV's rule: start from the config's, lengthen the SSP (next
    `ssp_lengthen_factors`) when no step satisfies the other constraints, and the phase whose
    ZMP fails (SSP or both DSPs, `dsp_lengthen_factors`) when only ZMP fails. `warm_start`: a
    Gait (its stored parameters and durations are the start). Raises StepOptimizationError.
    With more than one start, a bar over the starts of each duration tried on stderr; `log`'s
    lines print clear of it.
    """
    from tqdm import tqdm

    from biped_drake.progress import between_bars

    log = between_bars(log) if starts > 1 else log
    solver = solver or config.optimization.solver
    models = models or StepModels(config)
    o, t = config.optimization, config.timing
    base = (t.t3_s - t.t1_s, t.t4_s - t.t3_s, t.t5_s - t.t4_s)
    springs = models.springs("linear")
    start_time = time.perf_counter()
    tried = []
    rng = np.random.default_rng(seed)
    i_ssp, i_dsp = 0, 0
    x = None
    if warm_start is not None:
        info = warm_start if isinstance(warm_start, dict) else warm_start.info
        x = np.asarray(info["parameters"], float)
        d = info["durations_s"]
        i_ssp = closest_index(o.ssp_lengthen_factors, d[0] / base[0])
        i_dsp = closest_index(o.dsp_lengthen_factors, d[1] / base[1])
    best = None
    evaluations = 0

    def solved(m, n) -> str:
        """A solve's log line: J, the worst violation and its row, evaluations and time so far."""
        return (
            f"J = {m.J:.4g}, worst violation {m.violation:.2e} ({m.worst}) "
            f"[{n} evaluations, {time.perf_counter() - start_time:.0f} s]"
        )

    while True:
        durations = (
            base[0] * o.ssp_lengthen_factors[i_ssp],
            base[1] * o.dsp_lengthen_factors[i_dsp],
            base[2] * o.dsp_lengthen_factors[i_dsp],
        )
        st = models.shooting(springs, durations, free_rest_angles=free_rest_angles)
        if x is None or len(x) != st.layout.size:
            x = _start_parameters(st, x)
        results = []
        phases = f"durations {durations[0]:.2f}/{durations[1]:.2f}/{durations[2]:.2f} s"
        bar = tqdm(
            range(starts), desc=f"starts, SSP {durations[0]:.2f} s", unit="start", file=sys.stderr, disable=starts == 1
        )
        for start in bar:
            xs = x.copy()
            if start > 0:
                xs[:42] += 0.05 * rng.standard_normal(42)
            warm = warm_start is not None and start == 0 and not tried
            pair, n = _solve_start(st, xs, start, solver=solver, warm=warm, phases=phases, log=log, solved=solved)
            evaluations += n
            results.append(pair)
        ok = [m2 for _, m2 in results if m2 is not None and m2.violation <= FEASIBLE]
        tried.append({"durations_s": list(durations), "feasible": bool(ok), "J": min((m.J for m in ok), default=None)})
        if ok:
            best = min(ok, key=lambda m: m.J)
            break
        # only the ZMP fails: the failing phase(s) lengthened, from the relaxed step; no step at
        # all: the next SSP afresh (these parameters are polynomial coefficients in normalized
        # time, a poor start for another duration)
        relaxed_ok = [m1 for m1, _ in results if m1.violation <= FEASIBLE]
        x = relaxed_ok[0].x if relaxed_ok else None
        nxt = lengthened(o, i_ssp, i_dsp, zmp_failing_phases(st, x) if relaxed_ok else None)
        if nxt is None:
            break
        i_ssp, i_dsp = nxt
    wall = time.perf_counter() - start_time
    info = {
        "method": "simultaneous",
        "solver": solver,
        "seed": seed,
        "starts": starts,
        "spring_mode": spring_mode,
        "free_rest_angles": free_rest_angles,
        "durations_tried": tried,
        "wall_time_s": wall,
        "evaluations": evaluations,
        "config_hash": config.hash(),
    }
    if best is None:
        enforced = [m2 for _, m2 in results if m2 is not None]
        worst = min(enforced or [m1 for m1, _ in results], key=lambda m: m.violation)
        worst.info = info
        raise StepOptimizationError(
            f"no feasible step within the lengthening schedule: worst constraint '{worst.worst}' "
            f"violated by {worst.violation:.3g}",
            worst,
        )
    if spring_mode == "composite":
        info["linear_J"] = best.J
        best, info["composite_starts"] = composite_resolve(models, best, solver=solver, log=log)
    best.info = info
    best.info["wall_time_s"] = time.perf_counter() - start_time
    return best


def _start_parameters(st, x) -> np.ndarray:
    """The parameters to start `st` from when `x` (None, or another layout's) does not fit it:
    the default guess, with a semi-active step's motion and its swing fitted (a passive-swing
    step's `x`), or with the leading parameters `x` shares."""
    x0 = st.initial_parameters()
    if x is not None and st.layout.swing is not None and len(x) == st.layout.swing.start:
        x0 = start_from_passive_swing(st, x)  # a semi-active step's motion, its swing fitted
    elif x is not None:
        x0[: min(len(x), 45)] = x[: min(len(x), 45)]
    return x0


def _solve_start(st, xs, start: int, *, solver, warm: bool, phases: str, log, solved):
    """One start from `xs`: ((the ZMP-relaxed solution, the ZMP-enforced one or None), the
    evaluations). `warm`: first the full problem, kept when it is feasible (a warm start that
    already meets the ZMP). `phases` and `solved` make its log lines."""
    evaluations = 0
    if warm:
        _, m2, n2 = solve_all_parameters(st, xs, solver=solver, enforce_zmp=True)
        evaluations += n2
        log(f"  {phases}, warm start: {solved(m2, n2)}")
        if m2.violation <= FEASIBLE:
            return (m2, m2), evaluations
    relaxed, m1, n1 = solve_all_parameters(st, xs, solver=solver, enforce_zmp=False)
    evaluations += n1
    log(f"  {phases}, start {start}: ZMP relaxed {solved(m1, n1)}")
    if m1.violation > FEASIBLE:
        return (m1, None), evaluations
    _, m2, n2, path = solve_zmp_enforced(st, relaxed, solver=solver)
    evaluations += n2
    how = "" if len(path) == 1 else f" (CoP margin homotopy {', '.join(f'{1e3 * h:g}' for h in path)} mm)"
    log(f"  ... ZMP enforced{how} {solved(m2, n2)}")
    return (m1, m2), evaluations


def lengthened(o, i_ssp: int, i_dsp: int, zmp_failing) -> tuple[int, int] | None:
    """Section IV's rule after no start met every constraint: the next indices into `o`'s
    `ssp_lengthen_factors` and `dsp_lengthen_factors`, or None when the schedule is spent.
    `zmp_failing`: the phases whose ZMP fails when only the ZMP fails (those are lengthened: the
    SSP, else both DSPs, else the SSP), None when no step met the other constraints (the SSP)."""
    more_ssp = i_ssp + 1 < len(o.ssp_lengthen_factors)
    if zmp_failing is not None:
        if "SSP" in zmp_failing and more_ssp:
            return i_ssp + 1, i_dsp
        if i_dsp + 1 < len(o.dsp_lengthen_factors):
            return i_ssp, i_dsp + 1
    return (i_ssp + 1, i_dsp) if more_ssp else None


def start_from_passive_swing(st, x_passive) -> np.ndarray:
    """Parameters of the powered-swing step `st` from a passive-swing step's `x_passive` (the same
    layout without the swing block): its active leg and t4 state, `st`'s own springs, and the swing
    hip and knee coefficients fitted by least squares (time-weighted, rad) to the passive swing's
    angles on the SSP grid."""
    passive = copy.copy(st)
    passive.powered_swing = False
    passive.layout = Layout(*st.free_blocks)
    X = np.asarray(x_passive, float)[None]
    theta = passive.ssp_phase(X, passive.spring_arrays(X)).q[0, :, 6:8]
    P = st.basis_ssp[0]
    weight = np.sqrt(np.r_[st.h, 0.0] + np.r_[0.0, st.h])[:, None]
    hermite = P[:, [0]] * st.q1[6:8] + P[:, [2]] * st.q3[6:8]
    c, *_ = np.linalg.lstsq(weight * P[:, 4:], weight * (theta - hermite), rcond=None)
    x = st.initial_parameters()
    keep = np.setdiff1d(np.arange(passive.layout.size), st.layout.spring_columns())
    x[keep] = X[0, keep]
    x[st.layout.swing] = c.T.ravel()
    return x


def closest_index(factors, f):
    """The index of the entry of `factors` nearest to `f`."""
    return int(np.argmin([abs(a - f) for a in factors]))
