"""The allowed values are spelled out once, in biped_drake.choices: the config's checks and the
command line's `choices=` read them there; a joint's kind is its name without the leg."""

import argparse

import pytest

from biped_drake import choices
from biped_drake.config import ConfigError, config_from_yaml


def test_joint_kind_is_the_name_without_the_leg():
    assert choices.joint_kind("left_hip_pitch") == "hip_pitch"
    assert choices.joint_kind("right_ankle_roll") == "ankle_roll"
    assert choices.joint_kind("knee") == "knee", "a kind is not its own kind"
    names = [f"{leg}_{kind}" for leg in choices.LEGS for kind in choices.LEG_JOINTS]
    assert [choices.joint_kind(n) for n in names] == list(choices.LEG_JOINTS) * len(choices.LEGS)


@pytest.mark.parametrize(
    "field, allowed",
    [
        ("springs.mode", choices.SPRING_MODES),
        ("motor.drive", choices.DRIVES),
        ("motor.off_state", choices.OFF_STATES),
        ("optimization.solver", choices.SOLVERS),
        ("optimization.cost", choices.COSTS),
        ("optimization.gradients", choices.GRADIENTS),
        ("optimization.swing_ankle", choices.MOTOR_STATES),
        ("optimization.zmp_rule", choices.ZMP_RULES),
    ],
)
def test_the_config_refuses_a_value_outside_the_choices_and_names_them(field, allowed):
    section, name = field.split(".")
    with pytest.raises(ConfigError) as info:
        config_from_yaml(f"{section}: {{{name}: nonsense}}", source="bad.yaml")
    assert str(info.value) == f"bad.yaml: {field} = 'nonsense': {choices.must_be_one_of(allowed)}"
    assert all(value in str(info.value) for value in allowed)


def _choices(command: str, flag: str):
    from biped_drake.cli import build_parser

    sub = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    return tuple(next(a for a in sub.choices[command]._actions if flag in a.option_strings).choices)


@pytest.mark.parametrize(
    "command, flag, allowed",
    [
        ("stand", "--dim", choices.DIMS),
        ("stand", "--springs", choices.SPRING_MODES),
        ("optimize", "--method", choices.METHODS),
        ("optimize", "--solver", choices.SOLVERS),
        ("optimize", "--springs", choices.SPRUNG_MODES),
        ("optimize", "--cost", choices.COMMAND_LINE_COSTS),
        ("optimize", "--gradients", choices.GRADIENTS),
        ("simulate", "--mode", choices.MODES),
        ("compare", "--dim", choices.DIMS),
        ("robustness", "--mode", (*choices.MODES, "both")),
    ],
)
def test_the_command_line_offers_the_choices(command, flag, allowed):
    assert _choices(command, flag) == allowed


def test_the_command_line_costs_are_costs():
    assert set(choices.COMMAND_LINE_COSTS) <= set(choices.COSTS)
    assert set(choices.SPRUNG_MODES) <= set(choices.SPRING_MODES)
