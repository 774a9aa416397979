"""Exact gradients of the step problem: the shooting model's own numpy code traced by JAX.

`StepShooting.ssp_phase`, `dsp_phase` and `constraints_from_phases` are written
over `model.arrays`, so the same source runs on numpy arrays (the batched model) and on JAX
tracers. Here they are traced once per StepShooting, differentiated in forward mode and compiled
by XLA: J per phase, every constraint and their exact Jacobians (`ExactStep`). The model's
numbers (`StepShooting.numbers`: masses, lengths, damping, postures, motor figures, the three
phases' durations, ...) are an input of the programs, not constants in them, so one program serves
every model and timing of a step structure (`program_key`; the SSP's knots sit at fixed fractions
of it, the same for every SSP of a duration bucket: `steplayout.ssp_fractions`). The swing leg's
rollout is the numba kernel's scheme as a `lax.scan` with its own derivative rule
(`stepmodel._traced_rollout`), and the grid runs in chunks (`model.arrays.in_chunks`).
Tests hold the values to the numpy model's and the Jacobian to central differences.
Tracing is slow, so the traced and lowered programs are kept too (`jax.export`, in
CACHE/exported, one file per traced source, JAX and step structure): a later process loads them
and XLA's compiled code from JAX's own cache (docs/results.md has the times).
Importing this module sets JAX to float64 on the CPU, with two CPU devices, for the process.
"""

from __future__ import annotations

import contextlib
import dataclasses as dc
import fcntl
import functools
import hashlib
import io
import math
import os
import sys
from pathlib import Path

import jax
import jax.numpy as jnp
import jaxlib
import numpy as np
from jax import export

from biped_drake.config import PITCH_JOINTS
from biped_drake.io import write_atomic
from biped_drake.model.arrays import trapezoid

# PhaseArrays' arrays, which the passes compute; the rest (name, motors on) is static, and the
# grid's instants the traced shooting's (`StepShooting.times`: the durations are numbers)
# Spelled out: importing design.optimizer.shooting here would close an import cycle (it builds ExactStep)
FIELDS = ("q", "v", "a", "f_left", "f_right", "tau", "reach", "spring_tau")

jax.config.update("jax_enable_x64", True)  # the step model is float64 throughout
jax.config.update("jax_platforms", "cpu")
# two CPU devices, so the SSP's derivatives and the DSPs' run at once (ExactStep)
jax.config.update("jax_num_cpu_devices", max(1, min(2, os.cpu_count() or 1)))
CACHE = Path(os.environ.get("BIPED_DRAKE_JAX_CACHE", Path.home() / ".cache" / "biped_drake" / "jax"))
# compiled programs persist across processes: the first optimize of a config and grid compiles,
# later ones load it
jax.config.update("jax_compilation_cache_dir", str(CACHE))
jax.config.update("jax_persistent_cache_min_compile_time_secs", 0.5)


# stored program file -> its three passes, jitted: the process's own compile cache, as jax.jit's,
# so a later optimize of the same setup in this process neither loads nor lowers them again
_JITTED: dict[str, tuple] = {}
traces = 0  # step setups traced by this process (each traces its three passes once)


class ExactStep:
    """x (n,) -> J per phase (3,), constraints g (m,), dJ/dx (3, n), dg/dx (m, n), exact, compiled.

    Forward mode in two stages. Each phase carries the tangents of only the columns it
    depends on (`StepShooting.phase_columns`: 18 for the SSP, 24 for each DSP, of 48), the
    springs' from the spring parameters on, and DSP2 takes DSP1's end with its tangents; the SSP runs on one CPU device while both DSPs
    run on the other. The cost and the constraints, cheap pointwise functions of the phases,
    then carry all n tangents. Each pass hands its arrays over packed in one vector (one
    transfer between the devices, not one per array). The model's numbers (`StepShooting.numbers`,
    packed in one vector) are an argument of every stage and the CoP margin one of the last (the
    ZMP homotopy moves it), not constants of the programs."""

    def __init__(self, shooting, store=None):
        """`store`: the folder of exported programs (default CACHE/exported)."""
        self.shooting = shooting
        self.columns = shooting.phase_columns()
        # each phase's static part (name, grid, motors on) and its arrays' shapes, from the
        # numpy model; the arrays themselves come from the passes
        phases = shooting.phases(shooting.initial_parameters()[None])
        self._empty = {ph.name: dc.replace(ph, **dict.fromkeys(FIELDS)) for ph in phases}
        self._shapes = {
            ph.name: [None if getattr(ph, f) is None else getattr(ph, f).shape for f in FIELDS] for ph in phases
        }
        numbers = shooting.numbers()
        self._numbers_spec = tuple((k, numbers[k].shape) for k in sorted(numbers))
        # this shooting's numbers, in the order the passes unpack them (`_at`)
        self.numbers = np.concatenate([numbers[k].ravel() for k, _ in self._numbers_spec])
        cpus = jax.devices("cpu")
        self.devices = (cpus[0], cpus[-1])  # the SSP and the last stage; the DSPs
        self.store = Path(store) if store is not None else CACHE / "exported"
        self.loaded = False  # the programs came from the store or this process (no tracing)
        path = self.store / f"{program_key(shooting)}.npz"
        if str(path) in _JITTED:
            self.loaded = True
        else:
            _JITTED[str(path)] = self._jitted(path)
        self._ssp, self._dsp, self._outputs = _JITTED[str(path)]

    def _jitted(self, path: Path):
        """The three passes, jitted, of the programs traced and lowered (`jax.export`): from the
        store at `path` when the traced source, JAX and the step's structure made them
        (`program_key`), else traced now, stored and compiled once (one evaluation), all under the
        store's lock: a second process waits, then loads the programs and XLA's code from JAX's
        persistent cache instead of compiling them too."""
        programs = load_programs(path, path.stem)
        if programs is None:
            with file_lock(path.with_suffix(".lock")):
                programs = load_programs(path, path.stem)  # stored while this process waited
                if programs is None:
                    self._ssp, self._dsp, self._outputs = jitted = tuple(jax.jit(e.call) for e in self._traced(path))
                    self(self.shooting.initial_parameters())
                    return jitted
        self.loaded = True
        return tuple(jax.jit(e.call) for e in programs)

    def _traced(self, path: Path):
        global traces
        traces += 1
        print(
            "biped_drake: compiling the exact-gradient programs for this step setup (once per machine, about a minute)",
            file=sys.stderr,
            flush=True,
        )
        x = jax.ShapeDtypeStruct((self.shooting.layout.size,), jnp.float64)
        p = jax.ShapeDtypeStruct(self.numbers.shape, jnp.float64)
        ssp = export.export(jax.jit(self._ssp_pass))(x, p)
        dsp = export.export(jax.jit(self._dsp_passes))(x, p)
        packed = [jax.ShapeDtypeStruct(e.out_avals[0].shape, jnp.float64) for e in (ssp, dsp)]
        outputs = export.export(jax.jit(self._outputs_pass))(x, p, *packed, jax.ShapeDtypeStruct((), jnp.float64))
        programs = (ssp, dsp, outputs)
        try:
            write_atomic(path, stored_programs(programs, path.stem))
        except OSError:  # a read-only cache: trace again next time
            pass
        return programs

    def _at(self, numbers):
        """The shooting with the numbers of the packed vector `numbers` (traced)."""
        out, at = {}, 0
        for name, shape in self._numbers_spec:
            size = math.prod(shape)
            out[name] = numbers[at : at + size].reshape(shape)
            at += size
        return self.shooting.with_numbers(out)

    def _phase_pass(self, st, x, name, build, extra=(), extra_tangents=()):
        """(arrays, their tangents along this phase's columns (k, ...)) of one phase.

        The springs' columns enter a phase only through its spring parameters (`build(X, sp)`),
        so their tangents start there, past the polynomials and the kinematics they do not move:
        in double support they skip most of the work. The start `extra` (DSP1's end) carries
        none of them: double support is kinematic, and the springs do not move DSP1's end."""
        cols = self.columns[name]
        is_spring = np.isin(cols, st.layout.spring_columns())
        motion, springs = cols[~is_spring], cols[is_spring]

        def split_arrays(xm, xs, *extra):
            ph = build(x.at[motion].set(xm)[None], st.spring_arrays(x.at[springs].set(xs)[None]), *extra)
            return tuple(getattr(ph, f) for f in FIELDS)

        xm, xs = x[motion], x[springs]
        motion_tangents = (jnp.eye(len(motion)), *(t[motion] for t in extra_tangents))
        primal, along_motion = jax.vmap(
            lambda *t: jax.jvp(lambda a, *e: split_arrays(a, xs, *e), (xm, *extra), t), out_axes=(None, 0)
        )(*motion_tangents)
        if len(springs) == 0:
            return primal, along_motion
        _, along_springs = jax.vmap(
            lambda t: jax.jvp(lambda b: split_arrays(xm, b, *extra), (xs,), (t,)), out_axes=(None, 0)
        )(jnp.eye(len(springs)))
        order = np.argsort(np.r_[np.flatnonzero(~is_spring), np.flatnonzero(is_spring)])  # back to cols' order
        return primal, tuple(
            None if a is None else jnp.concatenate([a, b])[order] for a, b in zip(along_motion, along_springs)
        )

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

    def _ssp_pass(self, x, numbers):
        st = self._at(numbers)
        return self._pack(*self._phase_pass(st, x, "SSP", st.ssp_phase))

    def _dsp_passes(self, x, numbers):
        st = self._at(numbers)
        p1, t1 = self._phase_pass(st, x, "DSP1", lambda X, sp: st.dsp_phase("DSP1", X, sp))
        q, v, dq, dv = p1[FIELDS.index("q")], p1[FIELDS.index("v")], t1[FIELDS.index("q")], t1[FIELDS.index("v")]
        cols1 = self.columns["DSP1"]
        # DSP2 starts at DSP1's end: its tangents over every column (nonzero along the t4 state
        # only: DSP1 is kinematic), of which the DSP2 pass takes its own motion columns'
        end_tangents = [
            jnp.zeros((x.shape[0],) + d.shape[1:2] + d.shape[3:]).at[cols1].set(d[:, :, -1]) for d in (dq, dv)
        ]
        p2, t2 = self._phase_pass(
            st,
            x,
            "DSP2",
            lambda X, sp, q4, v4: st.dsp_phase("DSP2", X, sp, (q4, v4)),
            (q[:, -1], v[:, -1]),
            end_tangents,
        )
        return jnp.concatenate([self._pack(p1, t1), self._pack(p2, t2)])

    def _outputs_pass(self, x, numbers, ssp, dsp, zmp_margin):
        st = self._at(numbers)
        st.zmp_margin = zmp_margin
        n = x.shape[0]
        ssp_arrays, ssp_end = self._unpack("SSP", ssp, n)
        dsp1_arrays, dsp1_end = self._unpack("DSP1", dsp, n)
        dsp2_arrays, dsp2_end = self._unpack("DSP2", dsp, n, dsp1_end)
        if (ssp_end, dsp2_end) != (ssp.shape[0], dsp.shape[0]):
            raise ValueError("the traced phases' arrays are not the numpy model's shapes")
        passes = (ssp_arrays, dsp1_arrays, dsp2_arrays)

        def outputs(arrays):
            phases = [
                dc.replace(self._empty[name], time=st.times[name], **dict(zip(FIELDS, a)))
                for name, a in zip(self.columns, arrays)
            ]
            J = jnp.stack([trapezoid(st.cost_rate(ph), ph.time)[0] for ph in phases])
            return jnp.concatenate([J, st.constraints_from_phases(phases)[1][0]])

        primal, tangents = tuple(p for p, _ in passes), tuple(t for _, t in passes)
        return jax.vmap(lambda t: jax.jvp(outputs, (primal,), (t,)), out_axes=(None, 1))(tangents)

    def _evaluate(self, x, zmp_margin):
        """(values (3 + m,), Jacobian (3 + m, n)) as JAX arrays; the two passes run at once."""
        first, second = self.devices
        n1, n2 = (jax.device_put(self.numbers, d) for d in self.devices)
        x1 = jax.device_put(x, first)
        ssp = self._ssp(x1, n1)
        dsp = jax.device_put(self._dsp(jax.device_put(x, second), n2), first)
        return self._outputs(x1, n1, ssp, dsp, jax.device_put(zmp_margin, first))

    def __call__(self, x, zmp_margin: float | None = None):
        """(J per phase, g, dJ/dx, dg/dx) at x (n,), the CoP margin the shooting's unless given (m)."""
        margin = self.shooting.zmp_margin if zmp_margin is None else zmp_margin
        value, jac = self._evaluate(jnp.asarray(x, dtype=float), jnp.asarray(margin, dtype=float))
        value, jac = np.asarray(value), np.asarray(jac)
        return value[:3], value[3:], jac[:3], jac[3:]


PROGRAMS = ("ssp", "dsp", "outputs")


# the modules whose code the passes trace (the shooting's phases, constraints and cost, the step and
# planar models, the array helpers, the motor's supply power), relative to the package
TRACED = (
    "design/batched/exact.py",
    "design/optimizer/shooting.py",
    "design/optimizer/steplayout.py",
    "design/batched/stepmodel.py",
    "design/batched/planar.py",
    "model/arrays.py",
    "model/motor.py",
)


@functools.cache
def _traced_source() -> bytes:
    package = Path(__file__).resolve().parents[2]
    h = hashlib.sha256()
    for rel in TRACED:
        h.update(rel.encode() + (package / rel).read_bytes())
    return h.digest()


def structure(shooting) -> tuple:
    """What a step's programs are made of besides its numbers, as plain values: the springs' mode
    and sides, the SSP's duration bucket, grids and free blocks (`StepShooting._exact_key`), whether the cost is electrical, the CoP
    rule and lift-off window, the drive type (with the electrical cost), the motors on, the planar model's topology and the
    numbers' names and shapes."""
    st = shooting
    return (
        st._exact_key,
        st.cost == "electrical",  # the torque costs differ by a number (powered_cost_weight)
        st.zmp_rule,
        st.window,
        st.motor.drive if st.cost == "electrical" else None,  # only the electrical cost reads the drive
        {k: v.tolist() for k, v in st.dsp_powered.items()},
        st.ssp_rows.tolist(),
        st.ssp_stride,
        PITCH_JOINTS,
        st.model.pb.topology(),
        st.model.foot,
        [(k, v.shape) for k, v in sorted(st.numbers().items())],
    )


def program_key(shooting) -> str:
    """What the traced programs are made of: JAX's version, the TRACED modules' source and the
    step's structure; not its numbers, which the programs take as an input."""
    h = hashlib.sha256(f"{jax.__version__} {jaxlib.__version__} {np.__version__}".encode())
    h.update(_traced_source() + repr(structure(shooting)).encode())
    return h.hexdigest()[:24]


def stored_programs(programs, key: str) -> bytes:
    """The file of exported programs: each serialized, with the key they were made for and the
    SHA-256 of their bytes (`load_programs` checks both)."""
    blobs = [e.serialize() for e in programs]
    digest = hashlib.sha256(b"".join(blobs)).hexdigest()
    buffer = io.BytesIO()
    arrays = {name: np.frombuffer(b, np.uint8) for name, b in zip(PROGRAMS, blobs)}
    np.savez(buffer, key=np.array(key), digest=np.array(digest), **arrays)
    return buffer.getvalue()


def load_programs(path: Path, key: str | None = None):
    """The exported programs stored at path, or None when there are none or they do not load: a
    partial, foreign (another `key`) or altered file (its digest) is traced again and replaced."""
    try:
        with np.load(path, allow_pickle=False) as f:
            blobs = [f[name].tobytes() for name in PROGRAMS]
            if str(f["digest"]) != hashlib.sha256(b"".join(blobs)).hexdigest():
                return None
            if key is not None and str(f["key"]) != key:
                return None
        return tuple(export.deserialize(bytearray(b)) for b in blobs)
    except Exception:  # noqa: BLE001 - missing, truncated or from another version: not an error
        return None


@contextlib.contextmanager
def file_lock(path: Path):
    """An advisory lock on the file `path` (fcntl.flock) while inside: the processes sharing a
    store trace one at a time. No lock where the store is not writable."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        f = open(path, "a+b")  # noqa: SIM115 - held open for the lock's lifetime
    except OSError:
        yield
        return
    with f:
        fcntl.flock(f, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(f, fcntl.LOCK_UN)
