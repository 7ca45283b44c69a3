"""PNG figures of a scenario run, every variant on shared axes.

The scenario's ``figures:`` section (:class:`~cosim.scenario.schema.FigureSpec`) names
each figure: time panels of signal expressions (each drawn for every variant, a
``reference`` drawn once, dashed, from the first variant) or one x-y path. Without that
section every recorded number is plotted: ``figures/UNIT.png`` per unit, one panel per
signal, labelled with its unit from the unit's variables (an FMU's model description);
recorded Strings are listed in the CSV only.

Drawn with matplotlib's object API on the Agg canvas (no pyplot state, no display). Time
series longer than :data:`DISPLAY_BINS` x 2 points are drawn through
:func:`display_points` (the minimum and maximum of each of ``DISPLAY_BINS`` bins, in time
order): at 880 pixels across this looks the same, a switching torque's band included, and
draws several times faster than all 10,001 points. The figures are independent: where
``fork`` exists and there is more than one core, half of them are drawn in a forked child.
"""

from __future__ import annotations

from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from cosim.scenario.schema import FigureSpec, PanelSpec
from cosim.signals import signal_expression

__all__ = ["write_figures", "draw_in_two", "display_points", "default_figures", "DISPLAY_BINS", "MAX_PANELS"]

DISPLAY_BINS = 1000
MAX_PANELS = 8  # per default figure; a unit with more signals gets more figures


def display_points(t: np.ndarray, y: np.ndarray, bins: int = DISPLAY_BINS) -> tuple[np.ndarray, np.ndarray]:
    """``(t, y)`` reduced to the first and last point and, in each of ``bins`` equal
    runs of samples, its minimum and maximum in the order they occur."""
    n = len(y)
    if n <= 2 * bins + 2:
        return t, y
    edges = np.linspace(0, n, bins + 1).astype(int)
    keep = [0, n - 1]
    for a, b in zip(edges[:-1], edges[1:]):
        seg = y[a:b]
        keep += [a + int(np.argmin(seg)), a + int(np.argmax(seg))]
    idx = np.unique(keep)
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


def write_figures(runs: Sequence, figures: Sequence[FigureSpec] | None, out_dir: str | Path,
                  title: str = "") -> list[Path]:
    """Write the figures of ``runs`` (VariantRun) into ``out_dir``; returns the paths.
    ``figures`` None: :func:`default_figures` of what the first run recorded."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    if not runs:
        return []
    if figures is None:
        figures = default_figures(runs[0].recording.names, getattr(runs[0], "signal_units", {}))
    jobs = list(figures)
    draw_in_two(jobs, lambda f: _draw(runs, f, title, out_dir))
    return [out_dir / f"{f.name}.png" for f in jobs]


def draw_in_two(jobs: Sequence, draw) -> None:
    """``draw(job)`` for every job, every other one in a forked child where there is
    ``fork`` and a second core (figures are drawn by matplotlib in pure Python); a child
    that fails (its error printed) has its jobs drawn here."""
    jobs = list(jobs)
    from matplotlib.backends import backend_agg  # noqa: F401  (imported once, before the fork)
    from matplotlib import figure  # noqa: F401

    mine, theirs = jobs[::2], jobs[1::2]
    child = _fork(lambda: [draw(j) for j in theirs]) if len(jobs) > 1 else None
    if child is None:
        mine = jobs
    for j in mine:
        draw(j)
    if child is not None:
        child.join()
        if child.exitcode != 0:
            for j in theirs:
                draw(j)


def _fork(work):
    """``work()`` started in a forked child process, or None where that is not possible."""
    import multiprocessing
    import os

    if (os.cpu_count() or 1) < 2 or "fork" not in multiprocessing.get_all_start_methods():
        return None
    proc = multiprocessing.get_context("fork").Process(target=work, daemon=True)
    proc.start()
    return proc


_META = {"Software": "cosim"}  # no matplotlib version: same bytes across installs


def _canvas(size: tuple[float, float]):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, dpi=110)
    FigureCanvasAgg(fig)
    return fig


def _signals(rec) -> dict[str, np.ndarray]:
    return {n: rec.values[:, i] for i, n in enumerate(rec.names)}


def _series(expr, rec) -> np.ndarray:
    return np.broadcast_to(expr.evaluate(_signals(rec), rec.time), rec.time.shape)


def _draw(runs, spec: FigureSpec, title: str, out_dir: Path) -> None:
    heading = spec.title or spec.name
    heading = f"{title}: {heading}" if title else heading
    if spec.xy is not None:
        fig = _canvas((6.0, 6.0))
        ax = fig.add_subplot(1, 1, 1)
        xy, s = spec.xy, spec.xy.scale
        first = runs[0].recording
        if xy.x_ref is not None:
            ax.plot(s * _series(xy.x_ref, first), s * _series(xy.y_ref, first), "k--", lw=1.2,
                    label="reference")
        for r in runs:
            ax.plot(s * _series(xy.x, r.recording), s * _series(xy.y, r.recording), lw=0.9, label=r.label)
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel(xy.xlabel or xy.x.text)
        ax.set_ylabel(xy.ylabel or xy.y.text)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, loc="best")
        ax.set_title(heading)
    else:
        n = len(spec.panels)
        fig = _canvas((8.0, 2.6 * n))
        axes = fig.subplots(n, 1, sharex=True, squeeze=False)[:, 0]
        first = runs[0].recording
        for ax, panel in zip(axes, spec.panels):
            for ref in panel.reference:
                ax.plot(*display_points(first.time, _series(ref, first)), "k--", lw=1.2,
                        label="reference" if len(panel.reference) == 1 else ref.text)
            for r in runs:
                for e in panel.signals:
                    label = r.label if len(panel.signals) == 1 else f"{r.label}: {e.text}"
                    ax.plot(*display_points(r.recording.time, _series(e, r.recording)), lw=0.9, label=label)
            ax.set_ylabel(panel.ylabel or ", ".join(e.text for e in panel.signals), fontsize=8)
            ax.grid(True, alpha=0.3)
        axes[0].legend(fontsize=7, loc="best")
        axes[0].set_title(heading)
        axes[-1].set_xlabel("t (s)")
    fig.tight_layout()
    fig.savefig(out_dir / f"{spec.name}.png", metadata=_META)
