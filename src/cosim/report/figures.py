"""The figures of a scenario run: each of its ``figures:`` section, for every variant.

The scenario's ``figures:`` section (:class:`~cosim.scenario.schema.FigureSpec`, read by
:mod:`cosim.scenario.figures_section`) names each figure: time panels of signal
expressions or one x-y path, with layout, zoom windows, baselines, events and limits.
Without that section every recorded number is plotted: ``figures/UNIT.png`` per unit,
one panel per signal, labelled with its unit. What each figure shows is
:func:`cosim.report.plot_data.plot_data` (renderer-free, shared with the HTML report);
:func:`cosim.report.figure_render.render` draws it as PNG, SVG and/or PDF. The figures
are independent: where ``fork`` exists and there is more than one core, half of them are
drawn in a forked child. A figure whose plot data, format and dpi were drawn before is
copied from :mod:`cosim.report.figure_cache` instead.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Sequence

from cosim.report.figure_cache import from_cache, keep
from cosim.report.figure_render import DEFAULT_DPI, render
from cosim.report.plot_data import (
    DISPLAY_BINS, MAX_PANELS, FigureError, Plot, PlotContext, default_figures, display_points, plot_context,
    plot_data, variant_colors,
)
from cosim.scenario.schema import FigureSpec

__all__ = ["write_figures", "figure_plots", "render_plots", "figure_specs", "draw_in_two", "display_points", "default_figures",
           "DISPLAY_BINS", "MAX_PANELS"]


def figure_specs(runs: Sequence, figures: Sequence[FigureSpec] | None) -> tuple[FigureSpec, ...]:
    """The figures to draw: ``figures``, or (None) :func:`default_figures` of what the
    first run recorded."""
    if figures is None:
        return default_figures(runs[0].recording.names, getattr(runs[0], "signal_units", {}))
    return tuple(figures)


def figure_plots(runs: Sequence, figures: Sequence[FigureSpec] | None,
                 context: PlotContext) -> tuple[list[Plot], list[str]]:
    """The plot data of each figure (:func:`figure_specs`), and a one-line problem for
    each figure these runs cannot give (a baseline variant not run, a parameter that no
    variant has): that figure is left out, the others and the results are kept."""
    plots, problems = [], []
    for f in figure_specs(runs, figures):
        try:
            plots.append(plot_data(runs, f, context))
        except FigureError as exc:
            problems.append(f"{exc}; figure {f.name} left out")
    return plots, problems


def render_plots(plots: Sequence[Plot], out_dir: str | Path, formats: Sequence[str] = ("png",),
                 dpi: float = DEFAULT_DPI, title: str = "") -> list[Path]:
    """Each of ``plots`` as ``out_dir/NAME.FORMAT``, its title prefixed by ``title``."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    jobs = [replace(p, title=f"{title}: {p.title}") if title else p for p in plots]
    todo = [(p, missing) for p in jobs if (missing := from_cache(p, out_dir, formats, dpi))]

    def draw(job) -> None:
        render(job[0], out_dir, job[1], dpi)
        keep(job[0], out_dir, job[1], dpi)

    if todo:  # a figure's drawing time grows with its panels: the halves balanced by them
        draw_in_two(todo, draw, cost=lambda job: sum(len(row) for row in job[0].axes))
    return [out_dir / f"{p.name}.{f}" for p in jobs for f in formats]


def write_figures(runs: Sequence, figures: Sequence[FigureSpec] | None, out_dir: str | Path,
                  title: str = "", formats: Sequence[str] = ("png",), dpi: float = DEFAULT_DPI,
                  scenario=None) -> list[Path]:
    """Write the figures of ``runs`` (VariantRun) into ``out_dir`` in each of ``formats``
    at ``dpi``; returns the paths. ``scenario`` (when given) supplies parameter values
    and declared bounds for events and limits, and the variants' colours. Raises the
    first :class:`FigureError` before drawing anything (a results folder uses
    :func:`figure_plots` instead, which leaves such a figure out)."""
    if not runs:
        Path(out_dir).mkdir(parents=True, exist_ok=True)
        return []
    if scenario is not None:
        context = plot_context(scenario, runs)
    else:
        context = PlotContext("", variant_colors([r.name for r in runs]))
    jobs = [plot_data(runs, f, context) for f in figure_specs(runs, figures)]
    return render_plots(jobs, out_dir, formats, dpi, title)


def draw_in_two(jobs: Sequence, draw, cost=None) -> None:
    """``draw(job)`` for every job, half of them in a forked child where there is ``fork``
    and a second core (figures are drawn by matplotlib in pure Python); a child that
    fails (its error printed) has its jobs drawn here. ``cost(job)``: a job's relative
    drawing time, to balance the halves (largest first, each to the lighter half);
    without it every other job goes to the child."""
    jobs = list(jobs)
    from matplotlib.backends import backend_agg  # noqa: F401  (imported once, before the fork)
    from matplotlib import figure  # noqa: F401

    if cost is None:
        mine, theirs = jobs[::2], jobs[1::2]
    else:
        mine, theirs, loads = [], [], [0.0, 0.0]
        for j in sorted(jobs, key=cost, reverse=True):  # stable: equal costs keep their order
            half = 0 if loads[0] <= loads[1] else 1
            (mine, theirs)[half].append(j)
            loads[half] += cost(j)
    child = _fork(lambda: [draw(j) for j in theirs]) if len(jobs) > 1 and theirs else None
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
