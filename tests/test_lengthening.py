"""Section IV's lengthening rule (`design.optimizer.simultaneous.lengthened`), case by case: the
SSP when no step meets the other constraints, else the phase whose ZMP fails, until the
schedule is spent."""

import types

import pytest

from biped_drake.design.optimizer.simultaneous import lengthened

# three SSP factors and two DSP factors
SCHEDULE = types.SimpleNamespace(ssp_lengthen_factors=[1.0, 1.2, 1.4], dsp_lengthen_factors=[1.0, 1.5])


@pytest.mark.parametrize(
    "indices, zmp_failing, expected, case",
    [
        ((0, 0), None, (1, 0), "no step: the next SSP"),
        ((2, 0), None, None, "no step and no longer SSP: spent"),
        ((0, 0), ["SSP"], (1, 0), "the SSP's ZMP fails: the SSP"),
        ((0, 0), ["DSP1"], (0, 1), "a DSP's ZMP fails: both DSPs"),
        ((0, 0), ["SSP", "DSP2"], (1, 0), "both fail: the SSP first"),
        ((2, 0), ["SSP"], (2, 1), "the SSP's ZMP fails, no longer SSP: the DSPs"),
        ((0, 1), ["DSP1"], (1, 1), "a DSP's ZMP fails, no longer DSP: the SSP"),
        ((2, 1), ["SSP", "DSP1"], None, "every phase at its longest: spent"),
    ],
)
def test_the_rule_lengthens_the_phase_it_should(indices, zmp_failing, expected, case):
    assert lengthened(SCHEDULE, *indices, zmp_failing) == expected, case
