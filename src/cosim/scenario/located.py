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
from cosim.units import UnitError, dimension, unit_factors

__all__ = ["Where", "Problem", "ScenarioError", "NodeReader", "compose_file", "printable"]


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


# control and line-separator characters (from a key or a value in the file) shown
# escaped, so one problem stays one line
_CONTROL = {i: f"\\x{i:02x}" for i in (*range(32), *range(0x7F, 0xA0))} | {0x2028: "\\u2028", 0x2029: "\\u2029"}


def printable(text: str) -> str:
    """``text`` with control and line-separator characters escaped."""
    return text.translate(_CONTROL)


@dataclass(frozen=True)
class Problem:
    where: Where
    message: str

    def __str__(self) -> str:
        return printable(f"{self.where}: {self.message}")


class ScenarioError(CosimError, ValueError):
    """A scenario file that cannot be used; the message is one line per problem, each
    naming file, line and key (every problem found, none hidden)."""

    def __init__(self, problems: list[Problem] | Problem | str) -> None:
        if isinstance(problems, (Problem, str)):
            problems = [problems]  # type: ignore[list-item]
        self.problems = list(problems)
        super().__init__("\n".join(printable(str(p)) for p in self.problems))


#: limits on what a scenario file may expand to: nodes once YAML aliases are followed
#: (a "billion laughs" file is refused before anything is built) and nesting depth
MAX_NODES = 200_000
MAX_DEPTH = 64
MAX_BYTES = 16 * 1024 * 1024


def _expanded_size(root: yaml.Node) -> tuple[int, int]:
    """(nodes, depth) of the tree with every alias followed, counted without expanding it
    (each shared node's size is computed once)."""
    sizes: dict[int, tuple[int, int]] = {}
    stack = [(root, False)]
    while stack:  # post-order, iteratively: no recursion limit on deep files
        node, done = stack.pop()
        if id(node) in sizes:
            continue
        kids = []
        if isinstance(node, yaml.SequenceNode):
            kids = node.value
        elif isinstance(node, yaml.MappingNode):
            kids = [x for pair in node.value for x in pair]
        if done or not kids:
            n, d = 1, 0
            for k in kids:
                kn, kd = sizes[id(k)]
                n = min(n + kn, MAX_NODES + 1)
                d = max(d, kd)
            sizes[id(node)] = (n, d + 1)
            continue
        stack.append((node, True))
        stack.extend((k, False) for k in kids if id(k) not in sizes)
    return sizes[id(root)]


def compose_file(path: Path) -> yaml.Node | None:
    """The node tree of the YAML file ``path`` (None for an empty file). Refused with one
    line: no such file, a folder, not UTF-8 text, malformed YAML, more than
    :data:`MAX_BYTES`, nesting deeper than :data:`MAX_DEPTH`, or aliases that expand to
    more than :data:`MAX_NODES` nodes."""
    if path.is_dir():
        raise ScenarioError(f"{path}: is a folder, not a scenario file")
    if not path.is_file():
        raise ScenarioError(f"{path}: scenario file not found")
    if path.stat().st_size > MAX_BYTES:
        raise ScenarioError(f"{path}: larger than {MAX_BYTES // (1024 * 1024)} MiB; not a scenario file")
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise ScenarioError(f"{path}: not UTF-8 text (byte {exc.start}); a scenario file is YAML") from None
    try:
        root = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = mark.line + 1 if mark is not None else 1
        what = exc.problem or exc.context or "malformed YAML"
        raise ScenarioError(f"{path}:{line}: malformed YAML: {what}") from None
    except yaml.YAMLError as exc:
        raise ScenarioError(f"{path}: malformed YAML: {exc}".replace("\n", " ")) from None
    except RecursionError:
        raise ScenarioError(f"{path}: nested too deeply (more than {MAX_DEPTH} levels)") from None
    if root is not None:
        nodes, depth = _expanded_size(root)
        if depth > MAX_DEPTH:
            raise ScenarioError(f"{path}: nested too deeply ({depth} levels; at most {MAX_DEPTH})")
        if nodes > MAX_NODES:
            raise ScenarioError(f"{path}: expands to more than {MAX_NODES} values (YAML aliases "
                                f"repeating anchors); not a scenario file")
    return root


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
        """Plain Python value of any node (mappings, lists, scalars). A scalar no safe
        constructor takes (a ``!!python/...`` or ``=`` tag) is its text."""
        try:
            return self._constructor.construct_object(node, deep=True)
        except yaml.YAMLError:
            return node.value if isinstance(node, yaml.ScalarNode) else None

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

    def _numeric(self, node: yaml.Node):
        """The node's value, a plain scalar such as ``1e-3`` read as the float it means."""
        v = self.value(node) if isinstance(node, yaml.ScalarNode) else None
        if isinstance(v, str) and node.style is None:
            try:
                v = float(v)
            except ValueError:
                pass
        return v

    def is_number(self, node: yaml.Node) -> bool:
        """Whether :meth:`number` would read the node as a number (no problem filed)."""
        v = self._numeric(node)
        return isinstance(v, (int, float)) and not isinstance(v, bool)

    def unit(self, node: yaml.Node, key: str, known_dimension: bool = False) -> str | None:
        """A unit string in :mod:`cosim.units`' grammar; with ``known_dimension`` one whose
        dimension is known too (where it is compared with a signal's before drawing)."""
        text = self.string(node, key)
        if text is None:
            return None
        try:
            (dimension if known_dimension else unit_factors)(text)
        except UnitError as exc:
            self.problem(node, key, str(exc))
            return None
        return text

    def window(self, node: yaml.Node, key: str) -> tuple[float, float] | None:
        """A time window ``[from, to]`` in s that ends after it starts."""
        items = self.sequence(node, key)
        if items is None:
            return None
        if len(items) != 2:
            self.problem(node, key, f"expected [from, to] in s, got {len(items)} values")
            return None
        a, b = self.number(items[0], f"{key}[0]"), self.number(items[1], f"{key}[1]")
        if a is None or b is None:
            return None
        if not b > a:
            self.problem(node, key, f"the window must end after it starts, got [{a:g}, {b:g}]")
            return None
        return a, b

    def number(self, node: yaml.Node, key: str, positive: bool = False) -> float | None:
        v = self._numeric(node)
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            self.problem(node, key, f"expected a number, got {self.kind(node, v)}")
            return None
        try:
            v = float(v)
        except OverflowError:
            self.problem(node, key, "expected a finite number, got an integer too large for a float")
            return None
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
