"""Fast sagittal rigid-body dynamics, read from the same URDF plant, vectorized over samples.

The sagittal plant (pelvis on a planar joint, six pitch joints) is a tree of rigid groups
(pelvis with its hip links, thigh, shank, ankle link with foot). This module reads each group's
mass, centre of mass, pitch inertia, joint offset and axis sign from the plant, and evaluates
  inverse dynamics  ID(q, v, a) = M(q) a + C(q, v) v - tau_g(q)          (eq. 2, N*m or N)
by Newton-Euler projected on analytic planar Jacobians, for a whole batch of states at once
(arrays of shape (..., 9)). A test checks it against the plant's CalcInverseDynamics to 1e-9.
Coordinates as `SagittalDynamics`: q = [pelvis y, z, pitch; left hip, knee, ankle; right hip,
knee, ankle] (m, rad); y forward, z up, pitch about +x.
"""

from __future__ import annotations

import copy
import dataclasses as dc

import numpy as np
from pydrake.multibody.tree import RevoluteJoint, WeldJoint

from biped_drake.model.arrays import add_at, as_number, einsum, set_at, xp_of

GRAVITY = np.array([0.0, -9.81])


@dc.dataclass
class Group:
    name: str  # the group's root body
    parent: int  # index of the parent group, -1 for the pelvis
    q_index: int  # position index of its joint (pelvis: 2, the planar pitch)
    sign: float  # +1 if the joint turns about +x, -1 about -x
    offset: np.ndarray  # (y, z) of the joint in the parent group's frame, m
    mass: float  # kg
    com: np.ndarray  # (y, z) in the group's frame, m
    inertia: float  # pitch inertia about the centre of mass, kg*m^2


def _perp(d):
    """d rotated by +90 deg about x: (y, z) -> (-z, y)."""
    return xp_of(d).stack([-d[..., 1], d[..., 0]], axis=-1)


def rotate(alpha, p):
    """Rotate the fixed 2-vector p by angles alpha (...,) about +x."""
    xp = xp_of(alpha)
    c, s = xp.cos(alpha), xp.sin(alpha)
    return xp.stack([c * p[0] - s * p[1], s * p[0] + c * p[1]], axis=-1)


class PlanarBiped:
    """Batched kinematics and inverse dynamics of the sagittal biped."""

    def __init__(self, handles):
        plant = handles.plant
        context = plant.CreateDefaultContext()
        self.nq = plant.num_positions()
        assert self.nq == 9, "PlanarBiped needs the sagittal plant"
        roots = {}  # body index -> group root body
        groups: list[Group] = []
        index_of = {}
        bodies = [plant.get_body(b) for b in plant.GetBodyIndices(handles.model)]
        world = plant.world_body()

        def root_of(body):
            while True:
                joint = _inboard_joint(plant, body)
                if joint is None or not isinstance(joint, WeldJoint):
                    return body
                body = joint.parent_body()

        for body in bodies:  # bodies come in topological order
            root = root_of(body)
            roots[body.index()] = root
            if root.index() != body.index():
                continue
            joint = _inboard_joint(plant, body)
            if joint.parent_body().index() == world.index():
                parent, q_index, sign, offset = -1, 2, 1.0, np.zeros(2)
            else:
                assert isinstance(joint, RevoluteJoint), joint.name()
                parent_body = joint.parent_body()
                parent = index_of[roots[parent_body.index()].index()]
                X_RP = plant.CalcRelativeTransform(
                    context, roots[parent_body.index()].body_frame(), joint.frame_on_parent()
                )
                axis = joint.revolute_axis()
                assert np.allclose(np.abs(axis), [1, 0, 0]) and np.allclose(X_RP.rotation().matrix(), np.eye(3))
                assert np.allclose(joint.frame_on_child().GetFixedPoseInBodyFrame().GetAsMatrix4(), np.eye(4))
                q_index, sign, offset = joint.position_start(), float(axis[0]), X_RP.translation()[1:]
            index_of[body.index()] = len(groups)
            groups.append(Group(body.name(), parent, q_index, sign, np.array(offset), 0.0, np.zeros(2), 0.0))
        # mass properties of each group, from every body welded into it
        first = {g: [] for g in range(len(groups))}
        for body in bodies:
            first[index_of[roots[body.index()].index()]].append(body)
        for g, members in first.items():
            m_total, mc, i_origin = 0.0, np.zeros(2), 0.0
            for body in members:
                X = plant.CalcRelativeTransform(context, groups_root_frame(plant, groups[g]), body.body_frame())
                M = body.CalcSpatialInertiaInBodyFrame(context)
                m = M.get_mass()
                com = X.translation() + X.rotation().matrix() @ M.get_com()
                I_cm = M.Shift(M.get_com()).CalcRotationalInertia().CopyToFullMatrix3()
                I_cm = X.rotation().matrix() @ I_cm @ X.rotation().matrix().T
                m_total += m
                mc += m * com[1:]
                i_origin += I_cm[0, 0] + m * (com[1] ** 2 + com[2] ** 2)
            groups[g].mass = m_total
            groups[g].com = mc / m_total
            groups[g].inertia = i_origin - m_total * float(groups[g].com @ groups[g].com)
        self.groups = groups
        self.G = len(groups)
        # absolute angle of each group = A @ q
        self.A = np.zeros((self.G, self.nq))
        for g, grp in enumerate(groups):
            if grp.parent >= 0:
                self.A[g] = self.A[grp.parent]
            self.A[g, grp.q_index] += grp.sign
        self.path = []  # groups from the pelvis down to g
        for g, grp in enumerate(groups):
            p = [g]
            while groups[p[-1]].parent >= 0:
                p.append(groups[p[-1]].parent)
            self.path.append(p[::-1])
        self.by_name = {grp.name: g for g, grp in enumerate(groups)}
        self.mass = sum(grp.mass for grp in groups)
        self.masses = np.array([grp.mass for grp in groups])
        self.inertias = np.array([grp.inertia for grp in groups])

    # --- numbers and structure -------------------------------------------------------------
    def numbers(self) -> dict:
        """The groups' mass (G,) kg, com (G, 2) m, pitch inertia (G,) kg*m^2, joint offset (G, 2) m
        and the total mass (kg): what the step's programs take as inputs."""
        g = self.groups
        return {
            "mass": np.array([grp.mass for grp in g], float),
            "com": np.array([grp.com for grp in g], float),
            "inertia": np.array([grp.inertia for grp in g], float),
            "offset": np.array([grp.offset for grp in g], float),
            "total_mass": np.asarray(self.mass, float),
        }

    def with_numbers(self, numbers: dict) -> "PlanarBiped":
        """A shallow copy whose groups carry `numbers` (any of `numbers()`'s entries, numpy or
        JAX); the topology is shared."""
        out = copy.copy(self)
        fields = {"mass": "mass", "com": "com", "inertia": "inertia", "offset": "offset"}
        out.groups = [
            dc.replace(grp, **{f: as_number(numbers[k][g]) for k, f in fields.items() if k in numbers})
            for g, grp in enumerate(self.groups)
        ]
        if "total_mass" in numbers:
            out.mass = as_number(numbers["total_mass"])
        xp = xp_of(*numbers.values())
        out.masses = xp.stack([grp.mass for grp in out.groups]) if "mass" in numbers else self.masses
        out.inertias = xp.stack([grp.inertia for grp in out.groups]) if "inertia" in numbers else self.inertias
        return out

    def topology(self) -> tuple:
        """The tree as plain values (names, parents, joint indices, signs, A, paths): what the
        step's programs are built on."""
        g = self.groups
        return (
            tuple((grp.name, grp.parent, grp.q_index, grp.sign) for grp in g),
            self.A.tolist(),
            tuple(tuple(p) for p in self.path),
        )

    # --- kinematics -------------------------------------------------------------------------
    def frames(self, q):
        """(alpha (..., G), origins (..., G, 2), coms (..., G, 2)) for q (..., 9)."""
        xp = xp_of(q)
        q = xp.asarray(q, dtype=float)
        alpha = q @ self.A.T
        origins = [None] * self.G
        coms = [None] * self.G
        for g, grp in enumerate(self.groups):
            if grp.parent < 0:
                origins[g] = q[..., 0:2]
            else:
                origins[g] = origins[grp.parent] + rotate(alpha[..., grp.parent], grp.offset)
            coms[g] = origins[g] + rotate(alpha[..., g], grp.com)
        return alpha, xp.stack(origins, axis=-2), xp.stack(coms, axis=-2)

    def point_jacobian(self, g: int, point, origins):
        """(..., 2, 9) Jacobian of a point fixed in group g (world position `point` (..., 2))."""
        shape = point.shape[:-1]
        J = xp_of(point).zeros(shape + (2, self.nq))
        J = set_at(J, (..., 0, 0), 1.0)
        J = set_at(J, (..., 1, 1), 1.0)
        for k in self.path[g]:
            grp = self.groups[k]
            col = grp.sign * _perp(point - origins[..., k, :])
            J = add_at(J, (..., slice(None), grp.q_index), col)
        return J

    def point_bias(self, g: int, point, alpha, origins, v):
        """(..., 2) acceleration of the point at zero joint accelerations (centripetal part)."""
        omega = v @ self.A.T
        bias = 0.0
        path = self.path[g]
        for i, k in enumerate(path):
            end = point if i == len(path) - 1 else origins[..., path[i + 1], :]
            bias = bias - (omega[..., k] ** 2)[..., None] * (end - origins[..., k, :])
        return bias

    # --- dynamics ---------------------------------------------------------------------------
    def inverse_dynamics(self, q, v, a):
        """M a + C v - tau_g, shape (..., 9)."""
        xp = xp_of(q, v, a)
        alpha, origins, coms = self.frames(q)
        a = xp.asarray(a, dtype=float)
        out = 0.0
        for g, grp in enumerate(self.groups):
            J = self.point_jacobian(g, coms[..., g, :], origins)
            acc = einsum("...ij,...j->...i", J, a) + self.point_bias(g, coms[..., g, :], alpha, origins, v)
            out = out + grp.mass * einsum("...ji,...j->...i", J, acc - GRAVITY)
            out = out + grp.inertia * (a @ self.A[g])[..., None] * self.A[g]
        return out

    def mass_matrix(self, q):
        """M(q), shape (..., 9, 9)."""
        q = np.asarray(q, dtype=float)
        return self.mass_matrix_and_bias(q, np.zeros(q.shape))[0]

    def mass_matrix_and_bias(self, q, v, frames=None):
        """M(q) (..., 9, 9) and h(q, v) = C v - tau_g (..., 9), in one pass over the bodies."""
        q = np.asarray(q, dtype=float)
        alpha, origins, coms = frames if frames is not None else self.frames(q)
        M = np.zeros(q.shape[:-1] + (self.nq, self.nq))
        h = np.zeros(q.shape)
        for g, grp in enumerate(self.groups):
            J = self.point_jacobian(g, coms[..., g, :], origins)
            M += grp.mass * np.einsum("...ki,...kj->...ij", J, J)
            M += grp.inertia * np.outer(self.A[g], self.A[g])
            bias = self.point_bias(g, coms[..., g, :], alpha, origins, v)
            h += grp.mass * np.einsum("...ji,...j->...i", J, bias - GRAVITY)
        return M, h

    def subtree_rows(self, q_indices):
        """Groups whose motion a joint in q_indices moves (its subtree), and their ancestors."""
        moved = [
            g
            for g in range(self.G)
            if any(self.groups[k].q_index in q_indices and self.groups[k].parent >= 0 for k in self.path[g])
        ]
        needed = sorted({k for g in moved for k in self.path[g]})
        return moved, needed

    def mass_matrix_rows_and_bias(self, q, v, rows, subtree=None):
        """Rows `rows` of M(q) (..., r, 9) and of h(q, v) (..., r), summing only the bodies those
        joints move (the others have zero Jacobian columns there): equal to the full result's rows."""
        xp = xp_of(q, v)
        q = xp.asarray(q, dtype=float)
        moved, needed = subtree if subtree is not None else self.subtree_rows(rows)
        alpha = q @ self.A.T
        origins = xp.zeros(q.shape[:-1] + (self.G, 2))
        for g in needed:
            grp = self.groups[g]
            origins = set_at(
                origins,
                (..., g, slice(None)),
                q[..., 0:2]
                if grp.parent < 0
                else origins[..., grp.parent, :] + rotate(alpha[..., grp.parent], grp.offset),
            )
        rows = np.asarray(rows)
        Mr = 0.0
        hr = 0.0
        for g in moved:
            grp = self.groups[g]
            com = origins[..., g, :] + rotate(alpha[..., g], grp.com)
            J = self.point_jacobian(g, com, origins)
            Jr = J[..., :, rows]
            Mr = Mr + grp.mass * einsum("...ki,...kj->...ij", Jr, J)
            Mr = Mr + grp.inertia * np.outer(self.A[g, rows], self.A[g])
            bias = self.point_bias(g, com, alpha, origins, v)
            hr = hr + grp.mass * einsum("...ki,...k->...i", Jr, bias - GRAVITY)
        return Mr, hr

    def com(self, q):
        _, _, coms = self.frames(q)
        return np.einsum("g,...gi->...i", self.masses, coms) / self.mass


def groups_root_frame(plant, group: Group):
    return plant.GetBodyByName(group.name).body_frame()


def _inboard_joint(plant, body):
    for j in plant.GetJointIndices():
        joint = plant.get_joint(j)
        if joint.child_body().index() == body.index():
            return joint
    return None
