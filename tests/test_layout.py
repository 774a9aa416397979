"""The package's layout follows the data flow: config -> model -> Gait -> design -> simulation ->
analysis -> cli. Each stage imports only the stages before it (simulation takes a Gait, it never
designs one), and no modules import each other in a circle. io (files) and progress (the bars on
stderr) are one stage, before all the others. A module imports only the public names of another:
what one module uses of another has a public name and a docstring saying what it does.

Inside design the parts follow the same rule: the batched model and the checks import no other
part, the optimizer runs on the batched model and checks its answers with the checks, the 3D gait
builder is checked by the checks; the package's front door (design/__init__) calls the optimizer."""

import ast
import sys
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
# what each part of design may import (besides itself); "door" is design/__init__
DESIGN_ALLOWED = {
    "door": {"optimizer"},
    "batched": set(),
    "checks": set(),
    "optimizer": {"batched", "checks"},
    "frontal": {"batched", "checks", "optimizer"},
}
# (importing module, name) pairs allowed to import a private name of another module; each is a
# copy its module's owner has yet to change to the public name
PRIVATE_IMPORTS_ALLOWED: set[tuple[str, str]] = set()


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
        "choices": "config",
        "config_doc": "config",
        "progress": "io",
    }.get(head, head)


def _design_part(module: str) -> str | None:
    """The part of design a module belongs to (`DESIGN_ALLOWED`), None outside design."""
    parts = module.split(".")
    if len(parts) < 2 or parts[1] != "design":
        return None
    return parts[2] if len(parts) > 2 else "door"


def _imported_names(path: Path, module: str) -> list[tuple[str, str | None]]:
    """(biped_drake module, name) of every import in `path`, at module level or inside a function;
    name None for `import biped_drake.x`."""
    tree = ast.parse(path.read_text())
    package = module if path.name == "__init__.py" else module.rsplit(".", 1)[0]
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found += [(a.name, None) for a in node.names if a.name.startswith("biped_drake")]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.rsplit(".", node.level - 1)[0] if node.level > 1 else package
                target = f"{base}.{node.module}" if node.module else base
            else:
                target = node.module or ""
            if target.startswith("biped_drake"):
                found += [(target, a.name) for a in node.names]
    return found


def _is_module(name: str) -> bool:
    return (PACKAGE.parent / name.replace(".", "/")).with_suffix(".py").exists()


def _imports(path: Path, module: str) -> set[str]:
    """Every biped_drake module `path` imports, at module level or inside a function."""
    found = set()
    for target, name in _imported_names(path, module):
        sub = f"{target}.{name}"  # `from biped_drake.design.batched import swing_kernel` names a module
        found.add(sub if name is not None and _is_module(sub) else target)
    return found - {module}


def _private_imports(path: Path, module: str) -> list[str]:
    """Each name starting with `_` that `path` imports from another biped_drake module (a private
    name of its own module, or a dunder, is not one)."""
    return [
        f"{module} imports {name} from {target}"
        for target, name in _imported_names(path, module)
        if name is not None
        and name.startswith("_")
        and not name.startswith("__")
        and target != module
        and not _is_module(f"{target}.{name}")
        and (module, name) not in PRIVATE_IMPORTS_ALLOWED
    ]


@pytest.fixture(scope="module")
def graph():
    return {_module_name(p): _imports(p, _module_name(p)) for p in sorted(PACKAGE.rglob("*.py"))}


def test_every_module_has_a_stage(graph):
    unknown = sorted(m for m in graph if _stage(m) not in ALLOWED and _stage(m) != "package")
    assert not unknown, f"modules outside the stages {sorted(ALLOWED)}: {unknown}"


def _against_data_flow(graph) -> list[str]:
    return [
        f"{m} ({_stage(m)}) imports {t} ({_stage(t)})"
        for m, targets in graph.items()
        for t in sorted(targets)
        if _stage(m) in ALLOWED and _stage(t) not in ALLOWED[_stage(m)] | {_stage(m), "package"}
    ]


def test_imports_follow_the_data_flow(graph):
    against = _against_data_flow(graph)
    assert not against, "imports against the data flow:\n" + "\n".join(against)


def test_every_design_module_has_a_part(graph):
    unknown = sorted(m for m in graph if _design_part(m) is not None and _design_part(m) not in DESIGN_ALLOWED)
    assert not unknown, f"design modules outside the parts {sorted(DESIGN_ALLOWED)}: {unknown}"


def _against_design_parts(graph) -> list[str]:
    return [
        f"{m} ({_design_part(m)}) imports {t} ({_design_part(t)})"
        for m, targets in graph.items()
        if _design_part(m) in DESIGN_ALLOWED
        for t in sorted(targets)
        if _design_part(t) is not None and _design_part(t) not in DESIGN_ALLOWED[_design_part(m)] | {_design_part(m)}
    ]


def test_design_parts_follow_the_data_flow(graph):
    against = _against_design_parts(graph)
    assert not against, "imports against design's data flow:\n" + "\n".join(against)


def test_the_design_part_test_sees_a_violation(tmp_path):
    """The checker itself: the checks importing the optimizer, and the batched model importing the
    3D builder, are found; the optimizer importing the checks is not."""
    fake = tmp_path / "evaluate.py"
    fake.write_text(
        "from biped_drake.design.optimizer.solution import solution_gait\n"
        "def f():\n"
        "    from biped_drake.design.frontal import builder\n"
    )
    legal = tmp_path / "solution.py"
    legal.write_text("from biped_drake.design.checks.evaluate import evaluate_gait\n")
    graph = {
        "biped_drake.design.checks.evaluate": _imports(fake, "biped_drake.design.checks.evaluate"),
        "biped_drake.design.batched.planar": _imports(fake, "biped_drake.design.batched.planar"),
        "biped_drake.design.optimizer.solution": _imports(legal, "biped_drake.design.optimizer.solution"),
    }
    assert _against_design_parts(graph) == [
        "biped_drake.design.checks.evaluate (checks) imports biped_drake.design.frontal.builder (frontal)",
        "biped_drake.design.checks.evaluate (checks) imports biped_drake.design.optimizer.solution (optimizer)",
        "biped_drake.design.batched.planar (batched) imports biped_drake.design.frontal.builder (frontal)",
        "biped_drake.design.batched.planar (batched) imports biped_drake.design.optimizer.solution (optimizer)",
    ]


def _cycles(graph) -> list[str]:
    """Each import cycle of `graph` found by a depth-first walk, as "a -> b -> a"."""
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
    return cycles


def test_no_import_cycles(graph):
    cycles = _cycles(graph)
    assert not cycles, "import cycles:\n" + "\n".join(cycles)


def test_the_cycle_test_sees_a_cycle(graph):
    """The checker itself: a planted import of the optimizer's solution module by the batched
    model's planar module closes a cycle (solution -> step_models -> planar -> solution)."""
    planted = {m: set(t) for m, t in graph.items()}
    planted["biped_drake.design.batched.planar"].add("biped_drake.design.optimizer.solution")
    found = _cycles(planted)
    assert any("biped_drake.design.batched.planar -> biped_drake.design.optimizer.solution" in c for c in found), found


def test_no_private_name_is_imported_from_another_module():
    found = [line for p in sorted(PACKAGE.rglob("*.py")) for line in _private_imports(p, _module_name(p))]
    assert not found, "private names imported across modules (give each a public name):\n" + "\n".join(found)


def _imported_pairs() -> set[tuple[str, str]]:
    """(importing module, name) of every `from ... import name` in the package."""
    return {
        (_module_name(p), name)
        for p in sorted(PACKAGE.rglob("*.py"))
        for target, name in _imported_names(p, _module_name(p))
        if name is not None
    }


def _stale(allowed: set[tuple[str, str]]) -> list[tuple[str, str]]:
    """The allowances of `allowed` that no module's imports use."""
    return sorted(allowed - _imported_pairs())


def test_the_allowed_private_imports_are_still_there():
    """Each allowance is still used: one that is no longer needed is removed from the set."""
    stale = _stale(PRIVATE_IMPORTS_ALLOWED)
    assert not stale, f"PRIVATE_IMPORTS_ALLOWED lists imports no module makes: {stale}"


def test_the_stale_allowance_test_sees_a_stale_one():
    """The checker itself: an allowance of an import no module makes is stale, one of an import
    a module makes is not (the set being empty, the test above sees nothing of its own)."""
    unused = ("biped_drake.design.frontal.builder", "FeetOnTracksIK")  # builder's own class: not imported
    assert _stale({unused}) == [unused]
    made = ("biped_drake.sim.walking", "FootContacts")
    assert made in _imported_pairs(), "sim.walking no longer imports FootContacts: pick another import"
    assert _stale({made}) == []


def test_the_private_import_test_sees_a_violation(tmp_path, monkeypatch):
    """The checker itself: a private name imported from another module is found and named, an
    allowed one and the module's own are not."""
    monkeypatch.setattr(
        sys.modules[__name__], "PRIVATE_IMPORTS_ALLOWED", {("biped_drake.design.frontal.builder", "_torques")}
    )
    fake = tmp_path / "walking.py"
    fake.write_text(
        "from biped_drake.sim.logs import WalkingLog, _hidden\n"
        "from biped_drake.sim.walking import _own\n"
        "from biped_drake.design.frontal.wrench import _torques\n"
        "def f():\n"
        "    from ..gait import __version__, _late\n"
    )
    found = _private_imports(fake, "biped_drake.sim.walking")
    assert found == [
        "biped_drake.sim.walking imports _hidden from biped_drake.sim.logs",
        "biped_drake.sim.walking imports _torques from biped_drake.design.frontal.wrench",
        "biped_drake.sim.walking imports _late from biped_drake.gait",
    ], found
    allowed = _private_imports(fake, "biped_drake.design.frontal.builder")
    assert "biped_drake.design.frontal.builder imports _torques from biped_drake.design.frontal.wrench" not in allowed


def test_the_graph_test_sees_a_violation(tmp_path, graph):
    """The checker itself: a planted import of design by simulation (at module level, and inside a
    function) is found against the data flow; the package's own imports of simulation by
    analysis are not."""
    fake = tmp_path / "walking.py"
    fake.write_text(
        "from biped_drake.sim.logs import WalkingLog\n"
        "def f():\n"
        "    from biped_drake.design.frontal.builder import build_gait_3d\n"
    )
    planted = dict(graph)
    planted["biped_drake.sim.walking"] = _imports(fake, "biped_drake.sim.walking")
    assert _against_data_flow(planted) == [
        "biped_drake.sim.walking (sim) imports biped_drake.design.frontal.builder (design)"
    ]
    assert "biped_drake.sim.walking" in graph["biped_drake.analysis.walk"], "analysis.walk no longer imports sim"
