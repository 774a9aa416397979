"""The compiled step models of one config, shared by every solve (`StepModels`), and a step's
parameters measured on them (`StepSolution`, `solution_at`)."""

from __future__ import annotations

import dataclasses as dc

import numpy as np

from biped_drake.config import BipedConfig
from biped_drake.design.batched.planar import PlanarBiped
from biped_drake.design.optimizer.shooting import StepShooting
from biped_drake.model.arrays import trapezoid
from biped_drake.model.dynamics import SagittalDynamics
from biped_drake.model.postures import solve_postures
from biped_drake.model.spring_sizing import resolve_spring_set, with_appended_springs
from biped_drake.model.springs import SpringSet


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


class StepModels:
    """The model, postures and springs of one config and the compiled programs of its shootings
    (`exact_steps`): built once, shared by every solve."""

    def __init__(self, config: BipedConfig):
        self.config = config
        self.dyn = SagittalDynamics(config)
        self.planar = PlanarBiped(self.dyn.handles)
        self.postures = solve_postures(config)
        self.effort = self.dyn.handles.effort_limits()
        self.exact_steps = {}  # batched.exact programs of this config's shootings (StepShooting.exact_step)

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


def solution_at(st: StepShooting, x, *, enforce_zmp=True) -> StepSolution:
    """The step of parameters x on `st`: its J, J per phase and worst constraint violation."""
    J, G, lo, hi, names = st.outputs(x[None], enforce_zmp=enforce_zmp)
    bad = np.maximum(lo - G[0], G[0] - hi)
    i = int(np.argmax(bad))
    phases = st.phases(x[None])
    J_phases = {}
    for ph in phases:
        e = np.sum(ph.tau[0][..., ph.powered] ** 2, axis=-1)
        J_phases[ph.name] = float(trapezoid(e, ph.time))
    return StepSolution(st, np.array(x, float), float(J[0]), J_phases, float(max(bad[i], 0.0)), names[i])


FEASIBLE = 1e-5  # largest constraint violation accepted from the solver (N, N*m, rad, m); the
# evaluator then checks the physical limits, which the optimizer keeps with margins (0.95 mu, ...)


def zmp_failing_phases(st: StepShooting, x) -> list[str]:
    """Phases whose ZMP / centre-of-pressure constraints fail at x (ZMP relaxed solutions)."""
    _, G, lo, hi, names = st.outputs(x[None], enforce_zmp=True)
    bad = np.maximum(lo - G[0], G[0] - hi) > 1e-7
    return sorted({n.split(":")[0] for n, b in zip(names, bad) if b and ("ZMP" in n or "centre of pressure" in n)})
