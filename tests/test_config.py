"""Config loading and validation: one line naming the field, exit code 2."""

import subprocess
import sys
from pathlib import Path

import pytest

from biped_drake.config import BipedConfig, ConfigError, config_from_yaml, load_config


def test_paper_yaml_is_the_default(config):
    assert config == BipedConfig()
    assert config.timing.t3_s == 0.5 and config.foot.mu_static == 1.05


@pytest.mark.parametrize(
    "text, field",
    [
        ("robot: {shank: {mass_kg: -1.0}}", "robot.shank.mass_kg"),
        ("robot: {thigh: {length_m: 0.0}}", "robot.thigh.length_m"),
        ("timing: {t3_s: 1.2}", "timing"),
        ("timing: {t5_s: 0.9}", "timing"),
        ("springs: {stiffness_Nm_per_rad: {knee: -3.0}}", "springs.stiffness_Nm_per_rad.knee"),
        ("foot: {mu_static: 0.0}", "foot.mu_static"),
        ("foot: {mu_static: -1.0}", "foot.mu_static"),
        ("springs: {modee: linear}", "springs.modee"),
        ("sprungs: {}", "sprungs"),
        ("robot: {shank: {mass_kg: heavy}}", "robot.shank.mass_kg"),
        ("timing: {t1_s: [0]}", "timing.t1_s"),
        ("springs: {mode: nonlinear}", "springs.mode"),
        ("optimization: {polynomial_order: 7.5}", "optimization.polynomial_order"),
        ("controller: {handover_fraction_of_cycle: 0.9}", "controller.handover_fraction_of_cycle"),
        ("simulation: {fall_pelvis_roll_deg: 95.0}", "simulation.fall_pelvis_roll_deg"),
        ("controller: {passive_powered_3d: [knee]}", "controller.passive_powered_3d"),
        ("controller: {passive_powered_3d: [hip_roll, hip_roll]}", "controller.passive_powered_3d"),
        ("robot: {pelvis: {inertia_box_m: [0.09, 0.0, 0.03]}}", "robot.pelvis.inertia_box_m"),
        ("robot: {joint_limits_deg: {knee: [120.0, -5.0]}}", "robot.joint_limits_deg.knee"),
        ("robot: {urdf: no_such_file.urdf}", "robot.urdf"),
        ("robot: {urdf: package://other/robot.urdf}", "robot.urdf"),
        ("foot: {sole_thickness_m: 0.02}", "foot.sole_thickness_m"),
        ("motor: {torque_limit_Nm: 0.0}", "motor.torque_limit_Nm"),
        ("robot: {sensor_offset_deg: -1.0}", "robot.sensor_offset_deg"),
        ("robot: {sensor_offset_deg: .nan}", "robot.sensor_offset_deg"),
        ("robot: {sensor_offset_seed: -1}", "robot.sensor_offset_seed"),
        ("robot: {sensor_offset_seed: 0.5}", "robot.sensor_offset_seed"),
        ("robot: {gear_backlash_deg: 90.0}", "robot.gear_backlash_deg"),
        ("motor: {standby_current_A: -0.05}", "motor.standby_current_A"),
        ("optimization: {swing: powered, swing_ankle: passive}", "optimization.swing_ankle"),
        ("optimization: {swing: powered, dsp_passive_ankle: powered}", "optimization.dsp_passive_ankle"),
        ("optimization: {swing: powered, swing_ankle: free}", "optimization.swing_ankle"),
        ("optimization: {swing: flying}", "optimization.swing"),
    ],
)
def test_bad_value_names_the_field(text, field):
    with pytest.raises(ConfigError) as info:
        config_from_yaml(text, source="bad.yaml")
    message = str(info.value)
    assert message.startswith(f"bad.yaml: {field}"), message
    assert "\n" not in message


def test_negative_stiffness_message_reads_as_documented():
    with pytest.raises(
        ConfigError, match=r"^bad.yaml: springs.stiffness_Nm_per_rad.knee = -3.0: stiffness must be >= 0$"
    ):
        config_from_yaml("springs: {stiffness_Nm_per_rad: {knee: -3.0}}", source="bad.yaml")


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "biped_drake", *args], capture_output=True, text=True, timeout=300)


def test_cli_bad_config_exits_2_with_one_line(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("springs:\n  stiffness_Nm_per_rad:\n    knee: -3.0\n")
    out = run_cli("stand", "--config", str(bad), "--duration", "0.1", "--out", str(tmp_path / "out"))
    assert out.returncode == 2, out.stderr
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1, out.stderr
    assert "springs.stiffness_Nm_per_rad.knee = -3.0: stiffness must be >= 0" in lines[0]
    assert not (tmp_path / "out").exists(), "no output may be written for a bad config"


def test_cli_missing_config_exits_2_naming_the_path(tmp_path):
    missing = tmp_path / "nope.yaml"
    out = run_cli("stand", "--config", str(missing))
    assert out.returncode == 2
    assert str(missing) in out.stderr and len(out.stderr.strip().splitlines()) == 1, out.stderr


def test_load_config_missing_file(tmp_path):
    with pytest.raises(ConfigError, match="not found"):
        load_config(tmp_path / "missing.yaml")


def test_a_reading_overrides_its_base(tmp_path):
    """`base:` merges section by section: the fields a reading names change, the rest stay."""
    base = load_config()
    reading = load_config(Path(__file__).resolve().parent.parent / "configs" / "readings" / "mechanical_damping.yaml")
    assert reading.robot.joint_damping_Nms_per_rad == 0.488 and reading.motor.back_emf_compensated
    assert reading.motor.back_emf_damping_Nms_per_rad == 0.0
    assert reading.robot.shank == base.robot.shank and reading.timing == base.timing, "unnamed fields must stay"
    bad = tmp_path / "bad.yaml"
    bad.write_text("base: nope.yaml\n")
    with pytest.raises(ConfigError, match=r"base: .*nope.yaml: config file not found"):
        load_config(bad)
    loop = tmp_path / "loop.yaml"
    loop.write_text("base: loop.yaml\n")
    with pytest.raises(ConfigError, match="includes itself"):
        load_config(loop)


def test_back_emf_damping_is_k_t_n_squared_over_r(config):
    """The default servo: (k_t N)^2 / R = (0.007647 * 254)^2 / 8 = 0.4716 N*m*s/rad while its driver
    is on; with the mechanical 0.0165 that is section V's identified 0.488."""
    m = config.motor
    assert m.back_emf_damping_Nms_per_rad == pytest.approx(0.4716, abs=1e-4)
    assert config.robot.joint_damping_Nms_per_rad + m.back_emf_damping_Nms_per_rad == pytest.approx(0.488, abs=1e-3)


def test_every_committed_config_loads():
    """Every config under configs/ (the paper's, the readings, the controllers)
    passes the loader's checks, and each of them but the paper's changes something from it."""
    from biped_drake.config import dump_config

    root = Path(__file__).resolve().parent.parent / "configs"
    paper = dump_config(load_config(root / "paper.yaml"))
    paths = [p for folder in ("readings", "controllers", "robots") for p in sorted(root.glob(f"{folder}/*.yaml"))]
    assert len(paths) >= 8, [p.name for p in paths]
    for path in paths:
        assert dump_config(load_config(path)) != paper, f"{path.name} is the paper's config"
