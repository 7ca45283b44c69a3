"""The ``metrics:`` section of a scenario file, and the units its metrics are shown in.

::

    metrics:                        # NAME: {REDUCER: expression, [from, to, unit, label, group]}
      mse_A: {mean_square: reference.q1_ref - plant.q1, unit: mrad^2, label: mse_A}
      chattering_A: {total_variation_rate: controller.tau1, from: 4.0, group: more}
    notes:                          # lines printed under the table (and in run.json)
      - "cmac_sd equals PD here: see learning.yaml"

A metric's value is kept in the unit that follows from its signals and its reducer
(:func:`metric_units`: SI where the signals are SI, ``rad^2`` for a mean square of an
angle); ``unit:`` is the unit it is *shown* in, converted from that one
(:func:`shown_units`); a unit of another dimension is refused, naming the metric, once
the signals' units are known (:func:`check_metric_units`, before any step). Where no
unit can be inferred (signals without units) ``unit:`` is the metric's unit. Without
``unit:`` the table picks one per metric from the values (:mod:`cosim.report.table`).
``scale: s`` (older files) shows value / s as "s unit"; ``unit:`` replaces it.
"""

from __future__ import annotations

import dataclasses
from typing import Mapping

import yaml

from cosim.scenario.located import NodeReader, Problem, ScenarioError
from cosim.scenario.schema import MetricSpec, MetricsSpec
from cosim.signals.expressions import ExpressionError, parse_expression
from cosim.signals.reducers import REDUCERS, reduced_unit
from cosim.units import UnitError, conversion_factor

__all__ = ["parse_metrics", "parse_notes", "parse_expression_node", "metric_units", "shown_units",
           "check_metric_units"]

_OPTIONS = ("from", "to", "unit", "scale", "label", "group")


def parse_expression_node(r: NodeReader, node: yaml.Node, key: str):
    """The signal expression of a scalar node (a number is a constant), or None (a problem filed)."""
    text = r.value(node) if isinstance(node, yaml.ScalarNode) else None
    if isinstance(text, (int, float)) and not isinstance(text, bool):
        text = repr(text)
    if not isinstance(text, str):
        r.problem(node, key, f"expected a signal expression, got {r.kind(node)}")
        return None
    try:
        return parse_expression(text)
    except ExpressionError as exc:
        r.problem(node, key, str(exc))
        return None


def parse_metrics(r: NodeReader, node: yaml.Node, notes: tuple[str, ...] = ()) -> MetricsSpec:
    """The ``metrics:`` mapping (problems filed on ``r``), with the scenario's ``notes``."""
    out = []
    for name, (knode, vnode) in (r.mapping(node, "metrics") or {}).items():
        key = f"metrics.{name}"
        if not name.isidentifier():
            r.problem(knode, key, f"metric names must be identifiers, got {name!r}")
            continue
        m = r.mapping(vnode, key, REDUCERS + _OPTIONS)
        if m is None:
            continue
        reducers = [k for k in m if k in REDUCERS]
        if len(reducers) != 1:
            r.problem(vnode, key, f"give exactly one reducer ({', '.join(REDUCERS)}) with its expression, "
                                  f"got {len(reducers)}")
            continue
        red = reducers[0]
        expr = parse_expression_node(r, m[red][1], f"{key}.{red}")
        start = r.number(m["from"][1], f"{key}.from") if "from" in m else None
        stop = r.number(m["to"][1], f"{key}.to") if "to" in m else None
        unit = r.unit(m["unit"][1], f"{key}.unit") if "unit" in m else None
        scale = r.number(m["scale"][1], f"{key}.scale", True) if "scale" in m else 1.0
        label = r.string(m["label"][1], f"{key}.label") if "label" in m else ""
        group = r.string(m["group"][1], f"{key}.group") if "group" in m else ""
        if start is not None and stop is not None and not stop >= start:
            r.problem(m["to"][1], f"{key}.to", f"must not be before 'from' ({start!r}), got {stop!r}")
            continue
        if "unit" in m and "scale" in m:
            r.problem(m["scale"][1], f"{key}.scale", "give 'unit' (the unit to show it in) or 'scale', not both")
            continue
        if expr is None or scale is None or label is None or group is None or ("unit" in m and unit is None):
            continue
        out.append(MetricSpec(name, red, expr, start, stop, unit, scale, label, group, r.where(knode, key)))
    return MetricsSpec(tuple(out), notes)


def parse_notes(r: NodeReader, node: yaml.Node) -> tuple[str, ...]:
    """The top-level ``notes:``: a list of strings (or one string)."""
    if isinstance(node, yaml.ScalarNode):
        text = r.string(node, "notes")
        return () if text is None else (text,)
    items = r.sequence(node, "notes") or []
    out = []
    for i, item in enumerate(items):
        text = r.string(item, f"notes[{i}]")
        if text is not None:
            out.append(text)
    return tuple(out)


def metric_units(spec: MetricsSpec, signal_units: Mapping[str, str]) -> dict[str, str]:
    """Each metric's unit, the one its values are kept in: from its signals' units and its
    reducer; where that gives none, the ``unit:`` written."""
    out: dict[str, str] = {}
    for m in spec.metrics:
        if m.terms:  # a weighted sum is in the unit written, else its terms' one unit
            units = {out.get(n, "") for n, _ in m.terms}
            out[m.name] = m.unit if m.unit is not None else (units.pop() if len(units) == 1 else "")
            continue
        inferred = reduced_unit(m.reducer, m.expression.unit(signal_units))
        out[m.name] = inferred if inferred not in ("", "1") or m.unit is None else m.unit
    return out


def _problem(m: MetricSpec, message: str) -> Problem:
    return Problem(dataclasses.replace(m.where, key=f"{m.where.key or 'metrics.' + m.name}.unit"), message)


def shown_units(spec: MetricsSpec, signal_units: Mapping[str, str]) -> dict[str, tuple[str, float]]:
    """``{metric: (unit, factor)}`` of the metrics with a ``unit:``: shown = value * factor.
    Raises :class:`ScenarioError` (file:line: metrics.NAME.unit: ...) for a unit of
    another dimension than the metric's."""
    units = metric_units(spec, signal_units)
    out: dict[str, tuple[str, float]] = {}
    problems = []
    for m in spec.metrics:
        if m.unit is None or m.terms:
            continue
        have = units[m.name]
        if have == m.unit:
            out[m.name] = (m.unit, 1.0)
            continue
        try:
            out[m.name] = (m.unit, conversion_factor(have, m.unit))
        except UnitError:
            problems.append(_problem(m, f"metric {m.name!r} is in {have!r}; it cannot be shown in "
                                        f"{m.unit!r} (another dimension)"))
    if problems:
        raise ScenarioError(problems)
    return out


def check_metric_units(spec: MetricsSpec, signal_units: Mapping[str, str]) -> None:
    """Raise :class:`ScenarioError` naming each metric whose ``unit:`` cannot show it."""
    shown_units(spec, signal_units)
