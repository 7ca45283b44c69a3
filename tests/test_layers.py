"""The import layers of the package (docs/architecture.md draws them).

Every module of ``src/cosim``, ``components/`` (``cosim.components``) and ``analysis/``
(``cosim.analysis``) is parsed with :mod:`ast`; every import counts: at the top, inside a
function, under ``if TYPE_CHECKING:``, ``import x``, ``from x import y`` (``x.y`` when that
is a module), relative imports, and ``importlib.import_module("literal")``. Each module
belongs to one layer of :data:`LAYERS` (the longest prefix that matches), and

* no module imports a module of a higher layer (a lower rank may never name a higher one);
* no import cycle joins two layers (layers of one rank may use each other, not both ways).

Layers of one rank are independent peers (``signals`` and ``linear``; ``sweep``, ``tune``,
``ssp`` and ``regression``). An import names the module itself, not its parents'
``__init__``: ``cosim.master.unit`` is the contract, while ``cosim.master`` (the package's
``__init__``, which re-exports units and engines) is the master's top.
"""

from __future__ import annotations

import ast
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

# (folder, the package it is importable as): pyproject.toml's package-dir
SOURCES = ((ROOT / "src" / "cosim", "cosim"), (ROOT / "components", "cosim.components"),
           (ROOT / "analysis", "cosim.analysis"))

# rank (low -> high), layer, the module prefixes in it
LAYERS: tuple[tuple[int, str, tuple[str, ...]], ...] = (
    (0, "base", ("cosim", "cosim.errors", "cosim.options", "cosim.toolchain", "cosim.assignments", "cosim.units",
               "cosim.cache")),
    (1, "component", ("cosim.component",)),
    (2, "signals", ("cosim.signals",)),
    (2, "linear", ("cosim.linear",)),
    (2, "logs", ("cosim.logs",)),
    (2, "user components", ("cosim.user_components",)),
    (3, "build", ("cosim.build",)),
    (4, "master contract", ("cosim.master.unit", "cosim.master.schedule", "cosim.master.experiment",
                            "cosim.master.recording", "cosim.master.checkpoint")),
    (5, "components", ("cosim.components",)),
    (6, "master units", ("cosim.master.units",)),
    (7, "master engines", ("cosim.master.engines",)),
    (8, "master", ("cosim.master",)),
    (9, "scenario", ("cosim.scenario",)),
    (10, "report", ("cosim.report",)),
    (11, "sweep", ("cosim.sweep",)),
    (11, "tune", ("cosim.tune",)),
    (11, "fit", ("cosim.fit",)),
    (11, "ssp", ("cosim.ssp",)),
    (11, "regression", ("cosim.regression", "cosim.regression_signals", "cosim.regression_figures")),
    (12, "analysis", ("cosim.analysis",)),
    (12, "api", ("cosim.api",)),
    (13, "cli", ("cosim.cli",)),
)

# (importer, imported) allowed to go upwards: the package's __init__ re-exports the Python
# API by name, imported on first attribute access (PEP 562 __getattr__), never at
# ``import cosim`` (tests/test_cosim.py checks), so no layer below loads it.
FACADE = {("cosim", "cosim.api")}


@dataclass(frozen=True)
class Import:
    file: Path          # the importing file
    line: int
    importer: str       # its module name
    imported: str       # the module it names

    def where(self, root: Path) -> str:
        try:
            shown = self.file.relative_to(root)
        except ValueError:
            shown = self.file
        return f"{shown.as_posix()}:{self.line}"


def modules(sources) -> dict[str, tuple[Path, bool]]:
    """``{module name: (file, is a package __init__)}`` under the source folders."""
    out: dict[str, tuple[Path, bool]] = {}
    for folder, prefix in sources:
        for path in sorted(folder.rglob("*.py")):
            parts = list(path.relative_to(folder).with_suffix("").parts)
            if "__pycache__" in parts:
                continue
            package = parts[-1] == "__init__"
            if package:
                parts = parts[:-1]
            out[".".join([prefix, *parts])] = (path, package)
    return out


def _imported(node: ast.AST, package: str, known) -> list[str]:
    if isinstance(node, ast.Import):
        return [a.name for a in node.names]
    if isinstance(node, ast.ImportFrom):
        if node.level:
            base = package.split(".")[: len(package.split(".")) - node.level + 1]
            module = ".".join([*base, *([node.module] if node.module else [])])
        else:
            module = node.module or ""
        return [f"{module}.{a.name}" if f"{module}.{a.name}" in known else module for a in node.names]
    if (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)
            and node.func.attr == "import_module" and isinstance(node.func.value, ast.Name)
            and node.func.value.id == "importlib" and node.args
            and isinstance(node.args[0], ast.Constant) and isinstance(node.args[0].value, str)):
        return [node.args[0].value]
    return []


def collect_imports(sources) -> list[Import]:
    """Every import of a ``cosim`` module in the source folders (see the module docstring)."""
    known = modules(sources)
    out: list[Import] = []
    for name, (path, package) in known.items():
        tree = ast.parse(path.read_bytes(), str(path))
        parent = name if package else name.rpartition(".")[0]
        for node in ast.walk(tree):
            for target in _imported(node, parent, known):
                if target == "cosim" or target.startswith("cosim."):
                    out.append(Import(path, node.lineno, name, target))
    return list(dict.fromkeys(out))  # once per line and module (``from x import a, b``)


def layer_of(module: str) -> tuple[int, str] | None:
    """``(rank, layer)`` of ``module``: the layer with the longest matching prefix."""
    best = None
    for rank, layer, prefixes in LAYERS:
        for p in prefixes:
            if (module == p or module.startswith(p + ".")) and (best is None or len(p) > best[0]):
                best = (len(p), rank, layer)
    return None if best is None else best[1:]


def upward_imports(imports, root: Path = ROOT) -> list[str]:
    """One line per import from a lower layer to a higher one."""
    lines = []
    for i in imports:
        a, b = layer_of(i.importer), layer_of(i.imported)
        if (i.importer, i.imported) in FACADE:
            continue
        if a is not None and b is not None and b[0] > a[0]:
            lines.append(f"{i.where(root)}: {i.importer} ({a[1]}) imports {i.imported} "
                         f"({b[1]}, a higher layer)")
    return lines


def layer_cycles(imports, root: Path = ROOT) -> list[str]:
    """One line per import cycle between layers, naming every import on it."""
    edges: dict[str, dict[str, list[Import]]] = {}
    for i in imports:
        a, b = layer_of(i.importer), layer_of(i.imported)
        if (i.importer, i.imported) in FACADE:
            continue
        if a is not None and b is not None and a[1] != b[1]:
            edges.setdefault(a[1], {}).setdefault(b[1], []).append(i)
    # Tarjan's strongly connected components
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    groups: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in edges.get(v, {}):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            group = []
            while True:
                w = stack.pop()
                on.discard(w)
                group.append(w)
                if w == v:
                    break
            if len(group) > 1:
                groups.append(sorted(group))

    for v in sorted(edges):
        if v not in index:
            visit(v)
    lines = []
    for group in groups:
        hops = []
        for a in group:
            for b, found in sorted(edges.get(a, {}).items()):
                if b in group:
                    more = f" and {len(found) - 1} more" if len(found) > 1 else ""
                    hops.append(f"{a} -> {b} ({found[0].where(root)} {found[0].importer} -> "
                                f"{found[0].imported}{more})")
        lines.append(f"import cycle between layers {' <-> '.join(group)}: {'; '.join(hops)}")
    return lines


# -- the tree ---------------------------------------------------------------------------

IMPORTS = collect_imports(SOURCES)


def test_every_module_belongs_to_a_layer():
    unplaced = sorted(m for m in modules(SOURCES) if layer_of(m) is None)
    assert not unplaced, f"modules in no layer (add them to LAYERS and docs/architecture.md): {unplaced}"
    assert len(IMPORTS) > 300  # the walk found the imports


def test_no_import_from_a_lower_layer_to_a_higher_one():
    lines = upward_imports(IMPORTS)
    assert not lines, "\n" + "\n".join(lines)


def test_no_import_cycle_between_layers():
    lines = layer_cycles(IMPORTS)
    assert not lines, "\n" + "\n".join(lines)


# -- the checker on a small tree of its own ----------------------------------------------

def _tree(tmp_path: Path, files: dict[str, str]):
    for rel, text in files.items():
        path = tmp_path / "cosim" / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    return ((tmp_path / "cosim", "cosim"),)


def test_checker_finds_every_kind_of_import(tmp_path):
    sources = _tree(tmp_path, {
        "__init__.py": "",
        "errors.py": "import os\n",
        "master/__init__.py": "",
        "master/unit.py": "from cosim.errors import CosimError\n",
        "scenario/__init__.py": "",
        "scenario/loader.py": (
            "from . import describe\n"                   # relative, a module
            "from ..master import unit\n"                # relative from a parent
            "from typing import TYPE_CHECKING\n"
            "if TYPE_CHECKING:\n    import cosim.cli\n"  # type-checking only
            "def f():\n    from cosim.tune.spec import x\n"   # in a function
            "def g():\n    import importlib\n    importlib.import_module('cosim.ssp')\n"),
        "scenario/describe.py": "",
        "tune/__init__.py": "", "tune/spec.py": "", "ssp/__init__.py": "", "cli/__init__.py": "",
    })
    found = {(i.importer, i.imported, i.line) for i in collect_imports(sources)}
    assert found == {
        ("cosim.master.unit", "cosim.errors", 1),
        ("cosim.scenario.loader", "cosim.scenario.describe", 1),
        ("cosim.scenario.loader", "cosim.master.unit", 2),
        ("cosim.scenario.loader", "cosim.cli", 5),
        ("cosim.scenario.loader", "cosim.tune.spec", 7),
        ("cosim.scenario.loader", "cosim.ssp", 10),
    }


def test_checker_fails_on_an_upward_import_and_a_cycle(tmp_path):
    sources = _tree(tmp_path, {
        "__init__.py": "",
        "signals/__init__.py": "def f():\n    from cosim.report import table\n",   # up: signals -> report
        "report/__init__.py": "", "report/table.py": "from cosim.signals import f\n",
        "sweep/__init__.py": "from cosim.tune import spec\n",                    # peers, both ways
        "tune/__init__.py": "", "tune/spec.py": "\n\nfrom ..sweep import x\n",
    })
    imports = collect_imports(sources)
    assert upward_imports(imports, tmp_path) == [
        "cosim/signals/__init__.py:2: cosim.signals (signals) imports cosim.report.table "
        "(report, a higher layer)"]
    cycles = layer_cycles(imports, tmp_path)
    assert len(cycles) == 2 and all(c.startswith("import cycle between layers ") for c in cycles)
    assert any("report <-> signals" in c and "cosim/report/table.py:1 cosim.report.table -> cosim.signals" in c
               for c in cycles)
    assert any("sweep <-> tune" in c and "cosim/tune/spec.py:3 cosim.tune.spec -> cosim.sweep" in c
               and "cosim/sweep/__init__.py:1 cosim.sweep -> cosim.tune.spec" in c for c in cycles)


def test_checker_passes_a_clean_tree(tmp_path):
    sources = _tree(tmp_path, {
        "__init__.py": "", "errors.py": "",
        "signals/__init__.py": "from cosim.errors import *\n",
        "cli/__init__.py": "from cosim.signals import x\nfrom cosim import errors\n",
    })
    imports = collect_imports(sources)
    assert len(imports) == 3
    assert upward_imports(imports, tmp_path) == [] and layer_cycles(imports, tmp_path) == []


@pytest.mark.parametrize("module, layer", [
    ("cosim", "base"), ("cosim.errors", "base"), ("cosim.master", "master"),
    ("cosim.master.unit", "master contract"), ("cosim.master.units.fmi.archive", "master units"),
    ("cosim.master.engines.registry", "master engines"), ("cosim.components.fivebar", "components"),
    ("cosim.analysis.bode", "analysis"), ("cosim.regression", "regression"), ("cosim.cli.run", "cli"),
])
def test_layer_of_takes_the_longest_prefix(module, layer):
    assert layer_of(module)[1] == layer
