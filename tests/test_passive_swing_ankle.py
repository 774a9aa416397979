"""The passive swing ankle (`optimization.swing_ankle: passive`, configs/readings/passive_swing_ankle.yaml):
the field is checked, and the reading's step has the swing ankle's motor off in SSP, its angle and
rate among the posture-3 rows and the swing foot's heel and toe each under the clearance rule. The
3-joint swing against Drake's plant is tests/test_planar.py's; its compiled swing kernel and its
exact gradients against their references tests/test_fast_equals_reference.py's."""

from pathlib import Path

import numpy as np
import pytest

from biped_drake.config import ConfigError, load_config, validate_config

ROOT = Path(__file__).resolve().parent.parent
READING = ROOT / "configs" / "readings" / "passive_swing_ankle.yaml"


def test_swing_ankle_field_is_checked():
    config = load_config(READING)
    assert config.optimization.swing_ankle == "passive"
    assert load_config(ROOT / "configs" / "paper.yaml").optimization.swing_ankle == "powered"
    config.optimization.swing_ankle = "free"
    with pytest.raises(ConfigError, match="optimization.swing_ankle"):
        validate_config(config)
    config = load_config(READING)
    config.optimization.swing = "powered"  # every motor on: no passive swing ankle
    with pytest.raises(ConfigError, match="optimization.swing_ankle"):
        validate_config(config)


def test_the_step_lands_the_passive_ankle_flat_with_its_motor_off():
    """Three motors on in SSP (the stance leg's), the posture-3 rows the swing hip, knee and ankle's
    angle and rate (rad, rad/s), equal to the rollout's end less posture 3, and the clearance rows
    the heel's and the toe's (m): at the default guess, to 1e-12."""
    from biped_drake.design.optimizer.step_models import StepModels

    config = load_config(READING)
    config.optimization.gradients = "forward_difference"
    models = StepModels(config)
    st = models.shooting(models.springs("linear"), (0.5, 0.5, 0.5), free_rest_angles=True)
    x = st.initial_parameters()
    ssp = st.phases(x[None])[0]
    assert ssp.powered.tolist() == [True, True, True, False, False, False], f"SSP motors on {ssp.powered}"
    _, G, _, _, names = st.outputs(x[None])
    rows = G[0][[i for i, n in enumerate(names) if n == "SSP: swing leg at posture 3 (angle, rate)"]]
    expected = np.r_[ssp.q[0, -1, 6:9] - st.q3[6:9], ssp.v[0, -1, 6:9]]
    assert rows.shape == (6,) and np.max(np.abs(rows - expected)) < 1e-12, f"posture-3 rows {rows}, rollout {expected}"
    clear = G[0][[i for i, n in enumerate(names) if n == "SSP: swing foot clearance"]]
    alpha, origins, _ = st.model.pb.frames(ssp.q[0])
    f = st.model.foot["right"]
    s = ssp.time / ssp.time[-1]
    bound = st.clearance * np.sin(np.pi * s) ** 2
    corners = [
        origins[:, f, 1] + e * st.model.foot_half * np.sin(alpha[:, f]) - st.model.ankle_z * np.cos(alpha[:, f]) - bound
        for e in (-1, 1)
    ]
    least = min(c[1:-1].min() for c in corners)
    assert abs(clear.min() - least) < 1e-12, f"clearance rows' least {clear.min()} against heel/toe {least} (m)"
