"""Section IV's procedure (design.optimizer.paper_procedure) on a short, coarse step (0.2 s phases, 20 ms
Gamma_SSP steps, 11 DSP samples, forward differences): the fourth modification's cross-iteration
stops on its own tolerance and reports the SSP violation it is left with; the K grid on Dask gives
the serial loop's candidates; `optimize --method paper --json` prints one object when no step
is found, naming the centre-of-pressure row when the ZMP check is what fails (at the paper's
timing)."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from biped_drake.config import PITCH_JOINTS, config_from_yaml
from biped_drake.design.optimizer.paper_procedure import (
    active_leg_angles,
    cross_iterate,
    grid_candidates,
    phase_violation,
)
from biped_drake.design.optimizer.step_models import FEASIBLE, StepModels

SHORT = (
    "timing:\n  t3_s: 0.2\n  t4_s: 0.4\n  t5_s: 0.6\n"
    "optimization:\n  ssp_lengthen_factors: [1.0]\n  dsp_lengthen_factors: [1.0]\n"
    "  integration_step_s: 0.02\n  dsp_samples: 11\n  gradients: forward_difference\n"
)
DURATIONS = (0.2, 0.2, 0.2)


def optimize_paper_json(config, out):
    """`biped-drake optimize --method paper --workers 1 --json` on a config file, in a subprocess."""
    return subprocess.run(
        [sys.executable, "-m", "biped_drake", "optimize", "--method", "paper", "--workers", "1"]
        + ["--config", str(config), "--out", str(out), "--json"],
        capture_output=True,
        text=True,
        timeout=300,
    )


@pytest.fixture(scope="module")
def models():
    return StepModels(config_from_yaml(SHORT, source="short step"))


def test_cross_iteration_stops_on_its_tolerance_and_reports_its_violation(models):
    """One K point: the rounds stop when theta_a_SSP(t) changes less than cross_tolerance_rad
    between the two parts (or at cross_rounds); the violation it reports is the SSP's own at the
    returned parameters, named; posture 3 is met when the SSP's constraints are."""
    p = models.config.optimization.paper_procedure
    st = models.shooting(models.springs("linear", dict(zip(PITCH_JOINTS, (0.5, 0.5, 0.5)))), DURATIONS)
    x, info = cross_iterate(st, st.initial_parameters(), solver="snopt")
    assert 1 <= info["rounds"] <= p.cross_rounds, info
    if info["converged"]:
        assert info["last_change_rad"] < p.cross_tolerance_rad, info
    else:
        assert info["rounds"] == p.cross_rounds and info["last_change_rad"] >= p.cross_tolerance_rad, info
    v, worst = phase_violation(st, x, "SSP")
    assert (v, worst) == (info["violation"], info["worst"]), (v, worst, info)
    assert worst.startswith("SSP: ") or v == 0.0, worst
    names = st.outputs(x[None], enforce_zmp=False)[4]
    G, lo, hi = st.outputs(x[None], enforce_zmp=False)[1:4]
    posture = np.array(["posture 3" in n for n in names])
    posture_miss = float(np.max(np.abs(G[0][posture] - lo[posture])))
    if v <= FEASIBLE:
        assert posture_miss <= FEASIBLE, f"SSP feasible but posture 3 missed by {posture_miss:.3g}"
    else:  # what the split is left with, named in the report
        assert worst in info["worst"], (worst, info)
    assert active_leg_angles(st, x).shape == (len(st.t_ssp), 3)


def test_dask_grid_gives_the_serial_candidates(models):
    """Two K points, solved in this process one after another and on a two-worker in-process
    LocalCluster: the same parameters, J and binding constraint, in grid order."""
    from distributed import Client, LocalCluster

    grid = [(0.5, 0.5, 0.5), (0.0, 1.0, 0.0)]
    serial = grid_candidates(models, grid, DURATIONS, free_rest_angles=False, solver="snopt")
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=False, dashboard_address=":0") as cluster:
        with Client(cluster) as client:
            dask = grid_candidates(models, grid, DURATIONS, free_rest_angles=False, solver="snopt", client=client)
    assert [r["K"] for _, r in serial] == [r["K"] for _, r in dask] == [list(k) for k in grid]
    for (a, ra), (b, rb) in zip(serial, dask):
        assert np.array_equal(a.x, b.x), f"K {ra['K']}: parameters differ by {np.max(np.abs(a.x - b.x)):.3g}"
        assert (a.J, a.violation, a.worst) == (b.J, b.violation, b.worst), (ra["K"], a.worst, b.worst)


def test_failed_search_prints_one_json_object(tmp_path):
    """No step at 0.2 s phases with one K (springs.fixed_stiffness): exit 3, the error line names
    the phase and constraint, stdout is one JSON object with the closest point (no bar on it), and
    the K grid's bar, with the time left, is on stderr."""
    config = tmp_path / "short.yaml"
    config.write_text(SHORT + "springs:\n  fixed_stiffness: true\n")
    r = optimize_paper_json(config, tmp_path / "out")
    assert r.returncode == 3, r.stderr[-2000:]
    assert "K grid, SSP 0.20 s: 100%" in r.stderr and "<00:00" in r.stderr, r.stderr[-2000:]
    (line,) = r.stdout.strip().splitlines()
    summary = json.loads(line)
    c = summary["closest"]
    assert summary["feasible"] is False and c["binding_constraint"] in summary["error"], summary["error"]
    assert c["binding_constraint"].split(":")[0] in ("SSP", "DSP1", "DSP2"), c["binding_constraint"]
    assert c["violation"] > FEASIBLE and np.isfinite(c["J_optimizer"]) and c["wall_time_s"] > 0, c
    k = c["springs"]["stiffness_Nm_per_rad"]
    assert [k[j] for j in PITCH_JOINTS] == [0.5, 0.5, 0.5], k  # the config's K, the one grid point
    (tried,) = c["durations_tried"]
    (point,) = tried["points"]
    assert point["worst"] == c["binding_constraint"] and point["ssp"]["ssp_solve"] == "cross_iteration_then_joint"
    assert not (tmp_path / "out").exists()


def test_search_whose_zmp_fails_names_its_centre_of_pressure_row(tmp_path):
    """The paper's timing at one K (0/1/0 N*m/rad) with no lengthening left: the phases solved
    with the ZMP relaxed meet every other row, the ZMP check fails, and the error, the JSON's
    closest point and the schedule's record name the same centre-of-pressure row, its phase among
    the failing ones, its violation the worst of the rows with the ZMP enforced."""
    config = tmp_path / "zmp.yaml"
    config.write_text(
        f"base: {Path(__file__).parents[1] / 'configs' / 'paper.yaml'}\n"
        "springs:\n  fixed_stiffness: true\n  stiffness_Nm_per_rad: {hip_pitch: 0.0, knee: 1.0, ankle_pitch: 0.0}\n"
        "optimization:\n  ssp_lengthen_factors: [1.0]\n  dsp_lengthen_factors: [1.0]\n"
        "  gradients: forward_difference\n"
    )
    r = optimize_paper_json(config, tmp_path / "out")
    assert r.returncode == 3, r.stderr[-2000:]
    summary = json.loads(r.stdout.strip().splitlines()[-1])
    c = summary["closest"]
    (tried,) = c["durations_tried"]
    (point,) = tried["points"]
    assert point["violation"] <= FEASIBLE, f"ZMP relaxed, '{point['worst']}' violated by {point['violation']:.3g}"
    assert "ZMP still fails" in summary["error"] and c["binding_constraint"] in summary["error"], summary["error"]
    assert "centre of pressure" in c["binding_constraint"] and c["violation"] > FEASIBLE, c
    assert c["binding_constraint"].split(":")[0] in tried["zmp_failing_phases"], (c, tried["zmp_failing_phases"])
    assert (tried["zmp_worst"], tried["zmp_violation"]) == (c["binding_constraint"], c["violation"]), tried
    assert c["J_optimizer"] == pytest.approx(point["J"], rel=1e-12), (c["J_optimizer"], point["J"])
