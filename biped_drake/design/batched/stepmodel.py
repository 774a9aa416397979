"""The paper's step operators on the fast sagittal model (section II), batched.

One step, left leg active until t4, left foot at y = 0, right foot at -s (posture 1) and +s
after landing (posture 3), s = l_step / 2 the ankle separation (the swing foot travels l_step). Active-leg joints follow 7th-order polynomials (eq. 16);
everything else follows from them:
  Gamma_SSP  the swing leg (hip, knee) integrated forward under its springs and damping
             alone, with the stance foot flat and fixed; the swing ankle keeps the light foot
             level (powered: the paper lumps the foot into f_P, section II), or, with
             `optimization.swing_ankle: passive`, is integrated with them under its own
             spring and damping, the foot's inertia in the dynamics (StepModel.passive_swing_ankle);
  Gamma_DSP  the closed chain: the passive leg's angles from the pelvis and the fixed foot;
  f_P, f_A   (eqs. 7, 9) the wrenches that make the passive joints torque-free and balance the
             base, and the active torques that remain.
Arrays carry a leading batch axis (finite-difference copies) and a time axis.
Joint columns of q are [left hip, knee, ankle, right hip, knee, ankle] = q[3:9].
"""

from __future__ import annotations

import copy
import dataclasses as dc

import numpy as np

from biped_drake.choices import LEGS
from biped_drake.config import PITCH_JOINTS
from biped_drake.design.batched import swing_kernel
from biped_drake.design.batched.planar import PlanarBiped, rotate
from biped_drake.model.arrays import as_number, einsum, in_chunks, is_jax, set_at, solve, xp_of

KIND = {0: "hip_pitch", 1: "knee", 2: "ankle_pitch"}  # joint column within a leg
KIND_INDEX = np.array([PITCH_JOINTS.index(KIND[i % 3]) for i in range(6)])  # -> index in PITCH_JOINTS
LEG_COLS = {"left": np.array([3, 4, 5]), "right": np.array([6, 7, 8])}
FOOT_GROUP = {"left": "left_ankle_link", "right": "right_ankle_link"}


# --- 7th-order polynomials (eq. 16) -----------------------------------------------------------
def poly_basis(s):
    """(3, len(s), 8) basis of value, d/ds, d2/ds2 for [p0, v0*T, p1, v1*T, c0..c3].

    The cubic Hermite part meets the boundary values; c_k scale 16 s^2 (1-s)^2 s^k, which
    leaves them untouched, so the four c's per joint are the free coefficients of eq. (16)."""
    s = np.asarray(s, dtype=float)
    P = np.zeros((3, len(s), 8))
    herm = [np.array([2, -3, 0, 1.0]), np.array([1, -2, 1, 0.0]), np.array([-2, 3, 0, 0.0]), np.array([1, -1, 0, 0.0])]
    for i, c in enumerate(herm):
        p = np.poly1d(c)
        P[0, :, i], P[1, :, i], P[2, :, i] = p(s), p.deriv()(s), p.deriv(2)(s)
    bump = np.poly1d([1.0, -2.0, 1.0, 0.0, 0.0]) * 16.0  # 16 s^2 (1-s)^2
    for k in range(4):
        p = bump * np.poly1d([1.0] + [0.0] * k)
        P[0, :, 4 + k], P[1, :, 4 + k], P[2, :, 4 + k] = p(s), p.deriv()(s), p.deriv(2)(s)
    return P


def poly_eval(basis, p0, v0, p1, v1, c, T):
    """theta, theta_dot, theta_ddot (B, n, J) from boundary values (B, J) and c (B, J, 4)."""
    xp = xp_of(p0, v0, p1, v1, c)
    coef = xp.concatenate([p0[..., None], (v0 * T)[..., None], p1[..., None], (v1 * T)[..., None], c], axis=-1)
    out = xp.einsum("dnk,bjk->dbnj", basis, coef)
    return out[0], out[1] / T, out[2] / T**2


# --- springs ----------------------------------------------------------------------------------
@dc.dataclass
class SpringArrays:
    """Spring numbers as arrays over PITCH_JOINTS (ankle, knee, hip), batched (B, 3)."""

    k: np.ndarray
    rest: np.ndarray
    k_prime: np.ndarray  # zero for linear springs
    activation: np.ndarray
    side: np.ndarray

    def torque(self, theta):
        """tau_k (eq. 18) for the six joints; theta (B, ..., 6) -> (B, ..., 6)."""

        def per_joint(x):
            x = x[:, KIND_INDEX]
            return x.reshape((x.shape[0],) + (1,) * (theta.ndim - 2) + (6,))

        tau = per_joint(self.k) * (theta - per_joint(self.rest))
        side = per_joint(self.side)
        engaged = xp_of(theta, self.k).maximum(0.0, side * (theta - per_joint(self.activation)))
        return tau + per_joint(self.k_prime) * side * engaged

    def rows(self, index) -> "SpringArrays":
        """The batch members `index`."""
        return SpringArrays(*[getattr(self, f.name)[index] for f in dc.fields(SpringArrays)])

    @classmethod
    def from_spring_set(cls, springs, batch: int = 1) -> "SpringArrays":
        ap = springs.appended if springs.mode == "composite" else {}

        def arr(f):
            return np.tile(np.array([f(j) for j in PITCH_JOINTS], dtype=float), (batch, 1))

        if springs.mode == "none":
            zero = np.zeros((batch, 3))
            return cls(zero, zero, zero, zero, np.ones((batch, 3)))
        return cls(
            arr(lambda j: springs.stiffness[j]),
            arr(lambda j: springs.rest_rad[j]),
            arr(lambda j: ap[j].k_prime_Nm_per_rad if j in ap else 0.0),
            arr(lambda j: ap[j].activation_rad if j in ap else 0.0),
            arr(lambda j: ap[j].side if j in ap else 1.0),
        )


# --- the step ---------------------------------------------------------------------------------
class StepModel:
    """Kinematics and dynamics of one semi-active step, batched."""

    def __init__(
        self,
        planar: PlanarBiped,
        *,
        damping_on: float,
        damping_off: float,
        ankle_height: float,
        ankle_separation: float,
        foot_length: float,
        passive_swing_ankle: bool = False,
    ):
        self.pb = planar
        # structure: the swing ankle a third passive joint of the swing (its state in x) or
        # powered to keep the swing foot level (`optimization.swing_ankle`)
        self.passive_swing_ankle = bool(passive_swing_ankle)
        self.b_on = damping_on  # N*m*s/rad, a joint whose motor driver is on (config.joint_damping)
        self.b_off = damping_off  # N*m*s/rad, a joint whose driver is off
        self.ankle_z = ankle_height
        self.spacing = ankle_separation  # m, ankle to ankle in double support
        self.foot_half = foot_length / 2
        g = planar.groups
        self.knee_offset = g[planar.by_name["left_shank"]].offset  # knee in the thigh frame
        self.ankle_offset = g[planar.by_name["left_ankle_link"]].offset  # ankle in the shank frame
        self.l1 = float(np.linalg.norm(self.knee_offset))
        self.l2 = float(np.linalg.norm(self.ankle_offset))
        assert abs(self.knee_offset[0]) < 1e-12 and abs(self.ankle_offset[0]) < 1e-12
        for name in ("left_thigh", "right_thigh"):
            assert np.allclose(g[planar.by_name[name]].offset, 0.0), "hips at the pelvis origin"
        self.foot = {leg: planar.by_name[FOOT_GROUP[leg]] for leg in LEGS}
        self.swing_tables = None  # built on first use by ssp_rollout

    # numbers ---------------------------------------------------------------------------------
    NUMBERS = ("b_on", "b_off", "ankle_z", "spacing", "foot_half", "knee_offset", "ankle_offset", "l1", "l2")

    def numbers(self) -> dict:
        """The step model's own numbers (NUMBERS: N*m*s/rad and m), by attribute name."""
        return {k: np.array(getattr(self, k), float) for k in self.NUMBERS}

    def with_numbers(self, numbers: dict, planar: PlanarBiped | None = None) -> "StepModel":
        """A shallow copy carrying `numbers` (any of NUMBERS, numpy or JAX) over `planar`
        (default this one's); its swing tables are built again on use."""
        out = copy.copy(self)
        out.pb = self.pb if planar is None else planar
        for k, v in numbers.items():
            if k not in self.NUMBERS:
                raise KeyError(f"StepModel has no number {k!r}")
            setattr(out, k, as_number(v))
        out.swing_tables = None
        return out

    # kinematics ------------------------------------------------------------------------------
    def base_from_stance(self, leg_angles, foot_y):
        """Pelvis (y, z, pitch) with `leg`'s foot flat, ankle at (foot_y, ankle height)."""
        h, k, a = leg_angles[..., 0], leg_angles[..., 1], leg_angles[..., 2]
        phi = -h + k - a
        at, ash = k - a, -a  # thigh and shank absolute angles
        ankle_rel = rotate(at, self.knee_offset) + rotate(ash, self.ankle_offset)
        y = foot_y - ankle_rel[..., 0]
        z = self.ankle_z - ankle_rel[..., 1]
        return xp_of(leg_angles).stack([y, z, phi], axis=-1)

    def leg_to_foot(self, base, foot_y):
        """Hip, knee, ankle angles of a leg whose flat foot's ankle is at (foot_y, ankle height)
        (knee bent forward); also the reach ratio |hip-ankle| / (l1 + l2)."""
        xp = xp_of(base)
        d = xp.stack([foot_y - base[..., 0], self.ankle_z - base[..., 1]], axis=-1)
        D = xp.linalg.norm(d, axis=-1)
        reach = D / (self.l1 + self.l2)
        Dc = xp.minimum(D, 0.999999 * (self.l1 + self.l2))
        beta = xp.arctan2(d[..., 0], -d[..., 1])
        g1 = xp.arccos(xp.clip((self.l1**2 + Dc**2 - self.l2**2) / (2 * self.l1 * Dc), -1, 1))
        g2 = xp.arccos(xp.clip((self.l2**2 + Dc**2 - self.l1**2) / (2 * self.l2 * Dc), -1, 1))
        at, ash = beta + g1, beta - g2
        return xp.stack([at - base[..., 2], at - ash, -ash], axis=-1), reach

    def contact_jacobian(self, q, leg, frames=None):
        """(..., 3, 9) rows (foot pitch rate, ankle y, z velocity) and (..., 3) bias term."""
        alpha, origins, _ = frames if frames is not None else self.pb.frames(q)
        g = self.foot[leg]
        p = origins[..., g, :]
        xp = xp_of(q)
        J = xp.concatenate(
            [xp.broadcast_to(self.pb.A[g], q.shape)[..., None, :], self.pb.point_jacobian(g, p, origins)], axis=-2
        )
        return J, p

    def contact_bias(self, q, v, leg, frames):
        alpha, origins, _ = frames
        g = self.foot[leg]
        p = origins[..., g, :]
        b = self.pb.point_bias(g, p, alpha, origins, v)
        xp = xp_of(b)
        return xp.concatenate([xp.zeros(b.shape[:-1] + (1,)), b], axis=-1)

    def solve_unknown(self, J, rhs_bias, x, cols):
        """x with x[cols] set so that J x + rhs_bias = 0 (J square in cols), batched."""
        x = set_at(x.copy(), (..., cols), 0.0)
        r = einsum("...ij,...j->...i", J, x) + rhs_bias
        return set_at(x, (..., cols), -solve(J[..., cols], r[..., None])[..., 0])

    # dynamics --------------------------------------------------------------------------------
    def joint_torque(self, q, v, springs: SpringArrays, powered):
        """Springs and damping at the six joints (paper's sign, as eq. 2's K(theta - rest) + d);
        `powered` (6,) bool: whose driver is on (and so whose back-EMF damps it)."""
        return (
            springs.torque(q[..., 3:]) + xp_of(self.b_on, self.b_off).where(powered, self.b_on, self.b_off) * v[..., 3:]
        )


# --- single support: Gamma_SSP --------------------------------------------------------------
def swing_joints(model: StepModel) -> int:
    """The swing joints Gamma_SSP integrates: 2 (hip, knee) or 3 with a passive swing ankle."""
    return 3 if model.passive_swing_ankle else 2


def ssp_powered(model: StepModel) -> np.ndarray:
    """(6,) bool, the motors on in SSP: the stance leg's, and the swing ankle's unless passive."""
    return SSP_POWERED & ~(np.arange(6) == 5) if model.passive_swing_ankle else SSP_POWERED.copy()


def ssp_state(model: StepModel, th_a, thd_a, x, stance_y=0.0):
    """Full (q, v, frames) in SSP from the left (stance) leg's angles/rates and the swing state
    x = (right hip, right knee, their rates), the right foot kept level, or x = (right hip, knee,
    ankle, their rates) (..., 6) with a passive swing ankle."""
    xp = xp_of(th_a, thd_a, x)
    shape = x.shape[:-1]
    n = x.shape[-1] // 2
    q = xp.zeros(shape + (9,))
    q = set_at(q, (..., slice(3, 6)), th_a)
    q = set_at(q, (..., slice(6, 6 + n)), x[..., 0:n])
    base = model.base_from_stance(th_a, stance_y)
    q = set_at(q, (..., slice(0, 3)), base)
    if n == 2:
        q = set_at(q, (..., 8), -(base[..., 2] + q[..., 6] - q[..., 7]))
    frames = model.pb.frames(q)
    v = xp.zeros(shape + (9,))
    v = set_at(v, (..., slice(3, 6)), thd_a)
    v = set_at(v, (..., slice(6, 6 + n)), x[..., n:])
    if n == 2:
        phid = -(thd_a[..., 0] - thd_a[..., 1] + thd_a[..., 2])
        v = set_at(v, (..., 8), -(phid + v[..., 6] - v[..., 7]))
    J, _ = model.contact_jacobian(q, "left", frames)
    v = model.solve_unknown(J, xp.zeros(shape + (3,)), v, BASE)
    return q, v, frames, J


BASE = np.array([0, 1, 2])


def stance_motion(model: StepModel, th_a, thd_a, thdd_a):
    """Pelvis and stance-leg q, v, a (..., 6) in SSP: fixed by the stance leg alone (the stance
    foot is flat and still), whatever the swing leg does."""
    q, v, frames, J = ssp_state(model, th_a, thd_a, xp_of(th_a).zeros(th_a.shape[:-1] + (4,)))
    return q[..., :6], v[..., :6], _stance_acceleration(model, q, v, frames, J, thdd_a)


def _stance_acceleration(model: StepModel, q, v, frames, J, thdd_a):
    """Pelvis and stance-leg accelerations (..., 6): the stance foot's contact rows, which do not
    involve the swing leg."""
    a = set_at(xp_of(q, thdd_a).zeros(q.shape), (..., slice(3, 6)), thdd_a)
    return model.solve_unknown(J, model.contact_bias(q, v, "left", frames), a, BASE)[..., :6]


SWING_ROWS = np.array([6, 7])
SWING_ROWS_PASSIVE_ANKLE = np.array([6, 7, 8])  # the swing hip, knee and ankle
SSP_POWERED = np.array([True, True, True, False, False, True])  # the stance leg and the swing ankle
# a = a_known + SWING_DIRECTIONS @ (swing hip, knee accelerations): the swing ankle keeps the
# foot level, ankle = -(pelvis pitch + hip - knee)
SWING_DIRECTIONS = np.zeros((9, 2))
SWING_DIRECTIONS[6, 0], SWING_DIRECTIONS[8, 0] = 1.0, -1.0
SWING_DIRECTIONS[7, 1], SWING_DIRECTIONS[8, 1] = 1.0, 1.0


def swing_derivative(model: StepModel, qs, vs, as_, x, springs: SpringArrays, subtree=None):
    """d/dt of the swing state x = (hip, knee, rates) (..., 4): eq. (2)'s swing hip and knee rows
    with zero motor torque, given the pelvis/stance motion qs, vs, as_ (..., 6). With x = (hip,
    knee, ankle, rates) (..., 6) the swing ankle's row too, its motor off (a passive swing ankle)."""
    xp = xp_of(qs, vs, as_, x)
    if x.shape[-1] == 6:
        q = xp.concatenate([qs, x[..., 0:3]], axis=-1)
        v = xp.concatenate([vs, x[..., 3:6]], axis=-1)
        a = xp.concatenate([as_, xp.zeros(as_.shape[:-1] + (3,))], axis=-1)
        rows = SWING_ROWS_PASSIVE_ANKLE
        Mr, hr = model.pb.mass_matrix_rows_and_bias(q, v, rows, subtree)
        tau_j = model.joint_torque(q, v, springs, ssp_powered(model))[..., 3:6]
        rhs = -(einsum("...ij,...j->...i", Mr, a) + hr + tau_j)
        w = solve(Mr[..., :, 6:9], rhs[..., None])[..., 0]
        return xp.concatenate([x[..., 3:6], w], axis=-1)
    q = xp.concatenate([qs, x[..., 0:2], -(qs[..., 2] + x[..., 0] - x[..., 1])[..., None]], axis=-1)
    v = xp.concatenate([vs, x[..., 2:4], -(vs[..., 2] + x[..., 2] - x[..., 3])[..., None]], axis=-1)
    a = xp.concatenate([as_, xp.zeros(as_.shape[:-1] + (2,)), -as_[..., 2:3]], axis=-1)
    Mr, hr = model.pb.mass_matrix_rows_and_bias(q, v, SWING_ROWS, subtree)
    tau_j = model.joint_torque(q, v, springs, SSP_POWERED)[..., 3:5]
    lhs = Mr @ SWING_DIRECTIONS
    rhs = -(einsum("...ij,...j->...i", Mr, a) + hr + tau_j)
    w = solve(lhs, rhs[..., None])[..., 0]
    return xp.concatenate([x[..., 2:4], w], axis=-1)


def ssp_rollout(model: StepModel, th_a, thd_a, thdd_a, x0, h, springs: SpringArrays):
    """Swing leg (hip, knee, rates) integrated over a time grid with steps h (N,), x (B, N+1, 4).

    th_a, thd_a, thdd_a (B, N+1, 3): the stance leg on the grid; the pelvis and stance motion
    follow from it alone. The swing leg's damping against its small inertia is stiff (time
    constants down to 0.5 ms), so the scheme is the linearly implicit trapezoidal rule (second
    order, A-stable) with a complex-step Jacobian, on `swing_derivative`'s equations,
    compiled (swing_kernel: a sequential loop of small dense steps)."""
    qs, vs, as_ = stance_motion(model, th_a, thd_a, thdd_a)
    if is_jax(qs):
        return _traced_rollout(model, qs, vs, as_, x0, h, springs)
    n = swing_joints(model)
    if model.swing_tables is None:
        rows = SWING_ROWS_PASSIVE_ANKLE if n == 3 else SWING_ROWS
        model.swing_tables = swing_kernel.SwingTables(model.pb, rows)
    spring = swing_kernel.spring_rows(springs, *KIND_INDEX[3 : 3 + n])
    assert not ssp_powered(model)[3 : 3 + n].any(), "the kernel damps the swing joints as unpowered joints"
    assert x0.shape[-1] == 2 * n, "the swing state is the swing joints' angles and rates"
    return swing_kernel.rollout(model.swing_tables, qs, vs, as_, x0, h, spring, model.b_off)


def _trapezoid_step(model, x, u0, u1, hk, springs):
    """One step of the rollout's scheme, x (..., 2n) -> x_{k+1} (n swing joints), with u = (qs, vs,
    as_) (..., 18) at t_k and t_{k+1} and hk (...,): x_{k+1} = x_k + dx, (I - h/2 A) dx = h/2 (f_k +
    f_{k+1}(x_k)), A = df/dx at (t_{k+1}, x_k). A's first n rows are (0 I) (f = (rates, w)), so
    dx[:n] = rhs[:n] + h/2 dx[n:] leaves an n x n system in dx[n:]."""
    import jax.numpy as jnp

    def f(y, u):
        return swing_derivative(model, u[..., 0:6], u[..., 6:12], u[..., 12:18], y, springs)

    n = x.shape[-1] // 2
    c = 0.5 * hk[..., None]
    rhs = c * (f(x, u0) + f(x, u1))
    A = _state_jacobian(lambda y: f(y, u1), x)[..., n:, :]
    cc = c[..., None]
    lhs = jnp.eye(n) - cc * (A[..., n:] + cc * A[..., :n])
    right = rhs[..., n:] + c * einsum("...ij,...j->...i", A[..., :n], rhs[..., :n])
    d_rates = solve(lhs, right[..., None])[..., 0]
    return x + jnp.concatenate([rhs[..., :n] + c * d_rates, d_rates], axis=-1)


def _state_jacobian(fn, x):
    """d fn / d x (..., m, d) for a state x (..., d), pointwise over the leading axes: the d
    tangents in one batched forward pass (traced once, not d times)."""
    import jax
    import jax.numpy as jnp

    d = x.shape[-1]
    basis = jnp.broadcast_to(jnp.eye(d).reshape((d,) + (1,) * (x.ndim - 1) + (d,)), (d, *x.shape))
    return jax.vmap(lambda t: jax.jvp(fn, (x,), (t,))[1], out_axes=-1)(basis)


def _traced_rollout(model, qs, vs, as_, x0, h, springs):
    """X (B, N+1, 2n), as `swing_kernel.rollout`, for JAX: the primal a `lax.scan` of
    `_trapezoid_step`; its forward-mode derivative by a custom rule, dX_{k+1} = Phi_x dX_k + c_k,
    with Phi_x (4 x 4) and c_k (the step's response to its inputs' tangents) computed for every
    step at once from the primal X, and only that small linear recursion sequential (tangents
    carried through the scan itself would cost a step's whole Jacobian per step)."""
    import jax
    import jax.numpy as jnp

    side = springs.side
    x0 = jnp.asarray(x0, dtype=float)
    h = jnp.asarray(h, dtype=float)

    def params(k, rest, k_prime, activation):
        return SpringArrays(k, rest, k_prime, activation, side)

    def step_all(x, U, k, rest, k_prime, activation):
        """Every step at once: x (B, N, 4) the states at t_k, U (B, N+1, 18)."""
        sp = params(k, rest, k_prime, activation)  # (B, 3) each: SpringArrays broadcasts over steps
        return _trapezoid_step(model, x, U[:, :-1], U[:, 1:], h, sp)

    @jax.custom_jvp
    def rollout(U, k, rest, k_prime, activation):
        sp = params(k, rest, k_prime, activation)

        def step(x, inputs):
            hk, u0, u1 = inputs
            x_new = _trapezoid_step(model, x, u0, u1, jnp.broadcast_to(hk, x.shape[:-1]), sp)
            return x_new, x_new

        Ut = jnp.swapaxes(U, 0, 1)
        _, xs = jax.lax.scan(step, x0, (h, Ut[:-1], Ut[1:]))
        return jnp.concatenate([x0[:, None], jnp.swapaxes(xs, 0, 1)], axis=1)

    @rollout.defjvp
    def rollout_jvp(primals, tangents):
        X = rollout(*primals)
        U, *spring = primals
        dU, *d_spring = tangents
        xk = X[:, :-1]
        # the step's response to its inputs' tangents, every step at once (dX_k held at zero)
        _, c = jax.jvp(lambda U_, *s: step_all(xk, U_, *s), (U, *spring), (dU, *d_spring))
        Phi_x = _state_jacobian(lambda y: step_all(y, U, *spring), xk)  # (B, N, 4, 4)

        def recur(dx, inputs):
            P, ck = inputs
            dx_new = einsum("...ij,...j->...i", P, dx) + ck
            return dx_new, dx_new

        _, dxs = jax.lax.scan(recur, jnp.zeros_like(x0), (jnp.swapaxes(Phi_x, 0, 1), jnp.swapaxes(c, 0, 1)))
        return X, jnp.concatenate([jnp.zeros_like(x0)[:, None], jnp.swapaxes(dxs, 0, 1)], axis=1)

    as_float = [jnp.asarray(a, dtype=float) for a in (springs.k, springs.rest, springs.k_prime, springs.activation)]
    return rollout(jnp.concatenate([qs, vs, as_], axis=-1), *as_float)


def wrench_rows(model: StepModel, q, v, a, springs: SpringArrays, powered):
    """Generalized force eq. (2) needs before motors and ground: ID + springs + damping
    (`powered` (6,) bool: the joints whose drivers are on)."""
    r = model.pb.inverse_dynamics(q, v, a)
    xp = xp_of(r)
    return xp.concatenate([r[..., :3], r[..., 3:] + model.joint_torque(q, v, springs, powered)], axis=-1)


def ssp_solution(model: StepModel, th_a, thd_a, thdd_a, X, springs: SpringArrays):
    """q, v, a, stance wrench F (m_x, f_y, f_z) and joint torques (6, motors) on the SSP grid.

    The base rows give the stance wrench (eq. 9); the joint rows what the motors supply; the
    swing hip and knee rows are zero by construction (checked by the evaluator)."""
    q, v, frames, J = ssp_state(model, th_a, thd_a, X)
    as_ = _stance_acceleration(model, q, v, frames, J, thdd_a)
    n = X.shape[-1] // 2
    w = swing_derivative(model, q[..., :6], v[..., :6], as_, X, springs)[..., n:]
    return _ssp_wrench_and_torques(model, q, v, J, as_, w, springs, ssp_powered(model))


def ssp_powered_solution(model: StepModel, th_a, thd_a, thdd_a, swing, springs: SpringArrays):
    """As `ssp_solution`, every motor on (`optimization.swing: powered`): the swing hip and knee
    follow eq. (16)'s polynomials, swing = (basis, posture-1 angles (2,), posture-3 angles (2,),
    coefficients (B, 8), SSP duration), at rest at both ends; their rows are what their motors
    supply. Every grid point on its own (`model.arrays.in_chunks`)."""
    basis, start, end, c, T = swing
    xp = xp_of(th_a, c, start)
    B, zero = c.shape[0], np.zeros((c.shape[0], 2))
    th_s = poly_eval(basis, xp.tile(start, (B, 1)), zero, xp.tile(end, (B, 1)), zero, c.reshape(B, 2, 4), T)

    def points(th_a, thd_a, thdd_a, th, thd, thdd):
        q, v, frames, J = ssp_state(model, th_a, thd_a, xp.concatenate([th, thd], axis=-1))
        as_ = _stance_acceleration(model, q, v, frames, J, thdd_a)
        return _ssp_wrench_and_torques(model, q, v, J, as_, thdd, springs, ALL_POWERED)

    return in_chunks(points, (th_a, thd_a, thdd_a, *th_s))


ALL_POWERED = np.ones(6, bool)


def _ssp_wrench_and_torques(model, q, v, J, as_, w, springs, powered):
    """(q, v, a, F, tau) in SSP from the stance motion as_ (..., 6) and the swing hip and knee
    accelerations w (..., 2) (the swing ankle keeps the foot level), or the swing hip, knee and
    ankle accelerations w (..., 3) (a passive swing ankle)."""
    xp = xp_of(as_, w)
    if w.shape[-1] == 3:
        a = xp.concatenate([as_, w], axis=-1)
    else:
        a = xp.concatenate([as_, xp.zeros(as_.shape[:-1] + (2,)), -as_[..., 2:3]], axis=-1)
        a = a + xp.einsum("ij,...j->...i", SWING_DIRECTIONS, w)
    r = wrench_rows(model, q, v, a, springs, powered)
    F = solve(xp.swapaxes(J[..., :, BASE], -1, -2), r[..., BASE][..., None])[..., 0]
    tau = r[..., 3:] - einsum("...ji,...j->...i", J[..., :, 3:], F)
    return q, v, a, F, tau


def least_norm_split(JA, JP, r, ca, cp):
    """The feet's wrenches (FA, FP) (..., 3) and the six motors' torques tau (..., 6) of least
    |tau|^2 in double support with every motor on: r (..., 9) = JA^T FA + JP^T FP + (0, tau), the
    base rows exactly (three equations for six wrench components). Each foot's wrench reaches
    only its own leg's joints `ca`, `cp` (columns of q), so with T = J_leg^-1 J_base per foot the
    base rows read T_A^T tau_A + T_P^T tau_P = T_A^T r_A + T_P^T r_P - r_b =: b, and the least-norm
    torques are tau_leg = T_leg (T_A^T T_A + T_P^T T_P)^-1 b (3 x 3 solves only)."""
    xp = xp_of(JA, JP, r)
    TA = solve(JA[..., :, ca], JA[..., :, BASE])
    TP = solve(JP[..., :, cp], JP[..., :, BASE])
    rA, rP = r[..., ca], r[..., cp]
    b = einsum("...ji,...j->...i", TA, rA) + einsum("...ji,...j->...i", TP, rP) - r[..., BASE]
    M = einsum("...ki,...kj->...ij", TA, TA) + einsum("...ki,...kj->...ij", TP, TP)
    mu = solve(M, b[..., None])[..., 0]
    tA, tP = einsum("...ij,...j->...i", TA, mu), einsum("...ij,...j->...i", TP, mu)
    FA = solve(xp.swapaxes(JA[..., :, ca], -1, -2), (rA - tA)[..., None])[..., 0]
    FP = solve(xp.swapaxes(JP[..., :, cp], -1, -2), (rP - tP)[..., None])[..., 0]
    tau = set_at(set_at(xp.zeros(r.shape[:-1] + (6,)), (..., ca - 3), tA), (..., cp - 3), tP)
    return FA, FP, tau
