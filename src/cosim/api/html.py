"""What a notebook shows for results: small HTML tables, no external assets.

:func:`results_html`: the run's facts, then one table of metrics (rows, with units) by
variant (columns), then the recorded signals with units and each variant's final value.
:func:`variant_html`: the same for one variant, with each signal's final, min and max.
Every name and text is escaped; numbers are shown with 6 significant digits.
"""

from __future__ import annotations

from html import escape
from typing import Iterable, Sequence

import numpy as np

from cosim.report.table import table_cells

__all__ = ["results_html", "variant_html"]

_STYLE = "border-collapse:collapse;font-size:90%"  # inline: a notebook may strip <style>


def _number(x) -> str:
    try:
        return f"{float(x):.6g}"
    except (TypeError, ValueError):
        return escape(str(x))


def _table(head: Sequence[str], rows: Iterable[Sequence[str]]) -> str:
    """A table of already-escaped cells."""
    th = "".join(f"<th style='text-align:left;padding:0 .6em'>{h}</th>" for h in head)
    body = "".join("<tr>" + "".join(f"<td style='padding:0 .6em'>{c}</td>" for c in r) + "</tr>" for r in rows)
    return f"<table style='{_STYLE}'><thead><tr>{th}</tr></thead><tbody>{body}</tbody></table>"


def _status(v) -> str:
    if v.completed:
        return "completed"
    return f"failed: {escape(v.failure or '')}"


def _final(values: np.ndarray) -> str:
    return _number(values[-1]) if len(values) else ""


def results_html(results) -> str:
    """A :class:`~cosim.api.results.Results` as HTML."""
    names = list(results.variants)
    variants = [results.variants[n] for n in names]
    facts = (f"<p><b>{escape(results.scenario)}</b>: {len(names)} variant(s), "
             f"t = {_number(results.start_time)}..{_number(results.stop_time)} s, step "
             f"{_number(results.step_size)} s, {escape(results.algorithm)}; "
             + "; ".join(f"{escape(v.name)}: {escape(v.engine)}, {_status(v)}" for v in variants) + "</p>")
    head = ["", *map(escape, names)]
    metric_names = list(dict.fromkeys(m for v in variants for m in v.metrics))
    document = getattr(results, "metrics_document", None) or {}
    if metric_names and document.get("metrics"):  # the terminal's cells: engineering units, one format a row
        cells = table_cells(document)
        metrics = _table(list(map(escape, cells.header)), ([escape(c) for c in r] for r in cells.rows if r))
        metrics += "".join(f"<p>{escape(n)}</p>" for n in cells.notes)
    elif metric_names:
        units = variants[0].metric_units if variants else {}
        metrics = _table(["metric", "unit", *head[1:]],
                         ([escape(m), escape(units.get(m, "")), *(_number(v.metrics.get(m, "")) for v in variants)]
                          for m in metric_names))
    else:
        metrics = "<p>no metrics</p>"
    signal_names = list(dict.fromkeys(s for v in variants for s in v.signals))
    signal_units = {s: u for v in variants for s, u in v.units.items()}
    signals = _table(["signal", "unit", *(f"{n} (final)" for n in head[1:])],
                     ([escape(s), escape(signal_units.get(s, "")),
                       *(_final(v.signals[s]) if s in v.signals else "" for v in variants)]
                      for s in signal_names))
    return f"<div>{facts}{metrics}{signals}</div>"


def variant_html(v) -> str:
    """A :class:`~cosim.api.results.VariantResult` as HTML."""
    t = v.time
    span = f"t = {_number(t[0])}..{_number(t[-1])} s, {len(t)} samples" if len(t) else "no samples"
    facts = f"<p><b>{escape(v.name)}</b> ({escape(v.label)}): {escape(v.engine)}, {_status(v)}, {span}</p>"
    metrics = _table(["metric", "unit", "value"],
                     ([escape(m), escape(v.metric_units.get(m, "")), _number(x)] for m, x in v.metrics.items())
                     ) if v.metrics else "<p>no metrics</p>"
    signals = _table(["signal", "unit", "final", "min", "max"],
                     ([escape(s), escape(v.units.get(s, "")), _final(x),
                       _number(np.min(x)) if len(x) else "", _number(np.max(x)) if len(x) else ""]
                      for s, x in v.signals.items()))
    return f"<div>{facts}{metrics}{signals}</div>"
