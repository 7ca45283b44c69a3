"""The ``requirements:`` section of a scenario file (checked by :mod:`cosim.report.requirements`).

::

    requirements:
      - id: torque_A                  # an identifier, unique in the file
        text: joint A torque within the motor limit tau_max
        always: abs(controller.tau1) <= controller.tau_max   # EXPRESSION OP BOUND
      - id: track_A
        text: tracking error of joint A below 1 mrad after the transient
        always: abs(reference.q1_ref - plant.q1) < 1 mrad
        window: [1.0, 4.0]            # s; default: the whole run
      - id: settle_A
        text: back within 0.5 mrad 1 s after the disturbance
        settle: abs(reference.q1_ref - plant.q1) < 0.5 mrad
        after: disturbance.t_on       # the event: s or unit.parameter
        within: 1.0                   # s
      - id: mse_A
        text: mean square error of joint A at most 4 mrad^2
        metric: mse_A                 # a metric of the file
        max: 4                        # and/or min:
        unit: mrad^2                  # the bound's unit (default: the metric's)

A signal check is one of ``always``, ``eventually``, ``never`` or ``settle``: a signal
expression (the metrics' grammar, :mod:`cosim.signals.expressions`), an operator
``< <= > >=`` and a bound: a number with an optional unit (``1 mrad``; without one, the
expression's unit) or a parameter ``unit.parameter`` / ``-unit.parameter`` (in its
declared unit), taken per variant. ``settle`` checks ``[after + within, window end]``
and reports the settling time (:mod:`cosim.signals.requirements`). Units and parameters
are checked against the system before any step; every key here, with file and line.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

import yaml

from cosim.scenario.located import NodeReader, Where
from cosim.scenario.schema import parse_endpoint
from cosim.signals.expressions import Expression, ExpressionError, parse_expression
from cosim.signals.requirements import FORMS, OPERATORS
from cosim.units import UnitError, dimension

__all__ = ["Bound", "RequirementSpec", "parse_requirements", "REQUIREMENT_KEYS"]

REQUIREMENT_KEYS = ("id", "text", *FORMS, "window", "after", "within", "metric", "min", "max", "unit")
_NOWHERE = Where("", 0, "")
_NUMBER = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(.*?)\s*$")


@dataclass(frozen=True)
class Bound:
    """The right side of a comparison: ``value`` in ``unit`` (None: the expression's), or
    the parameter ``parameter`` (``unit.parameter``), negated where ``negative``."""

    value: float | None = None
    unit: str | None = None
    parameter: str | None = None
    negative: bool = False

    def text(self) -> str:
        if self.parameter is not None:
            return f"{'-' if self.negative else ''}{self.parameter}"
        return f"{self.value:g}" + (f" {self.unit}" if self.unit else "")


@dataclass(frozen=True)
class RequirementSpec:
    """One requirement: a metric bound (``metric`` with ``low``/``high`` in ``unit``) or a
    signal check (``form``, ``expression``, ``op``, ``bound``, window, settle's ``after`` and
    ``within``)."""

    id: str
    text: str
    metric: str | None = None
    low: float | None = None
    high: float | None = None
    unit: str | None = None
    form: str | None = None
    expression: Expression | None = None
    op: str | None = None
    bound: Bound | None = None
    start: float | None = None
    stop: float | None = None
    after: float | str | None = None  # s, or unit.parameter
    within: float | None = None
    where: Where = field(default=_NOWHERE, compare=False)

    def check_text(self) -> str:
        """The check in words, e.g. ``always abs(e) < 1 mrad over [1, 4] s``."""
        if self.metric is not None:
            parts = ([f"{self.metric} >= {self.low:g}"] if self.low is not None else []) + \
                    ([f"{self.metric} <= {self.high:g}"] if self.high is not None else [])
            return " and ".join(parts) + (f" {self.unit}" if self.unit else "")
        core = f"{self.form} {self.expression.text} {self.op} {self.bound.text()}"
        if self.form == "settle":
            after = self.after if isinstance(self.after, str) else f"{self.after:g} s"
            core += f" within {self.within:g} s after {after}"
        if self.start is not None or self.stop is not None:
            a = "start" if self.start is None else f"{self.start:g}"
            b = "end" if self.stop is None else f"{self.stop:g}"
            core += f" over [{a}, {b}] s"
        return core


def _split(text: str) -> tuple[str, str, str] | None:
    """``(left, op, right)`` of ``text`` at its one comparison outside parentheses."""
    depth, found = 0, []
    i = 0
    while i < len(text):
        ch = text[i]
        depth += 1 if ch in "([" else -1 if ch in ")]" else 0
        if depth == 0 and ch in "<>":
            op = text[i:i + 2] if text[i + 1:i + 2] == "=" else ch
            found.append((i, op))
            i += len(op)
            continue
        i += 1
    if len(found) != 1:
        return None
    i, op = found[0]
    return text[:i], op, text[i + len(op):]


def _bound(r: NodeReader, node: yaml.Node, key: str, text: str) -> Bound | None:
    text = text.strip()
    m = _NUMBER.match(text)
    if m:
        unit = m.group(2) or None
        if unit is not None:
            try:
                dimension(unit)
            except UnitError as exc:
                r.problem(node, key, f"bound {text!r}: {exc}")
                return None
        return Bound(float(m.group(1)), unit)
    negative = text.startswith("-")
    name = text[1:].strip() if negative else text
    if parse_endpoint(name) is None or not name.partition(".")[2].isidentifier():
        r.problem(node, key, f"the bound after the operator must be a number (with a unit) or "
                             f"unit.parameter, got {text!r}")
        return None
    return Bound(parameter=name, negative=negative)


def _comparison(r: NodeReader, node: yaml.Node, key: str):
    text = r.string(node, key)
    if text is None:
        return None
    parts = _split(text)
    if parts is None:
        r.problem(node, key, f"expected 'EXPRESSION OP BOUND' with one of {' '.join(OPERATORS)}, got {text!r}")
        return None
    left, op, right = parts
    try:
        expr = parse_expression(left.strip())
    except ExpressionError as exc:
        r.problem(node, key, str(exc))
        expr = None
    bound = _bound(r, node, key, right)
    return None if expr is None or bound is None else (expr, op, bound)


def _event(r: NodeReader, node: yaml.Node, key: str) -> float | str | None:
    if r.is_number(node):
        return r.number(node, key)
    v = r.value(node) if isinstance(node, yaml.ScalarNode) else None
    if isinstance(v, str) and node.style is None:
        if parse_endpoint(v) is not None:
            return v
        r.problem(node, key, f"expected a time in s or unit.parameter, got {v!r}")
        return None
    return r.number(node, key)  # files "expected a number, got ..."


def _requirement(r: NodeReader, node: yaml.Node, key: str, metrics: tuple[str, ...]) -> RequirementSpec | None:
    m = r.mapping(node, key, REQUIREMENT_KEYS, ("id", "text"))
    if m is None or "id" not in m or "text" not in m:
        return None
    rid = r.string(m["id"][1], f"{key}.id")
    text = r.string(m["text"][1], f"{key}.text")
    if rid is None or text is None:
        return None
    if not rid.isidentifier():
        r.problem(m["id"][1], f"{key}.id", f"requirement ids must be identifiers, got {rid!r}")
        return None
    key = f"requirements.{rid}"
    kinds = [k for k in ("metric", *FORMS) if k in m]
    if len(kinds) != 1:
        r.problem(node, key, f"give exactly one check (metric, {', '.join(FORMS)}), got {len(kinds)}")
        return None
    kind = kinds[0]
    allowed = ("id", "text", "metric", "min", "max", "unit") if kind == "metric" else \
        ("id", "text", kind, "window", *(("after", "within") if kind == "settle" else ()))
    stray = [k for k in m if k not in allowed]
    for k in stray:
        r.problem(m[k][0], f"{key}.{k}", f"{k!r} does not apply to a {kind} check; allowed: {', '.join(allowed)}")
    if stray:
        return None
    where = r.where(m["id"][0], key)
    if kind == "metric":
        name = r.string(m["metric"][1], f"{key}.metric")
        if name is None:
            return None
        if metrics and name not in metrics:
            r.problem(m["metric"][1], f"{key}.metric", f"no metric {name!r}; metrics: {', '.join(metrics)}")
            return None
        if "min" not in m and "max" not in m:
            r.problem(node, key, "a metric check needs min: and/or max:")
            return None
        low = r.number(m["min"][1], f"{key}.min") if "min" in m else None
        high = r.number(m["max"][1], f"{key}.max") if "max" in m else None
        unit = r.string(m["unit"][1], f"{key}.unit") if "unit" in m else None
        if unit is not None:
            try:
                dimension(unit)
            except UnitError as exc:
                r.problem(m["unit"][1], f"{key}.unit", str(exc))
                return None
        if ("min" in m and low is None) or ("max" in m and high is None) or ("unit" in m and unit is None):
            return None
        if low is not None and high is not None and not high >= low:
            r.problem(m["max"][1], f"{key}.max", f"must not be below min ({low:g}), got {high:g}")
            return None
        return RequirementSpec(rid, text, metric=name, low=low, high=high, unit=unit, where=where)
    cmp = _comparison(r, m[kind][1], f"{key}.{kind}")
    window = r.window(m["window"][1], f"{key}.window") if "window" in m else (None, None)
    after = within = None
    if kind == "settle":
        for k in ("after", "within"):
            if k not in m:
                r.problem(node, f"{key}.{k}", "missing required key (settle: the event time and the time allowed)")
        if "after" not in m or "within" not in m:
            return None
        after = _event(r, m["after"][1], f"{key}.after")
        within = r.number(m["within"][1], f"{key}.within")
        if within is not None and within < 0:
            r.problem(m["within"][1], f"{key}.within", f"must not be negative, got {within!r}")
            within = None
        if after is None or within is None:
            return None
    if cmp is None or window is None:
        return None
    expr, op, bound = cmp
    return RequirementSpec(rid, text, form=kind, expression=expr, op=op, bound=bound, start=window[0],
                           stop=window[1], after=after, within=within, where=where)


def parse_requirements(r: NodeReader, node: yaml.Node, metrics: tuple[str, ...] = ()) -> tuple[RequirementSpec, ...]:
    """The requirements listed at ``node`` (problems filed on ``r``); ``metrics``: the
    scenario's metric names (a metric check must name one; empty: unchecked)."""
    out: list[RequirementSpec] = []
    seen: dict[str, Where] = {}
    for i, item in enumerate(r.sequence(node, "requirements") or []):
        req = _requirement(r, item, f"requirements[{i}]", metrics)
        if req is None:
            continue
        if req.id in seen:
            r.problem(item, f"requirements.{req.id}", f"duplicate id (first at line {seen[req.id].line})")
            continue
        seen[req.id] = req.where
        out.append(req)
    return tuple(out)
