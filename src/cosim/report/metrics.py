"""Metrics of a run: named reducers of signal expressions, defined in the scenario file.

A metric (:class:`~cosim.scenario.schema.MetricSpec`) is a reducer
(:mod:`cosim.signals.reducers`) applied to a signal expression
(:mod:`cosim.signals.expressions`) over the samples t_0..t_n of a recording, optionally
only inside a time window ``[from, to]`` (s)::

    metrics:
      mse_A: {mean_square: reference.q1_ref - plant.q1, scale: 1e-3}
      chattering_A: {total_variation_rate: controller.tau1}
      e_A_after: {mean: reference.q1_ref - plant.q1, from: 4.0}

Its unit is given (``unit:``) or follows from the expression's signals and the reducer.
A run that stopped early is scored on what it recorded and marked incomplete; a window
with no sample gives NaN.

The metrics document (``metrics.json``)::

    {"scenario": NAME,
     "metrics": {NAME: {"reducer", "expression", "from", "to", "unit", "scale", "label", "group"}},
     "variants": {VARIANT: {"label", "completed", "end_time", ["failure"], ["ended_by"],
                            "values": {NAME: value}}}}

``ended_by`` names the unit that ended the run itself before the stop time. A scenario
that defines no metrics (a system of someone's FMUs, say) gets instead what it recorded:
``"recorded": {SIGNAL: unit}`` and, per variant, ``"final": {SIGNAL: value}`` (the value
at the last point; a String as its text), which the table lists.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from cosim.master import Recording
from cosim.signals.reducers import reduce, reduce_symbolic, reduced_unit
from cosim.scenario.schema import MetricSpec, MetricsSpec

__all__ = ["metric_value", "metric_row", "metric_units", "metrics_document", "write_metrics",
           "flatten", "metric_symbolic"]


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


def metric_units(spec: MetricsSpec, signal_units: Mapping[str, str]) -> dict[str, str]:
    """Each metric's unit: the one given, else from its signals' units and its reducer."""
    out: dict[str, str] = {}
    for m in spec.metrics:
        if m.unit is not None:
            out[m.name] = m.unit
        elif m.terms:
            units = {out.get(n, "") for n, _ in m.terms}
            out[m.name] = units.pop() if len(units) == 1 else ""
        else:
            out[m.name] = reduced_unit(m.reducer, m.expression.unit(signal_units))
    return out


def metrics_document(scenario_name: str, runs: Sequence, spec: MetricsSpec) -> dict[str, Any]:
    """The metrics JSON of a scenario run (see the module docstring)."""
    units = metric_units(spec, runs[0].signal_units if runs else {})
    definitions = {
        m.name: {"reducer": m.reducer,
                 "expression": m.expression.text if not m.terms else " + ".join(f"{w!r} {n}" for n, w in m.terms),
                 "from": m.start, "to": m.stop,
                 "unit": units[m.name], "scale": m.scale, "label": m.label or m.name, "group": m.group}
        for m in spec.metrics
    }
    variants = {}
    for r in runs:
        rec = r.recording
        entry: dict[str, Any] = {"label": r.label, "completed": rec.completed, "end_time": float(rec.time[-1])}
        if rec.failure is not None:
            entry["failure"] = str(rec.failure)
        if rec.ended_by:
            entry["ended_by"] = rec.ended_by
        entry["values"] = metric_row(spec, rec)
        if not spec.metrics:
            entry["final"] = _final_values(rec)
        variants[r.name] = entry
    doc: dict[str, Any] = {"scenario": scenario_name, "metrics": definitions, "variants": variants}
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
