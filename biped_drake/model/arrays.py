"""One source for numpy and JAX: the array module of the arguments, and index updates that
are in place on numpy arrays (as the batched step model always did) and functional on JAX
arrays and tracers (which the exact-gradient step model differentiates)."""

from __future__ import annotations

import numpy as np


def is_jax(a) -> bool:
    return type(a).__module__.startswith(("jax", "jaxlib"))


def xp_of(*arrays):
    """jax.numpy if any argument is a JAX array or tracer, else numpy."""
    if any(is_jax(a) for a in arrays):
        import jax.numpy as jnp

        return jnp
    return np


def as_number(a):
    """A model number as the code reads it: a JAX value as given, else a float (0-d) or a float
    array (a copy), so the numpy path (and numba) sees plain floats."""
    if is_jax(a):
        return a
    a = np.array(a, dtype=float)
    return float(a) if a.ndim == 0 else a


def set_at(a, index, value):
    """a with a[index] = value (numpy: in place, and returned). `index`: Ellipsis, then
    static ints, slices or integer arrays on the last axes."""
    if isinstance(a, np.ndarray):
        a[index] = value
        return a
    return _rebuilt(a, index, value, add=False)


def add_at(a, index, value):
    """a with a[index] += value (numpy: in place, and returned); `index` as `set_at`'s."""
    if isinstance(a, np.ndarray):
        a[index] += value
        return a
    return _rebuilt(a, index, value, add=True)


def _rebuilt(a, index, value, *, add):
    """JAX: the updated array rebuilt from slices of the trailing axes (XLA fuses slices and
    stacks; its scatter is a serial loop, and forward mode scatters every tangent; a static
    gather and select is slower)."""
    import jax.numpy as jnp

    assert index[0] is Ellipsis, index
    picks = index[1:]
    axes = a.ndim - len(picks)
    value = jnp.broadcast_to(value, a[index].shape)

    def build(sub, picks, val):
        # sub's axis `axes` is the one picks[0] indexes; picking removes it from sub and val
        if not picks:
            return sub + val if add else val
        n = sub.shape[axes]
        chosen = np.arange(n)[picks[0]]
        scalar = np.ndim(chosen) == 0
        lead = (slice(None),) * axes
        parts = []
        for j in range(n):
            piece = sub[lead + (j,)]
            hit = np.flatnonzero(np.atleast_1d(chosen) == j)
            if hit.size:
                piece = build(piece, picks[1:], val if scalar else val[lead + (int(hit[0]),)])
            parts.append(piece)
        return jnp.stack(parts, axis=axes)

    return build(a, picks, value)


def solve(A, b):
    """x with A x = b, batched over the leading axes (A (..., n, n), b (..., n, k)).

    numpy: `np.linalg.solve`. JAX: Cramer's rule for n = 2 or 3 (every solve of the step model:
    contact and mass-matrix blocks), elementwise over the batch, which XLA fuses; its batched
    LU calls LAPACK once per tiny matrix, slower than the model itself."""
    if not is_jax(A) and not is_jax(b):
        return np.linalg.solve(A, b)
    import jax.numpy as jnp

    n = A.shape[-1]
    a = [[A[..., i, j][..., None] for j in range(n)] for i in range(n)]
    r = [b[..., i, :] for i in range(n)]
    if n == 2:
        det = a[0][0] * a[1][1] - a[0][1] * a[1][0]
        x = [(a[1][1] * r[0] - a[0][1] * r[1]) / det, (a[0][0] * r[1] - a[1][0] * r[0]) / det]
    elif n == 3:
        c00 = a[1][1] * a[2][2] - a[1][2] * a[2][1]
        c01 = a[1][2] * a[2][0] - a[1][0] * a[2][2]
        c02 = a[1][0] * a[2][1] - a[1][1] * a[2][0]
        det = a[0][0] * c00 + a[0][1] * c01 + a[0][2] * c02
        inv = [
            [c00, a[0][2] * a[2][1] - a[0][1] * a[2][2], a[0][1] * a[1][2] - a[0][2] * a[1][1]],
            [c01, a[0][0] * a[2][2] - a[0][2] * a[2][0], a[0][2] * a[1][0] - a[0][0] * a[1][2]],
            [c02, a[0][1] * a[2][0] - a[0][0] * a[2][1], a[0][0] * a[1][1] - a[0][1] * a[1][0]],
        ]
        x = [(inv[i][0] * r[0] + inv[i][1] * r[1] + inv[i][2] * r[2]) / det for i in range(3)]
    else:
        raise ValueError(f"arrays.solve: JAX path solves 2x2 and 3x3 systems, not {n}x{n}")
    return jnp.stack(x, axis=-2)


def einsum(spec: str, a, b):
    """np.einsum for numpy; for JAX, the batched small products of the step model as
    broadcast products and sums, which XLA fuses (its batched dot calls a kernel per tiny
    matrix, under forward-mode tangents too)."""
    if not is_jax(a) and not is_jax(b):
        return np.einsum(spec, a, b)
    if spec == "...ij,...j->...i":  # A x
        return (a * b[..., None, :]).sum(-1)
    if spec in ("...ji,...j->...i", "...ki,...k->...i"):  # A^T x
        return (a * b[..., :, None]).sum(-2)
    if spec == "...ki,...kj->...ij":  # A^T B
        return (a[..., :, :, None] * b[..., :, None, :]).sum(-3)
    import jax.numpy as jnp

    return jnp.einsum(spec, a, b)


def trapezoid(e, t):
    """The trapezoid rule's integral of e (..., n) over the instants t (n,), along the last axis
    (t numpy or JAX: a traced program's durations are its inputs)."""
    xp = xp_of(e, t)
    dt = xp.diff(t)
    return xp.sum(0.5 * (e[..., 1:] + e[..., :-1]) * dt, axis=-1)


def in_chunks(fn, args, *, size: int = 11):
    """fn(*args) for arrays batched along axis 1 (the grid), each arg (B, n, ...) or None.

    numpy: one call. JAX: `lax.map` over chunks of `size` grid points (the last chunk padded by
    repeating the last point), so that forward mode's tangents of a chunk stay in cache; in one
    call every intermediate of the whole grid, times every tangent, goes through memory."""
    if not any(is_jax(a) for a in args if a is not None):
        return fn(*args)
    import jax
    import jax.numpy as jnp

    n = next(a for a in args if a is not None).shape[1]
    chunks = -(-n // size)
    pad = chunks * size - n

    def split(a):
        if a is None:
            return None
        a = jnp.concatenate([a, jnp.repeat(a[:, -1:], pad, axis=1)], axis=1) if pad else a
        return jnp.moveaxis(a.reshape((a.shape[0], chunks, size) + a.shape[2:]), 1, 0)

    def join(a):
        a = jnp.moveaxis(a, 0, 1)
        return a.reshape((a.shape[0], chunks * size) + a.shape[3:])[:, :n]

    out = jax.lax.map(lambda chunk: fn(*chunk), tuple(split(a) for a in args))
    return jax.tree_util.tree_map(join, out)
