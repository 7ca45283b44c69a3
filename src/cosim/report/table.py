"""The terminal table of a scenario run: one row per metric, one column per variant.

Every number formatting decision of a results table lives here (the terminal and the
HTML report render the same :class:`TableCells`):

* a metric is shown in one unit for the whole row (:func:`cosim.report.metrics.display_of`:
  the scenario's ``unit:``, else the engineering unit of the variants' median value), the
  label ``label (unit)`` with the unit as :func:`cosim.units.pretty` writes it
  (``mse_A (mrad^2)``); ``scale: s`` of older files gives ``e_A (1e-3 rad)``;
* one number format per row (:func:`format_row`): fixed decimals chosen from the row's
  largest magnitude (:data:`SIGNIFICANT` figures there, at least :data:`MIN_SIGNIFICANT`
  at its smallest), never fixed beside exponent; exponent notation for the whole row only
  where its unit cannot bring it between 1e-3 and 1e6;
* a note when variants agree within :data:`AGREEMENT` (relative) on every metric
  (:func:`agreement_notes`), then the scenario's ``notes:``.

Rows follow the scenario's metric definitions in order; a change of ``group`` draws a
rule. The scenario's requirements follow the table
(:func:`cosim.report.requirements.format_requirements`). A scenario without metrics lists what it recorded instead: one row per signal with
its unit, the value at each variant's last point.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Mapping, Sequence

from cosim.report.metrics import display_of, pretty_unit
from cosim.report.requirements import format_requirements

__all__ = ["TableCells", "table_cells", "format_table", "row_label", "format_row", "agreement_notes",
           "SIGNIFICANT", "MIN_SIGNIFICANT", "AGREEMENT"]

#: significant figures at a row's largest magnitude
SIGNIFICANT = 4
#: significant figures kept at a row's smallest nonzero magnitude (more decimals if needed)
MIN_SIGNIFICANT = 2
#: variants whose values differ by less than this fraction on every metric are said to agree
AGREEMENT = 0.01
_MAX_DIGITS = 9  # a fixed-point cell longer than this many digits is written in exponent form


def row_label(name: str, definition: Mapping[str, Any], values: Sequence[float] = ()) -> str:
    """``label (unit)`` of one metric definition of a metrics document, in the unit it is
    shown in (:func:`~cosim.report.metrics.display_of` with ``values``)."""
    label = definition.get("label") or name
    unit, _ = display_of(definition, values)
    unit = pretty_unit(unit)
    return f"{label} ({unit})" if unit and unit != "1" else label


def _number(v) -> float | None:
    if v is None or isinstance(v, (str, bool)):
        return None
    v = float(v)
    return None if math.isnan(v) else v


def format_row(values: Sequence[float | None]) -> list[str]:
    """The cells of one row in one format: ``-`` for a missing or NaN value, the others
    with the same decimals (or all in exponent form, see the module docstring)."""
    numbers = [_number(v) for v in values]
    sizes = [abs(v) for v in numbers if v is not None and v != 0 and math.isfinite(v)]
    if not sizes:
        return ["-" if v is None else (f"{v:g}" if not math.isfinite(v) else "0") for v in numbers]
    hi = math.floor(math.log10(max(sizes)))
    lo = math.floor(math.log10(min(sizes)))
    decimals = max(SIGNIFICANT - 1 - hi, MIN_SIGNIFICANT - 1 - lo, 0)
    exponent = hi >= 6 or hi <= -4 or max(hi, 0) + 1 + decimals > _MAX_DIGITS
    out = []
    for v in numbers:
        if v is None:
            out.append("-")
        elif not math.isfinite(v):
            out.append(f"{v:g}")
        elif exponent:
            out.append(f"{v:.{SIGNIFICANT - 1}e}")
        else:
            text = f"{v:.{decimals}f}"
            out.append(text[1:] if text.startswith("-") and float(text) == 0 else text)  # no "-0.00"
    return out


def _agree(a: Mapping[str, Any], b: Mapping[str, Any], names: Sequence[str], within: float) -> bool:
    compared = 0
    for m in names:
        x, y = _number(a.get(m)), _number(b.get(m))
        if x is None and y is None:
            continue
        if x is None or y is None or not (math.isfinite(x) and math.isfinite(y)):
            return False
        if abs(x - y) > within * max(abs(x), abs(y)):
            return False
        compared += 1
    return compared > 0


def agreement_notes(document: Mapping[str, Any], within: float = AGREEMENT) -> list[str]:
    """One line per group of completed variants that agree pairwise within ``within``
    (relative to the larger magnitude) on every metric: ``A and B agree within 1 % on
    every metric``."""
    variants = document["variants"]
    names = list(document.get("metrics", {}))
    if not names:
        return []
    todo = [n for n in variants if variants[n].get("completed", True)]
    groups: list[list[str]] = []
    for n in todo:
        if any(n in g for g in groups):
            continue
        group = [n]
        for k in todo:
            if k not in group and not any(k in g for g in groups) and all(
                    _agree(variants[k].get("values", {}), variants[g].get("values", {}), names, within)
                    for g in group):
                group.append(k)
        if len(group) > 1:
            groups.append(group)
    pct = f"{within * 100:g} %"
    out = []
    for g in groups:
        labels = [variants[n]["label"] for n in g]
        who = " and ".join([", ".join(labels[:-1]), labels[-1]])
        out.append(f"{who} agree within {pct} on every metric")
    return out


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
            finals = [variants[n].get("final", {}).get(signal) for n in names]
            numbers = iter(format_row([v for v in finals if not isinstance(v, str)]))
            cells = [f"{signal} ({pretty_unit(unit)})" if unit else signal]
            cells += [v if isinstance(v, str) else next(numbers) for v in finals]
            body.append(tuple(cells))
    for metric, d in definitions.items():
        if group is not None and d.get("group", "") != group:
            body.append(None)
        group = d.get("group", "")
        values = [variants[n].get("values", {}).get(metric) for n in names]
        _, factor = display_of(d, [v for v in values if _number(v) is not None])
        shown = [None if _number(v) is None else v * factor for v in values]
        body.append((row_label(metric, d, [v for v in values if _number(v) is not None]), *format_row(shown)))
    notes = [f"incomplete: {variants[n]['label']}: stopped at t = {variants[n]['end_time']:.6g} s "
             f"({variants[n].get('failure', '')})" for n in names if not variants[n].get("completed", True)]
    notes += [f"ended early: {variants[n]['label']}: {variants[n]['ended_by']} ended the simulation at "
              f"t = {variants[n]['end_time']:.6g} s" for n in names if variants[n].get("ended_by")]
    notes += agreement_notes(document)
    notes += list(document.get("notes", ()))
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
    text = "\n".join(out) + "\n"
    return text + format_requirements(document)  # after the metrics, when there are any
