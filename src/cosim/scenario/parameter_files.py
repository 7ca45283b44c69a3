"""Parameter files: ``unit.parameter: value`` mappings, read and written in one place.

A scenario (or a variant) lists them under ``parameter_files:``; ``cosim tune`` writes
one per tuned variant. Each entry becomes an :class:`~cosim.scenario.schema.Override`
located at its line, checked against the unit like a ``--set`` value
(:mod:`cosim.scenario.description`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Mapping

import yaml

from cosim.scenario.located import NodeReader, Problem, compose_file
from cosim.scenario.schema import Override, parse_endpoint
from cosim.scenario.tune_section import unit_parameter_name

__all__ = ["read_parameter_file", "write_parameter_file"]


def read_parameter_file(path: Path) -> tuple[tuple[Override, ...], list[Problem]]:
    """The overrides of a parameter file and the problems found (file:line: key)."""
    r = NodeReader(str(path))
    root = compose_file(path)
    out = []
    for name, (kn, vn) in (r.mapping(root, "") or {}).items():
        v = r.value(vn) if isinstance(vn, yaml.ScalarNode) else None
        number = float(v) if isinstance(v, bool) else r.number(vn, name)
        if unit_parameter_name(r, kn, name, name) and number is not None:
            out.append(Override(parse_endpoint(name), number, r.where(kn, name)))
    return tuple(out), r.problems


def write_parameter_file(path: Path, parameters: Mapping[str, float], comment: str) -> Path:
    """A parameter file: ``unit.parameter: value`` lines (repr-exact), with a comment."""
    lines = [f"# {line}" for line in comment.splitlines()]
    lines += [f"{name}: {value!r}" for name, value in parameters.items()]
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path
