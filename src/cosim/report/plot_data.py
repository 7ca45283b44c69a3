"""What a comparison figure shows, without drawing it: :class:`Plot` of :class:`Axes` of
:class:`Trace` and :class:`Line` (numpy arrays and words only).

:func:`plot_data` turns one :class:`~cosim.scenario.schema.FigureSpec` and the runs of a
scenario into a :class:`Plot`; the PNG/SVG/PDF renderer (:mod:`cosim.report.figure_render`)
and the HTML report draw the same data. Rules applied here, so every renderer agrees:

* layout ``overlay``: one row of axes per panel; ``rows``: one row per panel and
  variant; ``columns``: one column per variant. Zoom windows add columns (the full run
  first). Axes of one panel and column share their y range (:attr:`Axes.sharey`).
* a panel with ``baseline: V`` shows signal - signal of V, sample by sample, for every
  other variant (where curves coincide, their differences do not).
* a variant's colour is fixed by its place in the scenario (:data:`PALETTE`), the same
  in every figure. A curve that switches (mean step-to-step change above
  :data:`ROUGH_FRACTION` of the axes' range, a sliding-mode torque) is drawn first, thin
  and translucent, so it cannot cover the smooth ones; a figure's ``styles`` override.
* events: vertical lines at times or at a ``unit.parameter``'s value per variant;
  limits: horizontal lines at numbers, parameters (``-name`` for the negative) or the
  plotted variable's declared min/max, in the signal's unit like the curves.
* time series are cut to the axes' window and reduced by :func:`display_points`
  (min/max per bin: a 10 s run at 1 kHz stays light and keeps its extremes).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping, Sequence

import numpy as np

from cosim.errors import CosimError
from cosim.scenario.schema import FigureSpec, PanelSpec, TraceStyle
from cosim.signals import signal_expression
from cosim.units import UnitError, conversion_factor

__all__ = ["Trace", "Line", "Axes", "Plot", "PlotContext", "FigureError", "plot_data", "plot_context",
           "display_points", "default_figures", "variant_colors", "DISPLAY_BINS", "MAX_PANELS", "PALETTE",
           "ROUGH_FRACTION"]

DISPLAY_BINS = 1000
MAX_PANELS = 8  # per default figure; a unit with more signals gets more figures
# matplotlib's tab10, written out: the same colours whatever draws them
PALETTE = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f",
           "#bcbd22", "#17becf")
REFERENCE_COLOR = "#000000"
_SIGNAL_STYLES = ("solid", "dashed", "dotted")
ROUGH_FRACTION = 0.01  # mean |dy| per sample above this share of the axes' range: a switching curve


class FigureError(CosimError, ValueError):
    """A figure that cannot be drawn from these runs (names the figure's file:line: key)."""


@dataclass(frozen=True, eq=False)
class Trace:
    """One curve: ``order`` is the draw order (higher on top)."""

    label: str
    x: np.ndarray
    y: np.ndarray
    style: str = "solid"  # solid | dashed | dotted
    color: str | None = None
    width: float = 1.0
    alpha: float = 1.0
    order: int = 0


@dataclass(frozen=True)
class Line:
    """A marker across the axes: ``axis`` "x" a vertical line at x = value (an event),
    "y" a horizontal one (a limit)."""

    value: float
    label: str
    axis: str = "x"  # x (an event) | y (a limit)


@dataclass(frozen=True, eq=False)
class Axes:
    """One axes. ``width``: relative width of its column; ``sharey``: axes with the same
    non-empty key share their y range."""

    title: str
    xlabel: str
    ylabel: str
    traces: tuple[Trace, ...]
    lines: tuple[Line, ...] = ()
    xlim: tuple[float, float] | None = None
    equal_aspect: bool = False
    width: float = 1.0
    sharey: str = ""


@dataclass(frozen=True, eq=False)
class Plot:
    """A figure: ``axes`` rows x columns (every row as long)."""

    name: str
    title: str
    axes: tuple[tuple[Axes, ...], ...]


@dataclass(frozen=True)
class PlotContext:
    """What figures need beyond the recordings: ``title`` (prefixed to figure titles),
    ``colors`` (variant -> colour), ``parameters`` (variant -> ``unit.parameter`` ->
    value as run) and ``bounds`` (variant -> ``unit.variable`` -> declared (min, max))."""

    title: str = ""
    colors: Mapping[str, str] = field(default_factory=dict)
    parameters: Mapping[str, Mapping[str, float]] = field(default_factory=dict)
    bounds: Mapping[str, Mapping[str, tuple[float | None, float | None]]] = field(default_factory=dict)


def variant_colors(names: Sequence[str]) -> dict[str, str]:
    """Variant -> colour by its place in ``names`` (the scenario's order)."""
    return {n: PALETTE[i % len(PALETTE)] for i, n in enumerate(names)}


def plot_context(scenario, runs: Sequence, title: str = "") -> PlotContext:
    """The :class:`PlotContext` of ``runs`` of ``scenario``: parameters and declared
    bounds from the system description of each variant (no binary loaded); a scenario
    that cannot be described again (an SSP without its files) gives none."""
    from cosim.scenario.description import describe

    parameters: dict[str, dict[str, float]] = {}
    bounds: dict[str, dict[str, tuple[float | None, float | None]]] = {}
    for r in runs:
        try:
            d = describe(scenario, r.name)
        except (CosimError, KeyError):
            continue
        values: dict[str, float] = {}
        limits: dict[str, tuple[float | None, float | None]] = {}
        for u in d.units:
            for n, v in u.variables.items():
                if v.causality == "parameter" and isinstance(v.start, (int, float)):
                    values[f"{u.name}.{n}"] = float(v.start)
                if v.causality == "output" and (v.min is not None or v.max is not None):
                    limits[f"{u.name}.{n}"] = (v.min, v.max)
            values.update({f"{u.name}.{n}": float(x) for n, x in u.start_values().items()
                           if isinstance(x, (int, float)) and not isinstance(x, bool)})
        parameters[r.name], bounds[r.name] = values, limits
    names = list(scenario.variant_names()) if hasattr(scenario, "variant_names") else []
    names += [r.name for r in runs if r.name not in names]
    return PlotContext(title, variant_colors(names), parameters, bounds)


def display_points(t: np.ndarray, y: np.ndarray, bins: int = DISPLAY_BINS) -> tuple[np.ndarray, np.ndarray]:
    """``(t, y)`` reduced to the first and last point and, in each of ``bins`` equal
    runs of samples, its minimum and maximum in the order they occur."""
    n = len(y)
    if n <= 2 * bins + 2:
        return t, y
    edges = np.linspace(0, n, bins + 1).astype(int)
    if np.isnan(y).any():  # argmin/argmax pick the first NaN of a run: kept as they do
        keep = [0, n - 1]
        for a, b in zip(edges[:-1], edges[1:]):
            seg = y[a:b]
            keep += [a + int(np.argmin(seg)), a + int(np.argmax(seg))]
        idx = np.unique(keep)
        return t[idx], y[idx]
    # each run's first minimum and first maximum, as argmin/argmax give them: a stable
    # sort by (run, value) puts them first in their run (one sort, not a loop of runs)
    run = np.repeat(np.arange(bins), np.diff(edges))
    first = edges[:-1] - edges[0]
    lowest = np.lexsort((y, run))[first]
    highest = np.lexsort((-y, run))[first]
    idx = np.unique(np.concatenate(([0, n - 1], lowest, highest)))
    return t[idx], y[idx]


def default_figures(names: Sequence[str], units: Mapping[str, str]) -> tuple[FigureSpec, ...]:
    """One figure per unit of the recorded ``names`` (at most :data:`MAX_PANELS` panels
    each), one panel per signal."""
    by_unit: dict[str, list[str]] = {}
    for n in names:
        by_unit.setdefault(n.partition(".")[0], []).append(n)
    out = []
    for unit, signals in by_unit.items():
        for k in range(0, len(signals), MAX_PANELS):
            part = signals[k:k + MAX_PANELS]
            panels = tuple(PanelSpec((signal_expression(s),), (), f"{s.partition('.')[2]}"
                                     + (f" ({units[s]})" if units.get(s) else "")) for s in part)
            suffix = f"_{k // MAX_PANELS + 1}" if len(signals) > MAX_PANELS else ""
            out.append(FigureSpec(f"{unit}{suffix}", f"{unit}: recorded signals", panels))
    return tuple(out)


# ---------------------------------------------------------------------------- values


def _series(expr, rec) -> np.ndarray:
    signals = {n: rec.values[:, i] for i, n in enumerate(rec.names)}
    return np.array(np.broadcast_to(expr.evaluate(signals, rec.time), rec.time.shape), dtype=float)


def _factor(spec_unit: str | None, scale: float, signal_unit: str, where: str) -> tuple[float, str]:
    """(multiplier, unit shown): ``unit`` converted from the signal's unit, else ``scale``."""
    if spec_unit is None:
        return scale, ""
    try:
        return float(conversion_factor(signal_unit, spec_unit)), spec_unit
    except UnitError as exc:
        raise FigureError(f"{where}.unit: {exc}") from None


def _parameter(context: PlotContext, variant: str, text: str, where: str) -> float:
    sign, name = (-1.0, text[1:]) if text.startswith("-") else (1.0, text)
    values = context.parameters.get(variant, {})
    if name not in values:
        raise FigureError(f"{where}: variant {variant} has no parameter {name}")
    return sign * values[name]


def _window(t: np.ndarray, y: np.ndarray, xlim: tuple[float, float] | None):
    if xlim is not None:
        keep = (t >= xlim[0]) & (t <= xlim[1])
        t, y = t[keep], y[keep]
    return display_points(t, y)


def _rough(y: np.ndarray, span: float) -> bool:
    return len(y) > 2 and span > 0 and float(np.mean(np.abs(np.diff(y)))) > ROUGH_FRACTION * span


def _styled(traces: list[tuple[Trace, str | None, np.ndarray, np.ndarray]], spec: FigureSpec,
            xlim) -> tuple[Trace, ...]:
    """The traces with draw order, width and transparency, then cut and decimated. Judged
    on the whole run, so one curve looks the same in every window: a switching curve is
    drawn first, thin and translucent; a curve that coincides with one drawn under it
    (within :data:`ROUGH_FRACTION` of the range) is dashed, so both colours show. A
    figure's ``styles`` win."""
    finite = [y[np.isfinite(y)] for _, v, _, y in traces if v is not None]
    finite = [y for y in finite if len(y)]
    span = (max(float(y.max()) for y in finite) - min(float(y.min()) for y in finite)) if finite else 0.0
    drawn: list[np.ndarray] = []
    several = len({v for _, v, _, _ in traces if v is not None}) > 1  # alone, a curve hides nothing
    out = []
    for base, variant, t, y in traces:
        order, alpha, width, style = base.order, base.alpha, base.width, base.style
        if variant is not None:
            if not several:
                pass
            elif _rough(y, span):
                order, alpha, width = order - 100, 0.45, 0.6
            elif any(len(d) == len(y) and float(np.max(np.abs(d - y), initial=0.0)) <= ROUGH_FRACTION * span
                     for d in drawn):
                style, width = "dashed", width + 0.4
            else:
                drawn.append(y)
            s: TraceStyle = spec.style_of(variant)
            order = s.order if s.order is not None else order
            alpha = s.alpha if s.alpha is not None else alpha
            width = s.width if s.width is not None else width
            style = s.style or style
        x, yd = _window(t, y, xlim)
        out.append(Trace(base.label, x, yd, style, base.color, width, alpha, order))
    return tuple(out)


# ---------------------------------------------------------------------------- panels


def _panel_traces(runs: Sequence, panel: PanelSpec, where: str, context: PlotContext, shown: Sequence):
    """(trace, variant, t, y) at full resolution for the runs in ``shown``, and the unit shown."""
    units: dict[str, str] = {}
    for r in runs:  # an optional panel's signals may be another variant's
        units.update(getattr(r, "signal_units", {}) or {})
    signal_unit = panel.signals[0].unit(units) if panel.unit is not None else ""
    factor, unit = _factor(panel.unit, panel.scale, signal_unit, where)
    out = []
    base_run = None
    if panel.baseline is not None:
        base_run = next((r for r in runs if r.name == panel.baseline), None)
        if base_run is None:
            raise FigureError(f"{where}.baseline: variant {panel.baseline} was not run")
    if base_run is None:
        first = runs[0].recording
        for ref in (r for r in panel.reference if set(r.signals) <= set(first.names)):
            label = "reference" if len(panel.reference) == 1 else ref.text
            out.append((Trace(label, first.time, factor * _series(ref, first), "dashed", REFERENCE_COLOR, 1.2,
                              1.0, 1000), None, first.time, factor * _series(ref, first)))
    for i, r in enumerate(runs):
        if not any(r is s for s in shown) or r is base_run:
            continue
        rec = r.recording
        for e in panel.signals:
            if panel.optional and not set(e.signals) <= set(rec.names):
                continue  # a signal this variant does not have (its controller's own)
            t, y = rec.time, _series(e, rec)
            if base_run is not None:
                b = base_run.recording
                n = min(len(t), len(b.time))
                t, y = t[:n], y[:n] - _series(e, b)[:n]
            label = r.label if len(panel.signals) == 1 else f"{r.label}: {e.text}"
            dash = _SIGNAL_STYLES[panel.signals.index(e) % len(_SIGNAL_STYLES)]  # a variant's signals apart
            out.append((Trace(label, t, factor * y, dash, context.colors.get(r.name), 1.0, 1.0, i),
                        r.name, t, factor * y))
    return out, factor, unit


def _limits(panel: PanelSpec, factor: float, context: PlotContext, variants: Sequence[str],
            where: str) -> list[Line]:
    out: list[Line] = []
    if panel.baseline is not None:
        return out  # a difference has no limit of its own

    def add(value: float, label: str) -> None:
        line = Line(factor * value, label, "y")
        if line not in out:
            out.append(line)

    for item in panel.limits:
        if item == "declared":
            for e in panel.signals:
                if len(e.signals) != 1 or e.text.strip() != e.signals[0]:
                    continue  # only a plotted variable itself has declared bounds
                for v in variants:
                    lo, hi = context.bounds.get(v, {}).get(e.signals[0], (None, None))
                    for x, what in ((lo, "min"), (hi, "max")):
                        if x is not None and np.isfinite(x) and abs(x) < 1e300:
                            add(float(x), f"{e.signals[0]} {what}")
        elif isinstance(item, str):
            for v in variants:
                add(_parameter(context, v, item, f"{where}.limits"), item)
        else:
            add(float(item), f"limit {item:g}")
    return out


def _events(spec: FigureSpec, context: PlotContext, variants: Sequence[str], t_range) -> list[Line]:
    out: list[Line] = []
    where = f"{spec.where.file}:{spec.where.line}: figures.{spec.name}.events" if spec.where.line \
        else f"figures.{spec.name}.events"
    for item in spec.events:
        if isinstance(item, str):
            values: dict[float, list[str]] = {}
            for v in variants:
                values.setdefault(_parameter(context, v, item, where), []).append(v)
            for x, who in values.items():
                tag = "" if len(values) == 1 else f" ({', '.join(who)})"
                out.append(Line(x, f"{item} = {x:g} s{tag}", "x"))
        else:
            out.append(Line(float(item), f"t = {item:g} s", "x"))
    return [ln for ln in out if t_range[0] <= ln.value <= t_range[1]]


def _where(spec: FigureSpec, key: str) -> str:
    at = f"{spec.where.file}:{spec.where.line}: " if spec.where.line else ""
    return f"{at}figures.{spec.name}{key}"


def plot_data(runs: Sequence, spec: FigureSpec, context: PlotContext | None = None) -> Plot:
    """The :class:`Plot` of ``spec`` for ``runs`` (VariantRun: ``.name``, ``.label``,
    ``.recording``, ``.signal_units``); raises :class:`FigureError` naming the key when
    a baseline was not run or a parameter is missing."""
    context = context or PlotContext(colors=variant_colors([r.name for r in runs]))
    if spec.variants:  # the figure's selection; a baseline stays available for differences
        runs = [r for r in runs if r.name in spec.variants or any(p.baseline == r.name for p in spec.panels)]
        if not runs:
            raise FigureError(f"{_where(spec, '.variants')}: none of {', '.join(spec.variants)} was run")
    heading = spec.title or spec.name
    heading = f"{context.title}: {heading}" if context.title else heading
    if spec.xy is not None:
        return Plot(spec.name, heading, _xy_axes(runs, spec, context))
    t0 = min(float(r.recording.time[0]) for r in runs)
    t1 = max(float(r.recording.time[-1]) for r in runs)
    windows: list[tuple[float, float] | None] = [None, *spec.zoom]
    if spec.layout == "columns":
        groups = [[r] for r in runs]
    elif spec.layout == "rows":
        groups = [[r] for r in runs if not any(p.baseline == r.name for p in spec.panels)] or [[runs[0]]]
    else:
        groups = [list(runs)]
    rows: list[list[Axes]] = []
    for i, panel in enumerate(spec.panels):
        where = _where(spec, f".panels[{i}]")
        panel_rows: list[Axes] = [] if spec.layout == "columns" else None  # type: ignore[assignment]
        for group in groups:
            traces, factor, unit = _panel_traces(runs, panel, where, context, group)
            names = [r.name for r in group]
            lines = tuple(_events(spec, context, names, (t0, t1)) + _limits(panel, factor, context, names, where))
            ylabel = panel.ylabel or ", ".join(e.text for e in panel.signals) + (f" ({unit})" if unit else "")
            if panel.baseline is not None and not panel.ylabel:
                ylabel = f"{ylabel} - {panel.baseline}"
            row = []
            for c, w in enumerate(windows):
                title = panel.title if i == 0 or panel.title else ""
                if spec.layout != "overlay" and len(group) == 1:
                    title = f"{group[0].label}" + (f": {panel.title}" if panel.title else "")
                if w is not None:
                    title = f"{title}  [{w[0]:g}, {w[1]:g}] s".strip()
                xlim = (t0, t1) if w is None else (float(w[0]), float(w[1]))
                row.append(Axes(title, "", ylabel if c == 0 else "", _styled(traces, spec, xlim),
                                tuple(ln for ln in lines if ln.axis == "y" or xlim[0] <= ln.value <= xlim[1]),
                                xlim, False, 2.0 if (w is None and len(windows) > 1) else 1.0,
                                f"p{i}c{c}" if spec.layout != "columns" else f"p{i}"))
            if spec.layout == "columns":
                panel_rows.append(row[0])
            else:
                rows.append(row)
        if spec.layout == "columns":
            rows.append(panel_rows)
    if rows:  # the time axis named under the bottom row only
        rows[-1] = [_with_xlabel(a, "t (s)") for a in rows[-1]]
    return Plot(spec.name, heading, tuple(tuple(r) for r in rows))


def _with_xlabel(a: Axes, xlabel: str) -> Axes:
    return Axes(a.title, xlabel, a.ylabel, a.traces, a.lines, a.xlim, a.equal_aspect, a.width, a.sharey)


def _xy_axes(runs: Sequence, spec: FigureSpec, context: PlotContext) -> tuple[tuple[Axes, ...], ...]:
    xy = spec.xy
    units = getattr(runs[0], "signal_units", {}) or {}
    factor, unit = _factor(xy.unit, xy.scale, xy.x.unit(units), _where(spec, ".xy"))
    first = runs[0].recording
    ref = ()
    if xy.x_ref is not None:
        ref = (Trace("reference", factor * _series(xy.x_ref, first), factor * _series(xy.y_ref, first),
                     "dashed", REFERENCE_COLOR, 1.2, 1.0, 1000),)
    suffix = f" ({unit})" if unit else ""
    xlabel, ylabel = xy.xlabel or xy.x.text + suffix, xy.ylabel or xy.y.text + suffix

    def curve(i, r):
        s = spec.style_of(r.name)
        return Trace(r.label, factor * _series(xy.x, r.recording), factor * _series(xy.y, r.recording),
                     s.style or "solid", context.colors.get(r.name), s.width or 0.9,
                     s.alpha if s.alpha is not None else 1.0, s.order if s.order is not None else i)

    if spec.layout == "overlay":
        return ((Axes("", xlabel, ylabel, ref + tuple(curve(i, r) for i, r in enumerate(runs)),
                      equal_aspect=True),),)
    cells = [Axes(r.label, xlabel, ylabel, ref + (curve(i, r),), equal_aspect=True, sharey="xy")
             for i, r in enumerate(runs)]
    return (tuple(cells),) if spec.layout == "columns" else tuple((c,) for c in cells)
