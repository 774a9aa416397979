"""The README's first two commands are the set-up, and every CLI command it names exists."""

import re
import subprocess
import sys
from pathlib import Path

README = (Path(__file__).resolve().parent.parent / "README.md").read_text()


def test_first_two_commands_are_make_demo_and_make_test():
    block = README.split("```bash", 1)[1].split("```", 1)[0]
    commands = [line.split("#")[0].strip() for line in block.strip().splitlines()]
    assert commands[:2] == ["make demo", "make test"], commands


def test_every_named_command_has_help():
    named = sorted(set(re.findall(r"biped-drake ([a-z]+)", README)))
    assert {"stand", "optimize", "simulate", "compare"} <= set(named), named
    for command in named:
        r = subprocess.run(
            [sys.executable, "-m", "biped_drake", command, "--help"], capture_output=True, text=True, timeout=120
        )
        assert r.returncode == 0 and "usage:" in r.stdout, f"biped-drake {command} --help: {r.stderr}"
