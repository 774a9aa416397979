import pytest


def test_support_polygon_and_margin_on_known_shapes():
    """Two 7 x 5 cm soles side by side: the hull is their bounding box; margins by hand."""
    from biped_drake.model.support import polygon_margin, support_polygon

    poly = support_polygon([(-0.045, 0.0), (0.045, 0.0)], [True, True], 0.035, 0.025)
    assert len(poly) == 4, f"hull of two aligned rectangles has 4 corners, got {poly}"
    assert abs(polygon_margin((0.0, 0.0), poly) - 0.035) < 1e-12, "centre: 3.5 cm to the front/back edges"
    assert abs(polygon_margin((0.065, 0.01), poly) - 0.005) < 1e-12, "5 mm inside the right edge"
    assert abs(polygon_margin((0.08, 0.0), poly) + 0.01) < 1e-12, "1 cm outside the right edge"
    one = support_polygon([(-0.045, 0.0), (0.045, 0.08)], [True, False], 0.035, 0.025)
    assert abs(polygon_margin((-0.045, 0.0), one) - 0.025) < 1e-12, "single sole: half its width"
    assert abs(polygon_margin((0.0, 0.0), one) + 0.02) < 1e-12, "2 cm beside the single sole"
    step = support_polygon([(-0.045, 0.0), (0.045, 0.08)], [True, True], 0.035, 0.025)
    assert len(step) == 6, "staggered soles: a hexagon"
    assert polygon_margin((0.0, 0.04), step) > 0, "between staggered soles is inside their hull"


def test_support_polygon_follows_the_sole_yaw():
    """A 7 x 5 cm sole turned by 90 deg spans 3.5 cm sideways and 2.5 cm fore and aft."""
    import math

    from biped_drake.model.support import polygon_margin, support_polygon

    poly = support_polygon([(0.0, 0.0)], [True], 0.035, 0.025, [math.pi / 2])
    assert abs(polygon_margin((0.0, 0.0), poly) - 0.025) < 1e-12, "centre: 2.5 cm to the nearer edges"
    assert abs(polygon_margin((0.03, 0.0), poly) - 0.005) < 1e-12, "3 cm sideways: 5 mm inside the turned sole"
    assert polygon_margin((0.0, 0.03), poly) < 0, "3 cm forward: outside the turned sole"


def test_motors_on_per_phase_leaves_out_only_the_hand_over():
    """Two steps of a hand-made gain log (12 drivers, 1 ms): the left leg's six on until t4, the
    right's after it, both on within the hand-over window around t4, and the other leg's ankle
    pitch on in SSP: 7 in SSP, 6 in each DSP; counting the window too gives 12 in DSP1 and DSP2."""
    import numpy as np

    from biped_drake.analysis.metrics import motors_on_per_phase
    from biped_drake.config import GaitTiming

    timing = GaitTiming()
    T, t3, t4, window = timing.step_duration_s, timing.t3_s, timing.t4_s, 0.0225
    t = np.arange(0.0, 2 * T, 0.001)
    tau = np.mod(t, T)
    first = (t // T) % 2 == 0  # the left leg active first
    gains = np.zeros((len(t), 12))
    early = tau < t4 + window / 2
    late = tau > t4 - window / 2
    gains[:, :6] = np.where(first, early, late)[:, None]
    gains[:, 6:] = np.where(first, late, early)[:, None]
    ssp = tau < t3
    gains[ssp & first, 10] = 1.0  # the swing leg's ankle pitch
    gains[ssp & ~first, 4] = 1.0
    got = motors_on_per_phase(t, gains, timing, steps=2, handover_s=window)
    assert got == {"SSP": 7, "DSP1": 6, "DSP2": 6}, got
    with_window = motors_on_per_phase(t, gains, timing, steps=2, handover_s=0.0)
    assert with_window == {"SSP": 7, "DSP1": 12, "DSP2": 12}, with_window


def test_walk_metrics_json_lists_the_3d_figures_first_and_only_in_3d():
    """`WalkMetrics.to_json` keeps metrics.json's order: in 3D the lateral drift and the heading
    change come first, a sagittal walk has neither; the rest in the fields' order."""
    import dataclasses as dc

    from biped_drake.analysis.metrics import JointEnergy, WalkMetrics

    names = [f.name for f in dc.fields(WalkMetrics)]
    values = {name: 0.0 for name in names} | {
        "tracking_rms_rad": {"left_knee": 0.1},
        "motors_on_per_phase": {},
        "per_joint": {"left_knee": JointEnergy(0.5, 0.25, 0.125)},
    }
    sagittal = WalkMetrics(**(values | {"mode": "powered", "dim": "sagittal", "steps": 2}))
    assert list(sagittal.to_json()) == names[:-2]
    spatial = WalkMetrics(**(values | {"mode": "powered", "dim": "3d", "steps": 2}))
    assert list(spatial.to_json()) == ["lateral_drift_m", "heading_change_deg", *names[:-2]]
    assert spatial.to_json()["tracking_rms_rad"] == {"left_knee": 0.1}
    assert spatial.to_json()["per_joint"] == {
        "left_knee": {"supply_J": 0.5, "copper_loss_J": 0.25, "positive_work_J": 0.125}
    }


@pytest.mark.parametrize("dim", ["sagittal", "3d"])
def test_walk_metrics_read_back_from_their_json_and_from_a_file(dim, made_up_walk_metrics):
    """`WalkMetrics.from_json` inverts `to_json`, and reads the metrics back as metrics.json holds
    them (`gait.to_plain`: a cost of transport without advance as "inf")."""
    import json

    from biped_drake.analysis.metrics import WalkMetrics
    from biped_drake.gait import to_plain

    metrics = made_up_walk_metrics(dim)
    data = metrics.to_json()
    assert WalkMetrics.from_json(data) == metrics
    assert WalkMetrics.from_json(data).to_json() == data
    file = json.loads(json.dumps(to_plain(data)))
    assert file["C_et"] == "inf" and WalkMetrics.from_json(file) == metrics
