"""Exact gradients of the step problem: the shooting model's own numpy code traced by JAX.

`StepShooting.phases` and `constraints_from_phases` are written over `model.arrays`, so the
same source runs on numpy arrays (the batched model) and on JAX tracers. Here it is traced
once per StepShooting, differentiated in forward mode (`jax.jacfwd`, 48 tangents at once)
and compiled by XLA: J per phase, every constraint and their exact Jacobians in one call.
The swing leg's rollout is the numba kernel's scheme as a `lax.scan` with its own derivative
rule (`stepmodel._traced_rollout`), and the grid runs in chunks (`model.arrays.in_chunks`).
Tests hold the values to the numpy model's and the Jacobian to central differences.
Importing this module sets JAX to float64 on the CPU for the process.
"""

from __future__ import annotations

import copy
import os
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np

from biped_drake.model.arrays import trapezoid

jax.config.update("jax_enable_x64", True)  # the step model is float64 throughout
jax.config.update("jax_platforms", "cpu")
CACHE = Path(os.environ.get("BIPED_DRAKE_JAX_CACHE", Path.home() / ".cache" / "biped_drake" / "jax"))
# compiled programs persist across processes: the first optimize of a config and grid compiles
# (about a minute), later ones load it
jax.config.update("jax_compilation_cache_dir", str(CACHE))
jax.config.update("jax_persistent_cache_min_compile_time_secs", 0.5)


class ExactStep:
    """x (n,) -> J per phase (3,), constraints g (m,), dJ/dx (3, n), dg/dx (m, n), exact, compiled.

    One forward-mode pass carries all n tangents (per-block passes, which skip the phases a
    block does not reach, measured slower: each block retraces the swing rollout). The CoP
    margin is an argument (the ZMP homotopy moves it), not a constant of the program."""

    def __init__(self, shooting):
        self.shooting = shooting
        self._compiled = jax.jit(jax.jacfwd(self._values, has_aux=True))

    def _values(self, x, zmp_margin):
        st = copy.copy(self.shooting)
        st.zmp_margin = zmp_margin
        phases = st.phases(x[None])
        J = jnp.stack([trapezoid(st.cost_rate(ph), ph.time)[0] for ph in phases])
        G = st.constraints_from_phases(phases)[1][0]
        out = jnp.concatenate([J, G])
        return out, out

    def __call__(self, x, zmp_margin: float | None = None):
        """(J per phase, g, dJ/dx, dg/dx) at x (n,), the CoP margin the shooting's unless given (m)."""
        margin = self.shooting.zmp_margin if zmp_margin is None else zmp_margin
        jac, value = self._compiled(jnp.asarray(x, dtype=float), jnp.asarray(margin, dtype=float))
        value, jac = np.asarray(value), np.asarray(jac)
        return value[:3], value[3:], jac[:3], jac[3:]
