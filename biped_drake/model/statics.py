"""Static balance: the torques and foot wrenches that hold the robot still at a configuration.

Generalized-force balance at rest (v = 0):  0 = tau_g(q) + tau_s(q) + B u + sum_i J_i(q)^T F_i,
with tau_g gravity, tau_s the springs (both as generalized forces), u the joint torques and F_i
the spatial wrench of the ground on foot i at the foot frame origin, expressed in world.
"""

from __future__ import annotations

import functools

import numpy as np
from pydrake.multibody.tree import JacobianWrtVariable

from biped_drake.config import PITCH_JOINTS, BipedConfig
from biped_drake.model.springs import SpringSet, spring_generalized_force


def foot_wrench_jacobian(handles, context, leg: str) -> np.ndarray:
    """6 x nv Jacobian of the foot frame's spatial velocity (world), transpose maps wrenches."""
    plant = handles.plant
    frame = plant.GetFrameByName(f"{leg}_foot", handles.model)
    return plant.CalcJacobianSpatialVelocity(
        context, JacobianWrtVariable.kV, frame, np.zeros(3), plant.world_frame(), plant.world_frame()
    )


def actuation_matrix(handles) -> np.ndarray:
    return handles.plant.MakeActuationMatrix()


def static_feedforward(
    handles,
    q: np.ndarray,
    *,
    support_legs=("left", "right"),
    springs: SpringSet | None = None,
    wrench_weights=(1.0, 1.0, 1.0, 1.0, 1.0, 0.01),
):
    """Joint torques u (actuator order, N*m) and foot wrenches that hold q still.

    Minimises |u|^2 + sum_i |W F_i|^2 over all solutions of the balance: statics alone do not
    fix how the feet share the load, and W (weights on [mx, my, mz, fx, fy, fz], 1/m and 1)
    makes tangential forces and moments cost as much as torque while normal force is cheap,
    so the feet carry the weight without the internal push that would make them slip.
    Returns (u, {leg: F}, residual).
    """
    plant = handles.plant
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, q)
    b = -plant.CalcGravityGeneralizedForces(context)
    if springs is not None:
        b = b - spring_generalized_force(handles, q, springs)
    B = actuation_matrix(handles)
    J = [foot_wrench_jacobian(handles, context, leg) for leg in support_legs]
    w = np.asarray(wrench_weights, dtype=float)
    A = np.hstack([B] + [j.T / w[None, :] for j in J])
    x, *_ = np.linalg.lstsq(A, b, rcond=None)
    nu = B.shape[1]
    u = x[:nu]
    wrenches = {leg: x[nu + 6 * i : nu + 6 * (i + 1)] / w for i, leg in enumerate(support_legs)}
    residual = float(np.max(np.abs(A @ x - b)))
    return u, wrenches, residual


def active_leg_gravity_torque(config: BipedConfig, q_sagittal: np.ndarray, *, active_leg: str) -> dict[str, float]:
    """g_a of eq. (3)/(19): active-leg pitch torque that balances gravity, paper's sign (N*m).

    The active foot carries the whole robot (the other foot touches with zero force, as at
    posture 3); g_a = -(tau_g + J_A^T F_A) on the active joints, F_A from the base rows.
    """
    handles = _sagittal_plant(config)
    plant = handles.plant
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, q_sagittal)
    tau_g = plant.CalcGravityGeneralizedForces(context)
    J = foot_wrench_jacobian(handles, context, active_leg)
    base = slice(0, 3)  # planar joint velocities come first (the pelvis is the tree's root)
    F, *_ = np.linalg.lstsq(J[:, base].T, -tau_g[base], rcond=None)
    g = -(tau_g + J.T @ F)
    out = {}
    for j in PITCH_JOINTS:
        out[j] = float(g[plant.GetJointByName(f"{active_leg}_{j}", handles.model).velocity_start()])
    return out


@functools.lru_cache(maxsize=8)
def _sagittal_plant_cached(config_hash: str, config_yaml: str):
    from biped_drake.config import config_from_yaml
    from biped_drake.model.plant import make_biped_plant

    return make_biped_plant(config_from_yaml(config_yaml), dim="sagittal", springs="none")


def _sagittal_plant(config: BipedConfig):
    from biped_drake.config import dump_config

    handles = _sagittal_plant_cached(config.hash(), dump_config(config))
    start = handles.plant.GetJointByName("pelvis_sagittal").velocity_start()
    assert start == 0, "the planar base must own the first velocities"
    return handles
