"""Drawing a :class:`~cosim.report.plot_data.Plot` to PNG, SVG or PDF with matplotlib.

matplotlib's object API on the Agg canvas (no pyplot state, no display). The bytes do not
depend on the date or the matplotlib install: PNG carries only ``Software: cosim``, SVG
has no date and its ids come from a fixed ``svg.hashsalt``, PDF has no creation date.
One legend for the whole figure, above the axes, so no legend covers data; event and
limit lines are grey, dotted (events) or dash-dotted (limits), labelled in the legend.
"""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

from cosim.errors import CosimError
from cosim.report.plot_data import Plot

__all__ = ["render", "FORMATS", "DEFAULT_DPI", "FigureFormatError", "parse_formats"]

FORMATS = ("png", "svg", "pdf")
DEFAULT_DPI = 110
_METADATA = {
    "png": {"Software": "cosim"},  # no matplotlib version: same bytes across installs
    "svg": {"Date": None, "Creator": "cosim"},
    "pdf": {"CreationDate": None, "ModDate": None, "Creator": "cosim", "Producer": "cosim"},
}
_RC = {"svg.hashsalt": "cosim", "svg.fonttype": "path", "pdf.compression": 6}
_DASH = {"solid": "-", "dashed": "--", "dotted": ":"}
_ROW_HEIGHT, _COLUMN_WIDTH, _MIN_WIDTH = 2.3, 3.4, 8.0  # inches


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
    handles: dict[str, object] = {}
    shared: dict[str, object] = {}
    by_column: dict[int, object] = {}
    for i, row in enumerate(plot.axes):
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
            ax.set_title(a.title, fontsize=8)
            ax.set_xlabel(a.xlabel, fontsize=8)
            ax.set_ylabel(a.ylabel, fontsize=8)
            ax.tick_params(labelsize=7)
            ax.grid(True, alpha=0.3)
    return handles


def render(plot: Plot, out_dir: str | Path, formats: Sequence[str] = ("png",), dpi: float = DEFAULT_DPI) -> list[Path]:
    """``out_dir/NAME.FORMAT`` for each of ``formats``; returns the paths."""
    import matplotlib

    out_dir = Path(out_dir)
    paths = []
    with matplotlib.rc_context(_RC):
        fig, grid = _figure(plot, dpi)
        handles = _draw(fig, grid, plot)
        ncol = min(len(handles), 4) or 1
        legend_rows = -(-len(handles) // ncol)
        height = fig.get_size_inches()[1]
        top = 1 - (0.32 + 0.17 * legend_rows) / height
        fig.suptitle(plot.title, fontsize=10, y=1 - 0.06 / height, va="top")
        if handles:
            fig.legend(list(handles.values()), list(handles.keys()), loc="upper center", ncol=ncol,
                       fontsize=7, frameon=False, bbox_to_anchor=(0.5, 1 - 0.3 / height))
        fig.tight_layout(rect=(0, 0, 1, top))
        for f in formats:
            path = out_dir / f"{plot.name}.{f}"
            fig.savefig(path, format=f, metadata=_METADATA[f])
            paths.append(path)
    return paths
