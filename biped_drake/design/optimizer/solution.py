"""A solved step as a Gait: its arrays on every grid instant, its parameters and J, the
evaluator's report in both modes and the design-level energy."""

from __future__ import annotations

import numpy as np

from biped_drake.choices import MODES, STEP_PHASES
from biped_drake.design.optimizer.shooting import StepShooting
from biped_drake.design.optimizer.step_models import StepModels, StepSolution, solution_at
from biped_drake.model.plant import robot_hash


def gait_from_shooting(st: StepShooting, x, info: dict):
    """The solved step as a Gait artifact (every grid instant of every phase)."""
    from biped_drake.gait import Gait

    phases = st.phases(np.asarray(x, float)[None])
    cat = lambda f: np.concatenate([f(ph) for ph in phases])  # noqa: E731
    return Gait(
        time=cat(lambda p: p.time),
        phase=cat(lambda p: np.full(len(p.time), STEP_PHASES.index(p.name))),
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


def solution_gait(sol: StepSolution, models: StepModels, *, evaluate: bool = True):
    """The Gait artifact of a solution: arrays, parameters, J, springs and the evaluator's report."""
    from biped_drake.design.checks.evaluate import evaluate_gait

    st = sol.shooting
    info = dict(sol.info)
    info.update(
        {
            "J": sol.J,
            "J_phases": sol.J_phases,
            "max_constraint_violation": sol.violation,
            "durations_s": list(st.durations),
            "parameters": [float(v) for v in sol.x],
            "mass_kg": float(models.planar.mass),
            "robot_hash": robot_hash(models.config),
            "postures_vs_table_ii_deg": models.postures.table_ii_difference_deg(),
        }
    )
    gait = gait_from_shooting(st, sol.x, info)
    if evaluate:
        gait.info["evaluation"] = evaluate_gait(gait, models.config, dyn=models.dyn).to_json()
        gait.info["evaluation_powered"] = evaluate_gait(gait, models.config, dyn=models.dyn, mode="powered").to_json()
    from biped_drake.design.checks.energy import step_energy

    gait.info["cost"] = models.config.optimization.cost
    gait.info["step_energy"] = {
        mode: {
            k: v
            for k, v in step_energy(gait, models.config, mode=mode, dyn=models.dyn).items()
            if k in ("J_tau", "supply_J", "copper_J", "mechanical_abs_J", "drive")
        }
        for mode in MODES
    }
    return gait


def warm_start_gait(config, path, *, evaluate: bool = False):
    """The Gait at a warm start's parameters and durations (`load_warm_start`), with no solve: the
    step a warm start records, on `config`'s model (linear springs, free rest angles, as
    `optimize` solves it). evaluate: with the evaluator's report, as `optimize` writes it."""
    from biped_drake.design.optimizer.warm_start import load_warm_start

    warm = load_warm_start(path)
    models = StepModels(config)
    st = models.shooting(models.springs("linear"), warm["durations_s"], free_rest_angles=True)
    sol = solution_at(st, np.asarray(warm["parameters"], float))
    sol.info = {"method": "warm start"}
    return solution_gait(sol, models, evaluate=evaluate)
