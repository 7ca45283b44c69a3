"""Metrics of a run: named reducers of signal expressions, defined in the scenario file.

A metric (:class:`~cosim.scenario.schema.MetricSpec`) is a reducer
(:mod:`cosim.signals.reducers`) applied to a signal expression
(:mod:`cosim.signals.expressions`) over the samples t_0..t_n of a recording, optionally
only inside a time window ``[from, to]`` (s)::

    metrics:
      mse_A: {mean_square: reference.q1_ref - plant.q1, unit: mrad^2}
      chattering_A: {total_variation_rate: controller.tau1}
      e_A_after: {mean: reference.q1_ref - plant.q1, from: 4.0}

Its value is kept in the unit that follows from the expression's signals and the reducer
(``rad^2``; SI for this project's signals), in ``metrics.json`` and the regression
baselines alike; it is *shown* in one unit per metric (:func:`display_of`): the
scenario's ``unit:`` (converted), else the engineering unit of the variants' median
magnitude. A run that stopped early is scored on what it recorded and marked
incomplete; a window with no sample gives NaN.

The metrics document (``metrics.json``)::

    {"scenario": NAME,
     "metrics": {NAME: {"reducer", "expression", "from", "to", "unit", "scale", "label", "group",
                        "display_unit", "display_factor"}},       # shown = value * display_factor
     "variants": {VARIANT: {"label", "completed", "end_time", ["failure"], ["ended_by"],
                            "values": {NAME: value}}},
     ["notes": [LINE, ...]],                                         # the scenario's notes:
     ["requirements": [...]]}        # their verdicts per variant: cosim.report.requirements

``ended_by`` names the unit that ended the run itself before the stop time. A scenario
that defines no metrics (a system of someone's FMUs, say) gets instead what it recorded:
``"recorded": {SIGNAL: unit}`` and, per variant, ``"final": {SIGNAL: value}`` (the value
at the last point; a String as its text), which the table lists.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any, Iterable, Mapping, Sequence

import numpy as np

from cosim.master import Recording
from cosim.signals.reducers import reduce, reduce_symbolic
from cosim.scenario.metrics_section import metric_units, shown_units
from cosim.scenario.schema import MetricSpec, MetricsSpec
from cosim.units import UnitError, conversion_factor, engineering_unit, pretty

__all__ = ["metric_value", "metric_row", "metric_units", "metric_definitions", "metrics_document",
           "display_of", "pretty_unit", "write_metrics", "flatten", "metric_symbolic"]


def _window(spec: MetricSpec, time: np.ndarray) -> slice:
    """The samples with from <= t <= to (to 1e-9 relative: t_k = t0 + k h is rounded)."""
    a, b = 0, len(time)
    if spec.start is not None:
        a = int(np.searchsorted(time, spec.start - 1e-9 * max(1.0, abs(spec.start)), "left"))
    if spec.stop is not None:
        b = int(np.searchsorted(time, spec.stop + 1e-9 * max(1.0, abs(spec.stop)), "right"))
    return slice(a, max(a, b))


def metric_value(spec: MetricSpec, recording: Recording, known: Mapping[str, float] | None = None) -> float:
    """The value of one metric on ``recording`` (``known``: the values of the metrics a
    weighted sum refers to)."""
    if spec.terms:
        return float(sum(w * (known or {})[name] for name, w in spec.terms))
    keep = _window(spec, recording.time)
    t = recording.time[keep]
    if not len(t):
        return float("nan")
    # column views (not copies): numpy sums a strided column as it always has here
    signals = {n: recording.values[keep, i] for i, n in enumerate(recording.names)}
    y = np.broadcast_to(spec.expression.evaluate(signals, t), t.shape)
    return reduce(spec.reducer, t, y)


def metric_symbolic(spec: MetricSpec, signals: Mapping, time: np.ndarray, known: Mapping | None = None):
    """The metric as a CasADi expression of symbolic signal rows (1 x len(time))
    (``known``: the expressions of the metrics a weighted sum refers to)."""
    import casadi as ca

    if spec.terms:
        return sum(w * (known or {})[name] for name, w in spec.terms)
    w = _window(spec, time)
    keep = np.arange(len(time))[w]
    rows = {n: s[:, w.start:w.stop] for n, s in signals.items()}
    y = spec.expression.symbolic(rows, ca.DM(time[keep]).T)
    if not hasattr(y, "numel"):
        y = ca.DM(y)
    if y.numel() == 1 and len(keep) > 1:
        y = ca.repmat(y, 1, len(keep))
    return reduce_symbolic(spec.reducer, time[keep], y)


def metric_row(spec: MetricsSpec, recording: Recording) -> dict[str, float]:
    """Every metric of ``recording`` by name (a weighted sum after its terms)."""
    out: dict[str, float] = {}
    for m in spec.metrics:
        out[m.name] = metric_value(m, recording, out)
    return out


def display_of(definition: Mapping[str, Any], values: Iterable[float] = ()) -> tuple[str, float]:
    """``(unit, factor)`` a metric is shown in (shown = value * factor), one for all its
    values: the definition's ``display_unit`` (a metrics.json written now, or the
    scenario's ``unit:``), else ``scale`` s of an older file (``"1e-3 rad"``, 1 / s), else
    the engineering unit of the median magnitude of ``values`` (``rad^2`` at 3.4e-6:
    ``mrad2``, 1e6); the metric's own unit where none of these applies or it is not
    understood. The table, the HTML report and the sweep figures all call this."""
    unit = definition.get("unit") or ""
    if definition.get("display_unit") is not None:
        shown = definition["display_unit"]
        factor = definition.get("display_factor")
        if factor is None:
            factor = 1.0 if shown == unit else conversion_factor(unit, shown)
        return shown, float(factor)
    scale = float(definition.get("scale") or 1.0)
    if scale != 1.0:
        return f"{_scale_text(scale)} {pretty_unit(unit) or '1'}", 1.0 / scale
    magnitudes = [abs(float(v)) for v in values if v is not None and math.isfinite(v) and v != 0]
    if not unit or not magnitudes:
        return unit, 1.0
    try:
        shown = engineering_unit(unit, float(np.median(magnitudes)))
        return shown, conversion_factor(unit, shown)
    except UnitError:  # a unit this project cannot convert: shown as it is
        return unit, 1.0


def _scale_text(scale: float) -> str:
    exponent = math.log10(scale)
    if abs(exponent - round(exponent)) < 1e-12:
        return f"1e{int(round(exponent))}"
    return f"{scale:g}"


def pretty_unit(unit: str) -> str:
    """``unit`` for a reader (:func:`cosim.units.pretty`: ``mrad^2``); a string outside
    the unit grammar (``1e-3 rad^2``) as it is."""
    try:
        return pretty(unit)
    except UnitError:
        return unit


def metric_definitions(spec: MetricsSpec, signal_units: Mapping[str, str]) -> dict[str, dict[str, Any]]:
    """The ``metrics`` part of metrics.json before the values are known: each metric's
    reducer, expression, window, unit (the values' own), scale, label, group and, where the
    scenario gives ``unit:``, ``display_unit`` and ``display_factor``. Raises
    :class:`~cosim.scenario.located.ScenarioError` for a ``unit:`` of another dimension."""
    units = metric_units(spec, signal_units)
    shown = shown_units(spec, signal_units)
    out = {}
    for m in spec.metrics:
        d = {"reducer": m.reducer,
             "expression": m.expression.text if not m.terms else " + ".join(f"{w!r} {n}" for n, w in m.terms),
             "from": m.start, "to": m.stop,
             "unit": units[m.name], "scale": m.scale, "label": m.label or m.name, "group": m.group}
        if m.name in shown:
            d["display_unit"], d["display_factor"] = shown[m.name]
        out[m.name] = d
    return out


def metrics_document(scenario_name: str, runs: Sequence, spec: MetricsSpec,
                     values: Mapping[str, Mapping[str, float]] | None = None) -> dict[str, Any]:
    """The metrics JSON of a scenario run (see the module docstring). ``values``: each
    variant's metrics already computed (a streamed run's
    :class:`~cosim.report.stream_metrics.MetricSink`), else computed from its recording."""
    definitions = metric_definitions(spec, runs[0].signal_units if runs else {})
    variants = {}
    for r in runs:
        rec = r.recording
        entry: dict[str, Any] = {"label": r.label, "completed": rec.completed, "end_time": float(rec.time[-1])}
        if rec.failure is not None:
            entry["failure"] = str(rec.failure)
        if rec.ended_by:
            entry["ended_by"] = rec.ended_by
        entry["values"] = dict(values[r.name]) if values is not None else metric_row(spec, rec)
        if not spec.metrics:
            entry["final"] = _final_values(rec)
        variants[r.name] = entry
    for name, d in definitions.items():  # one shown unit per metric, from every variant's value
        d["display_unit"], d["display_factor"] = display_of(d, [v["values"][name] for v in variants.values()])
    doc: dict[str, Any] = {"scenario": scenario_name, "metrics": definitions, "variants": variants}
    if spec.notes:
        doc["notes"] = list(spec.notes)
    if not spec.metrics and runs:
        signal_units = runs[0].signal_units
        names = (*runs[0].recording.names, *runs[0].recording.text_names)
        doc["recorded"] = {n: signal_units.get(n, "") for n in names}
    return doc


def _final_values(rec: Recording) -> dict[str, Any]:
    out: dict[str, Any] = {n: float(v) for n, v in zip(rec.names, rec.values[-1])}
    if rec.text:
        out.update(zip(rec.text_names, rec.text[-1]))
    return out


def write_metrics(document: Mapping[str, Any], path: str | Path) -> Path:
    """JSON with repr-exact floats in a fixed key order (deterministic bytes); NaN as null."""
    path = Path(path)

    def clean(x):
        if isinstance(x, float) and not np.isfinite(x):
            return None if np.isnan(x) else x
        if isinstance(x, dict):
            return {k: clean(v) for k, v in x.items()}
        if isinstance(x, list):  # the requirements
            return [clean(v) for v in x]
        return x
    path.write_text(json.dumps(clean(document), indent=2) + "\n", encoding="utf-8")
    return path


def flatten(document: Mapping[str, Any]) -> dict[tuple[str, str], float]:
    """``{(variant, metric): value}`` of a metrics document."""
    out: dict[tuple[str, str], float] = {}
    for vname, v in document.get("variants", {}).items():
        for m, value in v.get("values", {}).items():
            out[(vname, m)] = value
    return out
