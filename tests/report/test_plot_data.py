"""What comparison figures show: every variant in its panel, exact differences, markers
and limits at each variant's values, decimation that keeps extremes."""

import numpy as np
import pytest

from cosim.master import Recording
from cosim.report.plot_data import FigureError, PlotContext, display_points, plot_data, variant_colors
from cosim.scenario import FigureSpec, PanelSpec, Variant, VariantRun
from cosim.scenario.schema import TraceStyle
from cosim.signals import parse_expression as px

T = np.arange(201) * 0.01  # short: no decimation, so values compare sample by sample
NAMES = ("p.q", "c.u")


def _run(name, gain, switching=False):
    u = gain * np.cos(T) + (0.5 * np.sign(np.sin(900 * T)) if switching else 0.0)
    return VariantRun(Variant(name, name.upper()), Recording(NAMES, T, np.column_stack([gain * np.sin(T), u])),
                      signal_units={"p.q": "rad", "c.u": "N.m"})


RUNS = (_run("a", 1.0), _run("b", 2.0), _run("c", 3.0))
CONTEXT = PlotContext(colors=variant_colors(["a", "b", "c"]),
                      parameters={"a": {"d.t_on": 0.5, "c.u_max": 4.0}, "b": {"d.t_on": 1.0, "c.u_max": 4.0},
                                  "c": {"d.t_on": 1.5, "c.u_max": 5.0}},
                      bounds={v: {"c.u": (-6.0, 6.0)} for v in "abc"})


def _panel(text="p.q", **kw):
    return PanelSpec((px(text),), **kw)


def _labels(axes):
    return [t.label for t in axes.traces]


def test_columns_put_each_variant_alone_in_its_column_and_rows_in_its_row():
    plot = plot_data(RUNS, FigureSpec("f", panels=(_panel(), _panel("c.u")), layout="columns"), CONTEXT)
    assert len(plot.axes) == 2 and all(len(row) == 3 for row in plot.axes)
    for row in plot.axes:
        assert [_labels(a) for a in row] == [["A"], ["B"], ["C"]]
        assert len({a.sharey for a in row}) == 1  # one y range per panel: comparable
    plot = plot_data(RUNS, FigureSpec("f", panels=(_panel(),), layout="rows", zoom=((0.2, 0.4),)), CONTEXT)
    assert [[_labels(a) for a in row] for row in plot.axes] == [[["A"], ["A"]], [["B"], ["B"]], [["C"], ["C"]]]


def test_overlay_has_every_variant_with_its_fixed_colour():
    (row,) = plot_data(RUNS, FigureSpec("f", panels=(_panel(),)), CONTEXT).axes
    assert _labels(row[0]) == ["A", "B", "C"]
    assert [t.color for t in row[0].traces] == [CONTEXT.colors[v] for v in "abc"]
    assert len(set(CONTEXT.colors.values())) == 3


def test_difference_is_signal_minus_baseline_exactly_and_omits_the_baseline():
    (row,) = plot_data(RUNS, FigureSpec("f", panels=(_panel(baseline="a"),)), CONTEXT).axes
    traces = {t.label: t for t in row[0].traces}
    assert set(traces) == {"B", "C"}
    q = {r.name: r.recording.values[:, 0] for r in RUNS}
    assert np.array_equal(traces["B"].y, q["b"] - q["a"]) and np.array_equal(traces["C"].y, q["c"] - q["a"])
    assert np.array_equal(traces["B"].x, T)
    assert not row[0].lines  # a difference has no declared limits


def test_baseline_not_run_is_named():
    with pytest.raises(FigureError, match=r"figures\.f\.panels\[0\]\.baseline: variant z was not run"):
        plot_data(RUNS, FigureSpec("f", panels=(_panel(baseline="z"),)), CONTEXT)


def test_zoom_columns_cut_to_their_window():
    (row,) = plot_data(RUNS, FigureSpec("f", panels=(_panel(),), zoom=((0.5, 0.8),)), CONTEXT).axes
    full, zoom = row
    assert full.xlim == (0.0, 2.0) and zoom.xlim == (0.5, 0.8)
    x = zoom.traces[0].x
    assert x.min() >= 0.5 - 1e-12 and x.max() <= 0.8 + 1e-12 and len(x) == 31


def test_decimation_keeps_every_extreme():
    t = np.arange(100_001) * 1e-4
    y = np.sin(t)
    y[12_345], y[77_777] = 5.0, -7.0
    td, yd = display_points(t, y)
    assert len(yd) <= 2 * 1000 + 2 and yd.max() == 5.0 and yd.min() == -7.0
    assert td[np.argmax(yd)] == t[12_345] and np.all(np.diff(td) > 0)
    assert td[0] == t[0] and td[-1] == t[-1]


def _display_points_by_runs(t, y, bins):
    """An independent form: each run's argmin and argmax, run by run."""
    n = len(y)
    edges = np.linspace(0, n, bins + 1).astype(int)
    keep = {0, n - 1}
    for a, b in zip(edges[:-1], edges[1:]):
        keep |= {a + int(np.argmin(y[a:b])), a + int(np.argmax(y[a:b]))}
    idx = np.array(sorted(keep))
    return t[idx], y[idx]


@pytest.mark.parametrize("n, bins", [(10_007, 1000), (5_000, 7), (2_003, 1000)])
def test_decimation_keeps_the_points_argmin_and_argmax_pick_in_each_run(n, bins):
    rng = np.random.default_rng(n)
    t = np.arange(n) * 1e-3
    y = np.round(rng.normal(size=n), 1)  # many ties: the first of equal extremes is kept
    y[100:400] = 0.0  # a plateau
    y[500], y[501] = -0.0, 0.0
    got, want = display_points(t, y, bins), _display_points_by_runs(t, y, bins)
    assert np.array_equal(got[0], want[0]) and np.array_equal(got[1], want[1])
    y[600] = np.nan  # NaN: as argmin/argmax treat it
    got, want = display_points(t, y, bins), _display_points_by_runs(t, y, bins)
    assert np.array_equal(got[0], want[0]) and np.array_equal(got[1], want[1], equal_nan=True)


def test_event_markers_at_each_variants_parameter_value():
    spec = FigureSpec("f", panels=(_panel(),), events=("d.t_on", 0.25))
    (row,) = plot_data(RUNS, spec, CONTEXT).axes
    assert sorted(ln.value for ln in row[0].lines if ln.axis == "x") == [0.25, 0.5, 1.0, 1.5]
    rows = plot_data(RUNS, FigureSpec("f", panels=(_panel(),), events=("d.t_on",), layout="rows"), CONTEXT).axes
    assert [[ln.value for ln in r[0].lines if ln.axis == "x"] for r in rows] == [[0.5], [1.0], [1.5]]


def test_an_event_outside_the_run_is_left_out():
    ctx = PlotContext(parameters={v: {"d.t_on": 1e9} for v in "abc"})
    (row,) = plot_data(RUNS, FigureSpec("f", panels=(_panel(),), events=("d.t_on",)), ctx).axes
    assert not [ln for ln in row[0].lines if ln.axis == "x"]


def test_limits_from_declared_bounds_and_from_parameters_with_their_negative():
    (row,) = plot_data(RUNS, FigureSpec("f", panels=(_panel("c.u", scale=10.0),)), CONTEXT).axes
    assert sorted(ln.value for ln in row[0].lines) == [-60.0, 60.0]  # declared, shown scaled
    panel = _panel("c.u", limits=("c.u_max", "-c.u_max", 2.5))
    (row,) = plot_data(RUNS, FigureSpec("f", panels=(panel,)), CONTEXT).axes
    assert sorted(ln.value for ln in row[0].lines) == [-5.0, -4.0, 2.5, 4.0, 5.0]
    (row,) = plot_data(RUNS, FigureSpec("f", panels=(_panel("c.u + 0", limits=("declared",)),)), CONTEXT).axes
    assert not row[0].lines  # an expression is not the declared variable


def test_missing_parameter_is_named():
    with pytest.raises(FigureError, match=r"figures\.f\.events: variant a has no parameter d\.nope"):
        plot_data(RUNS, FigureSpec("f", panels=(_panel(),), events=("d.nope",)), CONTEXT)


def test_switching_curve_drawn_first_thin_translucent_and_styles_win():
    runs = (_run("a", 1.0), _run("b", 1.0, switching=True), _run("c", 3.0))
    (row,) = plot_data(runs, FigureSpec("f", panels=(_panel("c.u"),)), CONTEXT).axes
    t = {x.label: x for x in row[0].traces}
    assert t["B"].order < min(t["A"].order, t["C"].order) and t["B"].alpha < 1 and t["B"].width < t["A"].width
    spec = FigureSpec("f", panels=(_panel("c.u"),), styles=(TraceStyle("b", order=9, alpha=1.0),))
    (row,) = plot_data(runs, spec, CONTEXT).axes
    t = {x.label: x for x in row[0].traces}
    assert t["B"].order == 9 and t["B"].alpha == 1.0


def test_coinciding_curve_is_dashed_so_both_show():
    runs = (_run("a", 1.0), _run("b", 1.0), _run("c", 3.0))
    (row,) = plot_data(runs, FigureSpec("f", panels=(_panel(),)), CONTEXT).axes
    assert [t.style for t in row[0].traces] == ["solid", "dashed", "solid"]


def test_optional_panel_skips_variants_without_the_signal():
    other = VariantRun(Variant("c", "C"), Recording(("p.q",), T, np.sin(T)[:, None]), signal_units={"p.q": "rad"})
    runs = (RUNS[0], RUNS[1], other)
    (row,) = plot_data(runs, FigureSpec("f", panels=(_panel("c.u", optional=True),)), CONTEXT).axes
    assert _labels(row[0]) == ["A", "B"]
    with pytest.raises(Exception):
        plot_data(runs, FigureSpec("f", panels=(_panel("c.u"),)), CONTEXT)


def test_figure_variants_select_the_curves_and_keep_the_baseline_for_differences():
    spec = FigureSpec("f", panels=(_panel(), _panel(baseline="a")), variants=("c",))
    rows = plot_data(RUNS, spec, CONTEXT).axes
    assert [_labels(r[0]) for r in rows] == [["A", "C"], ["C"]]
