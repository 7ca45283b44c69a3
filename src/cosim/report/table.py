"""The terminal table of a scenario run: one row per metric, one column per variant.

Rows follow the scenario's metric definitions in order; a change of ``group`` draws a
rule. A metric with ``scale`` s and unit u is shown as value / s under the label
``label (s u)`` (``e_A (1e-3 rad)``, as the paper's Tables III and IV print it).
A scenario without metrics lists what it recorded instead: one row per signal with its
unit, the value at each variant's last point.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Mapping

__all__ = ["TableCells", "table_cells", "format_table", "row_label"]


def _scale_text(scale: float) -> str:
    if scale == 1.0:
        return ""
    exponent = math.log10(scale)
    if abs(exponent - round(exponent)) < 1e-12:
        return f"1e{int(round(exponent))} "
    return f"{scale:g} "


def row_label(name: str, definition: Mapping[str, Any]) -> str:
    """``label (scale unit)`` of one metric definition of a metrics document."""
    label = definition.get("label") or name
    unit = definition.get("unit", "")
    scale = float(definition.get("scale", 1.0))
    if not unit and scale == 1.0:
        return label
    return f"{label} ({_scale_text(scale)}{unit or '1'})".replace(" )", ")")


def _fmt(v) -> str:
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "-"
    if v == 0:
        return "0"
    a = abs(v)
    if a >= 1e5 or a < 1e-3:
        return f"{v:.3e}"
    return f"{v:.4g}" if a >= 100 else f"{v:.4f}"


@dataclass(frozen=True)
class TableCells:
    """A table as final text: ``header`` cells, ``rows`` (None: a rule between groups),
    ``notes`` (one line each, printed under the table). The terminal
    (:func:`format_table`) and the HTML report render the same cells."""

    header: tuple[str, ...]
    rows: tuple[tuple[str, ...] | None, ...]
    notes: tuple[str, ...] = ()


def table_cells(document: Mapping[str, Any]) -> TableCells:
    """The cells of a metrics document (:func:`cosim.report.metrics.metrics_document`)."""
    variants = document["variants"]
    definitions = document.get("metrics", {})
    names = list(variants)
    header = ["Symbol"] + [variants[n]["label"] for n in names]
    body: list[tuple[str, ...] | None] = []
    group = None
    if not definitions and "recorded" in document:
        header[0] = "Recorded (value at the end)"
        for signal, unit in document["recorded"].items():
            cells = [f"{signal} ({unit})" if unit else signal]
            for n in names:
                v = variants[n].get("final", {}).get(signal)
                cells.append(v if isinstance(v, str) else _fmt(v))
            body.append(tuple(cells))
    for metric, d in definitions.items():
        if group is not None and d.get("group", "") != group:
            body.append(None)
        group = d.get("group", "")
        scale = float(d.get("scale", 1.0))
        cells = [row_label(metric, d)]
        for n in names:
            v = variants[n].get("values", {}).get(metric)
            cells.append(_fmt(None if v is None else v / scale))
        body.append(tuple(cells))
    notes = [f"incomplete: {variants[n]['label']}: stopped at t = {variants[n]['end_time']:.6g} s "
             f"({variants[n].get('failure', '')})" for n in names if not variants[n].get("completed", True)]
    notes += [f"ended early: {variants[n]['label']}: {variants[n]['ended_by']} ended the simulation at "
              f"t = {variants[n]['end_time']:.6g} s" for n in names if variants[n].get("ended_by")]
    return TableCells(tuple(header), tuple(body), tuple(notes))


def format_table(document: Mapping[str, Any], title: str = "") -> str:
    """The terminal table of a metrics document: :func:`table_cells`, aligned."""
    cells = table_cells(document)
    header, body = list(cells.header), list(cells.rows)
    widths = [max(len(r[i]) for r in [header] + [b for b in body if b]) for i in range(len(header))]

    def line(cells):
        return "  ".join(
            c.ljust(widths[0]) if i == 0 else c.rjust(widths[i]) for i, c in enumerate(cells)
        ).rstrip()

    rule = "-" * len(line(header))
    out = []
    if title:
        out.append(title)
    out += [rule, line(header), rule]
    out += [rule if b is None else line(b) for b in body]
    out.append(rule)
    out += list(cells.notes)
    return "\n".join(out) + "\n"
