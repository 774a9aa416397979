"""Eq. (18) composite spring, eq. (19) sizing, and energy conservation on the springs."""

import numpy as np
import pytest
from pydrake.systems.analysis import ResetIntegratorFromFlags, Simulator
from pydrake.systems.framework import DiagramBuilder

from biped_drake.choices import joint_kind
from biped_drake.config import PITCH_JOINTS
from biped_drake.model.plant import AddBipedMultibody
from biped_drake.model.spring_sizing import resolve_spring_set
from biped_drake.model.springs import AppendedSpring, SpringSet, spring_potential, spring_torque
from biped_drake.model.statics import foot_wrench_jacobian

K, REST, KP, ACT = 2.0, 0.1, 5.0, 0.3


def one_joint_springs(side=1):
    return SpringSet(
        mode="composite",
        stiffness={"knee": K},
        rest_rad={"knee": REST},
        appended={"knee": AppendedSpring(KP, ACT, side)},
    )


@pytest.mark.parametrize(
    "q, expected",
    [
        (0.2, K * (0.2 - REST)),  # linear branch, q <= q_act
        (0.3, K * (0.3 - REST)),  # at the activation angle
        (0.5, K * (0.5 - REST) + KP * (0.5 - ACT)),  # appended spring engaged
        (-0.4, K * (-0.4 - REST)),
    ],
)
def test_eq18_hand_computed_points(q, expected):
    assert spring_torque("knee", q, one_joint_springs()) == pytest.approx(expected, abs=1e-15)


def test_eq18_reversed_side_engages_below():
    s = one_joint_springs(side=-1)
    assert spring_torque("knee", 0.5, s) == pytest.approx(K * (0.5 - REST), abs=1e-15)
    assert spring_torque("knee", 0.1, s) == pytest.approx(K * (0.1 - REST) + KP * (0.1 - ACT), abs=1e-15)


def test_eq18_continuous_at_activation_angle():
    s = one_joint_springs()
    eps = 1e-9
    jump = spring_torque("knee", ACT + eps, s) - spring_torque("knee", ACT - eps, s)
    assert abs(jump) < 1e-7, f"torque jumps by {jump} N*m at the activation angle"
    slope_above = (spring_torque("knee", ACT + 2e-6, s) - spring_torque("knee", ACT + 1e-6, s)) / 1e-6
    assert slope_above == pytest.approx(K + KP, rel=1e-6)


def composite_diagram(config, springs, dim="sagittal", time_step=None):
    builder = DiagramBuilder()
    handles = AddBipedMultibody(builder, config, dim=dim, springs="composite", spring_set=springs, time_step=time_step)
    return builder, handles


def test_composite_spring_system_output_matches_the_law(config, postures):
    springs = resolve_spring_set(config, postures, mode="composite")
    builder = DiagramBuilder()
    handles = AddBipedMultibody(builder, config, dim="sagittal", springs="composite", spring_set=springs)
    system = handles.composite_spring
    context = system.CreateDefaultContext()
    plant = handles.plant
    rng = np.random.default_rng(0)
    x = rng.uniform(-0.8, 0.8, plant.num_positions() + plant.num_velocities())
    system.get_input_port().FixValue(context, x)
    out = system.get_output_port().Eval(context)
    for name in handles.joint_names:
        joint = plant.GetJointByName(name, handles.model)
        kind = joint_kind(name)
        expected = -spring_torque(kind, x[joint.position_start()], springs) if kind in PITCH_JOINTS else 0.0
        assert out[joint.velocity_start()] == pytest.approx(expected, abs=1e-14), name


def test_eq19_composite_springs_hold_posture_3_alone(config, postures):
    """Second path: plant gravity + the CompositeSpring output, active foot wrench from the base rows."""
    springs = resolve_spring_set(config, postures, mode="composite")
    _, handles = composite_diagram(config, springs)
    plant = handles.plant
    context = plant.CreateDefaultContext()
    q3 = postures.q_sagittal(3)
    plant.SetPositions(context, q3)
    spring_context = handles.composite_spring.CreateDefaultContext()
    handles.composite_spring.get_input_port().FixValue(
        spring_context, np.concatenate([q3, np.zeros(plant.num_velocities())])
    )
    tau_spring = handles.composite_spring.get_output_port().Eval(spring_context)
    tau = plant.CalcGravityGeneralizedForces(context) + tau_spring
    J = foot_wrench_jacobian(handles, context, "left")
    F, *_ = np.linalg.lstsq(J[:, :3].T, -tau[:3], rcond=None)
    residual = tau + J.T @ F
    for j in PITCH_JOINTS:
        v = plant.GetJointByName(f"left_{j}", handles.model).velocity_start()
        assert abs(residual[v]) < 1e-9, f"left_{j}: {residual[v]:.3e} N*m left for the motor at posture 3"
    for j, a in springs.appended.items():
        assert a.k_prime_Nm_per_rad > 0, j
        assert a.side * (postures.active_angle(3, j) - a.activation_rad) > 0, f"{j}: not engaged at posture 3"


def swing_energy(config, springs_mode, springs, start, duration=2.0):
    """Fixed pelvis, no gravity, no damping: every joint starts at its spring's rest angle but
    those in `start` (rad); the legs swing on their springs only, inside their joint limits
    (a limit would dissipate). Dormand-Prince RK5, accuracy 1e-9."""
    config.robot.joint_damping_Nms_per_rad = 0.0
    builder = DiagramBuilder()
    handles = AddBipedMultibody(
        builder, config, dim="fixed", springs=springs_mode, spring_set=springs, time_step=0.0, pelvis_height_m=1.0
    )  # feet far above the floor
    plant = handles.plant
    plant.mutable_gravity_field().set_gravity_vector([0, 0, 0])
    diagram = builder.Build()
    simulator = Simulator(diagram)
    ResetIntegratorFromFlags(simulator, "runge_kutta5", 0.01)
    simulator.get_mutable_integrator().set_target_accuracy(1e-9)
    context = simulator.get_mutable_context()
    pc = plant.GetMyContextFromRoot(context)
    for name in handles.joint_names:
        kind = joint_kind(name)
        plant.GetJointByName(name, handles.model).set_angle(pc, start.get(name, springs.rest_rad[kind]))

    def energy():
        q = plant.GetPositions(pc)
        e = plant.CalcKineticEnergy(pc)
        for name in handles.joint_names:
            joint = plant.GetJointByName(name, handles.model)
            kind = joint_kind(name)
            e += spring_potential(kind, q[joint.position_start()], springs)
        return e

    e0 = energy()
    angles = []
    lower, upper = plant.GetPositionLowerLimits(), plant.GetPositionUpperLimits()
    for t in np.linspace(0.05, duration, 40):
        simulator.AdvanceTo(t)
        angles.append(plant.GetJointByName("left_knee", handles.model).get_angle(pc))
        q = plant.GetPositions(pc)
        assert np.all(q > lower) and np.all(q < upper), f"t = {t:.2f} s: a joint reached its limit"
        rel = abs(energy() - e0) / e0
        assert rel < 1e-4, f"t = {t:.2f} s: energy drifted by {rel:.2e} (relative)"
    return e0, np.array(angles)


def test_linear_springs_conserve_energy(config):
    from copy import deepcopy

    c = deepcopy(config)
    springs = resolve_spring_set(c, mode="linear")
    r = springs.rest_rad
    start = {
        "left_hip_pitch": r["hip_pitch"] + 0.3,
        "left_knee": r["knee"] - 0.3,
        "left_ankle_pitch": r["ankle_pitch"] + 0.2,
        "left_hip_roll": 0.1,
    }
    # 1 s: at 1.15 s this swing's left foot strikes the right leg (a collision, which dissipates)
    e0, angles = swing_energy(c, "linear", springs, start, duration=1.0)
    assert e0 > 1e-3 and np.ptp(angles) > 0.2, "the leg must actually swing"


def test_composite_springs_conserve_energy_through_activation(config, postures):
    from copy import deepcopy

    c = deepcopy(config)
    springs = resolve_spring_set(c, postures, mode="composite")
    a = springs.appended
    knee_act = a["knee"].activation_rad
    # start each pitch joint 0.15 rad on the idle side of its activation angle
    start = {f"{leg}_{j}": a[j].activation_rad - a[j].side * 0.15 for j in PITCH_JOINTS for leg in ("left", "right")}
    e0, angles = swing_energy(c, "composite", springs, start)
    side = springs.appended["knee"].side
    assert np.any(side * (angles - knee_act) > 0) and np.any(side * (angles - knee_act) < 0), (
        "the knee must cross its activation angle during the swing"
    )


def test_k_prime_bound_is_the_motor_torque_over_the_stance_travel(config, postures):
    """k'_max (spring_sizing.k_prime_upper_bounds): an appended spring activated at posture 1's
    angle and pushed to posture 3's by the stance joint gives exactly the motor's torque limit
    (eq. 18 through spring_torque, k = 0), and the composite shooting's bounds carry it."""
    from biped_drake.design.optimizer.bounds import bounds
    from biped_drake.design.optimizer.step_models import StepModels
    from biped_drake.model.spring_sizing import k_prime_upper_bounds, with_appended_springs

    limit = config.motor.torque_limit_Nm
    k_max = k_prime_upper_bounds(config, postures)
    for j in PITCH_JOINTS:
        q1, q3 = postures.active_angle(1, j), postures.active_angle(3, j)
        side = 1 if q3 > q1 else -1
        s = SpringSet("composite", {j: 0.0}, {j: 0.0}, {j: AppendedSpring(k_max[j], q1, side)})
        tau = spring_torque(j, q3, s)
        assert abs(tau) == pytest.approx(limit, rel=1e-12), (
            f"{j}: |tau'| = {abs(tau):.6g} N*m at posture 3, not {limit}"
        )
    models = StepModels(config)
    composite = with_appended_springs(config, models.springs("linear"), models.postures)
    st = models.shooting(composite, (0.5, 0.5, 0.5), free_rest_angles=True, free_k_prime=True, free_activation=True)
    lo, hi = bounds(st)
    for i, j in enumerate(PITCH_JOINTS):
        assert lo[st.layout.k_prime][i] == 0.0, f"{j}: k' lower bound {lo[st.layout.k_prime][i]}"
        assert hi[st.layout.k_prime][i] == pytest.approx(k_max[j], rel=1e-12), f"{j}: k' upper bound"
