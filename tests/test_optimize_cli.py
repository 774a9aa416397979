"""`biped-drake optimize`: bad input exits 2 with one line; no feasible step exits 3 naming the
constraint and writes no gait file."""

import subprocess
import sys


def _run(*args, timeout=600):
    return subprocess.run(
        [sys.executable, "-m", "biped_drake", "optimize", *args], capture_output=True, text=True, timeout=timeout
    )


def test_missing_warm_start_is_bad_input(tmp_path):
    r = _run("--warm-start", str(tmp_path / "nope.yaml"), "--out", str(tmp_path / "out"))
    assert r.returncode == 2 and "warm-start file not found" in r.stderr and r.stderr.count("\n") == 1, r.stderr
    assert not (tmp_path / "out").exists()


def test_out_of_range_option_is_bad_input(tmp_path):
    r = _run("--starts", "0", "--out", str(tmp_path / "out"))
    assert r.returncode == 2 and "--starts" in r.stderr


def test_infeasible_timing_exits_3_and_writes_nothing(tmp_path):
    """A 0.6 s step (SSP and DSPs 0.2 s each, no lengthening allowed), on a coarse grid: the swing
    leg cannot clear the floor on its springs that fast, so no semi-active step; with --json the
    closest step's binding constraint is printed as one JSON object. Forward
    differences: exact ones would compile this step's own programs (a minute) to find nothing."""
    config = tmp_path / "short.yaml"
    config.write_text(
        "timing:\n  t3_s: 0.2\n  t4_s: 0.4\n  t5_s: 0.6\n"
        "optimization:\n  ssp_lengthen_factors: [1.0]\n  dsp_lengthen_factors: [1.0]\n"
        "  integration_step_s: 0.02\n  dsp_samples: 11\n  gradients: forward_difference\n"
    )
    r = _run("--config", str(config), "--json", "--out", str(tmp_path / "out"))
    assert r.returncode == 3, r.stderr[-2000:]
    last = r.stderr.strip().splitlines()[-1]
    assert last.startswith("error: no feasible step") and "violated by" in last, last
    assert not (tmp_path / "out").exists()
    import json

    import numpy as np

    (line,) = r.stdout.strip().splitlines()  # --json: one object, also when no step is found
    summary = json.loads(line)
    assert summary["feasible"] is False and summary["error"] in last, summary
    closest = summary["closest"]
    assert closest["binding_constraint"] in last and closest["violation"] > 0, closest
    assert np.allclose(closest["durations_s"], [0.2, 0.2, 0.2], atol=1e-12), closest
