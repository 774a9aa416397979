"""`biped-drake optimize` on a coarse grid: JSON keys, files, and exit 3 exactly when infeasible."""

import json
import subprocess
import sys

import yaml

KEYS = ("method", "solver", "J", "J_phases", "springs", "wall_time_s", "gait_file", "evaluation")
EVALUATION = ("feasible", "max_passive_torque_Nm", "max_passive_torque_ratio", "min_clearance_m",
              "max_friction_ratio", "min_zmp_margin_m", "max_continuity_error", "max_posture_speed",
              "periodicity_error")


def test_optimize_reports_and_saves(tmp_path):
    config = tmp_path / "coarse.yaml"
    config.write_text("optimization:\n  intervals: [6, 3, 3]\n  ssp_lengthen_factors: [2.0]\n")
    out = subprocess.run([sys.executable, "-m", "biped_drake", "optimize", "--method", "collocation", "--config", str(config),
                          "--out", str(tmp_path / "out"), "--json"], capture_output=True, text=True, timeout=600)
    result = json.loads(out.stdout)
    for key in KEYS:
        assert key in result, key
    for key in EVALUATION:
        assert key in result["evaluation"], key
    feasible = result["evaluation"]["feasible"]
    assert out.returncode == (0 if feasible else 3), out.stderr
    if not feasible:
        assert result["evaluation"]["first_failing_check"] in out.stderr
    summary = yaml.safe_load((tmp_path / "out" / "gait_collocation_linear.yaml").read_text())
    assert summary["feasible"] is feasible and summary["method"] == "collocation"
    assert (tmp_path / "out" / "gait_collocation_linear.npz").is_file()
