"""Sagittal dynamics of the biped (eq. 2) from the same URDF, in float and AutoDiffXd.

The sagittal MultibodyPlant (pelvis on a planar joint, 6 pitch joints) gives
  M(q) a + C(q, v) v - tau_g(q)  (inverse dynamics),
and this module adds the terms of eq. (2) with the spring constants as arguments, so that an
optimizer can treat them as decision variables:
  r(q, v, a, u, F; k, rest) = M a + C v - tau_g + tau_k(q; k, rest) + b v - B u - sum_i J_i^T F_i
r = 0 is eq. (2) (with the actuated / unactuated split of eqs. 3-4). F_i = (m_x, f_y, f_z) is the
ground wrench on foot i at its ankle point (the foot frame origin), in world coordinates.
The paper's operators map onto it: Gamma_SSP is r = 0 on the passive rows with F_P = 0,
integrated forward; Gamma_DSP is the closed chain (both feet fixed); Gamma_fP and Gamma_fA
(eqs. 7 and 9) are the wrenches that solve the unactuated and the base rows.
"""

from __future__ import annotations

import dataclasses as dc
from copy import deepcopy

import numpy as np
from pydrake.autodiffutils import AutoDiffXd
from pydrake.multibody.math import SpatialForce_
from pydrake.multibody.tree import JacobianWrtVariable, MultibodyForces_

from biped_drake.choices import joint_kind
from biped_drake.config import LEGS, BipedConfig
from biped_drake.model.plant import make_biped_plant
from biped_drake.model.springs import rest_sign

SAGITTAL_JOINTS = tuple(f"{leg}_{j}" for leg in LEGS for j in ("hip_pitch", "knee", "ankle_pitch"))


@dc.dataclass
class _Impl:
    plant: object
    context: object
    forces: object
    feet: dict
    foot_frames: dict


class SagittalDynamics:
    """Eq. (2) residual, foot kinematics and contact geometry for the sagittal model."""

    def __init__(self, config: BipedConfig):
        c = deepcopy(config)
        c.robot.joint_damping_Nms_per_rad = 0.0  # damping enters the residual explicitly
        self.config = config
        self.handles = make_biped_plant(c, dim="sagittal", springs="none")
        plant = self.handles.plant
        self.nq = plant.num_positions()
        self.nv = plant.num_velocities()
        self.damping = config.robot.joint_damping_Nms_per_rad
        self.joint_names = list(self.handles.joint_names)  # actuator order
        self.q_index = {n: plant.GetJointByName(n).position_start() for n in self.joint_names}
        self.v_index = {n: plant.GetJointByName(n).velocity_start() for n in self.joint_names}
        self.base_q = plant.GetJointByName("pelvis_sagittal").position_start()
        assert self.base_q == 0 and plant.GetJointByName("pelvis_sagittal").velocity_start() == 0
        self.B = plant.MakeActuationMatrix()
        self.kinds = [joint_kind(n) for n in self.joint_names]
        foot = config.foot
        self.ankle_height = foot.ankle_height_m
        self.foot_half_length = foot.length_m / 2
        # sole end points (heel, toe) in the foot frame, lowest points of the contact spheres
        self.sole_points = np.array(
            [[0.0, -foot.length_m / 2, -foot.ankle_height_m], [0.0, foot.length_m / 2, -foot.ankle_height_m]]
        ).T
        self._impl = {float: self._make(plant), AutoDiffXd: self._make(plant.ToAutoDiffXd())}
        self.mass = plant.CalcTotalMass(plant.CreateDefaultContext())

    def _make(self, plant) -> _Impl:
        context = plant.CreateDefaultContext()
        T = float if plant is self.handles.plant else AutoDiffXd
        return _Impl(
            plant,
            context,
            MultibodyForces_[T](plant),
            {leg: plant.GetBodyByName(f"{leg}_foot") for leg in LEGS},
            {leg: plant.GetFrameByName(f"{leg}_foot") for leg in LEGS},
        )

    def _impl_for(self, x) -> _Impl:
        return self._impl[AutoDiffXd if _is_autodiff(x) else float]

    # --- springs and damping (eq. 2 and 18) -------------------------------------------------
    def spring_torque(self, q, k: dict, rest: dict, appended: dict | None = None):
        """tau_k per actuated joint (paper's sign), actuator order; k, rest by joint type (the roll and
        yaw rest angles the left leg's, mirrored on the right: `springs.rest_angle`)."""
        out = []
        for name, kind in zip(self.joint_names, self.kinds):
            qi = q[self.q_index[name]]
            tau = k[kind] * (qi - rest_sign(name) * rest[kind])
            if appended and kind in appended:
                a = appended[kind]
                d = a.side * (qi - a.activation_rad)
                if (d.value() if isinstance(d, AutoDiffXd) else d) > 0:
                    tau = tau + a.k_prime_Nm_per_rad * a.side * d
            out.append(tau)
        return np.array(out)

    # --- eq. (2) ----------------------------------------------------------------------------
    def residual(self, q, v, a, u, wrenches: dict, k: dict, rest: dict, appended=None, damping=None):
        """Generalized-force residual of eq. (2), size nv (zero on a consistent motion).

        u: joint torques in actuator order (size 6); wrenches: leg -> (m_x, f_y, f_z);
        damping: per joint in actuator order, N*m*s/rad (default the config's mechanical one).
        """
        is_ad = any(_is_autodiff(x) for x in (q, v, a, u, *wrenches.values(), list(k.values())))
        T = AutoDiffXd if is_ad else float
        impl = self._impl[T]
        plant, context, forces = impl.plant, impl.context, impl.forces
        plant.SetPositions(context, _as(T, q))
        plant.SetVelocities(context, _as(T, v))
        forces.SetZero()
        plant.CalcForceElementsContribution(context, forces)  # gravity
        for leg, w in wrenches.items():
            w = _as(T, w)
            zero = 0.0 * w[0]
            F = SpatialForce_[T](np.array([w[0], zero, zero]), np.array([zero, w[1], w[2]]))
            impl.feet[leg].AddInForce(context, np.zeros(3), F, plant.world_frame(), forces)
        tau_id = plant.CalcInverseDynamics(context, _as(T, a), forces)
        b = self.damping if damping is None else damping
        tau_joint = (
            self.spring_torque(q, k, rest, appended) + b * np.array([v[self.v_index[n]] for n in self.joint_names]) - u
        )
        return tau_id + self.B @ tau_joint

    # --- kinematics -------------------------------------------------------------------------
    def foot_pose(self, q, leg: str):
        """(y, z, pitch) of the foot frame (ankle point) in world, m and rad."""
        impl = self._impl_for(q)
        plant, context = impl.plant, impl.context
        plant.SetPositions(context, q)
        X = plant.CalcRelativeTransform(context, plant.world_frame(), impl.foot_frames[leg])
        p = X.translation()
        R = X.rotation().matrix()
        # rotation about x: R = [[1,0,0],[0,c,-s],[0,s,c]]; small-angle-safe atan2 is not
        # AutoDiff-friendly here, so return sin(pitch) which is zero exactly when flat
        return np.array([p[1], p[2], R[2, 1]])

    def foot_motion(self, q, v, a, leg: str):
        """Foot frame (ankle point) pitch rate, y and z velocity, and the same accelerations."""
        T = AutoDiffXd if any(_is_autodiff(x) for x in (q, v, a)) else float
        impl = self._impl[T]
        plant, context = impl.plant, impl.context
        plant.SetPositions(context, _as(T, q))
        plant.SetVelocities(context, _as(T, v))
        frame, world = impl.foot_frames[leg], plant.world_frame()
        J = plant.CalcJacobianSpatialVelocity(context, JacobianWrtVariable.kV, frame, np.zeros(3), world, world)
        bias = plant.CalcBiasSpatialAcceleration(context, JacobianWrtVariable.kV, frame, np.zeros(3), world, world)
        rows = [0, 4, 5]
        vel = (J @ _as(T, v))[rows]
        acc = (J @ _as(T, a))[rows] + np.concatenate([bias.rotational(), bias.translational()])[rows]
        return np.concatenate([vel, acc])

    def foot_jacobian(self, q, leg: str):
        """3 x nv map from v to the foot's (pitch rate, y velocity, z velocity)."""
        T = AutoDiffXd if _is_autodiff(q) else float
        impl = self._impl[T]
        plant, context = impl.plant, impl.context
        plant.SetPositions(context, _as(T, q))
        world = plant.world_frame()
        J = plant.CalcJacobianSpatialVelocity(
            context, JacobianWrtVariable.kV, impl.foot_frames[leg], np.zeros(3), world, world
        )
        return J[[0, 4, 5], :]

    def sole_heights(self, q, leg: str):
        """World z of the heel and toe of `leg`'s sole, m."""
        impl = self._impl_for(q)
        plant, context = impl.plant, impl.context
        plant.SetPositions(context, q)
        p = plant.CalcPointsPositions(context, impl.foot_frames[leg], self.sole_points, plant.world_frame())
        return p[2, :]

    def com(self, q):
        impl = self._impl_for(q)
        impl.plant.SetPositions(impl.context, q)
        return impl.plant.CalcCenterOfMassPositionInWorld(impl.context)

    # --- helpers ----------------------------------------------------------------------------
    def mirror(self, q):
        """Positions with the legs exchanged (the base is unchanged)."""
        return self._swap_legs(q, self.q_index)

    def mirror_v(self, v):
        """Velocities with the legs exchanged."""
        return self._swap_legs(v, self.v_index)

    @staticmethod
    def _swap_legs(x, index):
        out = np.array(x, copy=True)
        for j in ("hip_pitch", "knee", "ankle_pitch"):
            out[index[f"left_{j}"]], out[index[f"right_{j}"]] = x[index[f"right_{j}"]], x[index[f"left_{j}"]]
        return out

    def leg_joint_indices(self, leg: str) -> list[int]:
        """Indices into the actuator order of `leg`'s joints."""
        return [i for i, n in enumerate(self.joint_names) if n.startswith(leg + "_")]


def _is_autodiff(x) -> bool:
    arr = np.asarray(x)
    return arr.dtype == object and arr.size > 0 and any(isinstance(e, AutoDiffXd) for e in arr.ravel())


def _as(T, x):
    arr = np.asarray(x)
    if T is float:
        return arr.astype(float)
    return np.array(
        [e if isinstance(e, AutoDiffXd) else AutoDiffXd(float(e)) for e in arr.ravel()], dtype=object
    ).reshape(arr.shape)
