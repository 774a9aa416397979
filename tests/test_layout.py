"""The package's layout follows the data flow: config -> model -> Gait -> design -> simulation ->
analysis -> cli. Each stage imports only the stages before it (simulation takes a Gait, it never
designs one), and no modules import each other in a circle. io (files) and progress (the bars on
stderr) are one stage, before all the others."""

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parent.parent / "biped_drake"
# what each stage may import (besides itself)
ALLOWED = {
    "io": set(),
    "config": set(),
    "model": {"config", "io"},
    "gait": {"config", "io", "model"},
    "design": {"config", "io", "model", "gait"},
    "sim": {"config", "io", "model", "gait"},
    "analysis": {"config", "io", "model", "gait", "design", "sim"},
    "cli": {"config", "io", "model", "gait", "design", "sim", "analysis"},
}
LONG_MODULES = {  # module -> why it is longer than 500 lines
    "biped_drake.config": "one typed schema: every field with its unit and source beside it, and the checks that name it",
}


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _stage(module: str) -> str:
    parts = module.split(".")
    if len(parts) == 1:
        return "package"
    head = parts[1]
    return {
        "gait3d": "gait",
        "__main__": "cli",
        "commands": "cli",
        "commands_robot": "cli",
        "config_doc": "config",
        "progress": "io",
    }.get(head, head)


def _imports(path: Path, module: str) -> set[str]:
    """Every biped_drake module `path` imports, at module level or inside a function."""
    tree = ast.parse(path.read_text())
    package = module if path.name == "__init__.py" else module.rsplit(".", 1)[0]
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names if a.name.startswith("biped_drake")}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.rsplit(".", node.level - 1)[0] if node.level > 1 else package
                target = f"{base}.{node.module}" if node.module else base
            else:
                target = node.module or ""
            if not target.startswith("biped_drake"):
                continue
            for alias in node.names:  # `from biped_drake.design import swing_kernel` names a module
                sub = f"{target}.{alias.name}"
                found.add(sub if (PACKAGE.parent / sub.replace(".", "/")).with_suffix(".py").exists() else target)
    return found - {module}


@pytest.fixture(scope="module")
def graph():
    return {_module_name(p): _imports(p, _module_name(p)) for p in sorted(PACKAGE.rglob("*.py"))}


def test_every_module_has_a_stage(graph):
    unknown = sorted(m for m in graph if _stage(m) not in ALLOWED and _stage(m) != "package")
    assert not unknown, f"modules outside the stages {sorted(ALLOWED)}: {unknown}"


def test_imports_follow_the_data_flow(graph):
    against = [
        f"{m} ({_stage(m)}) imports {t} ({_stage(t)})"
        for m, targets in graph.items()
        for t in sorted(targets)
        if _stage(m) in ALLOWED and _stage(t) not in ALLOWED[_stage(m)] | {_stage(m), "package"}
    ]
    assert not against, "imports against the data flow:\n" + "\n".join(against)


def test_no_import_cycles(graph):
    state, stack, cycles = {}, [], []

    def visit(m):
        state[m] = "open"
        stack.append(m)
        for t in sorted(graph.get(m, ())):
            if state.get(t) == "open":
                cycles.append(" -> ".join(stack[stack.index(t) :] + [t]))
            elif t not in state:
                visit(t)
        stack.pop()
        state[m] = "done"

    for m in sorted(graph):
        if m not in state:
            visit(m)
    assert not cycles, "import cycles:\n" + "\n".join(cycles)


def test_modules_are_short_or_say_why():
    long = {_module_name(p): len(p.read_text().splitlines()) for p in PACKAGE.rglob("*.py")}
    over = {m: n for m, n in long.items() if n > 500 and m not in LONG_MODULES}
    assert not over, f"modules over 500 lines without a reason in LONG_MODULES: {over}"


def test_the_graph_test_sees_a_violation(tmp_path):
    """The checker itself: an import from simulation into design is found."""
    path = PACKAGE / "sim" / "walking.py"
    fake = tmp_path / "walking.py"
    fake.write_text("from biped_drake.design.frontal import build_gait_3d\n")
    targets = _imports(fake, "biped_drake.sim.walking")
    assert "biped_drake.design.frontal" in targets
    assert "design" not in ALLOWED[_stage("biped_drake.sim.walking")]
    assert path.exists()
