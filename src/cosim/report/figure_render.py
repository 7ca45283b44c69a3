"""Drawing a :class:`~cosim.report.plot_data.Plot` to PNG, SVG or PDF with matplotlib.

matplotlib's object API on the Agg canvas (no pyplot state, no display). The bytes do not
depend on the date or the matplotlib install: PNG carries only ``Software: cosim``, SVG
has no date and its ids come from a fixed ``svg.hashsalt``, PDF has no creation date.
One legend for the whole figure, above the axes, so no legend covers data; event and
limit lines are grey, dotted (events) or dash-dotted (limits), labelled in the legend.
The layout is fixed from the panel grid and the texts each margin must hold (measured,
not drawn: ``tight_layout`` drew every figure twice), titles at a fixed height, at most
seven y ticks a panel.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Sequence

from cosim.errors import CosimError

if TYPE_CHECKING:  # the command line's --figure-format parser imports this module: keep it light
    from cosim.report.plot_data import Plot

__all__ = ["render", "figure", "RC", "FORMATS", "DEFAULT_DPI", "FigureFormatError", "parse_formats"]

FORMATS = ("png", "svg", "pdf")
DEFAULT_DPI = 110
_METADATA = {
    "png": {"Software": "cosim"},  # no matplotlib version: same bytes across installs
    "svg": {"Date": None, "Creator": "cosim"},
    "pdf": {"CreationDate": None, "ModDate": None, "Creator": "cosim", "Producer": "cosim"},
}
RC = {"svg.hashsalt": "cosim", "svg.fonttype": "path", "pdf.compression": 6,
      "axes.titley": 1.0}  # a fixed title place: not moved per draw over the tick labels
_DASH = {"solid": "-", "dashed": "--", "dotted": ":"}
_ROW_HEIGHT, _COLUMN_WIDTH, _MIN_WIDTH = 2.3, 3.4, 8.0  # inches
_TICK_FONT, _LABEL_FONT = 7, 8  # points: tick labels; titles and axis labels (the layout measures them)
_Y_TICKS = 6  # at most 7 labelled values a panel: readable, and every tick costs a few ms


class FigureFormatError(CosimError, ValueError):
    """An unknown figure format or a dpi that is not a positive number."""


def parse_formats(text: str) -> tuple[str, ...]:
    """``"png,svg"`` -> ("png", "svg"); an unknown name raises naming it."""
    out = []
    for part in text.split(","):
        f = part.strip().lower()
        if f not in FORMATS:
            raise FigureFormatError(f"--figure-format: {part.strip()!r} is not one of {', '.join(FORMATS)}")
        if f not in out:
            out.append(f)
    return tuple(out)


def _figure(plot: Plot, dpi: float):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    n_rows = len(plot.axes)
    n_cols = max(len(r) for r in plot.axes)
    square = any(a.equal_aspect for r in plot.axes for a in r)
    widths = [a.width for a in plot.axes[0]]
    if square:
        size = (max(4.6 * n_cols, 6.0), 4.8 * n_rows + 0.8)
    else:
        size = (max(_MIN_WIDTH, _COLUMN_WIDTH * sum(widths)), _ROW_HEIGHT * n_rows + 0.9)
    fig = Figure(figsize=size, dpi=dpi)
    FigureCanvasAgg(fig)
    grid = fig.add_gridspec(n_rows, n_cols, width_ratios=widths)
    return fig, grid


def _draw(fig, grid, plot: Plot):
    from matplotlib.ticker import MaxNLocator
    handles: dict[str, object] = {}
    shared: dict[str, object] = {}
    by_column: dict[int, object] = {}
    axes = []
    for i, row in enumerate(plot.axes):
        row_axes = []
        for j, a in enumerate(row):
            ax = fig.add_subplot(grid[i, j], sharex=by_column.get(j) if a.xlim is not None else None,
                                 sharey=shared.get(a.sharey) if a.sharey else None)
            by_column.setdefault(j, ax)
            if a.sharey:
                shared.setdefault(a.sharey, ax)
            for t in sorted(a.traces, key=lambda t: t.order):  # stable: equal orders keep theirs
                (h,) = ax.plot(t.x, t.y, _DASH.get(t.style, "-"), color=t.color, lw=t.width, alpha=t.alpha,
                               label=t.label, zorder=2 + t.order / 10000)
                handles.setdefault(t.label, h)
            for ln in a.lines:
                kw = dict(color="0.35", lw=0.9, zorder=1.5, label=ln.label)
                h = ax.axvline(ln.value, ls=":", **kw) if ln.axis == "x" else ax.axhline(ln.value, ls="-.", **kw)
                handles.setdefault(ln.label, h)
            if a.xlim is not None:
                ax.set_xlim(*a.xlim)
            if a.equal_aspect:
                ax.set_aspect("equal", adjustable="datalim")
            ax.set_title(a.title, fontsize=_LABEL_FONT)
            ax.set_xlabel(a.xlabel, fontsize=_LABEL_FONT)
            ax.set_ylabel(a.ylabel, fontsize=_LABEL_FONT)
            ax.tick_params(labelsize=_TICK_FONT)
            ax.yaxis.set_major_locator(MaxNLocator(_Y_TICKS, steps=[1, 2, 2.5, 5, 10]))
            ax.grid(True, alpha=0.3)
            row_axes.append(ax)
        axes.append(row_axes)
    return handles, axes


def figure(plot: Plot, dpi: float = DEFAULT_DPI):
    """The matplotlib Figure of ``plot`` on an Agg canvas, laid out (call inside
    ``matplotlib.rc_context(RC)`` for the bytes :func:`render` writes)."""
    fig, grid = _figure(plot, dpi)
    handles, axes = _draw(fig, grid, plot)
    ncol = min(len(handles), 4) or 1
    legend_rows = -(-len(handles) // ncol)
    height = fig.get_size_inches()[1]
    fig.suptitle(plot.title, fontsize=10, y=1 - 0.06 / height, va="top")
    if handles:
        fig.legend(list(handles.values()), list(handles.keys()), loc="upper center", ncol=ncol,
                   fontsize=7, frameon=False, bbox_to_anchor=(0.5, 1 - 0.3 / height))
    _place(fig, axes, plot, 0.32 + 0.17 * legend_rows if handles else 0.32)
    return fig


def render(plot: Plot, out_dir: str | Path, formats: Sequence[str] = ("png",), dpi: float = DEFAULT_DPI) -> list[Path]:
    """``out_dir/NAME.FORMAT`` for each of ``formats``; returns the paths."""
    import matplotlib

    out_dir = Path(out_dir)
    paths = []
    with matplotlib.rc_context(RC):
        fig = figure(plot, dpi)
        for f in formats:
            path = out_dir / f"{plot.name}.{f}"
            fig.savefig(path, format=f, metadata=_METADATA[f])
            paths.append(path)
    return paths


# -- a fixed layout from the panel grid ------------------------------------------------------
# tight_layout draws every figure once more to find its labels' extents (about 40 % of a
# render); here each margin is measured from the texts it must hold, without drawing.
_PT = 1 / 72  # inch
_TICK = (3.5 + 3.5) * _PT  # major tick length + label pad (matplotlib's defaults)
_LABEL_PAD, _TITLE_PAD = 4 * _PT, 6 * _PT
_GAP, _EDGE = 0.1, 0.08  # inches between neighbouring margins, and at the figure's edges
_BELOW_LEGEND = 0.06  # inches between the legend and the first row's titles


_SIZES: dict[tuple[str, float, float], tuple[float, float]] = {}  # tick labels recur in every axes


def _text_size(renderer, text: str, size: float) -> tuple[float, float]:
    """Width and height (inches) of one line of ``text`` at ``size`` points."""
    from matplotlib.font_manager import FontProperties

    if not text:
        return 0.0, 0.0
    key = (text, size, renderer.dpi)
    if key not in _SIZES:
        w, h, _ = renderer.get_text_width_height_descent(text, FontProperties(size=size), ismath=False)
        _SIZES[key] = (w / renderer.dpi, h / renderer.dpi)
    return _SIZES[key]


def _tick_labels(axis, lo: float, hi: float) -> tuple[list[str], str, list[float]]:
    """The labels matplotlib will draw on ``axis`` within [lo, hi], its offset text and
    the ticks' places."""
    lo, hi = min(lo, hi), max(lo, hi)
    span = (hi - lo) * 1e-9
    locs = [v for v in axis.get_major_locator()() if lo - span <= v <= hi + span]
    fmt = axis.get_major_formatter()
    labels = fmt.format_ticks(locs)
    offset = fmt.get_offset() if hasattr(fmt, "get_offset") else ""
    return labels, offset, locs


def _margins(ax, a, renderer) -> tuple[float, float, float, float, float, float]:
    """(left, right, top, bottom) room in inches that the texts of one axes need, and
    the room its y and x tick labels take (where the axis labels go)."""
    ax.apply_aspect()
    xlo, xhi = ax.get_xlim()
    ylo, yhi = ax.get_ylim()
    ylabels, yoff, _ = _tick_labels(ax.yaxis, ylo, yhi)
    xlabels, xoff, xlocs = _tick_labels(ax.xaxis, xlo, xhi)
    yw = max((_text_size(renderer, t, _TICK_FONT)[0] for t in ylabels), default=0.0)
    xh = max((_text_size(renderer, t, _TICK_FONT)[1] for t in xlabels), default=0.0)
    left = yw + _TICK + (_text_size(renderer, a.ylabel, _LABEL_FONT)[1] + _LABEL_PAD if a.ylabel else 0.0)
    # the last x label is centred on its tick: at the axes' end half of it sticks out
    at_end = bool(xlabels) and abs(xlocs[-1] - max(xlo, xhi)) <= 1e-9 * (abs(xhi - xlo) or 1.0)
    right = max(_text_size(renderer, xlabels[-1], _TICK_FONT)[0] / 2 if at_end else 0.0,
                _text_size(renderer, xoff, _TICK_FONT)[0] / 2)
    top = max(_text_size(renderer, a.title, _LABEL_FONT)[1] + _TITLE_PAD if a.title else 0.0,
              _text_size(renderer, yoff, _TICK_FONT)[1] + _TITLE_PAD if yoff else 0.0)
    bottom = xh + _TICK + (_text_size(renderer, a.xlabel, _LABEL_FONT)[1] + _LABEL_PAD if a.xlabel else 0.0)
    bottom += _text_size(renderer, xoff, _TICK_FONT)[1] if xoff else 0.0
    return left, right, top, bottom, yw + _TICK, xh + _TICK


def _place(fig, axes, plot: Plot, header: float) -> None:
    """Position every axes: per column the room its y labels need, per row its title's
    and x labels', ``header`` inches on top for the title and legend; the axes share
    what is left in the panel grid's width ratios (twice: tick counts follow sizes)."""
    width, height = fig.get_size_inches()
    renderer = fig.canvas.get_renderer()
    n_rows, n_cols = len(axes), len(axes[0])
    ratios = [a.width for a in plot.axes[0]]
    for _ in range(2):
        m = [[_margins(ax, a, renderer) for ax, a in zip(row, spec)] for row, spec in zip(axes, plot.axes)]
        left = [max(m[i][j][0] for i in range(n_rows)) for j in range(n_cols)]
        right = [max(m[i][j][1] for i in range(n_rows)) for j in range(n_cols)]
        top = [max(m[i][j][2] for j in range(n_cols)) for i in range(n_rows)]
        bottom = [max(m[i][j][3] for j in range(n_cols)) for i in range(n_rows)]
        free_w = width - 2 * _EDGE - sum(left) - sum(right) - _GAP * (n_cols - 1)
        free_h = height - header - _BELOW_LEGEND - _EDGE - sum(top) - sum(bottom) - _GAP * (n_rows - 1)
        ws = [max(free_w, 0.5) * r / sum(ratios) for r in ratios]
        h = max(free_h, 0.5) / n_rows
        y = height - header - _BELOW_LEGEND
        for i in range(n_rows):
            y -= top[i] + h
            x = _EDGE
            for j in range(n_cols):
                x += left[j]
                axes[i][j].set_position([x / width, y / height, ws[j] / width, h / height])
                x += ws[j] + right[j] + _GAP
            y -= bottom[i] + _GAP
    for i in range(n_rows):
        for j in range(n_cols):  # labels beside their own tick labels, as matplotlib puts them
            ax, (*_, yroom, xroom) = axes[i][j], m[i][j]
            ax.yaxis.set_label_coords(-(yroom + _LABEL_PAD) / ws[j], 0.5)
            ax.xaxis.set_label_coords(0.5, -(xroom + _LABEL_PAD) / h)
