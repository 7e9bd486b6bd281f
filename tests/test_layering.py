"""No import runs upward: the layering of ARCHITECTURE.md, checked on the sources.

``cli -> visualization -> qtg -> sim -> host/washout -> controllers -> mjcf``, the package
root's leaf modules (``errors``, ``validation``, ``cache``) the floor below all; inside ``sim``
its core (coupling, simulation, runner, recording, native library, linearisation, the actuator
interface, faults, tables) below the subsystems (``motion``, ``column``), the composed twin above
them, the studies and scenarios on top. A module may import its own floor and those below.
Every import counts: module level, inside a function, under ``TYPE_CHECKING``, relative.
Visualization, besides, draws what it is handed and runs no simulation."""

import ast
import textwrap
from dataclasses import dataclass
from pathlib import Path

import pytest

SRC = Path(__file__).parents[1] / "src"

# Bottom to top; a module's floor is that of its longest matching prefix ("ffstwin" alone: the
# package's own __init__, exactly). A module no prefix matches is an error: give it a floor.
FLOORS = (
    ("root leaves", ("ffstwin", "ffstwin.errors", "ffstwin.validation", "ffstwin.cache")),
    ("mjcf", ("ffstwin.mjcf",)),
    ("controllers", ("ffstwin.controllers",)),
    ("host/washout", ("ffstwin.host", "ffstwin.washout")),
    ("sim core", ("ffstwin.sim",)),
    ("sim subsystems", ("ffstwin.sim.motion", "ffstwin.sim.column")),
    ("sim twin", ("ffstwin.sim.twin",)),
    ("sim studies and scenarios", ("ffstwin.sim.studies", "ffstwin.sim.scenarios")),
    ("qtg", ("ffstwin.qtg",)),
    ("visualization", ("ffstwin.visualization",)),
    ("cli", ("ffstwin.cli",)),
)
# what runs a simulation: visualization may not import it (a TYPE_CHECKING import runs nothing)
RUNNERS = (
    "ffstwin.sim.simulation",
    "ffstwin.sim.runner",
    "ffstwin.sim.native_loop",
    "ffstwin.sim.coupling",
    "ffstwin.sim.motion.run",
    "ffstwin.sim.column.run",
    "ffstwin.sim.twin",
    "ffstwin.sim.studies",
    "ffstwin.sim.scenarios",
)


def floor_of(module: str) -> tuple[int, str] | None:
    """(level, name) of ``module``'s floor, None for a module no floor holds."""
    best = None
    for level, (name, prefixes) in enumerate(FLOORS):
        for p in prefixes:
            hit = module == p or (p != "ffstwin" and module.startswith(p + "."))
            if hit and (best is None or len(p) > best[0]):
                best = (len(p), level, name)
    return None if best is None else best[1:]


@dataclass(frozen=True)
class Import:
    importer: str  # the module that imports
    imported: str  # the ffstwin module it imports
    line: int
    typing_only: bool  # under ``if TYPE_CHECKING:``


def module_name(path: Path, src: Path) -> str:
    parts = path.relative_to(src).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _is_module(name: str, src: Path) -> bool:
    base = src.joinpath(*name.split("."))
    return base.with_suffix(".py").is_file() or (base / "__init__.py").is_file()


def imports_of(path: Path, src: Path) -> list[Import]:
    """Every ffstwin import in ``path``, wherever it stands; ``from a import b`` is module
    ``a.b`` where ``b`` is a module, else ``a``; relative imports resolved."""
    importer = module_name(path, src)
    package = importer if path.name == "__init__.py" else importer.rpartition(".")[0]
    found: list[Import] = []

    def visit(node, typing_only):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            for child in node.body:
                visit(child, True)
            for child in node.orelse:
                visit(child, typing_only)
            return
        names = []
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                up = package.split(".")[: len(package.split(".")) - (node.level - 1)]
                base = ".".join(up + ([node.module] if node.module else []))
            for a in node.names:
                sub = f"{base}.{a.name}"
                names.append(sub if _is_module(sub, src) else base)
        for n in names:
            if n == "ffstwin" or n.startswith("ffstwin."):
                found.append(Import(importer, n, node.lineno, typing_only))
        for child in ast.iter_child_nodes(node):
            visit(child, typing_only)

    visit(ast.parse(path.read_text(), str(path)), False)
    return found


def all_imports(src: Path) -> list[Import]:
    return [i for p in sorted((src / "ffstwin").rglob("*.py")) for i in imports_of(p, src)]


def upward_imports(src: Path) -> list[str]:
    """One line per import that runs upward or touches a module no floor holds."""
    bad = []
    for i in all_imports(src):
        mine, theirs = floor_of(i.importer), floor_of(i.imported)
        where = f"{i.importer} (line {i.line})"
        if mine is None or theirs is None:
            missing = i.importer if mine is None else i.imported
            bad.append(f"{where} imports {i.imported}: {missing} is on no floor (FLOORS)")
        elif theirs[0] > mine[0]:
            bad.append(
                f"{where}, floor {mine[1]!r}, imports {i.imported}, floor {theirs[1]!r}: "
                "an upward import"
            )
    return bad


def test_no_import_runs_upward():
    bad = upward_imports(SRC)
    assert not bad, "\n".join(bad)


def test_every_floor_holds_a_package():
    """A floor whose every prefix names nothing is a stale table (``host`` is to come)."""
    empty = [
        name
        for name, prefixes in FLOORS
        if not any(_is_module(p, SRC) for p in prefixes if p != "ffstwin.host")
    ]
    assert not empty


def test_visualization_runs_no_simulation():
    bad = [
        f"{i.importer} (line {i.line}) imports {i.imported}"
        for i in all_imports(SRC)
        if i.importer.startswith("ffstwin.visualization")
        and not i.typing_only
        and any(i.imported == r or i.imported.startswith(r + ".") for r in RUNNERS)
    ]
    assert not bad, "\n".join(bad)


# --- the test tested: a synthetic package with upward imports of every kind -----------------


def _package(root: Path, files: dict[str, str]) -> Path:
    for rel, text in files.items():
        path = root / "ffstwin" / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(textwrap.dedent(text))
    return root


@pytest.fixture
def synthetic(tmp_path):
    return _package(
        tmp_path,
        {
            "__init__.py": "from ffstwin.errors import FfstwinError\n",
            "errors.py": "",
            "controllers/__init__.py": "",
            "controllers/ok.py": "import numpy\nfrom ffstwin.mjcf import rig\nimport ffstwin\n",
            "mjcf/__init__.py": "",
            "mjcf/rig.py": "",
            "sim/__init__.py": "",
            "sim/coupling.py": "def f():\n    from ffstwin.sim.motion.run import X\n",
            "sim/native/__init__.py": "",
            "sim/motion/__init__.py": "",
            "sim/motion/run.py": "from ffstwin.sim import coupling\n",
            "washout/__init__.py": "",
            "washout/engine.py": """\
                from typing import TYPE_CHECKING

                if TYPE_CHECKING:
                    from ffstwin.qtg.metrics import M

                def run():
                    from ffstwin.sim import native
                """,
            "washout/relative.py": "from ..sim import coupling\n",
            "qtg/__init__.py": "",
            "qtg/metrics.py": "from ffstwin.visualization.plots import plot\n",
            "gadgets/__init__.py": "",
        },
    )


def test_the_test_catches_every_upward_import(synthetic):
    bad = upward_imports(synthetic)
    expected = [
        # a function-level import, inside sim: the core reaching into a subsystem
        "ffstwin.sim.coupling (line 2), floor 'sim core', imports ffstwin.sim.motion.run, "
        "floor 'sim subsystems': an upward import",
        # a module-level TYPE_CHECKING import and a function-level one (a submodule by name)
        "ffstwin.washout.engine (line 4), floor 'host/washout', imports ffstwin.qtg.metrics, "
        "floor 'qtg': an upward import",
        "ffstwin.washout.engine (line 7), floor 'host/washout', imports ffstwin.sim.native, "
        "floor 'sim core': an upward import",
        # a relative import
        "ffstwin.washout.relative (line 1), floor 'host/washout', imports ffstwin.sim.coupling, "
        "floor 'sim core': an upward import",
        # a module-level import of a module that does not exist is still its floor's
        "ffstwin.qtg.metrics (line 1), floor 'qtg', imports ffstwin.visualization.plots, "
        "floor 'visualization': an upward import",
    ]
    assert sorted(bad) == sorted(expected)  # and nothing else: downward and own-floor pass


def test_the_test_names_a_package_on_no_floor(synthetic):
    _package(synthetic, {"gadgets/tool.py": "from ffstwin.mjcf import rig\n"})
    _package(synthetic, {"mjcf/uses.py": "import ffstwin.gadgets.tool\n"})
    bad = upward_imports(synthetic)
    assert (
        "ffstwin.gadgets.tool (line 1) imports ffstwin.mjcf.rig: ffstwin.gadgets.tool is on "
        "no floor (FLOORS)" in bad
    )
    assert (
        "ffstwin.mjcf.uses (line 1) imports ffstwin.gadgets.tool: ffstwin.gadgets.tool is on "
        "no floor (FLOORS)" in bad
    )


def test_floors_by_longest_prefix():
    assert floor_of("ffstwin") == (0, "root leaves")
    assert floor_of("ffstwin.validation") == (0, "root leaves")
    assert floor_of("ffstwin.sim") == (4, "sim core")
    assert floor_of("ffstwin.sim.native.loader") == (4, "sim core")
    assert floor_of("ffstwin.sim.motion.run") == (5, "sim subsystems")
    assert floor_of("ffstwin.sim.motionx") == (4, "sim core")  # a prefix is a whole name
    assert floor_of("ffstwin.cli.run") == (10, "cli")
    assert floor_of("ffstwin.unknown") is None
