"""The dependency rules of ARCHITECTURE.md, checked on the sources: cli -> visualization ->
qtg -> sim -> controllers -> mjcf; visualization draws what it is handed and runs nothing."""

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).parents[1] / "src" / "ffstwin"

# package -> ffstwin packages it must not import (at run time; TYPE_CHECKING imports are types)
FORBIDDEN = {
    "mjcf": ("sim", "controllers", "qtg", "visualization", "cli"),
    "controllers": ("sim", "qtg", "visualization", "cli"),
    "sim": ("qtg", "visualization", "cli"),
    "qtg": ("visualization", "cli"),
    "visualization": ("cli",),
}
# what runs a simulation: visualization may not import it
RUNNERS = (
    "ffstwin.sim.simulation",
    "ffstwin.sim.runner",
    "ffstwin.sim.native_loop",
    "ffstwin.sim.coupling",
    "ffstwin.sim.motion.run",
    "ffstwin.sim.column.run",
    "ffstwin.sim.scenarios",
    "ffstwin.sim.studies.feel_study",
)


def _runtime_imports(path: Path) -> list[str]:
    tree = ast.parse(path.read_text())
    names: list[str] = []

    def visit(node, typing_only=False):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            for child in node.body:
                visit(child, True)
            for child in node.orelse:
                visit(child, typing_only)
            return
        if not typing_only:
            if isinstance(node, ast.Import):
                names.extend(a.name for a in node.names)
            elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                names.append(node.module)
        for child in ast.iter_child_nodes(node):
            visit(child, typing_only)

    visit(tree)
    return [n for n in names if n.startswith("ffstwin.")]


@pytest.mark.parametrize("package", sorted(FORBIDDEN))
def test_dependencies_point_downward(package):
    bad = []
    for path in sorted((SRC / package).rglob("*.py")):
        for name in _runtime_imports(path):
            top = name.split(".")[1]
            if top in FORBIDDEN[package]:
                bad.append(f"{path.relative_to(SRC)} imports {name}")
    assert not bad, "\n".join(bad)


def test_visualization_runs_no_simulation():
    bad = [
        f"{p.relative_to(SRC)} imports {n}"
        for p in sorted((SRC / "visualization").rglob("*.py"))
        for n in _runtime_imports(p)
        if n.startswith(RUNNERS)
    ]
    assert not bad, "\n".join(bad)
