"""The figures of a sweep (matplotlib object API on the Agg canvas, as cosim.report.figures).

* :func:`overview_figure` (``overview``): one row per metric, one row of axes per variant
  in each: its distribution (box 25-75 %, whiskers 5-95 %, every run a dot), the paired
  difference to the baseline per sample, the share of samples in which it took each
  place (1st..kth), and the rank correlation (Spearman's rho) of the parameters that
  move the metric most;
* :func:`band_figure` (``bands``): each band against t, one panel per variant (its median
  and 5-95 % band; the other variants' medians in grey behind), so no curve hides another;
* :func:`sensitive_figure` (``sensitive``): the metrics of the first group against the
  parameters with the largest |rho|, every run a hollow marker, larger for earlier
  variants, so coinciding runs stay visible.

Every axis carries its unit; values are scaled to an engineering unit (and a power of 10
where the unit takes no prefix, ``1e-5 kg.m^2``) so no axis has an offset text; each
variant has one colour everywhere (the sweep's order); legends sit above the axes.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from cosim.report.figure_render import FORMATS
from cosim.units import pretty

__all__ = ["FORMATS", "colours", "scaled", "overview_figure", "band_figure", "sensitive_figure", "save"]

# the formats cosim run draws, the same option (cosim.cli.figure_options)
_META = {"png": {"Software": "cosim"}, "svg": {"Creator": "cosim"}, "pdf": {"Creator": "cosim"}}
_PALETTE = ("#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf",
            "#7f7f7f", "#bcbd22")  # tab10, reordered so the first four differ most


def colours(variants: Sequence[str]) -> dict[str, str]:
    """One colour per variant, by position in the sweep's order."""
    return {v: _PALETTE[i % len(_PALETTE)] for i, v in enumerate(variants)}


def scaled(unit: str, factor: float, values) -> tuple[str, float]:
    """``(label unit, factor)`` for values already in a display unit: a power of 10 is
    added where they are still outside 0.01..1000 (a unit with no prefix, as kg.m2)."""
    x = np.abs(np.asarray(values, dtype=float)) * factor
    x = x[np.isfinite(x) & (x > 0)]
    if not len(x):
        return pretty(unit), factor
    e = math.floor(math.log10(float(np.median(x))))
    if -2 <= e <= 2:
        return pretty(unit), factor
    return (f"1e{e} {pretty(unit)}" if unit else f"1e{e}"), factor / 10.0 ** e


def _label(name: str, unit: str) -> str:
    return f"{name} ({unit})" if unit else name


def _canvas(width: float, height: float, dpi: float):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), dpi=dpi)
    FigureCanvasAgg(fig)
    return fig


def _plain(ax, *axes: str) -> None:
    """No offset or exponent text on linear axes (it collides with titles)."""
    from matplotlib.ticker import ScalarFormatter

    for which in axes or ("x", "y"):
        axis = ax.xaxis if which == "x" else ax.yaxis
        if isinstance(axis.get_major_formatter(), ScalarFormatter):
            axis.get_major_formatter().set_useOffset(False)
            axis.get_major_formatter().set_scientific(False)


def _style(ax) -> None:
    from matplotlib.ticker import MaxNLocator

    ax.tick_params(labelsize=7)
    ax.xaxis.set_major_locator(MaxNLocator(5))
    ax.grid(True, axis="x", alpha=0.3)


def save(fig, folder: Path, stem: str, formats: Sequence[str] = ("png",), dpi: float | None = None) -> list[Path]:
    """``folder/stem.FORMAT`` for each of ``formats``."""
    out = []
    for f in formats:
        path = Path(folder) / f"{stem}.{f}"
        fig.savefig(path, format=f, metadata=_META[f], **({"dpi": dpi} if dpi else {}))
        out.append(path)
    return out


def _ok(rows, variant, column) -> np.ndarray:
    return np.array([r[column] for r in rows if r["variant"] == variant and r["status"] == "ok"], dtype=float)


def _horizontal() -> dict:
    import matplotlib

    new = tuple(int(x) for x in matplotlib.__version__.split(".")[:2]) >= (3, 10)  # vert= deprecated there
    return {"orientation": "horizontal"} if new else {"vert": False}


def _boxes(ax, data: Sequence[np.ndarray], colour: Sequence[str], dots: bool = True) -> None:
    """Horizontal boxes, top to bottom in the order given; every value a dot."""
    k = len(data)
    pos = np.arange(k)[::-1]
    shown = [d if len(d) else np.array([np.nan]) for d in data]
    b = ax.boxplot(shown, positions=pos, **_horizontal(), whis=(5, 95), showfliers=False, widths=0.6,
                   patch_artist=True, manage_ticks=False)
    for i, c in enumerate(colour):
        b["boxes"][i].set(facecolor=c, alpha=0.35, edgecolor=c)
        b["medians"][i].set(color=c, lw=1.6)
        for part in ("whiskers", "caps"):
            for line in b[part][2 * i:2 * i + 2]:
                line.set(color=c)
        if dots and len(data[i]):
            jitter = (np.arange(len(data[i])) % 7 - 3) * 0.05  # deterministic spread, no random state
            ax.plot(data[i], pos[i] + jitter, ".", ms=2, color=c, alpha=0.6, zorder=3)
    ax.set_ylim(-0.6, k - 0.4)


def _variant_ticks(ax, variants: Sequence[str], colour: Mapping[str, str], labels: bool) -> None:
    ax.set_yticks(np.arange(len(variants))[::-1])
    if labels:
        ax.set_yticklabels(variants, fontsize=7)
        for t, v in zip(ax.get_yticklabels(), variants):
            t.set_color(colour[v])
    else:
        ax.set_yticklabels([])


def overview_figure(overview, rows: Sequence[dict], top: int = 5, dpi: float = 90):
    """The one-page overview of :class:`~cosim.sweep.summary.Overview` (a Figure, not saved)."""
    from matplotlib import colormaps
    from matplotlib.patches import Patch

    from cosim.sweep.sensitivity import ranked
    from cosim.sweep.summary import percent

    s = overview.summary
    variants, metrics = s.variants, s.metrics
    k, n = len(variants), len(metrics)
    colour = colours(variants)
    base = overview.baseline
    row_h, gap, head, foot, left = 0.2 * k + 0.3, 0.62, 1.45, 0.3, 1.0
    height = head + n * row_h + (n - 1) * gap + foot + 0.3
    width = 15.0
    fig = _canvas(width, height, dpi)
    grid = fig.add_gridspec(n, 4, left=left / width, right=1 - 0.75 / width, top=1 - head / height,
                            bottom=(foot + 0.3) / height, hspace=gap / row_h, wspace=0.42,
                            width_ratios=(1.2, 1.2, 1.0, 1.3))
    places = colormaps["Greys"](np.linspace(0.9, 0.25, k))  # greys: not mistaken for a variant
    by = {(x.metric, x.variant, x.parameter): x for x in overview.sensitivity}
    heat = colormaps["RdBu_r"]
    for i, m in enumerate(metrics):
        unit, f = s.shown(m)
        values = [_ok(rows, v, m) for v in variants]
        label_unit, g = scaled(unit, f, np.concatenate(values) if values else [])
        # distributions
        ax = fig.add_subplot(grid[i, 0])
        _style(ax)
        _boxes(ax, [g * x for x in values], [colour[v] for v in variants])
        allv = np.concatenate([x for x in values if len(x)]) if any(len(x) for x in values) else np.array([])
        if len(allv) and allv.min() > 0 and allv.max() > 100 * allv.min():
            ax.set_xscale("log")
        _plain(ax, "x")
        _variant_ticks(ax, variants, colour, True)
        ax.set_xlabel(_label(m, label_unit), fontsize=8, labelpad=1)
        if i == 0:
            ax.set_title("distribution over the runs\n(box 25-75 %, whiskers 5-95 %, dots: runs)", fontsize=8)
        # paired differences
        ax = fig.add_subplot(grid[i, 1])
        _style(ax)
        paired = overview.paired[m]
        diffs = [g * paired[v].differences if v in paired else np.array([]) for v in variants]
        _boxes(ax, diffs, [colour[v] for v in variants])
        ax.axvline(0.0, color="k", lw=0.8, zorder=1)
        _plain(ax, "x")
        _variant_ticks(ax, variants, colour, False)
        for j, v in enumerate(variants):
            y = k - 1 - j
            text = "baseline" if v == base else percent(paired[v].relative, True)
            trans = ax.get_yaxis_transform()
            ax.text(1.02, y, text, transform=trans, fontsize=6.5, va="center", color=colour[v], clip_on=False)
        ax.set_xlabel(_label(f"{m} - {base}", label_unit), fontsize=8, labelpad=1)
        if i == 0:
            ax.set_title(f"paired difference to {base}, per sample\n(right: median of (|x| - |{base}|) / |{base}|)", fontsize=8)
        # places
        ax = fig.add_subplot(grid[i, 2])
        _style(ax)
        r = overview.rankings[m]
        shares = 100 * r.shares()
        left_edge = np.zeros(k)
        pos = np.arange(k)[::-1]
        for j in range(k):
            ax.barh(pos, shares[:, j], left=left_edge, color=places[j], height=0.6, lw=0)
            left_edge += np.nan_to_num(shares[:, j])
        for j, v in enumerate(variants):
            win = shares[j, 0]
            ax.text(1.02, pos[j], f"{win:.0f} %" if math.isfinite(win) else "-", transform=ax.get_yaxis_transform(),
                    fontsize=6.5, va="center", color=colour[v], clip_on=False)
        ax.set_xlim(0, 100)
        ax.set_ylim(-0.6, k - 0.4)
        _variant_ticks(ax, variants, colour, False)
        ax.set_xlabel(f"share of {r.samples} samples (%)", fontsize=8, labelpad=1)
        if i == 0:
            ax.set_title("places per sample, 1st (dark) to last\n(right: win rate)", fontsize=8)
        # sensitivity
        ax = fig.add_subplot(grid[i, 3])
        params = ranked(overview.sensitivity, m)[:top]
        rho = np.array([[by[(m, v, p)].spearman if (m, v, p) in by else np.nan for p in params] for v in variants])
        ax.imshow(np.nan_to_num(rho).reshape(k, len(params)), cmap=heat, vmin=-1, vmax=1, aspect="auto")
        for a in range(k):
            for b, p in enumerate(params):
                x = by.get((m, variants[a], p))
                if x is None or not math.isfinite(x.spearman):
                    continue
                txt = f"{x.spearman:+.2f}" if x.significant else f"({x.spearman:+.2f})"
                ax.text(b, a, txt, ha="center", va="center", fontsize=6.5,
                        color=("white" if abs(x.spearman) > 0.6 else ("k" if x.significant else "0.45")))
        ax.set_yticks(range(k))
        ax.set_yticklabels([])
        ax.set_xticks(range(len(params)))
        ax.set_xticklabels(params, fontsize=6.5, rotation=25, ha="right", rotation_mode="anchor")
        ax.tick_params(length=0)
        if i == 0:
            ax.set_title(f"Spearman rho of the {top} strongest parameters\n((x): not significant at n = "
                         f"{r.samples or overview.samples})", fontsize=8)
    title = overview.title + (f" ({overview.samples} samples x {k} variants)" if overview.samples else "")
    fig.suptitle(title, fontsize=11, y=1 - 0.12 / height)
    fig.legend([Patch(color=colour[v], alpha=0.6) for v in variants], variants, loc="upper left",
               bbox_to_anchor=(left / width, 1 - 0.3 / height), ncol=k, fontsize=8, frameon=False,
               title="variant", title_fontsize=8)
    ordinal = [f"{j + 1}{'st' if j == 0 else 'nd' if j == 1 else 'rd' if j == 2 else 'th'}" for j in range(k)]
    fig.legend([Patch(color=c) for c in places], ordinal, loc="upper left", ncol=k, fontsize=8, frameon=False,
               bbox_to_anchor=(0.52, 1 - 0.3 / height), title="place", title_fontsize=8)
    return fig


def band_figure(series: Mapping[str, Mapping[str, np.ndarray]], time: np.ndarray,
                units: Mapping[str, tuple[str, float]], variants: Sequence[str], title: str = "",
                dpi: float = 90):
    """``series[band][variant]``: runs x points (SI); ``units[band]``: (display unit, factor).
    One row per band, one panel per variant, the rows' y axes shared."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    colour = colours(variants)
    nb, k = max(1, len(series)), max(1, len(variants))
    width, height = 3.0 * k + 0.8, 2.3 * nb + 1.1
    fig = _canvas(width, height, dpi)
    axes = fig.subplots(nb, k, squeeze=False, sharex=True, sharey="row")
    fig.subplots_adjust(left=0.8 / width, right=1 - 0.15 / width, top=1 - 0.85 / height, bottom=0.5 / height,
                        wspace=0.08, hspace=0.25)
    for row, (band, by_variant) in zip(axes, series.items()):
        unit, f = units.get(band, ("", 1.0))
        every = [s for s in by_variant.values() if len(s)]
        label_unit, g = scaled(unit, f, np.concatenate([s.ravel() for s in every]) if every else [])
        medians = {v: np.percentile(s, 50, axis=0) for v, s in by_variant.items() if len(s)}
        for ax, v in zip(row, variants):
            s = by_variant.get(v, np.empty((0, 0)))
            ax.tick_params(labelsize=7)
            ax.grid(True, alpha=0.3)
            for other, med in medians.items():
                if other != v:
                    ax.plot(time[:len(med)], g * med, lw=0.7, color="0.6", zorder=1)
            if len(s):
                lo, med, hi = np.percentile(s, (5, 50, 95), axis=0)
                t = time[:s.shape[1]]
                ax.fill_between(t, g * lo, g * hi, color=colour[v], alpha=0.25, lw=0, zorder=2)
                ax.plot(t, g * med, lw=1.1, color=colour[v], zorder=3)
            ax.set_title(f"{v} ({len(s)} runs)", fontsize=8, color=colour[v], pad=2)
            _plain(ax)
        row[0].set_ylabel(_label(band, label_unit), fontsize=8)
    for ax in axes[-1]:
        ax.set_xlabel("t (s)", fontsize=8)
    if title:
        fig.suptitle(f"{title}: median and 5-95 % over the runs", fontsize=10, y=1 - 0.1 / height)
    fig.legend([Line2D([], [], color="k", lw=1.1), Patch(color="k", alpha=0.25), Line2D([], [], color="0.6", lw=0.7)],
               ["median", "5-95 % of the runs", "the other variants' medians"], loc="upper center", ncol=3,
               fontsize=8, frameon=False, bbox_to_anchor=(0.5, 1 - 0.38 / height))
    return fig


def sensitive_figure(rows: Sequence[dict], variants: Sequence[str], metrics: Sequence[str],
                     parameters: Sequence[str], metric_units: Mapping[str, tuple[str, float]],
                     parameter_axes: Mapping[str, tuple[str, float, float]], title: str = "", dpi: float = 90):
    """``metrics`` (rows) against ``parameters`` (columns). ``parameter_axes[p]`` =
    (label, nominal, factor): shown as % from nominal when nominal is not None, else
    value * factor in label's unit."""
    from matplotlib.lines import Line2D

    colour = colours(variants)
    nm, npar = max(1, len(metrics)), max(1, len(parameters))
    width, height = 3.2 * npar + 0.9, 2.1 * nm + 1.0
    fig = _canvas(width, height, dpi)
    axes = fig.subplots(nm, npar, squeeze=False, sharex="col", sharey="row")
    fig.subplots_adjust(left=0.9 / width, right=1 - 0.15 / width, top=1 - 0.8 / height, bottom=0.55 / height,
                        wspace=0.08, hspace=0.12)
    sizes = np.linspace(30, 6, len(variants)) if len(variants) > 1 else [14]
    for i, m in enumerate(metrics):
        unit, f = metric_units.get(m, ("", 1.0))
        label_unit, g = scaled(unit, f, np.concatenate([_ok(rows, v, m) for v in variants]))
        for j, p in enumerate(parameters):
            ax = axes[i, j]
            label, nominal, factor = parameter_axes.get(p, (p, None, 1.0))
            for v, size in zip(variants, sizes):  # earlier variants: larger rings, drawn first
                x = _ok(rows, v, p)
                x = 100.0 * (x / nominal - 1.0) if nominal else factor * x
                ax.scatter(x, g * _ok(rows, v, m), s=size, facecolors="none", edgecolors=colour[v], lw=0.7)
            ax.tick_params(labelsize=7)
            ax.grid(True, alpha=0.3)
            _plain(ax)
            if i == nm - 1:
                ax.set_xlabel(label, fontsize=8)
        axes[i, 0].set_ylabel(_label(m, label_unit), fontsize=8)
    fig.suptitle(f"{title}: the first metrics against the strongest parameters" if title else
                 "the first metrics against the strongest parameters", fontsize=10, y=1 - 0.1 / height)
    fig.legend([Line2D([], [], ls="", marker="o", mfc="none", mec=colour[v]) for v in variants], variants,
               loc="upper center", ncol=len(variants), fontsize=8, frameon=False, bbox_to_anchor=(0.5, 1 - 0.36 / height))
    return fig
