"""A MathematicalProgram over a batched vector function, its gradients exact or by forward differences.

The step model evaluates many states at once for the price of one (numpy overhead dominates),
so forward differences take the Jacobian of every cost and constraint from one batched call at x
and at x plus each coordinate step; given `jacobian`, the program takes exact derivatives from it
instead (`design.batched.exact`). Cost and constraints share that call through a one-entry cache.
The solver's variables may be scaled, x = variable_scale * y, so that its first Hessian guess
(the identity) is near the cost's curvature (`StepShooting.cost_curvature`).
"""

from __future__ import annotations

import contextlib
import dataclasses as dc
from typing import Callable

import numpy as np
from pydrake.autodiffutils import ExtractGradient, ExtractValue, InitializeAutoDiff
from pydrake.solvers import IpoptSolver, MathematicalProgram, SnoptSolver, SolverOptions
from threadpoolctl import threadpool_limits

SOLVER_OPTIONS = {
    # optimality to 1e-4: forward-difference gradients (step 1e-6) are not exact to better than ~1e-5;
    # feasibility to 1e-7 (N, N*m, rad, m): tighter only makes SNOPT run to its iteration limit
    # polishing constraints that are met to far below their physical margins
    "snopt": {
        "Major optimality tolerance": 1e-4,
        "Major feasibility tolerance": 1e-7,
        "Major iterations limit": 300,
        "Iterations limit": 100000,
    },
    "ipopt": {"tol": 1e-4, "constr_viol_tol": 1e-7, "max_iter": 300, "print_level": 0},
}


@dc.dataclass
class Outputs:
    cost: np.ndarray  # (B,)
    constraints: np.ndarray  # (B, m)


class BatchedProblem:
    """min cost(x) s.t. lb <= g(x) <= ub, x_lo <= x <= x_hi, for `evaluate(X (B, n)) -> Outputs`."""

    def __init__(
        self,
        evaluate: Callable[[np.ndarray], Outputs],
        n: int,
        lb,
        ub,
        *,
        x_lo=None,
        x_hi=None,
        step: float = 1e-6,
        scale=None,
        jacobian: Callable[[np.ndarray], tuple] | None = None,
        variable_scale=None,
    ):
        """`jacobian(x) -> (cost, dcost/dx (n,), g (m,), dg/dx (m, n))`: exact derivatives, in
        place of forward differences of `evaluate`. `variable_scale` (n,): the solver works on
        y = x / variable_scale (bounds, start and answer converted; `solution` gives x)."""
        self.evaluate = evaluate
        self.jacobian = jacobian
        self.n = n
        self.lb, self.ub = np.asarray(lb, float), np.asarray(ub, float)
        self.step = step
        self.scale = np.ones(n) if scale is None else np.asarray(scale, float)
        self.variable_scale = np.ones(n) if variable_scale is None else np.asarray(variable_scale, float)
        if self.variable_scale.shape != (n,) or not np.all(self.variable_scale > 0):
            raise ValueError(f"variable_scale must be {n} positive numbers")
        self._key = None
        self._value = None
        self.evaluations = 0
        self.prog = MathematicalProgram()
        self.x = self.prog.NewContinuousVariables(n, "x")
        if x_lo is not None:
            self.prog.AddBoundingBoxConstraint(
                np.asarray(x_lo, float) / self.variable_scale, np.asarray(x_hi, float) / self.variable_scale, self.x
            )
        self.prog.AddCost(self._cost, self.x)
        self.prog.AddConstraint(self._constraints, self.lb, self.ub, self.x)

    def _eval(self, y):
        """(cost, its gradient in y, g, dg/dy) at the solver's y, from one model call at x."""
        key = y.tobytes()
        if key != self._key:
            c, dc_, g, dg = self._eval_x(y * self.variable_scale)
            self._value = c, dc_ * self.variable_scale, g, dg * self.variable_scale
            self._key = key
        return self._value

    def _eval_x(self, x):
        self.evaluations += 1
        if self.jacobian is not None:
            return self.jacobian(x)
        d = self.step * self.scale
        out = self.evaluate(np.vstack([x, x + np.diag(d)]))
        return (
            out.cost[0],
            (out.cost[1:] - out.cost[0]) / d,
            out.constraints[0],
            ((out.constraints[1:] - out.constraints[0]) / d[:, None]).T,
        )

    def _cost(self, y):
        if y.dtype != object:
            return float(self.evaluate((y * self.variable_scale)[None]).cost[0])
        c, dc_, _, _ = self._eval(ExtractValue(y).ravel())
        return InitializeAutoDiff(np.array([c]), (dc_ @ ExtractGradient(y))[None, :])[0, 0]

    def _constraints(self, y):
        if y.dtype != object:
            return self.evaluate((y * self.variable_scale)[None]).constraints[0]
        _, _, g, dg = self._eval(ExtractValue(y).ravel())
        return InitializeAutoDiff(g, dg @ ExtractGradient(y)).ravel()

    def solve(self, x0, solver: str = "snopt"):
        """The solver's result from x0 (unscaled); `solution(result)` reads its answer."""
        s = SnoptSolver() if solver == "snopt" else IpoptSolver()
        if not s.available():
            raise RuntimeError(f"solver {solver} is not available in this drake build")
        opts = SolverOptions()
        for k, v in SOLVER_OPTIONS[solver].items():
            opts.SetOption(s.solver_id(), k, v)
        # exact gradients: XLA's threads run the model between the solver's calls, and OpenBLAS's,
        # left spinning after numpy's small products here, would take their cores: one BLAS thread
        with threadpool_limits(1, user_api="blas") if self.jacobian is not None else contextlib.nullcontext():
            result = s.Solve(self.prog, np.asarray(x0, float) / self.variable_scale, opts)
        return result

    def solution(self, result) -> np.ndarray:
        """The solver's answer in x (unscaled)."""
        return result.GetSolution(self.x) * self.variable_scale

    def violation(self, x) -> float:
        g = self.evaluate(np.asarray(x, float)[None]).constraints[0]
        return float(max(np.max(self.lb - g, initial=0.0), np.max(g - self.ub, initial=0.0)))
