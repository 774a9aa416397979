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
    """The default step from the committed warm start's parameters, as `optimize` writes its Gait
    but for the evaluator's report (no solve: the warm start is the default optimizer's answer)."""
    from pathlib import Path

    from biped_drake.design.optimizer.solution import warm_start_gait

    return warm_start_gait(
        config, Path(__file__).resolve().parent.parent / "configs" / "warm_starts" / "paper_linear.yaml"
    )


@pytest.fixture(scope="session")
def default_gait3d(warm_gait, config):
    """The Gait3D that `frontal` and `compare --dim 3d` build by default on the default step: the
    default sway, the Gait's swing motors, the passive leg's roll and yaw motors off
    (`controller.passive_powered_3d`), its swing relaxed onto its springs (passive_swing "dynamics")."""
    from biped_drake.design.frontal.builder import walking_gait_3d

    return walking_gait_3d(warm_gait, config)


@pytest.fixture(scope="session")
def ik_path_gait3d(warm_gait, config):
    """The same 3D gait with the swing leg on its inverse-kinematics path (passive_swing "kinematics")."""
    from biped_drake.design.frontal.builder import walking_gait_3d

    return walking_gait_3d(warm_gait, config, passive_swing="kinematics")
