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


@pytest.fixture
def made_up_walk_metrics():
    """make(dim, steps): a WalkMetrics of made-up numbers (0.25 in every float, an infinite cost of
    transport and least ZMP margin, two joints' energies, the 3D fields None outside 3D), for the
    JSON round trips."""
    import dataclasses as dc
    import math

    from biped_drake.analysis.metrics import JointEnergy, WalkMetrics

    def make(dim: str, steps: int = 3) -> WalkMetrics:
        values = {f.name: 0.25 for f in dc.fields(WalkMetrics)} | {
            "mode": "semi-active",
            "dim": dim,
            "steps": steps,
            "C_et": math.inf,
            "min_zmp_margin_m": -math.inf,
            "tracking_rms_rad": {"left_knee": 0.1, "right_knee": 0.2},
            "motors_on_per_phase": {"SSP": 7, "DSP1": 6, "DSP2": 6},
            "per_joint": {"left_knee": JointEnergy(0.5, 0.25, 0.125), "right_knee": JointEnergy(0.75, 0.5, 0.0)},
            "motor": "dynamixel_ax12a",
            "drive": "pwm",
        }
        if dim != "3d":
            values |= {"lateral_drift_m": None, "heading_change_deg": None}
        return WalkMetrics(**values)

    return make
