"""The docs cannot drift: docs/cli.md names every command and option of the parser, docs/config.md
is the table `config_doc.config_markdown` makes from config.py, and the defaults that help texts
state are the code's."""

from pathlib import Path

DOCS = Path(__file__).resolve().parent.parent / "docs"


def _subparsers():
    import argparse

    from biped_drake.cli import build_parser

    action = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    return action.choices


def test_cli_md_names_every_command_and_option():
    text = (DOCS / "cli.md").read_text()
    missing = []
    for name, parser in _subparsers().items():
        section = text.split(f"## `biped-drake {name}`", 1)
        if len(section) == 1:
            missing.append(f"command {name}")
            continue
        body = section[1].split("\n## ", 1)[0]
        for action in parser._actions:
            for flag in action.option_strings:
                if flag.startswith("--") and flag != "--help" and f"`{flag}" not in body:
                    missing.append(f"{name} {flag}")
    assert not missing, f"docs/cli.md lacks: {missing}"


def test_stated_defaults_are_the_codes():
    from biped_drake.analysis.study import DEFAULT_READINGS
    from biped_drake.design.frontal import SWAY_AMPLITUDE_M

    frontal = _subparsers()["frontal"]
    sway = next(a for a in frontal._actions if "--sway" in a.option_strings)
    assert f"default {SWAY_AMPLITUDE_M:g}" in sway.help, sway.help
    assert f"(default {SWAY_AMPLITUDE_M:g})" in (DOCS / "cli.md").read_text()
    root = DOCS.parent
    every = {"configs/paper.yaml"} | {str(p.relative_to(root)) for p in (root / "configs" / "readings").glob("*.yaml")}
    baselines = {
        "configs/readings/ankles_8cm_apart.yaml",
        "configs/readings/powered_optimum.yaml",
        "configs/readings/passive_swing_ankle.yaml",  # a model reading of the swing ankle (docs/results.md)
    }  # not semi-active readings of the energy study
    assert set(DEFAULT_READINGS) == every - baselines, DEFAULT_READINGS


def test_config_md_is_generated_from_config_py():
    from biped_drake.config_doc import config_markdown

    assert (DOCS / "config.md").read_text() == config_markdown(), (
        "docs/config.md differs from config.py: regenerate it with `python -m biped_drake.config_doc > docs/config.md`"
    )
