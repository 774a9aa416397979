"""The allowed values are spelled out once, in biped_drake.choices: the config's checks and the
command line's `choices=` read them there; a joint's kind is its name without the leg."""

import argparse
import ast
from pathlib import Path

import pytest

from biped_drake import choices
from biped_drake.config import ConfigError, config_from_yaml

CONFIG_MD = Path(__file__).resolve().parent.parent / "docs" / "config.md"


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
        ("frontal.design", choices.FRONTAL_DESIGNS),
        ("frontal.solver", choices.SOLVERS),
        ("frontal.cost", choices.COMMAND_LINE_COSTS),
        ("springs.rest_angle_rule", choices.REST_ANGLE_RULES),
        ("optimization.paper_procedure.ssp_solve", choices.PAPER_SSP_SOLVES),
        ("optimization.paper_procedure.cross_rows", choices.CROSS_ROWS),
    ],
)
def test_the_config_refuses_a_value_outside_the_choices_and_names_them(field, allowed):
    """The check's message names every allowed value, and so does the field's row of docs/config.md."""
    *sections, name = field.split(".")
    text = "".join(f"{'  ' * i}{section}:\n" for i, section in enumerate(sections))
    with pytest.raises(ConfigError) as info:
        config_from_yaml(text + f"{'  ' * len(sections)}{name}: nonsense\n", source="bad.yaml")
    assert str(info.value) == f"bad.yaml: {field} = 'nonsense': {choices.must_be_one_of(allowed)}"
    assert all(value in str(info.value) for value in allowed)
    row = next(line for line in CONFIG_MD.read_text().splitlines() if line.startswith(f"| `{field}` |"))
    assert all(value in row.split("|")[3] for value in allowed), f"docs/config.md's {field} does not name {allowed}"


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
        ("robustness", "--push-direction", choices.PUSH_DIRECTIONS),
        ("optimize", "--rest-angles", choices.REST_ANGLE_CHOICES),
        ("frontal", "--frontal-springs", choices.FRONTAL_SPRING_CHOICES),
        ("frontal", "--passive-swing", choices.PASSIVE_SWING_CHOICES),
    ],
)
def test_the_command_line_offers_the_choices(command, flag, allowed):
    assert _choices(command, flag) == allowed


def test_the_command_line_costs_are_costs():
    assert set(choices.COMMAND_LINE_COSTS) <= set(choices.COSTS)
    assert set(choices.SPRUNG_MODES) <= set(choices.SPRING_MODES)


PACKAGE = Path(choices.__file__).parent
# the tuples whose copies are refused (LEGS is left out: ("left", "right") is also two feet or two sides)
SPELLED_ONCE = [
    name for name, value in vars(choices).items() if name.isupper() and isinstance(value, tuple) and name != "LEGS"
]
# (module, choice) copies allowed, each with its reason: none
COPIES_ALLOWED = set()


def _copies(path: Path, module: str, allowed=COPIES_ALLOWED) -> list[str]:
    """Each tuple, list or set of strings in `path` that spells out one of SPELLED_ONCE, but those `allowed`."""
    wanted = {getattr(choices, name): name for name in SPELLED_ONCE}
    found = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, (ast.Tuple, ast.List, ast.Set)) and node.elts:
            if all(isinstance(e, ast.Constant) and isinstance(e.value, str) for e in node.elts):
                name = wanted.get(tuple(e.value for e in node.elts))
                if name is not None and (module, name) not in allowed:
                    found.append(f"{module}, line {node.lineno}: a copy of choices.{name}")
    return found


def _module(path: Path) -> str:
    return ".".join(path.relative_to(PACKAGE.parent).with_suffix("").parts)


def test_no_module_spells_out_a_choice():
    found = [c for p in sorted(PACKAGE.rglob("*.py")) if p.name != "choices.py" for c in _copies(p, _module(p))]
    assert not found, "import these from biped_drake.choices:\n" + "\n".join(found)


def test_the_allowed_copies_are_still_there():
    """Each allowance is still used: one no longer needed is removed from COPIES_ALLOWED."""
    every = [c for p in sorted(PACKAGE.rglob("*.py")) if p.name != "choices.py" for c in _copies(p, _module(p), set())]
    stale = sorted(
        f"{m}: {n}" for m, n in COPIES_ALLOWED if not any(c.startswith(f"{m},") and c.endswith(f".{n}") for c in every)
    )
    assert not stale, f"COPIES_ALLOWED lists copies no module makes: {stale}"


def test_the_copy_test_sees_a_copy(tmp_path):
    fake = tmp_path / "walking.py"
    fake.write_text('MODES = ("semi-active", "powered")\nfor d in ["sagittal", "3d"]:\n    pass\n')
    assert _copies(fake, "biped_drake.sim.walking") == [
        "biped_drake.sim.walking, line 1: a copy of choices.MODES",
        "biped_drake.sim.walking, line 2: a copy of choices.DIMS",
    ]


def test_a_mode_key_is_the_mode_with_an_underscore_and_back():
    assert choices.MODE_KEYS == tuple(mode.replace("-", "_") for mode in choices.MODES)
    assert [choices.key_mode(choices.mode_key(m)) for m in choices.MODES] == list(choices.MODES)
