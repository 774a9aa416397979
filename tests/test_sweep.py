"""The sweep engine (analysis/sweep.py) on an in-process Dask LocalCluster: two points, short walks;
the same numbers from one worker and from two; a rerun computes nothing; bad specs end with one
line and exit 2, naming the field, before any work."""

import dataclasses as dc
import json
import subprocess
import sys

import pytest

from biped_drake.analysis.sweep import NUMBERS, SweepError, SweepRow, load_spec, points, run_sweep


@pytest.fixture(scope="module")
def gait_file(warm_gait, tmp_path_factory):
    npz, _ = warm_gait.save(tmp_path_factory.mktemp("gait") / "gait")
    return npz


@pytest.fixture
def spec_path(tmp_path, gait_file):
    from pathlib import Path

    root = Path(__file__).resolve().parent.parent
    path = tmp_path / "spec.yaml"
    path.write_text(
        f"base: {root / 'configs' / 'paper.yaml'}\ngait: {gait_file}\n"
        "axes:\n  drive: {motor.drive: [pwm, linear]}\nsteps: 1\n"
    )
    return path


def _run(spec_path, out, workers):
    from distributed import Client, LocalCluster

    with LocalCluster(n_workers=workers, threads_per_worker=1, processes=False, dashboard_address=":0") as cluster:
        with Client(cluster) as client:
            return run_sweep(load_spec(spec_path), out, client=client, progress=False, log=lambda m: None)


def test_two_points_on_one_and_two_workers(spec_path, tmp_path):
    one = _run(spec_path, tmp_path / "one", 1)
    two = _run(spec_path, tmp_path / "two", 2)
    assert one["computed"] == two["computed"] == 2 and one["failed"] == 0, one["table"]["error"].tolist()
    a, b = one["table"], two["table"]
    for column in NUMBERS:
        assert a[column].equals(b[column]), f"{column}: 1 worker {a[column].tolist()} vs 2 workers {b[column].tolist()}"
    assert a["ratio"].notna().all() and (a["ratio"] > 0).all(), a["ratio"].tolist()
    assert (
        a.loc[a["motor.drive"] == "linear", "E_semi_J_per_step"].item()
        > a.loc[a["motor.drive"] == "pwm", "E_semi_J_per_step"].item()
    ), "the linear amplifier should cost more than PWM"
    for name in ("sweep.parquet", "sweep.csv", "sweep.png"):
        assert (tmp_path / "one" / name).stat().st_size > 100, name
    again = _run(spec_path, tmp_path / "one", 2)
    assert again["computed"] == 0 and again["skipped"] == 2, "a rerun recomputed finished points"
    assert again["table"][list(NUMBERS)].equals(a[list(NUMBERS)])


# a point's designed step as a SweepRow holds it (made-up numbers)
A_DESIGNED_STEP = {
    "J": 0.8,
    "feasible": True,
    "first_failing_check": "",
    "ssp_s": 0.5,
    "dsp1_s": 0.5,
    "dsp2_s": 0.5,
    "K_Nm_per_rad": {"ankle_pitch": 0.1, "knee": 1.5, "hip_pitch": 0.03},
}


def test_sweep_row_to_json_is_row_json():
    """SweepRow.to_json(): the fields set, in row.json's order, the stiffnesses flattened; a failed
    point is its error (and time) alone."""
    row = SweepRow(**A_DESIGNED_STEP, survival_semi=1.0, wall_time_s=2.0)
    assert list(row.to_json()) == [
        "J",
        "feasible",
        "first_failing_check",
        "ssp_s",
        "dsp1_s",
        "dsp2_s",
        "K_ankle_pitch_Nm_per_rad",
        "K_knee_Nm_per_rad",
        "K_hip_pitch_Nm_per_rad",
        "survival_semi",
        "wall_time_s",
    ]
    assert SweepRow(error="optimize: no", wall_time_s=1.0).to_json() == {"error": "optimize: no", "wall_time_s": 1.0}
    assert set(NUMBERS) <= {f.name for f in dc.fields(SweepRow)} | set(row.to_json())


def test_sweep_row_is_read_back_from_row_json():
    """SweepRow.from_json inverts to_json (the stiffnesses folded back into K_Nm_per_rad), for a
    full row, a failed one and an empty one; a key of no field is a TypeError (a rerun recomputes
    that point)."""
    full = SweepRow(
        **A_DESIGNED_STEP | {"feasible": False, "first_failing_check": "zmp"},
        E_semi_J_per_step=1.4,
        E_powered_J_per_step=1.1,
        ratio=1.3,
        C_et_semi=3.0,
        C_et_powered=float("inf"),
        distance_semi_m=0.08,
        distance_powered_m=0.0,
        fell=True,
        fall="powered: step 0 SSP: pelvis low",
        survival_semi=0.5,
        survival_powered=0.0,
        wall_time_s=2.0,
    )
    for row in (full, SweepRow(error="optimize: no", wall_time_s=1.0), SweepRow()):
        data = json.loads(json.dumps(row.to_json()))
        assert SweepRow.from_json(data) == row
        assert SweepRow.from_json(data).to_json() == data
    with pytest.raises(TypeError):
        SweepRow.from_json({"J": 0.8, "overrides": {}})


@pytest.mark.parametrize(
    "axes, names",
    [
        ("  bad: {robot.no_such_field: [1, 2]}\n", "robot.no_such_field"),
        ("  bad: {motor.drive: [pwm, bogus]}\n", "motor.drive"),
        ("  bad: {robot.joint_damping_Nms_per_rad: [-1.0]}\n", "robot.joint_damping_Nms_per_rad"),
        ("  bad: {timing.t3_s: [0.5, 0.7], timing.t4_s: [1.0]}\n", "axes.bad"),
    ],
)
def test_bad_spec_names_the_field(spec_path, axes, names):
    text = spec_path.read_text().split("axes:")[0] + "axes:\n" + axes + "steps: 1\n"
    spec_path.write_text(text)
    with pytest.raises(SweepError, match=names.replace(".", r"\.")):
        points(load_spec(spec_path))


def test_cli_bad_spec_exits_2_before_any_work(spec_path, tmp_path):
    spec_path.write_text(spec_path.read_text().replace("motor.drive", "motor.drives"))
    out = tmp_path / "out"
    r = subprocess.run(
        [sys.executable, "-m", "biped_drake", "sweep", str(spec_path), "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "motor.drives" in lines[0] and "Traceback" not in r.stderr, r.stderr
    assert not out.exists(), "a refused sweep wrote its folder"


def test_robustness_stage_is_the_monte_carlo(spec_path, tmp_path, warm_gait, config):
    """stages [robustness]: a point's survival is the share of its samples that walked, the same
    samples `analysis.robustness.run_sample` walks."""
    from biped_drake.analysis.robustness import run_sample

    spec_path.write_text(
        spec_path.read_text().replace("[pwm, linear]", "[pwm]")
        + "stages: [robustness]\nrobustness: {samples: 2, steps: 2, modes: [semi-active]}\n"
    )
    result = _run(spec_path, tmp_path / "rb", 1)
    assert result["failed"] == 0, result["table"]["error"].tolist()
    survival = result["table"]["survival_semi"].item()
    rows = [
        r
        for i in range(2)
        for r in run_sample(
            warm_gait, config, index=i, seed=0, fraction=0.1, dim="sagittal", modes=("semi-active",), steps=2
        )
    ]
    expected = sum(r["survived"] for r in rows) / len(rows)
    assert survival == expected, f"sweep survival {survival} against the Monte Carlo's {expected}"
    assert (tmp_path / "rb" / "sweep.png").stat().st_size > 100


@pytest.mark.parametrize(
    "options, names",
    [
        ("{samples: 0}", "robustness.samples"),
        ("{perturb: 2}", "robustness.perturb"),
        ("{modes: [walk]}", "robustness.modes"),
        ("{fraction: 0.1}", "robustness.fraction"),
    ],
)
def test_bad_robustness_options_name_the_field(spec_path, options, names):
    spec_path.write_text(spec_path.read_text() + f"stages: [robustness]\nrobustness: {options}\n")
    with pytest.raises(SweepError, match=names.replace(".", r"\.")):
        load_spec(spec_path)


@pytest.mark.parametrize(
    "name, count", [("damping_timing", 9), ("spring_scale", 7), ("margins", 6), ("robot_scale", 4)]
)
def test_committed_studies_resolve(name, count):
    """Every point of the committed studies is a valid config (checked before any work)."""
    from pathlib import Path

    spec = load_spec(Path(__file__).resolve().parent.parent / "studies" / f"{name}.yaml")
    pts = points(spec)
    assert len(pts) == count and len({p.key for p in pts}) == count, [p.overrides for p in pts]


def test_fixed_stiffness_holds_k_in_the_optimizer(config):
    """springs.fixed_stiffness: the optimizer's K bounds collapse onto the config's K."""
    import dataclasses as dc

    import numpy as np

    from biped_drake.config import PITCH_JOINTS
    from biped_drake.design.optimizer.bounds import bounds
    from biped_drake.design.optimizer.step_models import StepModels

    springs = dc.replace(config.springs, fixed_stiffness=True)
    c = dc.replace(config, springs=springs)
    models = StepModels(c)
    st = models.shooting(models.springs("linear"), (0.5, 0.5, 0.5), free_rest_angles=True)
    lo, hi = bounds(st)
    k = [springs.stiffness_Nm_per_rad.as_dict()[j] for j in PITCH_JOINTS]
    assert np.array_equal(lo[st.layout.k], k) and np.array_equal(hi[st.layout.k], k), (lo[st.layout.k], k)
    lo_free, hi_free = bounds(
        StepModels(config).shooting(models.springs("linear"), (0.5, 0.5, 0.5), free_rest_angles=True)
    )
    assert np.all(hi_free[st.layout.k] > lo_free[st.layout.k]), "K should be free by default"


def test_robot_scale_corners_are_the_committed_robots():
    """studies/robot_scale.yaml's grid runs through configs/paper.yaml and configs/robots/."""
    from pathlib import Path

    from biped_drake.config import dump_config, load_config

    root = Path(__file__).resolve().parent.parent
    pts = points(load_spec(root / "studies" / "robot_scale.yaml"))
    robots = [None, "configs/robots/long_thighs.yaml", "configs/robots/heavy_pelvis.yaml"]
    for p, robot in zip(pts, robots):
        assert p.config_yaml == dump_config(load_config(root / robot if robot else None)), p.overrides
