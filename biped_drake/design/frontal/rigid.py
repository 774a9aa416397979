"""The 3D biped as a tree of rigid bodies in JAX: forward kinematics, each leg's closed-form
inverse kinematics, and the Newton-Euler joint torques of a motion, for the frontal design's
exact gradients (`design.frontal.step3d`).

The tree's numbers are read from the Drake plant that `model.plant.make_biped_plant` builds from
the config (dim 3d, no springs): each body's mass, centre of mass and rotational inertia, each
joint's parent, child, frame on the parent and axis. The pelvis is the root. Everything is in the
world frame: a body's pose (R, p) and the first and second time derivatives of both, which the
caller gets by differentiating its configuration along time (`jax.jvp`). Then for each body
    f_i = m_i (c_i'' - g),   n_i = I_i alpha_i + omega_i x I_i omega_i   (at its centre of mass),
and the torque joint j must carry to move everything beyond it (the bodies it leads to) is
    tau_j = a_j . sum_i (n_i + (c_i - o_j) x f_i),
a_j its axis and o_j its origin in the world: M(q) v' + C(q, v) v - tau_g(q) at the joint's row of
Drake's generalized forces. Tests hold these to `MultibodyPlant.CalcInverseDynamics`.
"""

from __future__ import annotations

import dataclasses as dc

import numpy as np

from biped_drake.choices import LEG_JOINTS, LEGS

# LEG_JOINTS: a leg's joints from the root to the foot
# the axes of LEG_JOINTS as the closed-form inverse kinematics assumes them (frames without rotation)
LEG_AXES = ((0, 0, 1), (0, 1, 0), (1, 0, 0), (-1, 0, 0), (1, 0, 0), (0, 1, 0))


class TreeMismatch(ValueError):
    """The plant is not the leg structure the closed-form inverse kinematics solves."""


@dc.dataclass(frozen=True)
class Tree:
    """The plant's bodies and joints as arrays (SI units), the pelvis first, joints in
    `joint_names` order (the plant's actuators', left leg then right)."""

    body_names: tuple
    mass: np.ndarray  # (nb,) kg
    com: np.ndarray  # (nb, 3) m, centre of mass in the body frame
    inertia: np.ndarray  # (nb, 3, 3) kg m^2, about the centre of mass, body frame
    joint_names: tuple
    parent: np.ndarray  # (nj,) body index of each joint's parent
    child: np.ndarray  # (nj,) body index of its child
    offset: np.ndarray  # (nj, 3) m, the joint's frame on the parent, in the parent's frame
    axis: np.ndarray  # (nj, 3) unit axis in the joint's frame
    beyond: tuple  # per joint: the body indices it moves (its child and all below it)
    hip: dict  # leg -> (3,) m, the hip's point in the pelvis frame
    thigh_m: float  # hip to knee
    shank_m: float  # knee to ankle
    foot: dict  # leg -> body index of its foot (its frame at the ankle's axes)
    leg_joints: dict  # leg -> (6,) joint indices, LEG_JOINTS order
    gravity: np.ndarray  # (3,) m/s^2

    @classmethod
    def from_plant(cls, handles) -> "Tree":
        """The tree of a 3D biped plant (`make_biped_plant(config, dim="3d")`); TreeMismatch if
        its legs are not hip yaw-roll-pitch meeting at one point, a knee, and ankle pitch-roll
        meeting at the foot's origin, each frame unrotated."""
        plant = handles.plant
        bodies = [plant.get_body(b) for b in plant.GetBodyIndices(handles.model)]
        names = [b.name() for b in bodies]
        if names[0] != "pelvis":
            raise TreeMismatch(f"the tree's root is {names[0]}, not the pelvis")
        mass, com, inertia = [], [], []
        for b in bodies:
            M = b.default_spatial_inertia()
            mass.append(M.get_mass())
            com.append(np.array(M.get_com()))
            inertia.append(M.Shift(M.get_com()).CalcRotationalInertia().CopyToFullMatrix3())
        joints = [plant.GetJointByName(n, handles.model) for n in handles.joint_names]
        parent, child, offset, axis = [], [], [], []
        for j in joints:
            X_PF = j.frame_on_parent().GetFixedPoseInBodyFrame()
            X_CM = j.frame_on_child().GetFixedPoseInBodyFrame()
            if not (np.allclose(X_PF.rotation().matrix(), np.eye(3)) and np.allclose(X_CM.GetAsMatrix4(), np.eye(4))):
                raise TreeMismatch(f"joint {j.name()}: its frames are rotated or offset on the child")
            parent.append(names.index(j.parent_body().name()))
            child.append(names.index(j.child_body().name()))
            offset.append(np.array(X_PF.translation()))
            axis.append(np.array(j.revolute_axis()))
        parent, child = np.array(parent), np.array(child)
        children = {i: [c for p, c in zip(parent, child) if p == i] for i in range(len(names))}

        def below(b):
            return [b] + [d for c in children[b] for d in below(c)]

        beyond = tuple(tuple(below(int(c))) for c in child)
        leg_joints = {leg: np.array([handles.joint_names.index(f"{leg}_{k}") for k in LEG_JOINTS]) for leg in LEGS}
        offset, axis = np.array(offset), np.array(axis)
        for leg in LEGS:
            js = leg_joints[leg]
            if not np.allclose(axis[js], LEG_AXES):
                raise TreeMismatch(f"the {leg} leg's joint axes are not {LEG_AXES}")
            if not (np.allclose(offset[js[[1, 2, 5]]], 0.0) and np.allclose(offset[js[[3, 4]], :2], 0.0)):
                raise TreeMismatch(f"the {leg} leg's hip or ankle axes do not meet at a point")
        thighs = {float(-offset[leg_joints[leg][3], 2]) for leg in LEGS}
        shanks = {float(-offset[leg_joints[leg][4], 2]) for leg in LEGS}
        if len(thighs) != 1 or len(shanks) != 1:
            raise TreeMismatch("the legs' lengths differ")
        return cls(
            body_names=tuple(names),
            mass=np.array(mass),
            com=np.array(com),
            inertia=np.array(inertia),
            joint_names=tuple(handles.joint_names),
            parent=parent,
            child=child,
            offset=offset,
            axis=axis,
            beyond=beyond,
            hip={leg: offset[leg_joints[leg][0]] for leg in LEGS},
            thigh_m=thighs.pop(),
            shank_m=shanks.pop(),
            foot={leg: int(child[leg_joints[leg][5]]) for leg in LEGS},
            leg_joints=leg_joints,
            gravity=np.array(plant.gravity_field().gravity_vector()),
        )


# --- rotations ------------------------------------------------------------------------------------
def axis_rotation(axis, angle):
    """The rotation by `angle` (rad) about the unit `axis` (3,): built entry by entry about a
    coordinate axis (+-x, y or z; the tree's joints), else by Rodrigues' formula."""
    import jax.numpy as jnp

    k = np.asarray(axis, float)
    c, s = jnp.cos(angle), jnp.sin(angle)
    hits = np.flatnonzero(np.isclose(np.abs(k), 1.0))
    if len(hits) == 1:
        i = int(hits[0])
        s = s * np.sign(k[i])
        j, l = (i + 1) % 3, (i + 2) % 3
        one, zero = jnp.ones_like(c), jnp.zeros_like(c)
        M = [[None] * 3 for _ in range(3)]
        M[i][i], M[i][j], M[i][l], M[j][i], M[l][i] = one, zero, zero, zero, zero
        M[j][j], M[j][l], M[l][j], M[l][l] = c, -s, s, c
        return jnp.stack([jnp.stack(row) for row in M])
    K = jnp.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return jnp.eye(3) + s * K + (1.0 - c) * (K @ K)


def _rx(a):
    return axis_rotation((1.0, 0.0, 0.0), a)


def _ry(a):
    return axis_rotation((0.0, 1.0, 0.0), a)


def _rz(a):
    return axis_rotation((0.0, 0.0, 1.0), a)


def vee(S):
    """The vector of a skew-symmetric matrix's skew part."""
    import jax.numpy as jnp

    return 0.5 * jnp.array([S[2, 1] - S[1, 2], S[0, 2] - S[2, 0], S[1, 0] - S[0, 1]])


# --- kinematics -----------------------------------------------------------------------------------
def forward_kinematics(tree: Tree, R0, p0, q):
    """World poses (R (nb, 3, 3), p (nb, 3)) of every body, the pelvis at (R0, p0) and the joints
    at q (nj,) rad."""
    import jax.numpy as jnp

    R = [None] * len(tree.body_names)
    p = [None] * len(tree.body_names)
    R[0], p[0] = R0, p0
    for j in range(len(tree.joint_names)):  # parents come before children
        a, c = int(tree.parent[j]), int(tree.child[j])
        R[c] = R[a] @ axis_rotation(tree.axis[j], q[j])
        p[c] = p[a] + R[a] @ tree.offset[j]
    return jnp.stack(R), jnp.stack(p)


def leg_chain(tree: Tree, q6):
    """(R, p) of the foot in the pelvis frame for one leg's LEG_JOINTS angles q6, less the hip's
    offset (p from the hip's point)."""
    y, r, hp, k, ap, ar = (q6[i] for i in range(6))
    import jax.numpy as jnp

    upper = _rz(y) @ _ry(r)
    thigh = upper @ _rx(hp)
    shank = thigh @ _rx(-k)
    p = thigh @ jnp.array([0.0, 0.0, -tree.thigh_m]) + shank @ jnp.array([0.0, 0.0, -tree.shank_m])
    return shank @ _rx(ap) @ _ry(ar), p


def pelvis_from_foot(tree: Tree, leg: str, R_foot, p_foot, q6):
    """The pelvis's world pose (R, p) with the foot of `leg` at (R_foot, p_foot) (its frame: the
    ankle's axes) and that leg's joints at q6 (LEG_JOINTS order)."""
    R_rel, p_rel = leg_chain(tree, q6)
    R0 = R_foot @ R_rel.T
    return R0, p_foot - R0 @ (p_rel + tree.hip[leg])


def leg_inverse(tree: Tree, leg: str, R0, p0, R_foot, p_foot):
    """The LEG_JOINTS angles (6,) that put the foot of `leg` at (R_foot, p_foot) with the pelvis
    at (R0, p0), the knee bent forward (k >= 0), and the leg's stretch |hip - ankle| / (thigh +
    shank). Closed form: the hip seen from the ankle in the foot's frame gives the ankle roll, the
    knee (law of cosines) and the ankle pitch; the rest of the rotation the hip's yaw, roll and
    pitch (R = Rz Ry Rx). The stretch is clipped below 1 inside the arc cosine: the caller bounds it."""
    import jax.numpy as jnp

    L1, L2 = tree.thigh_m, tree.shank_m
    hip = p0 + R0 @ tree.hip[leg]
    d = R_foot.T @ (hip - p_foot)
    stretch = jnp.linalg.norm(d) / (L1 + L2)
    ar = jnp.arctan2(-d[0], d[2])
    c = (jnp.sum(d * d) - L1**2 - L2**2) / (2 * L1 * L2)
    k = jnp.arccos(jnp.clip(c, -1.0 + 1e-12, 1.0 - 1e-12))
    wz = jnp.sqrt(d[0] ** 2 + d[2] ** 2)
    ap = jnp.arctan2(d[1], wz) - jnp.arctan2(-L1 * jnp.sin(k), L1 * jnp.cos(k) + L2)
    H = R0.T @ R_foot @ _ry(-ar) @ _rx(-(ap - k))
    r = jnp.arctan2(-H[2, 0], jnp.sqrt(H[2, 1] ** 2 + H[2, 2] ** 2))
    hp = jnp.arctan2(H[2, 1], H[2, 2])
    y = jnp.arctan2(H[1, 0], H[0, 0])
    return jnp.stack([y, r, hp, k, ap, ar]), stretch


# --- dynamics -------------------------------------------------------------------------------------
def joint_torques(tree: Tree, R0, p0, w0, dw0, a0, q, dq, ddq):
    """The Newton-Euler pass of one instant, the pelvis at pose (R0, p0) with angular velocity w0,
    angular acceleration dw0 and acceleration a0 of its origin (world), the joints at q, dq, ddq
    (nj,): (torques (nj,) N*m each joint carries to move the bodies beyond it, with no contact;
    the ground wrench the whole motion needs, moment about the world origin (3,) and force (3,);
    joint axes (nj, 3) and origins (nj, 3) in the world; body poses R (nb, 3, 3), p (nb, 3)).

    Forward, parent to child: R_c = R_a Rot(axis, q), p_c = p_a + R_a offset, omega_c = omega_a
    + a q', alpha_c = alpha_a + a q'' + omega_a x a q', the child's origin accelerating as a point
    of its parent. Then per body its centre of mass's acceleration and `f_i`, `n_i` (module
    docstring), summed from the leaves up: each joint's subtree force F and moment M about the
    world origin, tau_j = a_j . (M - o_j x F)."""
    import jax.numpy as jnp

    nb, nj = len(tree.body_names), len(tree.joint_names)
    R, p, w, dw, acc = [None] * nb, [None] * nb, [None] * nb, [None] * nb, [None] * nb
    R[0], p[0], w[0], dw[0], acc[0] = R0, p0, w0, dw0, a0
    axes = [None] * nj
    for j in range(nj):  # parents come before children
        a, c = int(tree.parent[j]), int(tree.child[j])
        axis = R[a] @ tree.axis[j]
        r = R[a] @ tree.offset[j]
        R[c] = R[a] @ axis_rotation(tree.axis[j], q[j])
        p[c] = p[a] + r
        w[c] = w[a] + axis * dq[j]
        dw[c] = dw[a] + axis * ddq[j] + jnp.cross(w[a], axis * dq[j])
        acc[c] = acc[a] + jnp.cross(dw[a], r) + jnp.cross(w[a], jnp.cross(w[a], r))
        axes[j] = axis
    R, p, w, dw, acc = (jnp.stack(v) for v in (R, p, w, dw, acc))
    rc = jnp.einsum("bij,bj->bi", R, jnp.asarray(tree.com))
    c = p + rc
    ddc = acc + jnp.cross(dw, rc) + jnp.cross(w, jnp.cross(w, rc))
    f = jnp.asarray(tree.mass)[:, None] * (ddc - jnp.asarray(tree.gravity))
    I_world = jnp.einsum("bij,bjk,blk->bil", R, jnp.asarray(tree.inertia), R)
    n = jnp.einsum("bij,bj->bi", I_world, dw) + jnp.cross(w, jnp.einsum("bij,bj->bi", I_world, w))
    F = [f[b] for b in range(nb)]
    M = [n[b] + jnp.cross(c[b], f[b]) for b in range(nb)]  # about the world origin
    tau = [None] * nj
    for j in reversed(range(nj)):  # children before parents: each child's subtree is complete
        a, ch = int(tree.parent[j]), int(tree.child[j])
        tau[j] = axes[j] @ (M[ch] - jnp.cross(p[ch], F[ch]))
        F[a] = F[a] + F[ch]
        M[a] = M[a] + M[ch]
    axes = jnp.stack(axes)
    origins = p[np.asarray(tree.child)]
    return jnp.stack(tau), (M[0], F[0]), axes, origins, R, p


def wrench_map(tree: Tree, leg: str, axes, origins, p_point):
    """(6, 6): rows the leg's LEG_JOINTS, columns a ground wrench [m; f] (world, moment about
    `p_point`) on its foot; the torque each joint feels from it, (J^T F) on the leg's rows."""
    import jax.numpy as jnp

    js = tree.leg_joints[leg]
    a, o = axes[js], origins[js]
    return jnp.concatenate([a, jnp.cross(a, p_point - o)], axis=1)
