import os

import pytest

os.environ.setdefault("MPLBACKEND", "Agg")


@pytest.fixture(scope="session")
def config():
    from biped_drake.config import load_config

    return load_config()


@pytest.fixture(scope="session")
def postures(config):
    from biped_drake.model.postures import solve_postures

    return solve_postures(config)


@pytest.fixture(scope="session")
def warm_gait(config):
    """The default step from the committed warm start's parameters, as a Gait (no solve)."""
    from pathlib import Path

    import numpy as np

    from biped_drake.design.engine import Engine, gait_from_shooting, load_warm_start

    ws = load_warm_start(Path(__file__).resolve().parent.parent / "configs" / "warm_starts" / "paper_linear.yaml")
    eng = Engine(config)
    st = eng.shooting(eng.springs("linear"), ws["durations_s"], free_rest_angles=True)
    return gait_from_shooting(st, np.asarray(ws["parameters"], float), {"mass_kg": float(eng.planar.mass)})
