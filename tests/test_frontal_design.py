"""The frontal design's 3D model against Drake's plant: the JAX Newton-Euler torques against
`MultibodyPlant.CalcInverseDynamics`, the closed-form leg inverse kinematics against the plant's
forward kinematics, and one instant of each phase of the 3D step (`step3d.FrontalStep`) against
eq. (2) on the plant solved exactly for the same motion."""

from __future__ import annotations

import numpy as np
import pytest
from pydrake.multibody.tree import JacobianWrtVariable, MultibodyForces

from biped_drake.choices import LEGS
from biped_drake.config import joint_damping, load_config
from biped_drake.model.plant import make_biped_plant
from biped_drake.model.springs import spring_generalized_force

jax = pytest.importorskip("jax")
import jax.numpy as jnp  # noqa: E402

from biped_drake.design.batched import exact as _jax_setup  # noqa: E402,F401 - float64 JAX
from biped_drake.design.frontal import rigid  # noqa: E402


@pytest.fixture(scope="module")
def plant3d():
    config = load_config()
    handles = make_biped_plant(config, dim="3d", springs="none")
    return config, handles, rigid.Tree.from_plant(handles)


def _random_state(handles, rng):
    """q (quaternion pelvis, position, joints), v, vdot of the 3D plant, the joints within +-0.6 rad
    and the knees bent."""
    plant = handles.plant
    q = np.zeros(plant.num_positions())
    quat = rng.normal(size=4)
    q[:4] = quat / np.linalg.norm(quat)
    q[4:7] = rng.normal(size=3) * 0.1
    jq = handles.actuated_position_indices()
    q[jq] = rng.uniform(-0.6, 0.6, size=len(jq))
    for leg in LEGS:
        q[plant.GetJointByName(f"{leg}_knee", handles.model).position_start()] = rng.uniform(0.3, 1.2)
    return q, rng.normal(size=plant.num_velocities()), rng.normal(size=plant.num_velocities())


def test_newton_euler_torques_match_the_plant(plant3d):
    """tau_j and the ground wrench the motion needs, from rigid.joint_torques, equal the plant's
    generalized forces M vdot + C v - tau_g at every joint row and at the floating base's rows
    (the pelvis's spatial force at its origin), for random states."""
    config, handles, tree = plant3d
    plant = handles.plant
    context = plant.CreateDefaultContext()
    forces = MultibodyForces(plant)
    names = handles.joint_names
    jq = np.array([plant.GetJointByName(n, handles.model).position_start() for n in names])
    jv = np.array([plant.GetJointByName(n, handles.model).velocity_start() for n in names])
    rng = np.random.default_rng(0)
    for trial in range(3):
        q, v, vdot = _random_state(handles, rng)
        plant.SetPositions(context, q)
        plant.SetVelocities(context, v)
        forces.SetZero()
        expected = plant.CalcInverseDynamics(context, vdot, forces) - plant.CalcGravityGeneralizedForces(context)
        X = plant.EvalBodyPoseInWorld(context, plant.GetBodyByName("pelvis", handles.model))
        R0, p0 = X.rotation().matrix(), X.translation()
        tau, (m_origin, f_total), _, _, _, _ = rigid.joint_torques(
            tree, jnp.asarray(R0), jnp.asarray(p0), jnp.asarray(v[:3]), jnp.asarray(vdot[:3]),
            jnp.asarray(vdot[3:6]), jnp.asarray(q[jq]), jnp.asarray(v[jv]), jnp.asarray(vdot[jv]),
        )  # fmt: skip
        tau = np.asarray(tau)
        for k, name in enumerate(names):
            assert abs(tau[k] - expected[jv[k]]) < 1e-10, (
                f"trial {trial}: {name} {tau[k]} vs the plant's {expected[jv[k]]}"
            )
        m_pelvis = np.asarray(m_origin) - np.cross(p0, np.asarray(f_total))
        np.testing.assert_allclose(m_pelvis, expected[:3], atol=1e-10, err_msg=f"trial {trial}: base moment")
        np.testing.assert_allclose(np.asarray(f_total), expected[3:6], atol=1e-10, err_msg=f"trial {trial}: base force")


def test_leg_inverse_kinematics_round_trip(plant3d):
    """For random leg angles, the plant's foot pose fed to rigid.leg_inverse gives the angles back,
    and its stretch is |hip - ankle| / (thigh + shank)."""
    _, handles, tree = plant3d
    plant = handles.plant
    context = plant.CreateDefaultContext()
    rng = np.random.default_rng(1)
    for trial in range(5):
        q, _, _ = _random_state(handles, rng)
        plant.SetPositions(context, q)
        X0 = plant.EvalBodyPoseInWorld(context, plant.GetBodyByName("pelvis", handles.model))
        for leg in LEGS:
            Xf = plant.EvalBodyPoseInWorld(context, plant.GetBodyByName(f"{leg}_foot", handles.model))
            angles, stretch = rigid.leg_inverse(
                tree, leg, jnp.asarray(X0.rotation().matrix()), jnp.asarray(X0.translation()),
                jnp.asarray(Xf.rotation().matrix()), jnp.asarray(Xf.translation()),
            )  # fmt: skip
            want = q[[plant.GetJointByName(f"{leg}_{k}", handles.model).position_start() for k in rigid.LEG_JOINTS]]
            np.testing.assert_allclose(np.asarray(angles), want, atol=1e-10, err_msg=f"trial {trial}: the {leg} leg")
            hip = X0.translation() + X0.rotation().matrix() @ tree.hip[leg]
            length = np.linalg.norm(hip - Xf.translation()) / (tree.thigh_m + tree.shank_m)
            assert abs(float(stretch) - length) < 1e-12, f"trial {trial}: the {leg} leg's stretch"


def test_pelvis_from_foot_is_the_inverse_of_the_chain(plant3d):
    """rigid.pelvis_from_foot puts the pelvis where the plant's forward kinematics from it puts the
    foot: the round trip through the plant."""
    _, handles, tree = plant3d
    plant = handles.plant
    context = plant.CreateDefaultContext()
    q, _, _ = _random_state(handles, np.random.default_rng(2))
    plant.SetPositions(context, q)
    X0 = plant.EvalBodyPoseInWorld(context, plant.GetBodyByName("pelvis", handles.model))
    for leg in LEGS:
        Xf = plant.EvalBodyPoseInWorld(context, plant.GetBodyByName(f"{leg}_foot", handles.model))
        angles = q[[plant.GetJointByName(f"{leg}_{k}", handles.model).position_start() for k in rigid.LEG_JOINTS]]
        R0, p0 = rigid.pelvis_from_foot(
            tree, leg, jnp.asarray(Xf.rotation().matrix()), jnp.asarray(Xf.translation()), jnp.asarray(angles)
        )
        np.testing.assert_allclose(
            np.asarray(R0), X0.rotation().matrix(), atol=1e-12, err_msg=f"{leg}: pelvis rotation"
        )
        np.testing.assert_allclose(np.asarray(p0), X0.translation(), atol=1e-12, err_msg=f"{leg}: pelvis position")


@pytest.fixture(scope="module")
def frontal_step(plant3d, warm_gait):
    from biped_drake.design.frontal.step3d import FrontalStep

    config, _, _ = plant3d
    return FrontalStep(config, warm_gait)


@pytest.mark.parametrize("phase, position", [("SSP", 30), ("DSP1", 60), ("DSP2", 100)])
def test_an_instant_of_the_3d_step_solves_eq_2_on_the_plant(frontal_step, phase, position):
    """At one instant of each phase (the start parameters), the 3D step's active motor torques and
    foot wrenches solve eq. (2) on the plant for the same motion: M vdot + C v - tau_g + damping +
    springs = B u + sum J_i^T F_i, the passive leg's motors off (in double support its foot's
    wrench unknown too, so the 18 rows fix u and both wrenches); in SSP the swing leg's residual is
    the plant's row at its joints."""
    fs = frontal_step
    x = jnp.asarray(_some_parameters(fs))
    idx = np.array([position])
    inputs = fs.phase_inputs(x, phase, idx)
    out = fs._instant(x, phase, *(a[0] for a in inputs))
    phases = {
        phase: {
            k: (
                tuple(np.asarray(a)[None] for a in v) if k == "pelvis" else (None if v is None else np.asarray(v)[None])
            )
            for k, v in out.items()
        }
    }
    Q, V, A = _plant_instant(fs, phases, phase)
    plant, model = fs.handles.plant, fs.handles.model
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, Q)
    plant.SetVelocities(context, V)
    forces = MultibodyForces(plant)
    names = fs.names
    jv = np.array([plant.GetJointByName(n, model).velocity_start() for n in names])
    active = "right" if phase == "DSP2" else "left"
    on = np.array([n.startswith(active) for n in names])
    b = plant.CalcInverseDynamics(context, A, forces) - plant.CalcGravityGeneralizedForces(context)
    damping = np.zeros(plant.num_velocities())
    damping[jv] = joint_damping(fs.config, on)
    b = b + damping * V - spring_generalized_force(fs.handles, Q, fs.spring_set(np.asarray(x)))
    feet = ("left",) if phase == "SSP" else LEGS
    J = {
        leg: plant.CalcJacobianSpatialVelocity(
            context, JacobianWrtVariable.kV, plant.GetFrameByName(f"{leg}_foot", model), np.zeros(3),
            plant.world_frame(), plant.world_frame(),
        )
        for leg in feet
    }  # fmt: skip
    B = plant.MakeActuationMatrix()
    M = np.hstack([B[:, on]] + [J[leg].T for leg in feet])
    rows = np.r_[np.arange(6), jv[on]] if phase == "SSP" else np.arange(plant.num_velocities())
    solution = np.linalg.solve(M[rows], b[rows])
    np.testing.assert_allclose(np.asarray(out["u"]), solution[:6], atol=1e-10, err_msg=f"{phase}: active motor torques")
    F = {leg: solution[6 + 6 * k : 12 + 6 * k] for k, leg in enumerate(feet)}
    np.testing.assert_allclose(
        np.asarray(out["F_active"]), F[active], atol=1e-10, err_msg=f"{phase}: active foot wrench"
    )
    if phase == "SSP":
        swing = jv[~on]
        residual = -(M[swing] @ solution - b[swing])  # the torque the unpowered swing joints still need
        np.testing.assert_allclose(np.asarray(out["residual"]), residual, atol=1e-10, err_msg="SSP: swing residual")
    else:
        passive = "left" if active == "right" else "right"
        np.testing.assert_allclose(
            np.asarray(out["F_passive"]), F[passive], atol=1e-10, err_msg=f"{phase}: passive foot wrench"
        )


def _some_parameters(fs, seed=0):
    """The start parameters with every block moved a little (the corrections and bumps nonzero)."""
    x = fs.initial_parameters()
    rng = np.random.default_rng(seed)
    L = fs.layout
    for block, size in ((L.ssp, 0.05), (L.dsp1, 0.05), (L.dsp2, 0.05), (L.swing, 0.02), (L.stance, 0.02), (L.t4, 0.02)):
        x[block] += rng.normal(size=x[block].shape) * size
    return x


def test_the_3d_step_is_continuous_at_t3_and_t4_and_periodic(frontal_step):
    """Eqs. (10)-(11) and periodicity by construction, checked: every joint's angle and rate where
    SSP ends equal DSP1's at t3, where DSP1 ends DSP2's at t4, and DSP2's end the step's start
    with the legs exchanged and mirrored (1e-9 rad, rad/s), for moved parameters."""
    from biped_drake.design.frontal.step3d import mirrored

    fs = frontal_step
    x = jnp.asarray(_some_parameters(fs, seed=1))
    ends = {}
    for phase in ("SSP", "DSP1", "DSP2"):
        n = len(fs.phase_index[phase])
        out = fs.phase_outputs(x, phase, np.array([0, n - 1]))
        ends[phase] = (np.asarray(out["q"]), np.asarray(out["dq"]))
    left, right = fs.cols["left"], fs.cols["right"]
    for a, b, where in (("SSP", "DSP1", "t3"), ("DSP1", "DSP2", "t4")):
        for k, what in enumerate(("angle", "rate")):
            gap = np.abs(ends[a][k][1] - ends[b][k][0])
            worst = int(np.argmax(gap))
            assert gap[worst] < 1e-9, f"{where}: {fs.names[worst]} {what} jumps by {gap[worst]:.3g}"
    for k, what in enumerate(("angle", "rate")):
        start, end = ends["SSP"][k][0], ends["DSP2"][k][1]
        swapped = np.empty_like(start)
        swapped[left], swapped[right] = mirrored(end[right]), mirrored(end[left])
        gap = np.abs(swapped - start)
        worst = int(np.argmax(gap))
        assert gap[worst] < 1e-9, f"periodicity: {fs.names[worst]} {what} off by {gap[worst]:.3g}"


def _plant_instant(fs, phases, phase):
    """(q, v, vdot) of the plant at the one instant of `phases[phase]` (`FrontalStep.plant_motion`'s rule)."""
    from pydrake.math import RotationMatrix

    plant, model = fs.handles.plant, fs.handles.model
    out = phases[phase]
    R, p, w, dp, dw, ddp = (a[0] for a in out["pelvis"])
    q = np.zeros(plant.num_positions())
    v = np.zeros(plant.num_velocities())
    a = np.zeros(plant.num_velocities())
    quat = RotationMatrix(R).ToQuaternion()
    q[:4], q[4:7] = [quat.w(), quat.x(), quat.y(), quat.z()], p
    v[:3], v[3:6], a[:3], a[3:6] = w, dp, dw, ddp
    for k, n in enumerate(fs.names):
        j = plant.GetJointByName(n, model)
        q[j.position_start()] = out["q"][0][k]
        v[j.velocity_start()] = out["dq"][0][k]
        a[j.velocity_start()] = out["ddq"][0][k]
    return q, v, a
