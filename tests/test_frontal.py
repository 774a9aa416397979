"""The 3D gait (frontal.build_gait_3d): sway kinematics on the 3D plant, and a powered 3D step."""

import numpy as np
import pytest

from biped_drake.config import LEGS
from biped_drake.design.frontal.builder import sway
from biped_drake.gait import JOINT_ORDER
from biped_drake.model.plant import make_biped_plant


@pytest.fixture(scope="module")
def gait(warm_gait):
    """The default step (the committed warm start: `optimize`'s answer from the default guess)."""
    return warm_gait


@pytest.fixture(scope="module")
def gait3d(default_gait3d):
    """The Gait3D that `frontal` and `compare --dim 3d` build by default (conftest)."""
    return default_gait3d


@pytest.fixture(scope="module")
def walked_gait3d(gait3d):
    return gait3d


def test_sway_profile_is_smooth_and_periodic(gait):
    d, dd, ddd = sway(gait.time, gait.phase, gait.phase_times, 0.05)
    assert np.allclose(d[gait.phase == 0], -0.05), "SSP: pelvis over the left foot"
    assert abs(d[-1] - 0.05) < 1e-12 and abs(dd[-1]) < 1e-12 and abs(ddd[-1]) < 1e-12, (
        "t5: over the right foot, at rest"
    )
    t3 = gait.phase_slice(1)[0]
    assert abs(dd[t3]) < 1e-12 and abs(ddd[t3]) < 1e-12, "t3: the sway starts from rest"


def test_feet_keep_the_sagittal_poses_on_their_tracks_and_pitch_joints_stay_close(gait, ik_path_gait3d, config):
    """The IK path (passive_swing "kinematics"; the default relaxes the swing leg from it), every
    sample, both feet: the sagittal gait's foot pose (flat on the floor, or the swing's height and
    pitch) moved onto its track sideways: no twist about the vertical, no slide forward; the pitch
    joints depart from the sagittal gait's by a second-order amount only."""
    gait3d = ik_path_gait3d
    from biped_drake.gait import initial_positions

    h = make_biped_plant(config, dim="3d", springs="none")
    plant = h.plant
    ctx = plant.CreateDefaultContext()
    frames = {leg: plant.GetFrameByName(f"{leg}_foot", h.model) for leg in LEGS}
    track = {"left": -0.045, "right": 0.045}
    for i in range(0, len(gait.time), 7):
        plant.SetPositions(ctx, initial_positions(h, gait, i))
        flat = {leg: plant.CalcRelativeTransform(ctx, plant.world_frame(), frames[leg]) for leg in LEGS}
        plant.SetPositions(ctx, gait3d.q[i])
        for leg in LEGS:
            X = plant.CalcRelativeTransform(ctx, plant.world_frame(), frames[leg])
            turn = float(np.linalg.norm(X.rotation().matrix() - flat[leg].rotation().matrix()))
            assert turn < 1e-9, f"sample {i} ({leg}): sole turned {turn:.2e} from the sagittal pose (twist or tilt)"
            assert abs(X.translation()[0] - track[leg]) < 1e-9, f"sample {i}: {leg} foot off its track sideways"
            gap = np.abs(X.translation()[1:] - flat[leg].translation()[1:])
            assert np.max(gap) < 1e-9, f"sample {i}: {leg} foot off its sagittal position (y, z) by {np.max(gap):.2e} m"
    names = list(gait3d.joint_names)
    roll = np.degrees(gait3d.joints[:, names.index("left_hip_roll")])
    # the roll axes tilt with the pelvis's pitch: the pitch (and yaw) joints correct by a
    # second-order amount, below max roll x max pelvis pitch (rad)
    bound = np.degrees(np.radians(np.max(np.abs(roll))) * np.max(np.abs(gait.q[:, 2])))
    for k, n in enumerate(JOINT_ORDER):
        d = np.degrees(np.abs(gait3d.joints[:, names.index(n)] - gait.q[:, 3 + k]))
        assert d.max() <= bound, f"{n}: 3D angle departs {d.max():.3g} deg from the sagittal gait (bound {bound:.3g})"
    assert 10 < np.max(np.abs(roll)) < 25, f"hip roll {np.max(np.abs(roll)):.1f} deg for a 5 cm sway"


@pytest.mark.parametrize("steps", [2, 10])
def test_semi_active_3d_walk(gait, walked_gait3d, config, steps):
    """Semi-active steps on the 12-DOF plant: no fall, forward travel, ZMP inside the soles' 2D
    polygon; over the 10 steps of the acceptance run, little drift sideways or in heading (the
    heading swings within a step: -3 deg after two, README)."""
    from biped_drake.analysis.walk import run_walking

    walk = run_walking(gait, config, mode="semi-active", dim="3d", steps=steps, gait3d=walked_gait3d)
    m = walk.metrics
    assert not walk.run.fell, f"semi-active 3D walk fell: {walk.run.fall}"
    least = {2: 1.7, 10: 9.0}[steps]  # pelvis advances per step; 10 steps: the pelvis travel >= 9 of them
    assert m.distance_m > least * config.timing.pelvis_advance_m, f"travelled {m.distance_m:.3f} m in {steps} steps"
    assert m.zmp_inside_fraction == 1.0, (
        f"ZMP outside the 2D polygon in {100 * (1 - m.zmp_inside_fraction):.2f} % of samples (min margin {m.min_zmp_margin_m:.4f} m)"
    )
    if steps == 10:
        assert abs(m.heading_change_deg) < 2.0 and abs(m.lateral_drift_m) < 0.01, (
            f"heading {m.heading_change_deg:.2f} deg, lateral drift {m.lateral_drift_m:.4f} m after 10 steps"
        )


def test_lateral_com_path_keeps_the_zmp_between_the_feet(gait, config):
    """The QP's path: at rest at +-reach at t3 and t5, within +-reach, and its sideways ZMP
    (x - z/g x'') inside the load-share band at every DSP instant outside the hand-over window."""
    from biped_drake.design.frontal.builder import foot_track_m, lateral_com_path

    reach, z = 0.027, 0.15
    handover = config.controller.handover_fraction_of_cycle * gait.step_duration
    times, xc, lo, hi = lateral_com_path(
        gait, reach, config.foot.width_m / 2, foot_track_m(config), z, handover_s=handover
    )
    assert abs(xc[0] + reach) < 1e-6 and abs(xc[-1] - reach) < 1e-6, f"ends {xc[0]:.4f}, {xc[-1]:.4f}"
    assert np.max(np.abs(xc)) <= reach + 1e-6, "the path goes further out than in single support"
    idx = np.flatnonzero(gait.phase > 0)
    acc = np.gradient(np.gradient(xc, times), times)
    t4 = gait.phase_times[2]
    for j, i in enumerate(idx):
        t = gait.time[i]
        k = int(np.searchsorted(times, t))
        if abs(t - t4) < 0.5 * handover or k in (0, len(times) - 1):
            continue
        zmp = xc[k] - z / 9.81 * acc[k]
        assert lo[j] - 2e-4 <= zmp <= hi[j] + 2e-4, (
            f"t = {t:.3f} s: sideways ZMP {zmp:.4f} outside [{lo[j]:.4f}, {hi[j]:.4f}]"
        )


def test_passive_foot_leveler_corrects_only_the_passive_ankle(config):
    """SwingFootLeveler: with the pelvis tilted sideways by r and the passive hip roll off by e,
    the passive ankle roll's desired angle drops by r + e; in SSP its ankle pitch by (hip error
    - knee error); every other entry is passed through."""
    from biped_drake.sim.reference import SwingFootLeveler
    from biped_drake.sim.schedule import Phase

    h = make_biped_plant(config, dim="3d", springs="none")
    plant = h.plant
    leveler = SwingFootLeveler(h)
    ctx = leveler.CreateDefaultContext()
    names = list(h.joint_names)
    n = len(names)
    rng = np.random.default_rng(4)
    desired = np.r_[rng.uniform(-0.3, 0.3, n), rng.uniform(-1, 1, n)]
    q = plant.GetPositions(plant.CreateDefaultContext())
    r = 0.03
    q[0:4] = [np.cos(r / 2), 0.0, np.sin(r / 2), 0.0]  # pelvis turned by r about the forward (y) axis
    col = {nm: i for i, nm in enumerate(names)}
    pos = {nm: plant.GetJointByName(nm, h.model).position_start() for nm in names}
    for nm in names:
        q[pos[nm]] = desired[col[nm]]
    q[pos["right_hip_roll"]] += 0.01
    q[pos["right_hip_pitch"]] += 0.02
    q[pos["right_knee"]] -= 0.005
    leveler.get_input_port(0).FixValue(ctx, desired)
    leveler.get_input_port(1).FixValue(ctx, np.r_[q, np.zeros(plant.num_velocities())])
    for fsm, pitch_change in ((Phase.SSP, 0.025), (Phase.DSP1, 0.0)):
        leveler.GetInputPort("schedule").FixValue(ctx, [float(fsm), 0.0])  # left active: the right leg is passive
        out = leveler.get_output_port(0).Eval(ctx)
        expect = desired.copy()
        expect[col["right_ankle_roll"]] -= r + 0.01
        expect[col["right_ankle_pitch"]] -= pitch_change
        assert np.max(np.abs(out - expect)) < 1e-12, (
            f"{Phase(fsm).name}: leveler output differs by {np.abs(out - expect).max():.2e}"
        )


def test_compare_3d_writes_the_frontal_figures(gait, walked_gait3d, config, tmp_path):
    """compare in 3D: the report gains the frontal stick figure and the ZMP path on the floor,
    and the metrics carry the 3D numbers (lateral drift, heading) for both modes."""
    from biped_drake.analysis.report import compare_modes

    result = compare_modes(gait, config, dim="3d", steps=1, out=tmp_path, gait3d=walked_gait3d)
    for name in ("stick_figures_frontal.png", "zmp.png", "tracking.png", "report.md", "metrics.json"):
        assert (tmp_path / name).is_file() and (tmp_path / name).stat().st_size > 1000, f"{name} missing or empty"
    assert (tmp_path / "stick_figures_frontal.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    summary = result["summary"]
    for mode in ("semi_active", "powered"):
        m = summary[mode].metrics
        assert m.dim == "3d" and m.lateral_drift_m is not None, f"{mode}: 3D metrics missing"
        assert summary["gait3d_evaluation"][mode]["feasible"] in (True, False), f"{mode}: 3D design checks missing"
    assert "## The 3D gait at design level" in (tmp_path / "report.md").read_text()
    assert not summary["powered"].run.fell, f"powered 3D step fell: {summary['powered'].run.fall}"


@pytest.mark.parametrize("mode", ["semi-active", "powered"])
def test_3d_gait_passes_the_evaluator(gait, gait3d, config, mode):
    """The frontal gait by the sagittal evaluator's rules: friction <= mu_s, ZMP inside the 2D
    polygon outside the lift-off window, swing sole above the floor, periodic to 1e-6 rad."""
    from biped_drake.design.checks.evaluate_3d import evaluate_gait_3d

    r = evaluate_gait_3d(gait, gait3d, config, mode)
    assert r.feasible, (
        f"{mode}: 3D gait fails '{r.first_failing_check}': friction {r.max_friction_ratio:.3f}, "
        f"ZMP margin {1e3 * r.min_zmp_margin_m:.2f} mm, clearance {1e3 * r.min_clearance_m:.2f} mm, "
        f"periodicity {r.periodicity_error_rad:.1e}"
    )


def test_wrench_qp_balances_the_3d_dynamics(gait, gait3d, config):
    """Per sample, eq. (2) in 3D with the gait's torques and foot wrenches, by the plant's own
    inverse dynamics (not the QP's matrices): the base rows are met, no joint row is off by more
    than the reported residual (the torque the motion needs at an unpowered joint), and each
    foot's wrench is inside its friction cone."""
    from pydrake.multibody.tree import JacobianWrtVariable, MultibodyForces

    from biped_drake.model.springs import spring_generalized_force

    h = make_biped_plant(config, dim="3d", springs="none")
    plant = h.plant
    ctx = plant.CreateDefaultContext()
    B = plant.MakeActuationMatrix()
    frames = {leg: plant.GetFrameByName(f"{leg}_foot", h.model) for leg in LEGS}
    jv = np.array([plant.GetJointByName(n, h.model).velocity_start() for n in h.joint_names])
    from biped_drake.config import joint_damping

    for mode in ("semi-active", "powered"):
        for i in range(0, len(gait.time), 5):
            damping = np.zeros(plant.num_velocities())
            damping[jv] = joint_damping(config, gait3d.powered[mode][i])  # back-EMF where the driver is on
            plant.SetPositions(ctx, gait3d.q[i])
            plant.SetVelocities(ctx, gait3d.v[i])
            need = (
                plant.CalcInverseDynamics(ctx, gait3d.vdot[i], MultibodyForces(plant))
                - plant.CalcGravityGeneralizedForces(ctx)
                + damping * gait3d.v[i]
            )
            if mode == "semi-active":
                need -= spring_generalized_force(h, gait3d.q[i], gait3d.springs)
            supply = B @ gait3d.tau[mode][i]
            for k, leg in enumerate(LEGS):
                J = plant.CalcJacobianSpatialVelocity(
                    ctx, JacobianWrtVariable.kV, frames[leg], np.zeros(3), plant.world_frame(), plant.world_frame()
                )
                supply += J.T @ gait3d.wrench[mode][i, k]
            gap = np.abs(need - supply)
            where = f"{mode}, t = {gait.time[i]:.3f} s (phase {gait.phase[i]})"
            assert float(np.max(gap[:6])) < 1e-6, f"{where}: base rows off by {np.max(gap[:6]):.2e}"
            assert float(np.max(gap)) <= gait3d.residual[mode][i] + 1e-6, (
                f"{where}: a joint row off by {np.max(gap):.3e} > reported residual {gait3d.residual[mode][i]:.3e}"
            )
            W = gait3d.wrench[mode][i]
            for k, leg in enumerate(LEGS):
                if W[k, 5] > 0:
                    ratio = np.hypot(W[k, 3], W[k, 4]) / W[k, 5]
                    assert ratio <= config.foot.mu_static, f"{where}, {leg} foot: friction {ratio:.3f}"


def test_evaluate_gait_3d_checks(gait, gait3d, config):
    """The 3D evaluator on hand-altered copies of a feasible gait, one check broken at a time:
    a sideways push beyond friction on one foot in DSP1, a roll moment that moves the stance
    CoP 20 cm sideways in SSP (ZMP), a pelvis 2 cm lower in single support (the swing sole
    under the floor), the step's last sample a degree off (periodicity), the two feet's CoPs moved
    5 cm apart in DSP1 with their ZMP kept (CoP), an unpowered joint needing 3 % of the peak
    torque (passive torque)."""
    import copy

    from biped_drake.design.checks.evaluate_3d import evaluate_gait_3d

    rep = evaluate_gait_3d(gait, gait3d, config)
    assert list(rep.to_json()) == [
        "max_friction_ratio",
        "mu_s",
        "min_normal_force_N",
        "min_zmp_margin_m",
        "min_zmp_margin_t_s",
        "liftoff_window_s",
        "liftoff_min_zmp_margin_m",
        "min_cop_margin_m",
        "min_cop_margin_t_s",
        "min_clearance_m",
        "periodicity_error_rad",
        "max_passive_torque_Nm",
        "max_active_torque_Nm",
        "max_passive_torque_ratio",
        "feasible",
        "first_failing_check",
    ]  # the 3D gait's YAML and `frontal --json`, in this order
    assert rep.feasible == (rep.first_failing_check is None)
    i = gait.phase_slice(1)[len(gait.phase_slice(1)) // 2]
    slip = copy.deepcopy(gait3d)
    slip.wrench["semi-active"][i, 1, 3] += 2 * config.foot.mu_static * slip.wrench["semi-active"][i, 1, 5]
    r = evaluate_gait_3d(gait, slip, config)
    assert r.first_failing_check == "friction", f"friction {r.max_friction_ratio:.3f}: {r.first_failing_check}"
    out = copy.deepcopy(gait3d)
    j = gait.phase_slice(0)[len(gait.phase_slice(0)) // 2]
    out.wrench["semi-active"][j, 0, 1] += 0.2 * out.wrench["semi-active"][j, 0, 5]
    r = evaluate_gait_3d(gait, out, config)
    assert r.first_failing_check == "ZMP", f"ZMP margin {r.min_zmp_margin_m:.4f} m: {r.first_failing_check}"
    low = copy.deepcopy(gait3d)
    low.q[gait.phase == 0, 6] -= 0.02
    r = evaluate_gait_3d(gait, low, config)
    assert r.min_clearance_m < -0.01, f"swing sole {r.min_clearance_m:.4f} m: should be under the floor"
    assert not r.feasible
    odd = copy.deepcopy(gait3d)
    odd.joints[-1, 1] += np.radians(1.0)
    r = evaluate_gait_3d(gait, odd, config)
    assert r.first_failing_check == "periodicity", r.first_failing_check
    # one foot's CoP 5 cm sideways, the other's back the other way: the ZMP of both stays put
    tipped = copy.deepcopy(gait3d)
    W = tipped.wrench["semi-active"]
    W[i, 0, 1] += 0.05 * W[i, 0, 5]
    W[i, 1, 1] -= 0.05 * W[i, 0, 5]
    r = evaluate_gait_3d(gait, tipped, config)
    assert r.first_failing_check == "CoP", f"CoP margin {r.min_cop_margin_m:.4f} m: {r.first_failing_check}"
    assert abs(r.min_cop_margin_t_s - gait.time[i]) < 1e-12, r.min_cop_margin_t_s
    pushed = copy.deepcopy(gait3d)
    pushed.residual["semi-active"][j] = 0.03 * np.max(np.abs(pushed.tau["semi-active"]))
    r = evaluate_gait_3d(gait, pushed, config)
    assert r.first_failing_check == "passive torque", r.first_failing_check


def test_frontal_spring_design_recovers_a_known_spring_and_lowers_the_effort(gait, gait3d, config):
    """design_frontal_springs on hand-made torques, all motors on: a torque that a spring of 0.7
    N*m/rad would cancel exactly gives 0.7 for that joint kind (and the lower bound where the
    spring would push the wrong way); the rest angles are kept."""
    from biped_drake.design.frontal.springs import ROLL_YAW, design_frontal_springs

    names = list(gait3d.joint_names)
    q = gait3d.joints
    bare = gait3d.springs
    tau = np.zeros_like(q)
    for i, n in enumerate(names):
        kind = n.split("_", 1)[1]
        rest = bare.rest_rad[kind] * (-1 if n.startswith("right_") else 1)
        if kind == "hip_roll":
            tau[:, i] = -0.7 * (q[:, i] - rest)
        elif kind == "ankle_roll":
            tau[:, i] = +0.7 * (q[:, i] - rest)  # a negative spring would cancel it
    designed = design_frontal_springs(bare, names, q, tau, np.ones_like(q, bool), gait.time, (0.0, 3.0))
    assert abs(designed.stiffness["hip_roll"] - 0.7) < 1e-12, designed.stiffness
    assert designed.stiffness["ankle_roll"] == 0.0, designed.stiffness
    assert designed.rest_rad == bare.rest_rad, "all motors on: the rest angles are kept"
    for kind in set(designed.stiffness) - set(ROLL_YAW):
        assert designed.stiffness[kind] == bare.stiffness[kind], f"{kind}: a pitch spring changed"


def test_frontal_spring_rest_angles_carry_a_passive_swing_leg(gait, gait3d, config):
    """With the passive leg's frontal motors off: on hand-made needs k (q - rest_true) at the swing
    leg (the right one in SSP), design_frontal_springs finds rest_true mirrored to the left leg,
    stiffness kept; on the default 3D gait, the designed springs carry the swing leg, so the
    torque its roll and yaw joints still need is a small part of the peak (its 0.5 % target:
    tests/test_frontal_swing.py)."""
    from biped_drake.design.checks.evaluate_3d import evaluate_gait_3d
    from biped_drake.design.frontal.springs import ROLL_YAW, design_frontal_springs

    names = list(gait3d.joint_names)
    q = gait3d.joints
    springs = gait3d.springs
    in_air = np.array([[p == 0 and n.startswith("right_") for n in names] for p in gait.phase])
    truth = {"hip_yaw": 0.05, "hip_roll": 0.3, "ankle_roll": -0.2}
    needed = np.zeros_like(q)
    for i, n in enumerate(names):
        kind = n.split("_", 1)[1]
        if kind in ROLL_YAW and n.startswith("right_"):
            needed[:, i] = springs.stiffness[kind] * (q[:, i] + truth[kind])  # the right leg's rest is -rest
    powered = ~in_air
    designed = design_frontal_springs(
        springs, names, q, np.zeros_like(q), powered, gait.time, (0.0, 3.0), needed_without=needed, in_air=in_air
    )
    for kind in ROLL_YAW:
        assert abs(designed.rest_rad[kind] - truth[kind]) < 1e-12, f"{kind}: rest {designed.rest_rad[kind]:.6f} rad"
        assert designed.stiffness[kind] == springs.stiffness[kind], f"{kind}: stiffness changed"
    r = evaluate_gait_3d(gait, gait3d, config, "semi-active")
    assert gait3d.passive_powered() == (), "the default 3D gait keeps no passive-leg frontal motor on"
    assert r.max_passive_torque_ratio < 0.03, f"passive torque {100 * r.max_passive_torque_ratio:.2f} % of peak"


def test_3d_gait_keeps_six_motors_on(gait, gait3d):
    """The default semi-active 3D gait powers the active leg, and at the passive leg only the swing
    ankle pitch in SSP (the Gait's `passive_motors`): 7 motors in SSP, 6 in DSP."""
    names = list(gait3d.joint_names)
    on = gait3d.powered["semi-active"]
    for p, most in ((0, 7), (1, 6), (2, 6)):
        rows = on[gait.phase == p]
        assert rows.sum(axis=1).max() == most, f"phase {p}: {rows.sum(axis=1).max()} motors on, expected {most}"
        passive = "right" if p < 2 else "left"
        for kind in ("hip_yaw", "hip_roll", "ankle_roll", "hip_pitch", "knee"):
            assert not rows[:, names.index(f"{passive}_{kind}")].any(), f"phase {p}: {passive}_{kind} motor on"


def test_gait3d_file_round_trip_and_bad_files(gait, gait3d, tmp_path):
    """Gait3D.save / load: the same arrays, springs and info; a sagittal Gait file, a truncated
    file and a 3D gait of another sagittal gait end with GaitFileError naming the problem."""
    import copy

    from biped_drake.gait import GaitFileError
    from biped_drake.gait3d import Gait3D

    npz, yml = gait3d.save(tmp_path / "g3", gait, {"semi_active": {"feasible": True}})
    assert yml.is_file() and "schema: biped_drake.gait3d/2" in yml.read_text()
    back = Gait3D.load(npz, gait)
    for name in ("q", "v", "vdot", "joints", "joint_rates"):
        assert np.array_equal(getattr(back, name), getattr(gait3d, name)), f"{name} changed on the round trip"
    for mode in ("semi-active", "powered"):
        assert np.array_equal(back.tau[mode], gait3d.tau[mode]) and np.array_equal(
            back.wrench[mode], gait3d.wrench[mode]
        ), mode
    assert back.springs == gait3d.springs and back.joint_names == gait3d.joint_names
    assert back.info["J"] == gait3d.info["J"]
    sag, _ = gait.save(tmp_path / "sagittal")
    with pytest.raises(GaitFileError, match="not a biped_drake 3D gait"):
        Gait3D.load(sag)
    cut = tmp_path / "cut.npz"
    cut.write_bytes(npz.read_bytes()[:300])
    with pytest.raises(GaitFileError, match="not a readable 3D gait file"):
        Gait3D.load(cut)
    other = copy.deepcopy(gait)
    other.q = other.q + 1e-6
    with pytest.raises(GaitFileError, match="built from another sagittal gait"):
        Gait3D.load(npz, other)


def test_cli_frontal_writes_the_3d_gait_and_simulate_uses_it(gait, tmp_path):
    """`biped-drake frontal --json` builds, checks and saves the 3D gait; `simulate --gait3d` walks
    it; --gait3d without --dim 3d, and a sway the legs cannot reach, are bad input (exit 2, one
    line, nothing written)."""
    import json
    import subprocess
    import sys

    sag, _ = gait.save(tmp_path / "gait")
    run = lambda *a: subprocess.run(
        [sys.executable, "-m", "biped_drake", *a], capture_output=True, text=True, timeout=600
    )  # noqa: E731
    out = run("frontal", "--gait", str(sag), "--design", "sway", "--out", str(tmp_path), "--json")
    assert out.returncode == 0, out.stderr
    summary = json.loads(out.stdout)
    assert set(summary) >= {"gait3d_file", "springs_Nm_per_rad", "J", "evaluation", "rolls_vs_table_ii"}
    rolls = summary["rolls_vs_table_ii"]
    assert set(rolls) == {"posture1", "posture3"} and all(set(r) == {"theta1_r", "theta3_r"} for r in rolls.values())
    assert all(5 < v["ours_deg"] < 30 for r in rolls.values() for v in r.values()), rolls
    assert summary["evaluation"]["semi_active"]["feasible"], summary["evaluation"]["semi_active"]
    g3 = summary["gait3d_file"]
    walk = run("simulate", "--gait", str(sag), "--gait3d", g3, "--dim", "3d", "--steps", "1", "--json")
    assert walk.returncode == 0, walk.stderr
    assert json.loads(walk.stdout)["dim"] == "3d"
    bad = run("simulate", "--gait", str(sag), "--gait3d", g3, "--steps", "1")
    assert bad.returncode == 2 and bad.stderr.strip() == "error: --gait3d needs --dim 3d", bad.stderr
    far = run("frontal", "--gait", str(sag), "--design", "sway", "--out", str(tmp_path / "far"), "--sway", "0.3")
    lines = far.stderr.strip().splitlines()
    assert far.returncode == 2 and len(lines) == 1 and lines[0].startswith("error: --sway = 0.3 m:"), far.stderr
    assert not (tmp_path / "far").exists(), "no file may be written for an unreachable sway"


def test_optimize_sway_takes_the_least_effort_amplitude_that_passes(gait, config):
    """optimize_sway on a coarse grid (2 to 3 cm): the amplitude it returns passes the 3D
    evaluator with the ZMP margin, no passing amplitude it tried has a lower effort, and it
    sits within the tolerance of one that fails (the effort grows with the sway here)."""
    from biped_drake.design.checks.evaluate_3d import evaluate_gait_3d
    from biped_drake.design.frontal.builder import optimize_sway
    from biped_drake.gait3d import ROLL_YAW

    a, g3, table = optimize_sway(
        gait,
        config,
        bounds=(0.02, 0.03),
        step_m=0.005,
        tolerance_m=0.002,
        progress=False,
        passive_powered=ROLL_YAW,  # the reading with the passive leg's frontal motors on
    )
    for mode in ("semi-active", "powered"):
        r = evaluate_gait_3d(gait, g3, config, mode)
        assert r.feasible and r.min_zmp_margin_m >= config.optimization.zmp_margin_m, (mode, r)
    passing = {row[0]: row[1] for row in table if row[2]}
    assert passing[a] == min(passing.values()), table
    failing = [row[0] for row in table if not row[2]]
    assert failing and min(abs(a - f) for f in failing) <= 0.002 + 1e-9, table


def test_optimize_frontal_springs_takes_the_least_effort_grid_point_that_passes():
    """On a made-up effort (least at hip roll 2, ankle roll 0.2, yaw 1) with the ankle roll's
    stiffest points failing: the roll springs are searched together, then the yaw; the answer
    is the grid's best passing point, and every point tried is in the table. When nothing
    passes, the start's stiffness stands."""
    import dataclasses as dc

    from biped_drake.design.frontal.springs import optimize_frontal_springs
    from biped_drake.model.springs import SpringSet

    start = SpringSet(
        "linear",
        {"hip_yaw": 0.5, "hip_roll": 0.5, "ankle_roll": 0.5},
        {"hip_yaw": 0.0, "hip_roll": 0.0, "ankle_roll": 0.0},
    )
    grid = [0.2, 0.5, 1.0, 2.0]

    def design(springs):  # a designed rest angle that depends on the stiffness, as the real one
        return dc.replace(springs, rest_rad={k: 0.1 * v for k, v in springs.stiffness.items()})

    def effort(s):
        k = s.stiffness
        return (k["hip_roll"] - 2.0) ** 2 + (k["ankle_roll"] - 0.2) ** 2 + 0.01 * (k["hip_yaw"] - 1.0) ** 2

    def attempt(s):
        ok = s.stiffness["ankle_roll"] <= 0.5
        return effort(s), ok, None if ok else "CoP"

    best, table = optimize_frontal_springs(start, ("hip_yaw", "hip_roll", "ankle_roll"), grid, design, attempt)
    assert best.stiffness == {"hip_yaw": 1.0, "hip_roll": 2.0, "ankle_roll": 0.2}, best.stiffness
    assert best.rest_rad["hip_roll"] == 0.2, "the rest angles are the design's at the chosen stiffness"
    assert len(table) == 16 + 3, len(table)  # the roll pairs (the start one of them), the other yaw values
    assert min(row["J"] for row in table if row["feasible"]) == effort(best)
    never, _ = optimize_frontal_springs(start, ("hip_roll",), grid, design, lambda s: (effort(s), False, "CoP"))
    assert never.stiffness == start.stiffness, "nothing passes: the start stands"


def test_the_sway_gait_keeps_the_sagittal_gaits_swing_motor_and_the_walk_reads_it(default_gait3d, warm_gait):
    """The sway builder's Gait3D powers the swing motors the sagittal Gait does in SSP (its ankle
    pitch), and `Gait3D.swing_powered` reads them back, so a 3D walk with no swing_powered given
    keeps them on; a Gait3D with none on reads none."""
    import dataclasses as dc

    assert default_gait3d.swing_powered() == warm_gait.passive_motors(0) == ("ankle_pitch",)
    names = list(default_gait3d.joint_names)
    semi = default_gait3d.powered["semi-active"].copy()
    semi[:, names.index("right_ankle_pitch")] = False
    off = dc.replace(default_gait3d, powered={**default_gait3d.powered, "semi-active": semi})
    assert off.swing_powered() == ()
