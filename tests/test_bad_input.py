"""Every command, given bad input, ends with one line and exit 2: no traceback, and nothing
written. Bad input: malformed configs, a robot that cannot stand, garbage, truncated and foreign
.npz files, a Gait of another robot, out-of-range options, an unreachable sway, an output folder
that cannot be written."""

import subprocess
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent
CONFIGS = {
    "not YAML": "robot: [unclosed\n",
    "unknown field": "robot:\n  no_such_field: 1\n",
    "wrong type": "robot:\n  foot_mass_kg: heavy\n",
    "out of range": "foot:\n  mu_static: -1.0\n",
}


@pytest.fixture(scope="module")
def files(warm_gait, tmp_path_factory):
    """A real gait file and the bad ones: garbage, truncated, foreign, missing."""
    d = tmp_path_factory.mktemp("bad")
    good, _ = warm_gait.save(d / "gait")
    (d / "garbage.npz").write_bytes(b"\x00not a zip at all" * 10)
    data = good.read_bytes()
    (d / "truncated.npz").write_bytes(data[: len(data) // 2])
    np.savez(d / "foreign.npz", x=np.arange(3), y=np.eye(2))
    for name, text in CONFIGS.items():
        (d / f"{name.replace(' ', '_')}.yaml").write_text(f"base: {ROOT / 'configs' / 'paper.yaml'}\n" + text)
    (d / "stiff_ankles.yaml").write_text(  # no posture 1 within these limits
        f"base: {ROOT / 'configs' / 'paper.yaml'}\nrobot:\n  joint_limits_deg: {{ankle_pitch: [-5.0, 5.0]}}\n"
    )
    blocker = d / "a_file"
    blocker.write_text("")
    return {"dir": d, "good": good, "unwritable": blocker / "out"}


def _run(args, cwd):
    """The command in this process (each bad input must fail before any heavy work), as
    (returncode, stderr); an exception that escapes `main` is a traceback, and fails the check."""
    import contextlib
    import io
    import os
    import traceback

    from biped_drake.cli import main

    err = io.StringIO()
    here = os.getcwd()
    os.chdir(cwd)
    try:
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
            try:
                code = main([str(a) for a in args])
            except SystemExit as e:
                code = e.code
            except Exception:
                code = 1
                err.write(traceback.format_exc())
    finally:
        os.chdir(here)
    return subprocess.CompletedProcess(args, code, "", err.getvalue())


def _check(r, args, out=None):
    what = " ".join(str(a) for a in args)
    assert r.returncode == 2, f"{what}: exit {r.returncode}, stderr {r.stderr[-500:]}"
    lines = [line for line in r.stderr.strip().splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("error:"), f"{what}: stderr is not one error line: {r.stderr!r}"
    assert "Traceback" not in r.stderr, what
    if out is not None:
        assert not Path(out).exists() or not any(Path(out).iterdir()), f"{what}: wrote into {out}"


def _cases(files):
    d, good = files["dir"], str(files["good"])
    out = str(d / "out")
    cases = []
    for name in CONFIGS:
        cfg = str(d / f"{name.replace(' ', '_')}.yaml")
        cases += [
            ["optimize", "--config", cfg, "--out", out],
            ["compare", "--config", cfg, "--gait", good, "--out", out],
            ["simulate", "--config", cfg, "--gait", good],
            ["frontal", "--config", cfg, "--gait", good, "--out", out],
            ["stand", "--config", cfg],
            ["urdf", "--config", cfg, "--out", f"{out}/robot.urdf"],
        ]
    cases += [["energy", "--readings", str(d / "unknown_field.yaml"), "--out", out]]
    stiff, heavy = str(d / "stiff_ankles.yaml"), str(ROOT / "configs" / "robots" / "heavy_pelvis.yaml")
    cases += [["optimize", "--config", stiff, "--out", out], ["stand", "--config", stiff]]
    cases += [  # a Gait of the default robot walked or made 3D on another
        ["compare", "--config", heavy, "--gait", good, "--out", out],
        ["simulate", "--config", heavy, "--gait", good],
        ["frontal", "--config", heavy, "--gait", good, "--out", out],
        ["robustness", "--config", heavy, "--gait", good, "--out", out],
    ]
    cases += [["optimize", "--config", str(d / "missing.yaml"), "--out", out]]
    for bad in ("garbage.npz", "truncated.npz", "foreign.npz", "missing.npz"):
        g = str(d / bad)
        cases += [
            ["compare", "--gait", g, "--out", out],
            ["simulate", "--gait", g],
            ["frontal", "--gait", g, "--out", out],
            ["optimize", "--warm-start", g, "--out", out],
            ["compare", "--dim", "3d", "--gait", good, "--gait3d", g, "--out", out],
        ]
    cases += [
        ["compare", "--gait", good, "--steps", "0", "--out", out],
        ["simulate", "--gait", good, "--steps", "-3"],
        ["stand", "--duration", "-1"],
        ["optimize", "--starts", "0", "--out", out],
        ["frontal", "--gait", good, "--sway", "abc", "--out", out],
        ["frontal", "--gait", good, "--sway", "0.03", "--out", out],  # a sway given to the optimized design
        ["frontal", "--gait", good, "--warm-start", str(d / "garbage.npz"), "--out", out],
        ["frontal", "--gait", good, "--warm-start", str(ROOT / "configs" / "paper.yaml"), "--out", out],
        ["frontal", "--gait", good, "--warm-start", str(d / "missing.yaml"), "--out", out],
        ["energy", "--steps", "0", "--out", out],
        ["optimize", "--method", "collocation", "--out", out],
        ["compare", "--gait", good, "--dim", "4d", "--out", out],
    ]
    cases += [
        ["robustness", "--gait", str(d / "garbage.npz"), "--out", out],
        ["robustness", "--gait", good, "--samples", "0", "--out", out],
        ["robustness", "--gait", good, "--perturb", "1.5", "--out", out],
        ["robustness", "--gait", good, "--perturb", "-0.1", "--out", out],
        ["robustness", "--config", str(d / "wrong_type.yaml"), "--gait", good, "--out", out],
        ["robustness", "--gait", good, "--push", "hard@ssp", "--out", out],
        ["robustness", "--gait", good, "--push", "0.2@walk", "--out", out],
        ["robustness", "--gait", good, "--push", "0.2@ssp", "--push-direction", "left", "--out", out],
        ["robustness", "--gait", good, "--push", "0.2@ssp", "--push-step", "30", "--out", out],
    ]
    unwritable = str(files["unwritable"])
    cases += [
        ["compare", "--gait", good, "--out", unwritable],
        ["frontal", "--gait", good, "--out", unwritable],
        ["optimize", "--out", unwritable],
        ["stand", "--out", unwritable],
        ["energy", "--out", unwritable],
        ["robustness", "--gait", good, "--out", unwritable],
        ["urdf", "--out", unwritable],
        ["urdf", "--out", str(d)],
    ]
    return cases, out


def test_every_command_refuses_bad_input_in_one_line(files):
    cases, out = _cases(files)
    failures = []
    for args in cases:
        r = _run(args, files["dir"])
        try:
            _check(r, args, out)
        except AssertionError as e:
            failures.append(str(e))
    assert not failures, f"{len(failures)} of {len(cases)} bad inputs not refused cleanly:\n" + "\n".join(failures)


def test_an_unreachable_sway_is_refused(files):
    args = [
        "frontal",
        "--gait",
        str(files["good"]),
        "--design",
        "sway",
        "--sway",
        "0.5",
        "--out",
        str(files["dir"] / "sway_out"),
    ]
    _check(_run(args, files["dir"]), args, files["dir"] / "sway_out")


def test_as_a_process_too(files):
    """The installed entry point behaves the same: one line, exit 2."""
    import sys

    args = ["compare", "--gait", str(files["dir"] / "garbage.npz"), "--out", str(files["dir"] / "p_out")]
    r = subprocess.run([sys.executable, "-m", "biped_drake", *args], capture_output=True, text=True, timeout=300)
    _check(r, args, files["dir"] / "p_out")
