import os

import pytest

os.environ.setdefault("MPLBACKEND", "Agg")


@pytest.fixture(scope="session")
def config():
    from biped_drake.config import load_config
    return load_config()


@pytest.fixture(scope="session")
def postures(config):
    from biped_drake.postures import solve_postures
    return solve_postures(config)
