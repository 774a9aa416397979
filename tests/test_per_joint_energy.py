"""Energy per joint: the walk's (`WalkMetrics.per_joint`, metrics.json, the report) against its totals
and against the plant's side, and the designed 3D step's (`design.checks.energy.gait3d_step_energy`)
against the drive's own rule and a constant-torque case worked by hand."""

import dataclasses as dc
import json
import types

import numpy as np
import pytest

from biped_drake.choices import DIMS, MODES

STEPS = 1  # and the walk's default rest after it: the whole log is longer than the walking time
SUM_RTOL = 1e-12  # joints vs total: the same integrals summed in another order
JOINT_ATOL_J = 1e-12  # a joint vs the plant's side: torques equal to 1e-12 N*m (tests/test_motor.py)
TOTALS = {  # JointEnergy field -> the WalkMetrics total it adds up to
    "supply_J": "electrical_energy_J",
    "copper_loss_J": "copper_loss_J",
    "positive_work_J": "mechanical_positive_work_J",
}


@pytest.fixture(scope="module")
def walks(warm_gait, default_gait3d, config):
    """(dim, mode) -> a short real Walk of the default step, each dim and mode."""
    from biped_drake.analysis.walk import run_walking

    out = {}
    for dim in DIMS:
        for mode in MODES:
            g3 = default_gait3d if dim == "3d" else None
            out[dim, mode] = run_walking(warm_gait, config, mode=mode, dim=dim, steps=STEPS, gait3d=g3)
            assert not out[dim, mode].run.fell, (dim, mode, out[dim, mode].run.fall)
    return out


def sum_mismatches(metrics) -> list[str]:
    """Where the joints' figures do not add up to the walk's totals, one line each."""
    bad = []
    for field, total in TOTALS.items():
        joints = sum(getattr(e, field) for e in metrics.per_joint.values())
        whole = getattr(metrics, total)
        if abs(joints - whole) > SUM_RTOL * abs(whole):
            bad.append(
                f"{metrics.dim} {metrics.mode}: {field} of the joints sums to {joints:.9f} J, {total} {whole:.9f} J"
            )
    return bad


def plant_side(log, config) -> dict:
    """Per joint (J), by the drive's equations written out here for the default drive (pwm, open
    circuit when off, no standby or no-load current): the joint torque from the plant's own
    actuation input less the back-EMF damping it applies, g b_e w, and its joint rates."""
    m = config.motor
    assert (m.drive, m.off_state, m.standby_current_A, m.count_no_load_current) == ("pwm", "open", 0.0, False), (
        "plant_side writes out the default drive only"
    )
    kN, R, eta = m.torque_constant_Nm_per_A * m.gear_ratio, m.winding_resistance_ohm, m.gearbox_efficiency
    g, w = log.gains, log.joint_v
    tau = log.plant_actuation - m.back_emf_damping_Nms_per_rad * g * w
    on = g > 0
    i = np.where(on, np.where(tau * w >= 0, tau / (eta * kN), tau * eta / kN), 0.0)
    V = i * R + kN * w
    powers = {
        "supply_J": np.where(on, np.maximum(V * i, 0.0), 0.0),
        "copper_loss_J": i**2 * R,
        "positive_work_J": np.maximum(tau * w, 0.0),
    }
    return {field: np.trapezoid(p, log.times, axis=0) for field, p in powers.items()}


def joint_mismatches(metrics, expected: dict, joint_names) -> list[str]:
    """Where a joint's figure differs from `expected` (field -> per joint), one line each."""
    bad = []
    for k, name in enumerate(joint_names):
        for field, values in expected.items():
            got = getattr(metrics.per_joint[name], field)
            if abs(got - values[k]) > JOINT_ATOL_J:
                bad.append(
                    f"{metrics.dim} {metrics.mode} {name}: {field} {got:.9f} J, the plant's side {values[k]:.9f} J"
                )
    return bad


@pytest.mark.parametrize("dim", DIMS)
def test_the_joints_add_up_to_the_walks_totals(walks, dim):
    """Supply, copper loss and positive work: the joints' figures sum to the walk's totals, in both
    modes; each joint of the log has its figures, and the walk draws energy."""
    for mode in MODES:
        walk = walks[dim, mode]
        m = walk.metrics
        assert list(m.per_joint) == list(walk.log.joint_names), (dim, mode, list(m.per_joint))
        assert len(m.per_joint) == (12 if dim == "3d" else 6), (dim, mode)
        assert m.electrical_energy_J > 0 and m.mechanical_positive_work_J > 0, (dim, mode)
        bad = sum_mismatches(m)
        assert not bad, "\n".join(bad)


@pytest.mark.parametrize("dim", DIMS)
def test_each_joint_is_the_plants_side(walks, config, dim):
    """Each joint's supply, copper loss and positive work equal the drive's equations applied to the
    plant's own actuation input and joint rates, integrated by numpy, within 1e-12 J."""
    for mode in MODES:
        log = walks[dim, mode].log
        bad = joint_mismatches(walks[dim, mode].metrics, plant_side(log, config), log.joint_names)
        assert not bad, "\n".join(bad)


def test_the_checks_see_planted_defects(walks, config):
    """Per-joint figures over the walking time only (the totals hold the whole log, rest included)
    fail the sum, naming the mode; two joints' figures swapped pass the sum and fail the joint
    check, naming both joints."""
    from biped_drake.analysis.metrics import per_joint_energy
    from biped_drake.model.motor import DriveLog

    walk = walks["3d", "semi-active"]
    log, m = walk.log, walk.metrics
    walking = log.times <= STEPS * walk.run.timing.step_duration_s
    assert not walking.all(), "the log must outlast the walking time for this defect"
    short = DriveLog({k: v[walking] for k, v in log.drive.data.items()})
    windowed = dc.replace(m, per_joint=per_joint_energy(log.times[walking], short, log.joint_names))
    bad = sum_mismatches(windowed)
    assert len(bad) == len(TOTALS) and all(line.startswith("3d semi-active: ") for line in bad), bad
    a, b = "left_hip_roll", "left_knee"
    swapped = dc.replace(m, per_joint=m.per_joint | {a: m.per_joint[b], b: m.per_joint[a]})
    assert not sum_mismatches(swapped)
    bad = joint_mismatches(swapped, plant_side(log, config), log.joint_names)
    assert bad and {line.split(":")[0].split()[-1] for line in bad} == {a, b}, bad


def test_a_real_walks_metrics_read_back_from_their_file(walks):
    """The per-joint figures go through metrics.json's form (`gait.to_plain`) and back."""
    from biped_drake.analysis.metrics import JointEnergy, WalkMetrics
    from biped_drake.gait import to_plain

    m = walks["3d", "powered"].metrics
    data = json.loads(json.dumps(to_plain(m.to_json())))
    assert set(data["per_joint"]["left_hip_roll"]) == {"supply_J", "copper_loss_J", "positive_work_J"}
    back = WalkMetrics.from_json(data)
    assert back == m and all(isinstance(e, JointEnergy) for e in back.per_joint.values())


def test_compare_writes_the_per_joint_figures(warm_gait, config, tmp_path):
    """`compare_modes` (sagittal, one step): metrics.json and `summary_json` (compare --json) carry
    each mode's per-joint figures; report.md tables them, a row per joint and the totals; the
    figure is written."""
    from biped_drake.analysis.report import compare_modes, summary_json
    from biped_drake.choices import MODE_KEYS
    from biped_drake.gait import to_plain

    result = compare_modes(warm_gait, config, steps=STEPS, out=tmp_path, progress=False)
    on_file = json.loads((tmp_path / "metrics.json").read_text())
    printed = json.loads(json.dumps(to_plain(summary_json(result["summary"]))))
    for key in MODE_KEYS:
        walk = result["summary"][key]
        expected = {j: e.to_json() for j, e in walk.metrics.per_joint.items()}
        assert on_file[key]["per_joint"] == expected, key
        assert printed[key]["per_joint"] == expected, key
        assert list(expected) == list(walk.log.joint_names), key
    assert (tmp_path / "per_joint_energy.png").is_file()
    text = (tmp_path / "report.md").read_text()
    table = text.split("## Energy per joint")[1].split("\n## ")[0]
    rows = [line for line in table.splitlines() if line.startswith("| ") and "joint |" not in line]
    assert len(rows) == 6 + 1, rows  # the joints and the totals
    total = result["summary"]["semi_active"].metrics.electrical_energy_J
    assert rows[-1].startswith("| **all joints** | ") and f"**{total:.3f}**" in rows[-1], rows[-1]


def test_the_3d_table_and_figure_have_every_joint(walks):
    """The report's table and bar chart of a 3D walk: twelve joints, each mode's bars side by side."""
    import matplotlib.pyplot as plt

    from biped_drake.analysis.plots import PER_JOINT_ROWS, per_joint_energy_figure
    from biped_drake.analysis.report import per_joint_lines

    by_mode = {mode: walks["3d", mode] for mode in MODES}
    lines = per_joint_lines({mode: w.metrics for mode, w in by_mode.items()})
    assert len(lines) == 2 + 12 + 1, lines
    assert lines[0].count("(J)") == 3 * len(MODES), lines[0]
    fig = per_joint_energy_figure(by_mode)
    try:
        axes = fig.axes
        assert len(axes) == len(PER_JOINT_ROWS)
        for ax, (field, label) in zip(axes, PER_JOINT_ROWS):
            assert "(J)" in ax.get_ylabel(), label
            assert len(ax.patches) == 12 * len(MODES), (field, len(ax.patches))
            for mode, container in zip(MODES, ax.containers):
                heights = [bar.get_height() for bar in container]
                want = [getattr(e, field) for e in by_mode[mode].metrics.per_joint.values()]
                assert heights == pytest.approx(want, rel=1e-12), (mode, field)
    finally:
        plt.close(fig)


# --- the designed 3D step -------------------------------------------------------------------


def _per_phase_trapezoid(gait, x) -> np.ndarray:
    """(..., n) -> per column: numpy's trapezoid phase by phase on the Gait's grid, summed."""
    return sum(np.trapezoid(x[gait.phase == p], gait.time[gait.phase == p], axis=0) for p in range(3))


@pytest.mark.parametrize("mode", MODES)
def test_the_designed_3d_step_is_the_drives_rule(warm_gait, default_gait3d, config, mode):
    """Per joint, the designed step's figures equal the drive's own rule on the Gait3D as a walk's
    drive gets it (`model.motor.drive_rows` of [command; gain; rate], the torque limit; nothing cut
    at the supply voltage on this step), integrated by numpy per phase, within 1e-12 J; the joints
    add up to the totals."""
    from biped_drake.design.checks.energy import gait3d_step_energy
    from biped_drake.model.motor import QUANTITIES, drive_rows

    g3 = default_gait3d
    on = g3.powered[mode]
    inputs = np.concatenate([np.where(on, g3.tau[mode], 0.0), on.astype(float), g3.joint_rates], axis=1)
    rows = dict(zip(QUANTITIES, drive_rows(inputs, config.motor, np.full(12, config.motor.torque_limit_Nm))))
    assert not rows["saturated"].any(), f"{mode}: the drive cuts a command, the designed torque is not delivered"
    expected = {
        "supply_J": _per_phase_trapezoid(warm_gait, rows["supply_power"]),
        "copper_loss_J": _per_phase_trapezoid(warm_gait, rows["copper_loss"]),
        "positive_work_J": _per_phase_trapezoid(warm_gait, np.maximum(rows["joint_power"], 0.0)),
    }
    e = gait3d_step_energy(warm_gait, g3, config, mode)
    assert list(e.per_joint) == list(g3.joint_names) and e.mode == mode
    for k, name in enumerate(g3.joint_names):
        for field, values in expected.items():
            got = e.per_joint[name][field]
            assert abs(got - values[k]) <= 1e-12, f"{mode} {name}: {field} {got:.12f} J, drive rule {values[k]:.12f} J"
    for field in expected:
        joints = sum(j[field] for j in e.per_joint.values())
        assert joints == pytest.approx(getattr(e, field), rel=SUM_RTOL), (
            f"{mode}: {field} {joints} vs {getattr(e, field)}"
        )
    assert e.supply_J > 0 and e.to_json()["per_joint"] == e.per_joint
    assert json.loads(json.dumps(e.to_json())) == e.to_json()


def _constant_step(u, w, on, names):
    """A hand-made step of 1.5 s (three phases of 0.5 s, 11 knots each, the boundary knots in both)
    holding the commands `u` (N*m), rates `w` (rad/s) and drivers `on` of the joints `names`."""
    time = np.concatenate([np.linspace(0.5 * p, 0.5 * (p + 1), 11) for p in range(3)])
    phase = np.repeat([0, 1, 2], 11)
    gait = types.SimpleNamespace(time=time, phase=phase)
    n = len(time)
    hold = {mode: np.tile(np.asarray(x, float), (n, 1)) for mode, x in (("semi-active", u), ("powered", u))}
    g3 = types.SimpleNamespace(
        joint_names=tuple(names),
        tau=hold,
        joint_rates=np.tile(np.asarray(w, float), (n, 1)),
        powered={mode: np.tile(np.asarray(on, bool), (n, 1)) for mode in MODES},
    )
    return gait, g3


@pytest.mark.parametrize("off_state", ["open", "short"])
def test_the_designed_3d_step_at_constant_torque(config, off_state):
    """Constant torques and rates over 1.5 s, worked by hand from V = i R + k N w, the gear's
    efficiency by the direction of the power, and the pwm supply max(V i, 0): a joint driving, one
    back-driven with V i < 0 (the supply pays nothing), one back-driven with V i > 0, one holding
    still, and one off (open: nothing; short: V = 0, i = -k N w / R, the brake's torque -b_e w)."""
    from biped_drake.design.checks.energy import gait3d_step_energy

    c = dc.replace(config, motor=dc.replace(config.motor, off_state=off_state))
    m = c.motor
    assert m.drive == "pwm" and m.standby_current_A == 0 and not m.count_no_load_current
    kN, R, eta = m.torque_constant_Nm_per_A * m.gear_ratio, m.winding_resistance_ohm, m.gearbox_efficiency
    b_e = m.back_emf_damping_Nms_per_rad
    T = 1.5
    names = ("left_hip_pitch", "left_knee", "left_ankle_pitch", "left_hip_roll", "right_knee")
    tau_j = np.array([0.5, -0.4, -1.0, 0.3, 0.0])  # delivered, N*m (the off joint's is set below)
    w = np.array([1.0, 0.8, 0.05, 0.0, 2.0])
    on = np.array([True, True, True, True, False])
    u = np.where(on, tau_j + b_e * w, 7.0)  # the command; an off joint's is never delivered
    expected = {}
    for k, name in enumerate(names):
        if on[k]:
            t = tau_j[k]
            i = t / (eta * kN) if t * w[k] >= 0 else t * eta / kN
            V = i * R + kN * w[k]
            expected[name] = {"supply_J": max(V * i, 0.0) * T, "copper_loss_J": i**2 * R * T, "work": t * w[k]}
        elif off_state == "short":
            i = -kN * w[k] / R
            expected[name] = {"supply_J": 0.0, "copper_loss_J": i**2 * R * T, "work": -b_e * w[k] ** 2}
        else:
            expected[name] = {"supply_J": 0.0, "copper_loss_J": 0.0, "work": 0.0}
        expected[name]["positive_work_J"] = max(expected[name].pop("work"), 0.0) * T
    V_i = [(tau_j[k] * eta / kN * R + kN * w[k]) * tau_j[k] * eta / kN for k in (1, 2)]
    assert V_i[0] < 0 < V_i[1], f"the back-driven cases' V i: {V_i}"  # the cases are the ones named
    gait, g3 = _constant_step(u, w, on, names)
    for mode in MODES:
        e = gait3d_step_energy(gait, g3, c, mode)
        for name in names:
            for field, want in expected[name].items():
                got = e.per_joint[name][field]
                assert got == pytest.approx(want, rel=1e-12, abs=1e-15), (
                    f"{off_state} {mode} {name}: {field} {got} vs {want}"
                )
        assert e.supply_J == pytest.approx(sum(x["supply_J"] for x in expected.values()), rel=1e-12)
    for field in ("supply_J", "copper_loss_J", "positive_work_J"):
        want = expected["left_hip_roll"][field] / sum(x[field] for x in expected.values())
        assert e.share(("hip_roll",), field) == pytest.approx(want, rel=1e-12), field


def test_gait3d_step_energy_refuses_an_unknown_mode(warm_gait, default_gait3d, config):
    from biped_drake.design.checks.energy import gait3d_step_energy

    with pytest.raises(ValueError, match="mode = 'passive'"):
        gait3d_step_energy(warm_gait, default_gait3d, config, "passive")
