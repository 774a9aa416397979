"""The Gait artifact: round trip, corrupt and foreign files, atomic writes."""

import numpy as np
import pytest

from biped_drake.gait import Gait, GaitFileError, hermite, hermite_derivative
from biped_drake.model.springs import AppendedSpring, SpringSet


def small_gait():
    t = np.concatenate([np.linspace(0, 0.5, 3), np.linspace(0.5, 1.0, 3), np.linspace(1.0, 1.5, 3)])
    n = len(t)
    rng = np.random.default_rng(0)
    springs = SpringSet(
        "composite",
        {"ankle_pitch": 1.0, "knee": 2.0, "hip_pitch": 0.5, "hip_yaw": 0.1, "hip_roll": 0.2, "ankle_roll": 0.3},
        {"ankle_pitch": 0.1, "knee": 0.5, "hip_pitch": 0.2, "hip_yaw": 0.0, "hip_roll": 0.0, "ankle_roll": 0.0},
        {
            "ankle_pitch": AppendedSpring(3.0, 0.3, 1),
            "knee": AppendedSpring(4.0, 0.4, -1),
            "hip_pitch": AppendedSpring(5.0, 0.0, 1),
        },
    )
    return Gait(
        time=t,
        phase=np.repeat([0, 1, 2], 3),
        q=rng.normal(size=(n, 9)),
        v=rng.normal(size=(n, 9)),
        a=rng.normal(size=(n, 9)),
        tau=rng.normal(size=(n, 6)),
        wrench_left=rng.normal(size=(n, 3)),
        wrench_right=rng.normal(size=(n, 3)),
        phase_times=np.array([0, 0.5, 1.0, 1.5]),
        powered=np.eye(3, 6, dtype=bool),
        springs=springs,
        info={"method": "test", "J": 1.5},
    )


def test_round_trip(tmp_path):
    gait = small_gait()
    npz, yml = gait.save(tmp_path / "g")
    back = Gait.load(npz)
    for name in ("time", "phase", "q", "v", "a", "tau", "wrench_left", "wrench_right", "phase_times", "powered"):
        np.testing.assert_array_equal(getattr(back, name), getattr(gait, name), err_msg=name)
    assert back.springs == gait.springs
    assert back.info == gait.info
    assert "J: 1.5" in yml.read_text()
    assert Gait.load(yml).info == gait.info  # the .yaml path finds its .npz
    assert sorted(p.name for p in tmp_path.iterdir()) == ["g.npz", "g.yaml"], "no temp files left"


def test_corrupt_and_foreign_files(tmp_path):
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"not a zip")
    with pytest.raises(GaitFileError, match="not a readable gait file"):
        Gait.load(bad)
    foreign = tmp_path / "foreign.npz"
    np.savez(foreign, x=np.zeros(3))
    with pytest.raises(GaitFileError, match="not a biped_drake gait"):
        Gait.load(foreign)
    with pytest.raises(GaitFileError, match="not found"):
        Gait.load(tmp_path / "missing.npz")


def test_hermite_reproduces_a_cubic():
    c = np.array([0.3, -1.2, 0.7, 2.0])
    p = lambda t: c[0] + c[1] * t + c[2] * t**2 + c[3] * t**3
    dp = lambda t: c[1] + 2 * c[2] * t + 3 * c[3] * t**2
    t0, h = 0.4, 0.25
    for s in np.linspace(0, 1, 7):
        t = t0 + s * h
        assert hermite(p(t0), dp(t0), p(t0 + h), dp(t0 + h), h, s) == pytest.approx(p(t), abs=1e-12)
        assert hermite_derivative(p(t0), dp(t0), p(t0 + h), dp(t0 + h), h, s) == pytest.approx(dp(t), abs=1e-12)


def test_written_files_take_the_umask(tmp_path):
    """write_atomic gives 0666 less the umask (a lab's web server can read a report), not mkstemp's 0600."""
    import os
    import stat

    from biped_drake.io import write_atomic

    old = os.umask(0o027)
    try:
        mode = stat.S_IMODE(write_atomic(tmp_path / "a.txt", "x").stat().st_mode)
    finally:
        os.umask(old)
    assert mode == 0o640, oct(mode)
    mode = stat.S_IMODE(write_atomic(tmp_path / "b.bin", b"x").stat().st_mode)
    assert mode == 0o666 & ~old, oct(mode)
