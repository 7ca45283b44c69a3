"""PNG figures of a sweep (matplotlib object API on the Agg canvas, as cosim.report.figures).

* ``distributions.png``: each metric's distribution per variant (box: quartiles,
  whiskers 5-95 %), a log axis where the values are positive and span over 100x;
* ``bands.png``: each ``bands`` expression against t, per variant its median and the
  5-95 % band over the ok runs;
* ``scatter_<unit.parameter>.png``: each metric against that swept parameter, one
  colour per variant.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

__all__ = ["distribution_figure", "band_figure", "scatter_figures"]

_META = {"Software": "cosim"}


def _figure(n: int, cols: int, width: float = 11.0, height: float = 2.2, sharex: bool = False):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.ticker import MaxNLocator

    cols = max(1, min(cols, n))
    rows = max(1, math.ceil(n / cols))
    fig = Figure(figsize=(width, height * rows + 0.5), dpi=90)
    FigureCanvasAgg(fig)
    axes = fig.subplots(rows, cols, squeeze=False, sharex=sharex).ravel()
    for ax in axes[n:]:
        ax.set_visible(False)
    for ax in axes[:n]:
        ax.yaxis.set_major_locator(MaxNLocator(4))
        ax.tick_params(labelsize=7)
        ax.grid(True, alpha=0.3)
    # a fixed layout: tight_layout costs more than drawing on figures of many axes
    fig.subplots_adjust(left=0.07, right=0.98, bottom=0.06 / rows + 0.03, top=1 - 0.5 / (height * rows + 0.5),
                        wspace=0.35, hspace=0.55)
    return fig, axes[:n]


def _save(fig, path: Path) -> Path:
    fig.savefig(path, metadata=_META)
    return path


def _label(metric: str, units: Mapping[str, str]) -> str:
    u = units.get(metric, "")
    return f"{metric} ({u})" if u else metric


def _ok(rows, variant, column) -> np.ndarray:
    return np.array([r[column] for r in rows if r["variant"] == variant and r["status"] == "ok"], dtype=float)


def distribution_figure(rows: Sequence[dict], variants: Sequence[str], metrics: Sequence[str],
                        units: Mapping[str, str], path: Path, title: str = "") -> Path:
    fig, axes = _figure(len(metrics), 4)
    for ax, m in zip(axes, metrics):
        data = [_ok(rows, v, m) for v in variants]
        shown = [d if len(d) else np.array([np.nan]) for d in data]
        ax.boxplot(shown, whis=(5, 95), showfliers=False)
        ax.set_xticks(range(1, len(variants) + 1), variants, fontsize=7, rotation=20)
        values = np.concatenate([d for d in data if len(d)]) if any(len(d) for d in data) else np.array([])
        if len(values) and values.min() > 0 and values.max() > 100 * values.min():
            ax.set_yscale("log")
        ax.set_title(_label(m, units), fontsize=8, pad=2)
    if title:
        fig.suptitle(f"{title}: distribution per variant (box 25-75 %, whiskers 5-95 %)", fontsize=9)
    return _save(fig, path)


def band_figure(series: Mapping[str, Mapping[str, np.ndarray]], time: np.ndarray, path: Path,
                title: str = "") -> Path:
    """``series[band][variant]``: runs x points."""
    fig, axes = _figure(len(series), 1, 9.0, 3.0, sharex=True)
    for ax, (band, by_variant) in zip(axes, series.items()):
        for v, s in by_variant.items():
            if not len(s):
                continue
            lo, med, hi = np.percentile(s, (5, 50, 95), axis=0)
            line, = ax.plot(time[:s.shape[1]], med, lw=0.9, label=f"{v} (median, {len(s)} runs)")
            ax.fill_between(time[:s.shape[1]], lo, hi, color=line.get_color(), alpha=0.2, lw=0)
        ax.set_ylabel(band, fontsize=8)
        ax.legend(fontsize=7, loc="upper left")
    axes[-1].set_xlabel("t (s)")
    if title:
        fig.suptitle(f"{title}: median and 5-95 % over the runs", fontsize=9)
    return _save(fig, path)


def scatter_figures(rows: Sequence[dict], variants: Sequence[str], parameters: Sequence[str],
                    metrics: Sequence[str], units: Mapping[str, str], folder: Path,
                    title: str = "") -> list[Path]:
    out = []
    for p in parameters:
        fig, axes = _figure(len(metrics), 4, sharex=True)
        for ax, m in zip(axes, metrics):
            for v in variants:  # plot with markers: the same picture as scatter, faster
                ax.plot(_ok(rows, v, p), _ok(rows, v, m), ".", ms=2, label=v)
            ax.set_title(_label(m, units), fontsize=8, pad=2)
        axes[0].legend(fontsize=6, markerscale=3)
        fig.suptitle(f"{title}: metrics against {p}" if title else f"metrics against {p}", fontsize=9)
        out.append(_save(fig, folder / f"scatter_{p}.png"))
    return out
