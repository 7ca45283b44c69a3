"""Reading YAML with line numbers: the composed node tree, checked key by key.

``yaml.compose`` keeps a start mark (line, column) on every node; :class:`NodeReader`
reads values from nodes and files a :class:`Problem` (file, line, key path, message)
for every key it cannot accept instead of raising, so a validator can return all of
them. Plain scalars such as ``1e-3``, which YAML 1.1 reads as strings, are accepted
where a number is expected.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from cosim.errors import CosimError

__all__ = ["Where", "Problem", "ScenarioError", "NodeReader", "compose_file"]


@dataclass(frozen=True)
class Where:
    """A place in a scenario file: ``file:line: key``."""

    file: str
    line: int
    key: str

    def __str__(self) -> str:
        if self.line <= 0:  # not in a file: the command line
            return f"{self.file}: {self.key}"
        return f"{self.file}:{self.line}: {self.key}"


@dataclass(frozen=True)
class Problem:
    where: Where
    message: str

    def __str__(self) -> str:
        return f"{self.where}: {self.message}"


class ScenarioError(CosimError, ValueError):
    """A scenario file that cannot be used; the message is one line per problem, each
    naming file, line and key (every problem found, none hidden)."""

    def __init__(self, problems: list[Problem] | Problem | str) -> None:
        if isinstance(problems, (Problem, str)):
            problems = [problems]  # type: ignore[list-item]
        self.problems = list(problems)
        super().__init__("\n".join(str(p) for p in self.problems))


def compose_file(path: Path) -> yaml.Node | None:
    """The node tree of the YAML file ``path`` (None for an empty file)."""
    if not path.is_file():
        raise ScenarioError(f"{path}: scenario file not found")
    text = path.read_text(encoding="utf-8")
    try:
        return yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = mark.line + 1 if mark is not None else 1
        what = exc.problem or exc.context or "malformed YAML"
        raise ScenarioError(f"{path}:{line}: malformed YAML: {what}") from None
    except yaml.YAMLError as exc:
        raise ScenarioError(f"{path}: malformed YAML: {exc}".replace("\n", " ")) from None


_TYPE_NAMES = {
    yaml.MappingNode: "a mapping",
    yaml.SequenceNode: "a list",
    yaml.ScalarNode: "a scalar",
}


class NodeReader:
    """Typed access to nodes of one file, collecting problems in ``self.problems``."""

    def __init__(self, file: str) -> None:
        self.file = file
        self.problems: list[Problem] = []
        self._constructor = yaml.SafeLoader("")

    def where(self, node: yaml.Node | None, key: str) -> Where:
        line = node.start_mark.line + 1 if node is not None else 1
        return Where(self.file, line, key)

    def problem(self, node: yaml.Node | None, key: str, message: str) -> None:
        self.problems.append(Problem(self.where(node, key), message))

    def value(self, node: yaml.Node) -> Any:
        """Plain Python value of any node (mappings, lists, scalars)."""
        return self._constructor.construct_object(node, deep=True)

    def mapping(
        self,
        node: yaml.Node,
        key: str,
        allowed: tuple[str, ...] | None = None,
        required: tuple[str, ...] = (),
    ) -> dict[str, tuple[yaml.Node, yaml.Node]] | None:
        """Entries ``name -> (key node, value node)``; unknown, duplicate and missing keys
        are problems. ``allowed=None`` accepts any key."""
        if isinstance(node, yaml.ScalarNode) and node.tag == "tag:yaml.org,2002:null":
            out: dict[str, tuple[yaml.Node, yaml.Node]] = {}
        elif not isinstance(node, yaml.MappingNode):
            self.problem(node, key, f"expected a mapping, got {self.kind(node)}")
            return None
        else:
            out = {}
            for knode, vnode in node.value:
                name = self.value(knode) if isinstance(knode, yaml.ScalarNode) else None
                child = f"{key}.{name}" if key else str(name)
                if not isinstance(name, str):
                    self.problem(knode, key or "(top level)", f"keys must be names, got {name!r}")
                    continue
                if name in out:
                    self.problem(knode, child, "duplicate key")
                    continue
                if allowed is not None and name not in allowed:
                    self.problem(
                        knode, child, f"unknown key {name!r}; allowed: {', '.join(allowed)}"
                    )
                    continue
                out[name] = (knode, vnode)
        for name in required:
            if name not in out:
                self.problem(node, f"{key}.{name}" if key else name, "missing required key")
        return out

    def sequence(self, node: yaml.Node, key: str) -> list[yaml.Node] | None:
        if isinstance(node, yaml.ScalarNode) and node.tag == "tag:yaml.org,2002:null":
            return []
        if not isinstance(node, yaml.SequenceNode):
            self.problem(node, key, f"expected a list, got {self.kind(node)}")
            return None
        return list(node.value)

    def string(self, node: yaml.Node, key: str, choices: tuple[str, ...] = ()) -> str | None:
        v = self.value(node) if isinstance(node, yaml.ScalarNode) else None
        if not isinstance(v, str):
            self.problem(node, key, f"expected a string, got {self.kind(node, v)}")
            return None
        if choices and v not in choices:
            self.problem(node, key, f"{v!r} is not one of {', '.join(choices)}")
            return None
        return v

    def number(self, node: yaml.Node, key: str, positive: bool = False) -> float | None:
        v = self.value(node) if isinstance(node, yaml.ScalarNode) else None
        if isinstance(v, str) and node.style is None:
            try:
                v = float(v)
            except ValueError:
                pass
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            self.problem(node, key, f"expected a number, got {self.kind(node, v)}")
            return None
        v = float(v)
        if v != v or v in (float("inf"), float("-inf")):
            self.problem(node, key, f"expected a finite number, got {v!r}")
            return None
        if positive and not v > 0:
            self.problem(node, key, f"must be positive, got {v!r}")
            return None
        return v

    def kind(self, node: yaml.Node, value: Any = None) -> str:
        """What ``node`` is, for messages: "a list", "str 'x'", "nothing (null)"."""
        if isinstance(node, yaml.ScalarNode):
            v = self.value(node) if value is None else value
            if v is None:
                return "nothing (null)"
            return f"{type(v).__name__} {v!r}"
        return _TYPE_NAMES.get(type(node), type(node).__name__)
