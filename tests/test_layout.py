"""The package layout: no import cycle, no stage importing a later one, a cheap public API.

Imports are read from the source (ast), every ``import`` and ``from ... import``
wherever it is (module level, inside functions, under ``TYPE_CHECKING``), so a
lazy import inside a function counts as much as one at the top.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

STAGES = ("plans", "hand", "reaching", "forces", "sim", "scenario", "cli")
"""executor's sub-packages in stage order: a module may import its own stage or an earlier one."""
SHARED = {"executor.json_output", "executor.native_output"}
"""executor's top-level helpers: every stage may import them; they import no stage."""


def module_name(path: Path) -> str:
    """executor/plans/reader.py -> executor.plans.reader; a package's __init__.py -> its name."""
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


MODULES = {
    module_name(path): path
    for package in ("executor", "fcgrasp")
    for path in sorted((ROOT / package).rglob("*.py"))
}
MODULE_NAMES = set(MODULES)


def imported_modules(path: Path) -> set[str]:
    """Every module ``path`` imports (``from a.b import c`` is a.b.c when that is a module)."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names = {f"{node.module}.{alias.name}" for alias in node.names}
            submodules = names & MODULE_NAMES
            found.update(submodules)
            if submodules != names:  # a name defined in the module itself
                found.add(node.module)
    return found


def internal_imports(name: str) -> set[str]:
    return {target for target in imported_modules(MODULES[name]) if target in MODULES} - {name}


GRAPH = {name: internal_imports(name) for name in MODULES}


def stage(name: str) -> int | None:
    parts = name.split(".")
    if parts[0] == "executor" and len(parts) > 1 and parts[1] in STAGES:
        return STAGES.index(parts[1])
    return None


def test_the_graph_sees_the_imports():
    # A reader that found nothing would pass every rule below.
    assert "executor.plans.reader" in GRAPH["executor.reaching.reach"]
    assert "executor.forces.problem" in GRAPH["executor.scenario.run"]  # inside a function
    assert "fcgrasp.errors" in GRAPH["executor.plans.reader"]


def test_no_import_cycle():
    done: set[str] = set()

    def visit(name: str, path: list[str]) -> None:
        if name in path:
            cycle = [*path[path.index(name) :], name]
            pytest.fail("import cycle: " + " -> ".join(cycle))
        if name in done:
            return
        for target in sorted(GRAPH[name]):
            visit(target, [*path, name])
        done.add(name)

    for name in sorted(GRAPH):
        visit(name, [])


def test_no_stage_imports_a_later_stage():
    wrong = [
        f"{name} ({STAGES[stage(name)]}) imports {target} ({STAGES[stage(target)]})"
        for name, targets in GRAPH.items()
        if stage(name) is not None
        for target in targets
        if stage(target) is not None and stage(target) > stage(name)
    ]
    assert wrong == []


def test_shared_modules_import_no_stage():
    for name in SHARED:
        assert not {t for t in GRAPH[name] if t.startswith("executor.")}, name


def test_fcgrasp_never_imports_executor_or_the_simulator():
    forbidden = ("executor", "pybullet", "pinocchio", "pink", "coal")
    wrong = [
        f"{name} imports {target}"
        for name, path in MODULES.items()
        if name.split(".")[0] == "fcgrasp"
        for target in imported_modules(path)
        if target.split(".")[0] in forbidden
    ]
    assert wrong == []


def test_executor_has_sub_packages_and_few_top_level_modules():
    top = sorted(p.name for p in (ROOT / "executor").glob("*.py"))
    assert top == ["__init__.py", "json_output.py", "native_output.py"]
    for name in STAGES:
        init = ROOT / "executor" / name / "__init__.py"
        assert ast.get_docstring(ast.parse(init.read_text())), f"{init} needs a docstring"


def test_the_public_api_names_resolve():
    import executor
    import fcgrasp

    for name in ("load_polyhedron", "plan", "check_force_closure", "Polyhedron", "Plan", "Grasp"):
        assert name in fcgrasp.__all__
    assert {"FcgraspError", "InputError", "MeshError", "FcgraspWarning"} <= set(fcgrasp.__all__)
    required = (
        "load_hand", "reach", "force_problem", "solve_forces", "grasp_capacity", "simulate",
        "load_scenario", "run_scenario",
    )  # fmt: skip
    assert set(required) <= set(executor.__all__)
    for package in (executor, fcgrasp):
        for name in package.__all__:
            assert callable(getattr(package, name)), f"{package.__name__}.{name}"
    assert sorted(executor.__all__) == sorted(executor._LAZY)
    assert set(fcgrasp.__all__) == set(fcgrasp._LAZY) | {
        "FcgraspError", "FcgraspWarning", "InputError", "MeshError",
    }  # fmt: skip


@pytest.mark.parametrize(
    "code",
    [
        "import fcgrasp, executor",
        "from fcgrasp import plan, load_polyhedron",
        "from executor.cli import build_parser; build_parser()",
    ],
)
def test_importing_the_packages_loads_no_simulator(code):
    check = (
        f"{code}; import sys; "
        "heavy = [m for m in ('pinocchio', 'pybullet', 'pink', 'coal') if m in sys.modules]; "
        "print(heavy); sys.exit(bool(heavy))"
    )
    done = subprocess.run([sys.executable, "-c", check], capture_output=True, text=True, cwd=ROOT)
    assert done.returncode == 0, done.stdout + done.stderr


def test_both_packages_are_typed():
    assert (ROOT / "fcgrasp" / "py.typed").is_file()
    assert (ROOT / "executor" / "py.typed").is_file()
    assert "py.typed" in (ROOT / "pyproject.toml").read_text()
