"""Standing in posture 1 under PD + static feedforward: no fall, < 1 mm drift, < 0.5 mm slip."""

import json
import subprocess
import sys

import numpy as np
import pytest

from biped_drake.model.plant import make_biped_plant
from biped_drake.model.postures import posture_to_q
from biped_drake.model.spring_sizing import resolve_spring_set
from biped_drake.model.statics import static_feedforward
from biped_drake.sim.standing import run_standing


@pytest.mark.parametrize(
    "dim, springs",
    [("3d", "linear"), ("sagittal", "linear"), ("3d", "composite"), ("sagittal", "composite"), ("3d", "none")],
)
def test_stands_still(config, dim, springs):
    m = run_standing(config, dim=dim, springs=springs, duration_s=3.0).metrics
    assert not m["fell"], f"{dim}/{springs}: fell"
    assert m["max_pelvis_drift_m"] < 1e-3, f"{dim}/{springs}: pelvis drift {m['max_pelvis_drift_m']:.2e} m"
    assert m["max_foot_slip_m"] < 0.5e-3, f"{dim}/{springs}: foot slip {m['max_foot_slip_m']:.2e} m"


def test_without_feedforward_it_sags(config, monkeypatch):
    """The static feedforward matters: with PD alone the pelvis sags >10x further."""
    from biped_drake.sim import standing

    with_ff = run_standing(config, dim="sagittal", springs="none", duration_s=1.0).metrics
    monkeypatch.setattr(
        standing, "static_feedforward", lambda handles, q, **kw: (np.zeros(handles.num_actuators), None, 0.0)
    )
    without = run_standing(config, dim="sagittal", springs="none", duration_s=1.0).metrics
    assert without["max_pelvis_drift_m"] > 10 * with_ff["max_pelvis_drift_m"], (without, with_ff)


@pytest.mark.parametrize("springs", ["none", "linear"])
def test_static_feedforward_balances_exactly(config, postures, springs):
    spring_set = resolve_spring_set(config, postures, mode=springs) if springs != "none" else None
    handles = make_biped_plant(config, dim="3d", springs=springs, spring_set=spring_set)
    q = posture_to_q(handles, postures.by_index[1])
    u, wrenches, residual = static_feedforward(handles, q, springs=spring_set)
    assert residual < 1e-9
    weight = handles.plant.CalcTotalMass(handles.plant.CreateDefaultContext()) * 9.81
    assert sum(F[5] for F in wrenches.values()) == pytest.approx(weight, rel=1e-9)


def test_cli_stand_json_and_help(tmp_path):
    out = subprocess.run(
        [
            sys.executable,
            "-m",
            "biped_drake",
            "stand",
            "--dim",
            "3d",
            "--springs",
            "linear",
            "--duration",
            "0.5",
            "--json",
            "--out",
            str(tmp_path),
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert out.returncode == 0, out.stderr
    m = json.loads(out.stdout)
    for key in ("fell", "max_pelvis_drift_m", "max_foot_slip_m", "real_time_factor"):
        assert key in m, key
    assert json.loads((tmp_path / "stand.json").read_text()) == m
    assert (tmp_path / "stand.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    help_text = subprocess.run([sys.executable, "-m", "biped_drake", "--help"], capture_output=True, text=True).stdout
    assert "stand" in help_text
