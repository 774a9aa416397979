"""Exact gradients of the step problem: the shooting model's own numpy code traced by JAX.

`StepShooting.ssp_phase`, `dsp_phase` and `constraints_from_phases` are written
over `model.arrays`, so the same source runs on numpy arrays (the batched model) and on JAX
tracers. Here they are traced once per StepShooting, differentiated in forward mode and compiled
by XLA: J per phase, every constraint and their exact Jacobians (`ExactStep`). The swing leg's
rollout is the numba kernel's scheme as a `lax.scan` with its own derivative rule
(`stepmodel._traced_rollout`), and the grid runs in chunks (`model.arrays.in_chunks`).
Tests hold the values to the numpy model's and the Jacobian to central differences.
Importing this module sets JAX to float64 on the CPU, with two CPU devices, for the process.
"""

from __future__ import annotations

import copy
import dataclasses as dc
import math
import os
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np

from biped_drake.model.arrays import trapezoid

# PhaseArrays' arrays, which the passes compute; the rest (name, grid, motors on) is static.
# Spelled out: importing design.shooting here would close an import cycle (it builds ExactStep)
FIELDS = ("q", "v", "a", "f_left", "f_right", "tau", "reach", "spring_tau")

jax.config.update("jax_enable_x64", True)  # the step model is float64 throughout
jax.config.update("jax_platforms", "cpu")
# two CPU devices, so the SSP's derivatives and the DSPs' run at once (ExactStep)
jax.config.update("jax_num_cpu_devices", max(1, min(2, os.cpu_count() or 1)))
CACHE = Path(os.environ.get("BIPED_DRAKE_JAX_CACHE", Path.home() / ".cache" / "biped_drake" / "jax"))
# compiled programs persist across processes: the first optimize of a config and grid compiles
# (about a minute), later ones load it
jax.config.update("jax_compilation_cache_dir", str(CACHE))
jax.config.update("jax_persistent_cache_min_compile_time_secs", 0.5)


class ExactStep:
    """x (n,) -> J per phase (3,), constraints g (m,), dJ/dx (3, n), dg/dx (m, n), exact, compiled.

    Forward mode in two stages. Each phase carries the tangents of only the columns it
    depends on (`StepShooting.phase_columns`: 18 for the SSP, 24 for each DSP, of 48), and
    DSP2 takes DSP1's end with its tangents; the SSP runs on one CPU device while both DSPs
    run on the other. The cost and the constraints, cheap pointwise functions of the phases,
    then carry all n tangents. Each pass hands its arrays over packed in one vector (one
    transfer between the devices, not one per array). The CoP margin is an argument of the
    last stage (the ZMP homotopy moves it), not a constant of the program."""

    def __init__(self, shooting):
        self.shooting = shooting
        self.columns = shooting.phase_columns()
        # each phase's static part (name, grid, motors on) and its arrays' shapes, from the
        # numpy model; the arrays themselves come from the passes
        phases = shooting.phases(shooting.initial_parameters()[None])
        self._empty = {ph.name: dc.replace(ph, **dict.fromkeys(FIELDS)) for ph in phases}
        self._shapes = {
            ph.name: [None if getattr(ph, f) is None else getattr(ph, f).shape for f in FIELDS] for ph in phases
        }
        cpus = jax.devices("cpu")
        self._devices = (cpus[0], cpus[-1])  # the SSP and the last stage; the DSPs
        self._ssp = jax.jit(self._ssp_pass)
        self._dsp = jax.jit(self._dsp_passes)
        self._outputs = jax.jit(self._outputs_pass)

    def _phase_pass(self, x, name, build, extra=(), extra_tangents=()):
        """(arrays, their tangents along this phase's columns (k, ...)) of one phase."""
        st, cols = self.shooting, self.columns[name]

        def arrays(xb, *extra):
            X = x.at[cols].set(xb)[None]
            ph = build(X, st.spring_params(X), *extra)
            return tuple(getattr(ph, f) for f in FIELDS)

        tangents = (jnp.eye(len(cols)), *(t[cols] for t in extra_tangents))
        return jax.vmap(lambda *t: jax.jvp(arrays, (x[cols], *extra), t), out_axes=(None, 0))(*tangents)

    @staticmethod
    def _pack(primal, tangent):
        return jnp.concatenate([a.ravel() for a in (*primal, *tangent) if a is not None])

    def _unpack(self, name, flat, n, at=0):
        """A phase's part of a packed vector, from `at` -> ((arrays, tangents (n, ...) over every
        column), where its part ends)."""
        cols, shapes = self.columns[name], self._shapes[name]
        out = []
        for lead in ((), (len(cols),)):
            arrays = []
            for shape in shapes:
                size = 0 if shape is None else math.prod(lead + shape)
                arrays.append(None if shape is None else flat[at : at + size].reshape(lead + shape))
                at += size
            out.append(arrays)
        primal, tangent = out
        full = tuple(None if t is None else jnp.zeros((n,) + t.shape[1:]).at[cols].set(t) for t in tangent)
        return (tuple(primal), full), at

    def _ssp_pass(self, x):
        return self._pack(*self._phase_pass(x, "SSP", self.shooting.ssp_phase))

    def _dsp_passes(self, x):
        st = self.shooting
        p1, t1 = self._phase_pass(x, "DSP1", lambda X, sp: st.dsp_phase("DSP1", X, sp))
        q, v, dq, dv = p1[FIELDS.index("q")], p1[FIELDS.index("v")], t1[FIELDS.index("q")], t1[FIELDS.index("v")]
        cols1 = self.columns["DSP1"]
        # DSP2 starts at DSP1's end: its tangents over every column (nonzero along the t4 state
        # and the springs), of which the DSP2 pass takes its own columns'
        end_tangents = [
            jnp.zeros((x.shape[0],) + d.shape[1:2] + d.shape[3:]).at[cols1].set(d[:, :, -1]) for d in (dq, dv)
        ]
        p2, t2 = self._phase_pass(
            x, "DSP2", lambda X, sp, q4, v4: st.dsp_phase("DSP2", X, sp, (q4, v4)), (q[:, -1], v[:, -1]), end_tangents
        )
        return jnp.concatenate([self._pack(p1, t1), self._pack(p2, t2)])

    def _outputs_pass(self, x, ssp, dsp, zmp_margin):
        st = copy.copy(self.shooting)
        st.zmp_margin = zmp_margin
        n = x.shape[0]
        ssp_arrays, ssp_end = self._unpack("SSP", ssp, n)
        dsp1_arrays, dsp1_end = self._unpack("DSP1", dsp, n)
        dsp2_arrays, dsp2_end = self._unpack("DSP2", dsp, n, dsp1_end)
        if (ssp_end, dsp2_end) != (ssp.shape[0], dsp.shape[0]):
            raise ValueError("the traced phases' arrays are not the numpy model's shapes")
        passes = (ssp_arrays, dsp1_arrays, dsp2_arrays)

        def outputs(arrays):
            phases = [dc.replace(self._empty[name], **dict(zip(FIELDS, a))) for name, a in zip(self.columns, arrays)]
            J = jnp.stack([trapezoid(st.cost_rate(ph), ph.time)[0] for ph in phases])
            return jnp.concatenate([J, st.constraints_from_phases(phases)[1][0]])

        primal, tangents = tuple(p for p, _ in passes), tuple(t for _, t in passes)
        return jax.vmap(lambda t: jax.jvp(outputs, (primal,), (t,)), out_axes=(None, 1))(tangents)

    def _evaluate(self, x, zmp_margin):
        """(values (3 + m,), Jacobian (3 + m, n)) as JAX arrays; the two passes run at once."""
        first, second = self._devices
        x1 = jax.device_put(x, first)
        ssp = self._ssp(x1)
        dsp = jax.device_put(self._dsp(jax.device_put(x, second)), first)
        return self._outputs(x1, ssp, dsp, jax.device_put(zmp_margin, first))

    def __call__(self, x, zmp_margin: float | None = None):
        """(J per phase, g, dJ/dx, dg/dx) at x (n,), the CoP margin the shooting's unless given (m)."""
        margin = self.shooting.zmp_margin if zmp_margin is None else zmp_margin
        value, jac = self._evaluate(jnp.asarray(x, dtype=float), jnp.asarray(margin, dtype=float))
        value, jac = np.asarray(value), np.asarray(jac)
        return value[:3], value[3:], jac[:3], jac[3:]
