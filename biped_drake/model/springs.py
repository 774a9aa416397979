"""Joint springs: the linear law of eq. (2), the composite law of eq. (18), sizing by eq. (19).

Sign: the paper writes the spring term on the left of eq. (2), tau_k = k (theta - rest); the
generalized force the spring applies to the joint is its negative. Every function here returns
tau_k (the paper's sign) unless its name says `generalized_force`.

The appended spring of eq. (18) engages on one side of its activation angle:
  side = +1:  tau_k = k (q - rest) + k' (q - q_act)   if q > q_act     (eq. 18 as printed)
  side = -1:  tau_k = k (q - rest) + k' (q - q_act)   if q < q_act     (same law, joint axis reversed)
Both legs carry the same springs: a spring is a part of the joint, whichever leg is active. The
roll and yaw joints' axes point the same way on both legs, so a rest angle that turns the left leg
outward turns the right leg inward: their rest angles are given for the left leg and mirrored
(negated) on the right (`rest_angle`), as the mirrored step needs.
"""

from __future__ import annotations

import dataclasses as dc
import math

import numpy as np
from pydrake.systems.framework import BasicVector

from biped_drake.choices import FRONTAL_JOINTS, joint_kind
from biped_drake.model.leaf import PyLeafSystem


class SpringSizingError(ValueError):
    """Eq. (19) gives no usable appended spring (the load does not match the activation side)."""


@dc.dataclass
class AppendedSpring:
    """The appended spring of one pitch joint (eq. 18)."""

    k_prime_Nm_per_rad: float  # N*m/rad
    activation_rad: float  # rad, q_act
    side: int  # +1 engages above q_act, -1 below


@dc.dataclass
class SpringSet:
    """Resolved springs, by joint type (both legs equal). Angles in rad, stiffness in N*m/rad."""

    mode: str
    stiffness: dict[str, float]
    rest_rad: dict[str, float]
    appended: dict[str, AppendedSpring] = dc.field(default_factory=dict)

    def removed(self) -> "SpringSet":
        """The same joints with no springs (mode none, K = 0; rest angles kept for reference)."""
        return SpringSet("none", {j: 0.0 for j in self.stiffness}, dict(self.rest_rad), {})

    def as_summary(self) -> dict:
        out = {
            "mode": self.mode,
            "stiffness_Nm_per_rad": {j: float(k) for j, k in self.stiffness.items()},
            "rest_angles_deg": {j: math.degrees(a) for j, a in self.rest_rad.items()},
        }
        if self.appended:
            out["appended"] = {
                j: {
                    "k_prime_Nm_per_rad": a.k_prime_Nm_per_rad,
                    "activation_angle_deg": math.degrees(a.activation_rad),
                    "side": a.side,
                }
                for j, a in self.appended.items()
            }
        return out


MIRRORED_KINDS = FRONTAL_JOINTS  # rest angle negated on the right leg


def rest_sign(joint: str) -> float:
    """-1 for the right leg's roll and yaw joints (their rest angle is the left leg's mirrored),
    else +1; a kind alone is the left leg's."""
    return -1.0 if joint.startswith("right_") and joint_kind(joint) in MIRRORED_KINDS else 1.0


def rest_angle(joint: str, springs: SpringSet) -> float:
    """The rest angle (rad) of a joint (`left_hip_roll`) or of a kind (the left leg's): the kind's
    rest angle times `rest_sign`."""
    return rest_sign(joint) * springs.rest_rad[joint_kind(joint)]


def spring_torque(joint: str, q: np.ndarray | float, springs: SpringSet):
    """tau_k of eq. (2)/(18) for a joint (`left_knee`) or a joint type (`knee`: the left leg's
    rest angle) at angle(s) q (rad), N*m. Works on arrays."""
    if springs.mode == "none":
        return 0.0 * q
    kind = joint_kind(joint)
    tau = springs.stiffness[kind] * (q - rest_angle(joint, springs))
    a = springs.appended.get(kind)
    if springs.mode == "composite" and a is not None:
        engaged = np.maximum(0.0, a.side * (q - a.activation_rad))
        tau = tau + a.k_prime_Nm_per_rad * a.side * engaged
    return tau


def spring_potential(joint: str, q: np.ndarray | float, springs: SpringSet):
    """Elastic energy stored at angle(s) q, J: the integral of tau_k (for energy checks)."""
    if springs.mode == "none":
        return 0.0 * q
    kind = joint_kind(joint)
    v = 0.5 * springs.stiffness[kind] * (q - rest_angle(joint, springs)) ** 2
    a = springs.appended.get(kind)
    if springs.mode == "composite" and a is not None:
        v = v + 0.5 * a.k_prime_Nm_per_rad * np.maximum(0.0, a.side * (q - a.activation_rad)) ** 2
    return v


def spring_generalized_force(handles, q: np.ndarray, springs: SpringSet, *, joints=None) -> np.ndarray:
    """Generalized force (-tau_k at each joint's velocity index) of all springs, size nv."""
    plant = handles.plant
    out = np.zeros(plant.num_velocities())
    for name in joints if joints is not None else handles.joint_names:
        joint = plant.GetJointByName(name, handles.model)
        out[joint.velocity_start()] = -spring_torque(name, q[joint.position_start()], springs)
    return out


class CompositeSpring(PyLeafSystem):
    """Eq. (18) spring torques as a generalized force for the plant.

    Input  `plant_state` [q; v] of the plant.
    Output `generalized_force` (size nv, N*m): -tau_k(q_j) at each listed joint, zero elsewhere.
    Stateless: the torque depends on the present joint angles only.
    """

    def __init__(self, plant, model, springs: SpringSet, *, joints: list[str]):
        super().__init__()
        self._nq = plant.num_positions()
        self._nv = plant.num_velocities()
        self._q_index = np.array([plant.GetJointByName(n, model).position_start() for n in joints], dtype=int)
        self._v_index = np.array([plant.GetJointByName(n, model).velocity_start() for n in joints], dtype=int)
        kinds = [joint_kind(n) for n in joints]
        self._k = np.array([springs.stiffness[j] for j in kinds])
        self._rest = np.array([rest_angle(n, springs) for n in joints])
        app = [springs.appended.get(j) for j in kinds] if springs.mode == "composite" else [None] * len(kinds)
        self._kp = np.array([a.k_prime_Nm_per_rad if a else 0.0 for a in app])
        self._act = np.array([a.activation_rad if a else 0.0 for a in app])
        self._side = np.array([a.side if a else 1 for a in app], dtype=float)
        self.joints = list(joints)
        self.DeclareVectorInputPort("plant_state", self._nq + self._nv)
        self.DeclareVectorOutputPort("generalized_force", self._nv, self._calc)

    def torques(self, q_joints: np.ndarray) -> np.ndarray:
        """tau_k of eq. (18) for this system's joints, N*m."""
        engaged = np.maximum(0.0, self._side * (q_joints - self._act))
        return self._k * (q_joints - self._rest) + self._kp * self._side * engaged

    def _calc(self, context, output: BasicVector) -> None:
        x = self.get_input_port().Eval(context)
        tau = np.zeros(self._nv)
        tau[self._v_index] = -self.torques(x[self._q_index])
        output.SetFromVector(tau)
