"""A figure (:class:`cosim.report.plot_data.Plot`) as an interactive plot of the report.

The plot's data goes into the page once, as JSON in a ``<script type="application/json">``
beside an empty ``div.cosim-plot`` that :mod:`cosim.report.html.plot_script` fills.
Read by field name only (``Plot(name, title, axes)``, ``Axes(title, xlabel, ylabel,
traces, lines, xlim, equal_aspect)``, ``Trace(label, x, y, style, color, width, alpha,
order)``, ``Line(value, label, axis)``), so anything with those fields renders. Numbers
are written to 7 significant digits of each trace's largest value (the screen shows far
fewer); points that are not finite are left out. Traces the figure code did not decimate are reduced here as well
(min/max per bin for time series, a stride for x-y paths), so no report carries a
10,001-point curve.
"""

from __future__ import annotations

import json
import math
import numpy as np

from cosim.report.plot_data import DISPLAY_BINS, display_points
from cosim.report.html.document import element_id, escape

__all__ = ["plot_html", "plot_json", "axes_grid", "MAX_POINTS"]

MAX_POINTS = 2 * DISPLAY_BINS + 2  # per trace


def axes_grid(plot) -> list[list]:
    """The plot's axes as rows of columns (a flat sequence is one column)."""
    axes = list(plot.axes)
    if axes and isinstance(axes[0], (list, tuple)):
        return [list(row) for row in axes]
    return [[a] for a in axes]


def _numbers(v: np.ndarray) -> list:
    """``v`` to 7 significant digits of its largest magnitude (one rounding for the whole
    trace, vectorised: per-number formatting costs a second per report)."""
    top = float(np.max(np.abs(v))) if len(v) else 0.0
    if top == 0.0:
        return v.tolist()
    return np.round(v, max(0, 6 - int(np.floor(np.log10(top))))).tolist()


def _trace(t) -> dict:
    x = np.asarray(t.x, dtype=float).ravel()
    y = np.asarray(t.y, dtype=float).ravel()
    n = min(len(x), len(y))
    x, y = x[:n], y[:n]
    keep = np.isfinite(x) & np.isfinite(y)
    x, y = x[keep], y[keep]
    if len(x) > MAX_POINTS:
        if np.all(np.diff(x) >= 0):
            x, y = display_points(x, y)
        else:
            idx = np.unique(np.r_[np.linspace(0, len(x) - 1, MAX_POINTS).astype(int)])
            x, y = x[idx], y[idx]
    return {"label": str(t.label), "x": _numbers(x), "y": _numbers(y),
            "style": getattr(t, "style", "solid") or "solid", "color": getattr(t, "color", None),
            "width": float(getattr(t, "width", 1.0)), "alpha": float(getattr(t, "alpha", 1.0)),
            "order": int(getattr(t, "order", 0))}


def _line(line) -> dict | None:
    value = float(line.value)
    if not math.isfinite(value):
        return None
    return {"value": value, "label": str(getattr(line, "label", "") or ""), "axis": getattr(line, "axis", "x")}


def plot_json(plot) -> dict:
    """The plot as the script reads it: axes in reading order and the number of columns."""
    rows = axes_grid(plot)
    cols = max((len(r) for r in rows), default=1)
    axes = []
    for row in rows:
        for a in row + [None] * (cols - len(row)):
            if a is None:
                axes.append({"title": "", "xlabel": "", "ylabel": "", "traces": [], "lines": [],
                             "xlim": None, "equal": False})
                continue
            xlim = getattr(a, "xlim", None)
            axes.append({"title": str(getattr(a, "title", "") or ""), "xlabel": str(a.xlabel or ""),
                         "ylabel": str(a.ylabel or ""), "traces": [_trace(t) for t in a.traces],
                         "lines": [d for d in (_line(x) for x in getattr(a, "lines", ())) if d],
                         "xlim": None if xlim is None else [float(xlim[0]), float(xlim[1])],
                         "equal": bool(getattr(a, "equal_aspect", False)),
                         "sharey": str(getattr(a, "sharey", "") or "")})
    real = [a for a in axes if a["traces"] or a["lines"]]
    # zooming time in one panel zooms its neighbours when they all share the same x axis
    # (axes above the bottom row often leave the x label out: an empty one does not count)
    named = {a["xlabel"] for a in real if a["xlabel"]}
    shared = bool(real) and len(named) <= 1 and not any(a["equal"] for a in real)
    widths = [float(getattr(a, "width", 1.0) or 1.0) for a in rows[0]] if rows else [1.0]
    widths += [1.0] * (cols - len(widths))
    return {"name": str(plot.name), "title": str(getattr(plot, "title", "") or ""), "cols": cols,
            "widths": widths, "shared_x": shared, "xname": next(iter(named), "") if shared else "", "axes": axes}


def plot_html(plot, index: int) -> str:
    """The plot's heading, its JSON and its container (``index``: its place in the report,
    for a unique, deterministic id)."""
    pid = element_id("plot", index, plot.name)
    data = json.dumps(plot_json(plot), separators=(",", ":"), allow_nan=False).replace("<", "\\u003c")
    title = getattr(plot, "title", "") or plot.name
    fallback = "<noscript>scripts are off: this figure is figures/" + escape(plot.name) + ".png</noscript>"
    return (f'<h3>{escape(title)}</h3>\n<div class="cosim-plot" id="{pid}" data-plot="{pid}-data" '
            f'data-name="{escape(plot.name)}"></div>\n{fallback}\n'
            f'<script type="application/json" id="{pid}-data">{data}</script>')
