"""The scenario layer imports nothing above it: not the reports (scores belong above),
not tuning, sweeps or SSP (``cosim.ssp.load_system`` dispatches file kinds one level up),
not the command line; and sweep, tune and ssp do not import the command line. Every
import counts, at module level or inside a function."""

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[2] / "src" / "cosim"

ABOVE = {
    "scenario": ("cosim.report", "cosim.sweep", "cosim.tune", "cosim.ssp", "cosim.cli"),
    "sweep": ("cosim.cli",),
    "tune": ("cosim.cli",),
    "ssp": ("cosim.cli",),
}


def _imports(path: Path):
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            yield from ((a.name, node.lineno) for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            yield node.module, node.lineno


@pytest.mark.parametrize("package", sorted(ABOVE))
def test_no_import_from_a_lower_layer_to_a_higher_one(package):
    found = [f"{path.relative_to(SRC)}:{line}: {name}"
             for path in sorted((SRC / package).rglob("*.py"))
             for name, line in _imports(path)
             if any(name == p or name.startswith(p + ".") for p in ABOVE[package])]
    assert found == []


def test_the_scenario_package_has_files_to_check():
    assert len(list((SRC / "scenario").glob("*.py"))) > 5  # the walk above saw the package
