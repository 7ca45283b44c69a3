"""The fixed layout of a rendered figure: every text inside the figure, no axes' texts
over another axes or the legend, and the axis labels beside their own tick labels."""

import matplotlib
import numpy as np
import pytest

from cosim.report.figure_render import RC, figure
from cosim.report.plot_data import Axes, Line, Plot, Trace

T = np.linspace(0.0, 10.0, 501)


def _axes(title, ylabel, scale, xlabel="t (s)", xlim=None):
    return Axes(title, xlabel, ylabel, (Trace("a", T, scale * np.sin(T), color="#1f77b4"),
                                        Trace("b", T, -scale * np.cos(T), color="#ff7f0e", style="dashed")),
                (Line(4.0, "event"),), xlim=xlim)


# wide y tick labels in one column, narrow in the other; rows with and without titles
PLOTS = [
    Plot("grid", "a grid of panels, long and short tick labels",
         ((_axes("first", "big (N.m)", 123456.7, xlabel=""), _axes("", "small", 1e-3, xlabel="")),
          (_axes("zoom", "big (N.m)", 0.5, xlim=(3.9, 4.4)), _axes("second", "y", 2.0, xlim=(8.0, 10.0))))),
    Plot("one", "one panel", ((_axes("", "e (mrad)", 3.0),),)),
    Plot("path", "an x-y path", ((Axes("", "x (mm)", "y (mm)", (Trace("p", 40 + 20 * np.cos(T), 200 + 20 * np.sin(T)),),
                                       equal_aspect=True),),)),
]


def _boxes(plot):
    with matplotlib.rc_context(RC):
        fig = figure(plot, 100)
        fig.canvas.draw()
        r = fig.canvas.get_renderer()
        axes = fig.get_axes()
        return fig, r, axes


@pytest.mark.parametrize("plot", PLOTS, ids=lambda p: p.name)
def test_every_text_is_inside_the_figure_and_no_axes_covers_another(plot):
    fig, r, axes = _boxes(plot)
    page = fig.bbox
    tight = [ax.get_tightbbox(r) for ax in axes]
    for ax, box in zip(axes, tight):
        assert page.x0 <= box.x0 and box.x1 <= page.x1 and page.y0 <= box.y0 and box.y1 <= page.y1, \
            (ax.get_title(), box, page)
    for i in range(len(axes)):
        for j in range(len(axes)):
            if i != j:  # the texts of one axes never reach into another axes' texts
                assert not tight[i].overlaps(tight[j]), (i, j, tight[i], tight[j])
    legends = fig.legends
    if legends:
        lb = legends[0].get_window_extent(r)
        for box in tight:
            assert box.y1 <= lb.y0, (box, lb)
        assert lb.y1 <= fig._suptitle.get_window_extent(r).y0 + 1


def test_axis_labels_sit_beside_their_own_tick_labels():
    fig, r, axes = _boxes(PLOTS[0])
    for ax in axes:
        ticks = [t.get_window_extent(r) for t in ax.get_yticklabels() if t.get_text()]
        label = ax.yaxis.label.get_window_extent(r)
        gap = min(b.x0 for b in ticks) - label.x1
        assert 0 < gap < 12, (ax.get_title(), gap)  # px at 100 dpi: beside, not over, not far
        xt = [t.get_window_extent(r) for t in ax.get_xticklabels() if t.get_text()]
        if ax.get_xlabel():
            below = min(b.y0 for b in xt) - ax.xaxis.label.get_window_extent(r).y1
            assert 0 < below < 12, (ax.get_title(), below)

