"""Energy of a designed step through the drive model (biped_drake.design.checks.energy): the per-cause split
against the totals, against the simulated walk (a second method), the open-chain feedforward in
single support, and the optimizer's electrical cost."""

import dataclasses as dc
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from biped_drake.design.checks.energy import CAUSES, gait_torque, step_energy

ROOT = Path(__file__).resolve().parent.parent
WARM = ROOT / "configs" / "warm_starts" / "paper_linear.yaml"


@pytest.mark.parametrize("drive", ["pwm", "pwm_regenerative", "linear"])
@pytest.mark.parametrize("mode", ["semi-active", "powered"])
def test_causes_sum_to_the_totals(config, warm_gait, mode, drive):
    e = step_energy(warm_gait, config, mode=mode, motor=dc.replace(config.motor, drive=drive))
    assert e["model_residual_Nm"] < 1e-6, (
        f"{mode}: causes do not rebuild the Gait's torques ({e['model_residual_Nm']:.2e} N*m)"
    )
    for j, name in enumerate(e["joints"]):
        s = sum(e["causes"][c]["supply_J"][j] for c in CAUSES)
        assert s == pytest.approx(e["per_joint_supply_J"][j], rel=1e-9, abs=1e-12), f"{mode} {drive} {name}: supply"
    cu = sum(sum(e["causes"][c]["copper_J"]) for c in CAUSES)
    assert cu == pytest.approx(e["copper_J"], rel=1e-9), f"{mode} {drive}: copper"
    assert e["supply_J"] >= e["copper_J"] - 1e-12 or drive == "pwm_regenerative"
    if mode == "powered":
        assert all(v == 0.0 for v in e["causes"]["springs"]["supply_J"]), "powered: no springs"


def test_designed_energy_matches_the_simulated_walk(config, warm_gait):
    """The drive model on the designed step against the drive System in a 4-step walk."""
    from biped_drake.analysis.metrics import integrate
    from biped_drake.analysis.walk import run_walking

    steps = 4
    for mode in ("semi-active", "powered"):
        design = step_energy(warm_gait, config, mode=mode)["supply_J"]
        walk = run_walking(warm_gait, config, mode=mode, steps=steps, rest_s=0.0)
        assert not walk.run.fell, f"{mode}: {walk.run.fall}"
        log = walk.log
        T = warm_gait.step_duration
        later = log.times >= T  # after the first step's start from rest
        simulated = float(integrate(log.times[later], log.drive.supply_power[later].sum(axis=1))) / (steps - 1)
        assert simulated == pytest.approx(design, rel=0.06), (
            f"{mode}: simulated {simulated:.4f} J/step vs designed {design:.4f}"
        )


def test_open_chain_feedforward_is_the_closed_chain_one_in_single_support(config, warm_gait):
    from biped_drake.sim.walking import open_chain_feedforward

    ff = open_chain_feedforward(warm_gait, config)
    closed = gait_torque(warm_gait, "powered", config)
    ssp = warm_gait.phase == 0
    assert np.abs(ff[ssp] - closed[ssp]).max() < 1e-6, "SSP: one foot on the floor, one split"
    dsp = ~ssp
    assert np.abs(ff[dsp] - closed[dsp]).max() > 1e-3, "DSP: the open-chain split differs from the Gait's"


def test_optimizer_electrical_cost_lowers_the_supply_energy(tmp_path):
    """Both costs from the warm start, with forward differences: the electrical cost is a program of
    its own, which the default exact gradients would compile (a minute) for this one check."""
    runs = {}
    for cost in ("torque_squared", "electrical"):
        r = subprocess.run(
            [
                sys.executable,
                "-m",
                "biped_drake",
                "optimize",
                "--warm-start",
                str(WARM),
                "--cost",
                cost,
                "--gradients",
                "forward_difference",
                "--out",
                str(tmp_path / cost),
                "--json",
            ],
            capture_output=True,
            text=True,
            cwd=ROOT,
            timeout=600,
        )
        assert r.returncode == 0, r.stderr[-2000:]
        runs[cost] = json.loads(r.stdout)
    t, e = runs["torque_squared"], runs["electrical"]
    assert e["evaluation"]["feasible"], e["evaluation"]["first_failing_check"]
    semi = lambda r, k: r["step_energy"]["semi-active"][k]  # noqa: E731
    assert semi(e, "supply_J") < semi(t, "supply_J"), "the electrical optimum draws no less than the torque optimum"
    assert semi(e, "J_tau") >= semi(t, "J_tau") - 1e-6, "the torque optimum's J_tau must be the lower"


def test_energy_cli_refuses_bad_input_before_work(tmp_path):
    r = subprocess.run(
        [sys.executable, "-m", "biped_drake", "energy", "--steps", "0", "--out", str(tmp_path)],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=60,
    )
    assert r.returncode == 2 and "--steps" in r.stderr and "Traceback" not in r.stderr, r.stderr
    bad = tmp_path / "bad.yaml"
    bad.write_text("motor:\n  drive: diesel\n")
    r = subprocess.run(
        [sys.executable, "-m", "biped_drake", "energy", "--readings", str(bad), "--out", str(tmp_path / "o")],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=60,
    )
    assert r.returncode == 2 and "motor.drive" in r.stderr and "Traceback" not in r.stderr, r.stderr
    assert not (tmp_path / "o").exists(), "nothing written on bad input"


def test_energy_study_end_to_end(tmp_path):
    """One reading, one step per walk: the table, the figure and the numbers agree with each other.
    Exact gradients: baseline b''s cost runs on the torque cost's programs (a number of them)."""
    reading = ROOT / "configs" / "readings" / "servo_regenerative.yaml"
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "biped_drake",
            "energy",
            "--readings",
            str(reading),
            "--steps",
            "1",
            "--out",
            str(tmp_path),
        ],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=900,
    )
    assert r.returncode == 0, r.stderr[-2000:]
    assert "energy study: 100%" in r.stderr and "6/6" in r.stderr, r.stderr[-2000:]  # its bar, on stderr
    study = json.loads((tmp_path / "energy.json").read_text())
    rows = {row["baseline"]: row for row in study["rows"]}
    assert set(rows) == {"a", "b'", "c"}, rows
    for b, row in rows.items():
        assert not row["fell"], f"baseline {b} fell"
        assert row["ratio"] == pytest.approx(row["E_semi_J_per_step"] / row["E_powered_J_per_step"], rel=1e-12)
        assert row["durations_s"] == [0.5, 0.5, 0.5], row["durations_s"]
    assert rows["a"]["E_semi_J_per_step"] == rows["c"]["E_semi_J_per_step"], "one semi-active walk for both baselines"
    assert (tmp_path / "attribution_servo_regenerative.png").stat().st_size > 10_000
    assert "| servo_regenerative | pwm_regenerative | a |" in (tmp_path / "energy.md").read_text()
