"""The 3D gait (frontal.build_gait_3d): sway kinematics on the 3D plant, and a powered 3D step."""

from pathlib import Path

import numpy as np
import pytest

from biped_drake.config import LEGS
from biped_drake.frontal import SWAY_AMPLITUDE_M, build_gait_3d, sway
from biped_drake.gait import JOINT_ORDER
from biped_drake.gaitopt import Engine, load_warm_start, optimize_simultaneous, solution_gait
from biped_drake.model import make_biped_plant

WARM = Path(__file__).resolve().parent.parent / "configs" / "warm_starts" / "paper_linear.yaml"


@pytest.fixture(scope="module")
def gait(config):
    eng = Engine(config)
    sol = optimize_simultaneous(config, warm_start=load_warm_start(WARM), engine=eng, log=lambda m: None)
    return solution_gait(sol, eng, evaluate=False)


@pytest.fixture(scope="module")
def gait3d(gait, config):
    return build_gait_3d(gait, config, amplitude_m=SWAY_AMPLITUDE_M)


def test_sway_profile_is_smooth_and_periodic(gait):
    d, dd, ddd = sway(gait.time, gait.phase, gait.phase_times, 0.05)
    assert np.allclose(d[gait.phase == 0], -0.05), "SSP: pelvis over the left foot"
    assert abs(d[-1] - 0.05) < 1e-12 and abs(dd[-1]) < 1e-12 and abs(ddd[-1]) < 1e-12, "t5: over the right foot, at rest"
    t3 = gait.phase_slice(1)[0]
    assert abs(dd[t3]) < 1e-12 and abs(ddd[t3]) < 1e-12, "t3: the sway starts from rest"


def test_feet_stay_flat_on_their_tracks_and_pitch_joints_follow_the_sagittal_gait(gait, gait3d, config):
    h = make_biped_plant(config, dim="3d", springs="none")
    plant = h.plant
    ctx = plant.CreateDefaultContext()
    frames = {leg: plant.GetFrameByName(f"{leg}_foot", h.model) for leg in LEGS}
    track = {"left": -0.045, "right": 0.045}
    for i in range(0, len(gait.time), 7):
        plant.SetPositions(ctx, gait3d.q[i])
        support = ("left",) if gait.phase[i] == 0 else LEGS
        for leg in LEGS:
            X = plant.CalcRelativeTransform(ctx, plant.world_frame(), frames[leg])
            tilt = float(np.linalg.norm(X.rotation().matrix()[:2, 2]))  # sole normal's horizontal part, ~rad
            assert abs(X.translation()[0] - track[leg]) < 1e-9, f"sample {i}: {leg} foot off its track sideways"
            if leg in support:
                assert tilt < 1e-9, f"sample {i} ({leg}, on the floor): sole tilted {tilt:.2e} rad"
                assert abs(X.translation()[2] - config.foot.ankle_height_m) < 1e-9, f"sample {i}: {leg} ankle height"
    names = list(gait3d.joint_names)
    roll = np.degrees(gait3d.joints[:, names.index("left_hip_roll")])
    # hip/ankle pitch exact; the stance knee and ankle correct for the roll axes tilting with the
    # pelvis's pitch, a second-order effect: below max roll x max pelvis pitch (rad)
    bound = np.degrees(np.radians(np.max(np.abs(roll))) * np.max(np.abs(gait.q[:, 2])))
    for k, n in enumerate(JOINT_ORDER):
        d = np.degrees(np.abs(gait3d.joints[:, names.index(n)] - gait.q[:, 3 + k]))
        limit = 1e-9 if n.endswith("hip_pitch") else bound
        assert d.max() <= limit, f"{n}: 3D angle departs {d.max():.3g} deg from the sagittal gait (bound {limit:.3g})"
    assert 10 < np.max(np.abs(roll)) < 25, f"hip roll {np.max(np.abs(roll)):.1f} deg for a 5 cm sway"


def test_semi_active_3d_walk_of_two_steps(gait, config):
    """Two semi-active steps on the 12-DOF plant: no fall, forward travel, ZMP inside the soles'
    2D polygon, little drift sideways or in heading."""
    from biped_drake.walking import run_walking

    m, _, _ = run_walking(gait, config, mode="semi-active", dim="3d", steps=2)
    assert not m["fell"], f"semi-active 3D walk fell: {m.get('fall')}"
    assert m["distance_m"] > 1.7 * config.timing.step_length_m, f"travelled {m['distance_m']:.3f} m in 2 steps"
    assert m["zmp_inside_fraction"] == 1.0, f"ZMP outside the 2D polygon in {100 * (1 - m['zmp_inside_fraction']):.2f} % of samples (min margin {m['min_zmp_margin_m']:.4f} m)"
    assert abs(m["heading_change_deg"]) < 2.0 and abs(m["lateral_drift_m"]) < 0.01, \
        f"heading {m['heading_change_deg']:.2f} deg, lateral drift {m['lateral_drift_m']:.4f} m"


def test_lateral_com_path_keeps_the_zmp_between_the_feet(gait, config):
    """The QP's path: at rest at +-reach at t3 and t5, within +-reach, and its sideways ZMP
    (x - z/g x'') inside the load-share band at every DSP instant outside the hand-over window."""
    from biped_drake.frontal import TRACK_M, lateral_com_path

    reach, z = 0.027, 0.15
    handover = config.controller.handover_fraction_of_cycle * gait.step_duration
    times, xc, lo, hi = lateral_com_path(gait, reach, config.foot.width_m / 2, TRACK_M, z, handover_s=handover)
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
        assert lo[j] - 2e-4 <= zmp <= hi[j] + 2e-4, f"t = {t:.3f} s: sideways ZMP {zmp:.4f} outside [{lo[j]:.4f}, {hi[j]:.4f}]"


def test_passive_foot_leveler_corrects_only_the_passive_ankle(config):
    """SwingFootLeveler: with the pelvis tilted sideways by r and the passive hip roll off by e,
    the passive ankle roll's desired angle drops by r + e; in SSP its ankle pitch by (hip error
    - knee error); every other entry is passed through."""
    from biped_drake.schedule import Phase
    from biped_drake.walking import SwingFootLeveler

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
    leveler.get_input_port(2).FixValue(ctx, [0.0])  # left active: the right leg is passive
    for fsm, pitch_change in ((Phase.SSP, 0.025), (Phase.DSP1, 0.0)):
        leveler.get_input_port(3).FixValue(ctx, [float(fsm)])
        out = leveler.get_output_port(0).Eval(ctx)
        expect = desired.copy()
        expect[col["right_ankle_roll"]] -= r + 0.01
        expect[col["right_ankle_pitch"]] -= pitch_change
        assert np.max(np.abs(out - expect)) < 1e-12, f"{Phase(fsm).name}: leveler output differs by {np.abs(out - expect).max():.2e}"


def test_compare_3d_writes_the_frontal_figures(gait, config, tmp_path):
    """compare in 3D: the report gains the frontal stick figure and the ZMP path on the floor,
    and the metrics carry the 3D numbers (lateral drift, heading) for both modes."""
    from biped_drake.report import compare_modes

    result = compare_modes(gait, config, dim="3d", steps=1, out=tmp_path)
    for name in ("stick_figures_frontal.png", "zmp.png", "tracking.png", "report.md", "metrics.json"):
        assert (tmp_path / name).is_file() and (tmp_path / name).stat().st_size > 1000, f"{name} missing or empty"
    assert (tmp_path / "stick_figures_frontal.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    summary = result["summary"]
    for mode in ("semi_active", "powered"):
        assert summary[mode]["dim"] == "3d" and "lateral_drift_m" in summary[mode], f"{mode}: 3D metrics missing"
    assert not summary["powered"]["fell"], f"powered 3D step fell: {summary['powered'].get('fall')}"


def test_evaluate_gait_3d_checks(gait, gait3d, config):
    """The 3D evaluator on hand-altered copies of the gait: without sideways forces the friction
    is the sagittal design's (<= mu); a pelvis 2 cm lower in single support puts the swing sole
    under the floor; the report names its first failing check."""
    import copy

    from biped_drake.frontal import evaluate_gait_3d

    rep = evaluate_gait_3d(gait, gait3d, config)
    assert set(rep) >= {"max_friction_ratio", "min_normal_force_N", "min_zmp_margin_m", "min_clearance_m",
                        "periodicity_error_rad", "feasible", "first_failing_check"}
    assert rep["feasible"] == (rep["first_failing_check"] is None)
    flat = copy.deepcopy(gait3d)
    flat.wrench["semi-active"][:, :, 1:4] = 0.0  # no m_y, m_z, f_x
    r = evaluate_gait_3d(gait, flat, config)
    assert r["max_friction_ratio"] <= config.foot.mu_static, f"sagittal friction {r['max_friction_ratio']:.3f} > mu"
    low = copy.deepcopy(gait3d)
    low.q[gait.phase == 0, 6] -= 0.02
    r = evaluate_gait_3d(gait, low, config)
    assert r["min_clearance_m"] < -0.01, f"swing sole {r['min_clearance_m']:.4f} m: should be under the floor"
    assert not r["feasible"]
