"""Compiled Gamma_SSP: the swing leg's rows of eq. (2) integrated over the SSP grid.

The swing state is (hip, knee, their rates) with the foot kept level by its ankle motor, or
(hip, knee, ankle, their rates) with the ankle passive too (`optimization.swing_ankle`): the
tables' `rows` (2 or 3 of q) say which.

The equations of `stepmodel.swing_derivative` (a test checks the two equal to 1e-10 at random
states), written as loops for numba: the rollout is a sequential loop of small dense
operations, where numpy spends its time on call overhead.
"""

from __future__ import annotations

import numba
import numpy as np

GRAVITY_Z = -9.81
STEP = 1e-30  # complex step of the integrator's Jacobian: df/dx = Im f(x + i STEP e) / STEP, exact
# to rounding (a finite difference's rounding error would make the rollout noisy in the parameters)


class SwingTables:
    """The planar model's groups as plain arrays, for the kernel."""

    def __init__(self, planar, rows):
        moved, needed = planar.subtree_rows(rows)
        g = planar.groups
        self.parent = np.array([grp.parent for grp in g], dtype=np.int64)
        self.q_index = np.array([grp.q_index for grp in g], dtype=np.int64)
        self.sign = np.array([grp.sign for grp in g], dtype=float)
        self.offset = np.array([grp.offset for grp in g], dtype=float)
        self.com = np.array([grp.com for grp in g], dtype=float)
        self.mass = np.array([grp.mass for grp in g], dtype=float)
        self.inertia = np.array([grp.inertia for grp in g], dtype=float)
        self.A = np.ascontiguousarray(planar.A, dtype=float)
        depth = max(len(p) for p in planar.path)
        self.path = np.full((len(g), depth), -1, dtype=np.int64)
        self.path_len = np.array([len(p) for p in planar.path], dtype=np.int64)
        for i, p in enumerate(planar.path):
            self.path[i, : len(p)] = p
        self.moved = np.array(moved, dtype=np.int64)
        self.needed = np.array(needed, dtype=np.int64)
        self.rows = np.asarray(rows, dtype=np.int64)

    def args(self):
        return (
            self.parent,
            self.q_index,
            self.sign,
            self.offset,
            self.com,
            self.mass,
            self.inertia,
            self.A,
            self.path,
            self.path_len,
            self.moved,
            self.needed,
            self.rows,
        )


@numba.njit(cache=True)
def _derivative(
    qs,
    vs,
    as_,
    x,
    spring,
    damping,
    tables,
    out,
):
    """out (2r,) = d/dt (swing angles, their rates) for r = len(rows) swing joints (hip, knee[,
    ankle]); spring (5r,) = [k, rest, k', activation, side], each the r joints' values; tables
    `SwingTables.args()`."""
    parent, q_index, sign, offset, com, mass, inertia, A, path, path_len, moved, needed, rows = tables
    nq = 9
    dt = x.dtype  # complex for the complex-step Jacobian
    q = np.zeros(nq, dtype=dt)
    v = np.zeros(nq, dtype=dt)
    a = np.zeros(nq, dtype=dt)
    for j in range(6):
        q[j] = qs[j]
        v[j] = vs[j]
        a[j] = as_[j]
    nr = rows.shape[0]
    q[6], q[7] = x[0], x[1]
    if nr == 3:  # the ankle passive: its own state, its acceleration unknown
        q[8] = x[2]
        v[6], v[7], v[8] = x[3], x[4], x[5]
    else:  # the foot kept level: ankle = -(pelvis pitch + hip - knee)
        v[6], v[7] = x[2], x[3]
        q[8] = -(qs[2] + x[0] - x[1])
        v[8] = -(vs[2] + x[2] - x[3])
        a[8] = -as_[2]
    G = parent.shape[0]
    alpha = np.zeros(G, dtype=dt)
    omega = np.zeros(G, dtype=dt)
    for g in range(G):
        s_q = q[0] * 0.0
        s_v = q[0] * 0.0
        for j in range(nq):
            s_q += A[g, j] * q[j]
            s_v += A[g, j] * v[j]
        alpha[g] = s_q
        omega[g] = s_v
    origin = np.zeros((G, 2), dtype=dt)
    for i in range(needed.shape[0]):
        g = needed[i]
        p = parent[g]
        if p < 0:
            origin[g, 0] = q[0]
            origin[g, 1] = q[1]
        else:
            c, s = np.cos(alpha[p]), np.sin(alpha[p])
            origin[g, 0] = origin[p, 0] + c * offset[g, 0] - s * offset[g, 1]
            origin[g, 1] = origin[p, 1] + s * offset[g, 0] + c * offset[g, 1]
    Mr = np.zeros((nr, nq), dtype=dt)
    hr = np.zeros(nr, dtype=dt)
    J = np.zeros((2, nq), dtype=dt)
    for i in range(moved.shape[0]):
        g = moved[i]
        c, s = np.cos(alpha[g]), np.sin(alpha[g])
        py = origin[g, 0] + c * com[g, 0] - s * com[g, 1]
        pz = origin[g, 1] + s * com[g, 0] + c * com[g, 1]
        J[:, :] = 0.0
        J[0, 0] = 1.0
        J[1, 1] = 1.0
        by, bz = q[0] * 0.0, q[0] * 0.0
        n = path_len[g]
        for m in range(n):
            k = path[g, m]
            dy, dz = py - origin[k, 0], pz - origin[k, 1]
            J[0, q_index[k]] += sign[k] * (-dz)
            J[1, q_index[k]] += sign[k] * dy
            if m == n - 1:
                ey, ez = py, pz
            else:
                ey, ez = origin[path[g, m + 1], 0], origin[path[g, m + 1], 1]
            w2 = omega[k] * omega[k]
            by -= w2 * (ey - origin[k, 0])
            bz -= w2 * (ez - origin[k, 1])
        for r in range(nr):
            jr0, jr1 = J[0, rows[r]], J[1, rows[r]]
            ar = inertia[g] * A[g, rows[r]]
            for j in range(nq):
                Mr[r, j] += mass[g] * (jr0 * J[0, j] + jr1 * J[1, j]) + ar * A[g, j]
            hr[r] += mass[g] * (jr0 * by + jr1 * (bz - GRAVITY_Z))
    tau = np.zeros(nr, dtype=dt)
    for r in range(nr):
        th = q[6 + r]
        side = spring[4 * nr + r]
        engaged = side * (th - spring[3 * nr + r])
        if engaged.real < 0.0:
            engaged = engaged * 0.0
        tau[r] = spring[r] * (th - spring[nr + r]) + spring[2 * nr + r] * side * engaged + damping * v[6 + r]
    if nr == 3:  # Mr[:, 6:9] w = -(Mr a_known + hr + tau), by Cramer's rule
        rr = np.zeros(3, dtype=dt)
        for r in range(3):
            rr[r] = -hr[r] - tau[r]
            for j in range(nq):
                rr[r] -= Mr[r, j] * a[j]
        det = _det3(Mr, rr, -1)
        for r in range(3):
            out[r] = x[3 + r]
            out[3 + r] = _det3(Mr, rr, r) / det
        return
    # a = a_known + D w, D[:, 0] = e6 - e8, D[:, 1] = e7 + e8 (the swing foot kept level)
    l00 = Mr[0, 6] - Mr[0, 8]
    l01 = Mr[0, 7] + Mr[0, 8]
    l10 = Mr[1, 6] - Mr[1, 8]
    l11 = Mr[1, 7] + Mr[1, 8]
    r0 = -hr[0] - tau[0]
    r1 = -hr[1] - tau[1]
    for j in range(nq):
        r0 -= Mr[0, j] * a[j]
        r1 -= Mr[1, j] * a[j]
    det = l00 * l11 - l01 * l10
    out[0] = x[2]
    out[1] = x[3]
    out[2] = (l11 * r0 - l01 * r1) / det
    out[3] = (l00 * r1 - l10 * r0) / det


@numba.njit(cache=True)
def _det3(Mr, rr, col):
    """det of Mr[:, 6:9] with its column `col` replaced by rr (none for col < 0)."""
    m = np.empty((3, 3), dtype=Mr.dtype)
    for i in range(3):
        for j in range(3):
            m[i, j] = rr[i] if j == col else Mr[i, 6 + j]
    return (
        m[0, 0] * (m[1, 1] * m[2, 2] - m[1, 2] * m[2, 1])
        - m[0, 1] * (m[1, 0] * m[2, 2] - m[1, 2] * m[2, 0])
        + m[0, 2] * (m[1, 0] * m[2, 1] - m[1, 1] * m[2, 0])
    )


@numba.njit(cache=True)
def _rollout(
    qs,
    vs,
    as_,
    x0,
    h,
    spring,
    damping,
    tables,
):
    B, n1, n = qs.shape[0], qs.shape[1], x0.shape[1]
    X = np.zeros((B, n1, n))
    f_now = np.zeros(n)
    f_next = np.zeros(n)
    f_pert = np.zeros(n, dtype=np.complex128)
    xp = np.zeros(n, dtype=np.complex128)
    W = np.zeros((n, n))
    rhs = np.zeros(n)
    for b in range(B):
        x = x0[b].copy()
        X[b, 0] = x
        for k in range(n1 - 1):
            hk = h[k]
            _derivative(
                qs[b, k],
                vs[b, k],
                as_[b, k],
                x,
                spring[b],
                damping,
                tables,
                f_now,
            )
            _derivative(
                qs[b, k + 1],
                vs[b, k + 1],
                as_[b, k + 1],
                x,
                spring[b],
                damping,
                tables,
                f_next,
            )
            for i in range(n):
                for j in range(n):
                    xp[j] = x[j]
                xp[i] += 1j * STEP
                _derivative(
                    qs[b, k + 1],
                    vs[b, k + 1],
                    as_[b, k + 1],
                    xp,
                    spring[b],
                    damping,
                    tables,
                    f_pert,
                )
                for j in range(n):
                    W[j, i] = -0.5 * hk * f_pert[j].imag / STEP
            for j in range(n):
                W[j, j] += 1.0
                rhs[j] = 0.5 * hk * (f_now[j] + f_next[j])
            dx = np.linalg.solve(W, rhs)
            for j in range(n):
                x[j] += dx[j]
            X[b, k + 1] = x
    return X


def spring_rows(springs, *joints: int) -> np.ndarray:
    """(B, 5r) spring numbers of the r swing joints (indices in PITCH_JOINTS) for the kernel
    (see `_derivative`)."""
    cols = list(joints)
    return np.ascontiguousarray(
        np.concatenate(
            [
                springs.k[:, cols],
                springs.rest[:, cols],
                springs.k_prime[:, cols],
                springs.activation[:, cols],
                springs.side[:, cols],
            ],
            axis=1,
        ),
        dtype=float,
    )


def derivative(tables: SwingTables, qs, vs, as_, x, spring, damping: float) -> np.ndarray:
    """The kernel's swing-state derivative (2r,) at one state (for tests)."""
    out = np.zeros(len(x))
    _derivative(
        np.asarray(qs, float),
        np.asarray(vs, float),
        np.asarray(as_, float),
        np.asarray(x, float),
        np.asarray(spring, float),
        float(damping),
        tables.args(),
        out,
    )
    return out


def rollout(tables: SwingTables, qs, vs, as_, x0, h, spring, damping: float) -> np.ndarray:
    """X (B, N+1, 2r): the swing state on the grid (see `stepmodel.ssp_rollout`)."""
    c = np.ascontiguousarray
    return _rollout(
        c(qs, dtype=float),
        c(vs, dtype=float),
        c(as_, dtype=float),
        c(x0, dtype=float),
        c(np.broadcast_to(h, (qs.shape[1] - 1,)), dtype=float),
        spring,
        float(damping),
        tables.args(),
    )
