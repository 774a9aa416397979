"""Progress bars on stderr (biped_drake.progress): the simulated-time bar follows the simulators
built while it is open, one span each; none open, no monitor."""

import io

import pytest

from biped_drake import progress


def test_the_bar_follows_each_simulator_over_its_span(config, monkeypatch):
    from biped_drake.sim.standing import run_standing

    stderr = io.StringIO()
    monkeypatch.setattr(progress.sys, "stderr", stderr)
    seen = []
    with progress.simulated_time_bar([0.1, 0.1, 0.1], "stand") as bar:
        advance = bar._advance_to
        monkeypatch.setattr(bar, "_advance_to", lambda n: (seen.append(n), advance(n)))
        for k in range(2):
            run_standing(config, dim="sagittal", springs="none", duration_s=0.1)
            assert bar.bar.n == pytest.approx(0.1 * (k + 1), abs=progress.UPDATE_EVERY_S), k
        assert max(seen) <= 0.2 + 1e-12 and seen == sorted(seen)  # the second from 0.1 on, never past 0.2
    assert bar.bar.n == pytest.approx(0.3)  # a normal exit fills the bar (the third run never came)
    assert "s simulated" in stderr.getvalue()


def test_no_monitor_without_an_open_bar(config, monkeypatch):
    from pydrake.systems.analysis import Simulator

    installed = []
    monkeypatch.setattr(Simulator, "set_monitor", lambda self, m: installed.append(m))
    from biped_drake.sim.standing import run_standing

    assert progress.open_bar() is None
    run_standing(config, dim="sagittal", springs="none", duration_s=0.01)
    with progress.simulated_time_bar([0.01], "stand", disable=True):
        assert progress.open_bar() is None
        run_standing(config, dim="sagittal", springs="none", duration_s=0.01)
    assert installed == []
