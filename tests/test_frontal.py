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
    for k, n in enumerate(JOINT_ORDER):
        d = np.degrees(np.abs(gait3d.joints[:, names.index(n)] - gait.q[:, 3 + k]))
        assert d.max() < 1.5, f"{n}: 3D angle departs {d.max():.2f} deg from the sagittal gait"
    roll = np.degrees(gait3d.joints[:, names.index("left_hip_roll")])
    assert 10 < np.max(np.abs(roll)) < 25, f"hip roll {np.max(np.abs(roll)):.1f} deg for a 5 cm sway"


def test_powered_3d_step_does_not_fall(gait, config):
    from biped_drake.walking import run_walking

    metrics, _, _ = run_walking(gait, config, mode="powered", dim="3d", steps=1)
    assert not metrics["fell"], f"powered 3D step fell: {metrics.get('fall')}"
    assert metrics["distance_m"] > 0.7 * config.timing.step_length_m, f"travelled {metrics['distance_m']:.3f} m"
