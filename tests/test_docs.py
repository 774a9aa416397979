"""The docs cannot drift: docs/cli.md names every command and option of the parser, docs/config.md
is the table `config_doc.config_markdown` makes from config.py, and the defaults that help texts
state are the code's; nothing in the repository refers to a path outside it; docs/architecture.md
names every module, and the README stays short."""

import re
import subprocess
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
    from biped_drake.design.frontal.builder import SWAY_AMPLITUDE_M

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


# what points outside the repository: a machine's work folder, the paper's folder beside the
# repository, a design note that is not in it (spelled in pieces, so this file does not match itself)
OUTSIDE_MARKERS = ("/wo" + "rk/", "shared" + "/paper", "DES" + "IGN.md")
TEXT_FILES = (".py", ".md", ".yaml", ".ipynb", ".toml")
UP_PATH = re.compile(r"(?<![\w./-])((?:\.\./)+[\w.-]*(?:/[\w.-]+)*)")


def tracked_text_files(root: Path) -> list[Path]:
    """The repository's text files that can name a path: *.py, *.md, *.yaml, *.ipynb, *.toml and
    the Makefile, as git tracks them (outside a checkout: the tree without hidden folders and the
    ones a run makes)."""
    listed = subprocess.run(["git", "ls-files"], cwd=root, capture_output=True, text=True)
    if listed.returncode == 0:
        names = [root / n for n in listed.stdout.splitlines()]
    else:
        skip = {".venv", "results", "build"}
        names = [p for p in root.rglob("*") if not any(part.startswith(".") or part in skip for part in p.parts)]
    return [p for p in names if p.is_file() and (p.suffix in TEXT_FILES or p.name == "Makefile")]


def outside_references(root: Path, files: list[Path]) -> list[str]:
    """`file:line: what` for every reference to a path outside `root`: a marker of
    OUTSIDE_MARKERS, or a ../ path that, taken from the file's folder, leaves the repository."""
    root = root.resolve()
    found = []
    for path in files:
        for n, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
            where = f"{path.relative_to(root)}:{n}"
            found += [f"{where}: {m}" for m in OUTSIDE_MARKERS if m in line]
            for m in UP_PATH.finditer(line):
                target = (path.parent / m.group(1)).resolve()
                if not target.is_relative_to(root):
                    found.append(f"{where}: {m.group(1)} leaves the repository")
    return found


def test_nothing_refers_to_a_path_outside_the_repository():
    root = DOCS.parent
    files = tracked_text_files(root)
    assert any(p.name == "README.md" for p in files) and any(p.name == "Makefile" for p in files)
    found = outside_references(root, files)
    assert not found, "references outside the repository:\n" + "\n".join(found)


def test_the_outside_check_sees_a_planted_reference(tmp_path):
    up = ".." + "/"  # in pieces, as the markers
    (tmp_path / "configs" / "readings").mkdir(parents=True)
    inside = tmp_path / "configs" / "readings" / "a.yaml"
    inside.write_text(f"base: {up}paper.yaml\nnote: see {up}{up}docs/paper.md\n")
    planted = {
        "notes.md": f"the paper's PDF: {up}papers/paper.pdf\n",
        "b.py": "# run from " + "/wo" + "rk/main\n",
        "c.toml": 'doc = "' + "shared" + '/paper/figure.png"\n',
        "d.ipynb": '{"source": ["as ' + "DES" + 'IGN.md says"]}\n',
        "Makefile": f"x:\n\tcat {up}{up}elsewhere/data.csv\n",
    }
    for name, text in planted.items():
        (tmp_path / name).write_text(text)
    files = [inside] + [tmp_path / name for name in planted]
    found = outside_references(tmp_path, files)
    assert not [f for f in found if f.startswith("configs/")], found
    for name in planted:
        assert any(f.startswith(f"{name}:") for f in found), (name, found)


def test_architecture_md_names_every_module():
    """Each module of biped_drake, by its dotted name under the package (`design.optimizer.subset`,
    `sim.walking`, `config`), and each subpackage of design, appears in docs/architecture.md in
    backticks."""
    package = DOCS.parent / "biped_drake"
    text = (DOCS / "architecture.md").read_text()
    names = {
        ".".join(p.relative_to(package).with_suffix("").parts) for p in package.rglob("*.py") if p.name != "__init__.py"
    }
    names |= {".".join(p.parent.relative_to(package).parts) for p in (package / "design").rglob("__init__.py")}
    missing = sorted(n for n in names if f"`{n}`" not in text)
    assert not missing, f"docs/architecture.md does not name: {missing}"


def test_readme_is_at_most_1500_words():
    words = len((DOCS.parent / "README.md").read_text().split())
    assert words <= 1500, f"README.md has {words} words (at most 1500: replace, don't add)"


# a module name: `design.x.y` (or sim., model., analysis.) in the docs, `biped_drake.x.y` anywhere;
# not a schema name (`biped_drake.gait/1`) and not a file (`design.md`)
STAGE_NAME = re.compile(
    r"(?<![\w/.])(?:biped_drake\.)?(?:design|sim|model|analysis)\.(?!md\b|py\b)[A-Za-z_][\w.]*\w(?![\w/])"
)
PACKAGE_NAME = re.compile(r"(?<![\w/.])biped_drake\.[A-Za-z_][\w.]*\w(?![\w/])")
PACKAGE_FILE = re.compile(r"(?<![\w/.])biped_drake/[\w/]+\.py")
# the pages that keep other names: config.md is config.py's, findings_earlier_readings.md those of its time
NAMES_OF_THEIR_OWN = ("config.md", "findings_earlier_readings.md")


def stale_names(root: Path, files: list[Path]) -> list[str]:
    """`file: name (why)` for each module name or package file that `files` give and that does not
    resolve: in Markdown the stage-relative names (`sim.walking.simulate_walking`) too, elsewhere
    the `biped_drake.` ones (a variable `model.pb` in code is no module name)."""
    import importlib

    wrong = []
    for path in files:
        text = path.read_text(errors="replace")
        refs = set(PACKAGE_NAME.findall(text)) | (set(STAGE_NAME.findall(text)) if path.suffix == ".md" else set())
        for ref in sorted(refs):
            parts = (ref if ref.startswith("biped_drake.") else "biped_drake." + ref).split(".")
            for i in range(len(parts), 1, -1):
                try:
                    obj = importlib.import_module(".".join(parts[:i]))
                except ImportError:
                    continue
                rest = parts[i:]
                break
            else:
                wrong.append(f"{path.relative_to(root)}: {ref} (no such module)")
                continue
            for name in rest:
                if not hasattr(obj, name):
                    wrong.append(f"{path.relative_to(root)}: {ref} (no {name} in {getattr(obj, '__name__', obj)})")
                    break
                obj = getattr(obj, name)
        wrong += [
            f"{path.relative_to(root)}: {f} (no such file)"
            for f in PACKAGE_FILE.findall(text)
            if not (root / f).is_file()
        ]
    return wrong


def test_the_module_names_the_repository_gives_resolve():
    """Each module, name in a module, or package file that the README, docs/, configs, the code,
    benchmarks and tests name exists."""
    root = DOCS.parent
    files = [
        p
        for p in tracked_text_files(root)
        if p.suffix in (".md", ".py", ".yaml", ".ipynb", ".urdf")
        and p.name not in NAMES_OF_THEIR_OWN
        and p != Path(__file__).resolve()  # its planted names
    ]
    assert any(p.name == "architecture.md" for p in files) and any(p.name == "walking.py" for p in files)
    wrong = stale_names(root, files)
    assert not wrong, "names of modules that do not exist:\n" + "\n".join(wrong)


def test_the_name_check_sees_a_stale_name(tmp_path):
    page = tmp_path / "page.md"
    page.write_text("See `sim.walking.simulate_walking`, `biped_drake/walking.py` and `sim.no_such_module`.\n")
    code = tmp_path / "code.py"
    code.write_text("model.pb.frames  # biped_drake.energy, schema biped_drake.gait/1\n")
    assert stale_names(tmp_path, [page, code]) == [
        "page.md: sim.no_such_module (no no_such_module in biped_drake.sim)",
        "page.md: biped_drake/walking.py (no such file)",
        "code.py: biped_drake.energy (no such module)",
    ]
