"""Variable scaling (`optimization.variable_scaling: cost_curvature`): the solver's variables
scaled by the cost's curvature at the start of a solve."""

from __future__ import annotations

import numpy as np

from biped_drake.design.optimizer.shooting import StepShooting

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
