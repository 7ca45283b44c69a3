"""Figures kept by content: a rerun with the same plot data copies the same bytes without
drawing; other data, format or dpi draws again; the cache stays bounded."""

import numpy as np
import pytest

import cosim.report.figures as figures_module
from cosim.report import figure_cache
from cosim.report.figure_cache import plot_key
from cosim.report.figures import render_plots
from cosim.report.plot_data import Axes, Plot, Trace

T = np.linspace(0.0, 1.0, 201)


def _plot(scale=1.0, name="p"):
    return Plot(name, "demo", ((Axes("", "t (s)", "y", (Trace("a", T, scale * np.sin(T), color="#1f77b4"),)),),))


@pytest.fixture(autouse=True)
def _own_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))


def _counting(monkeypatch):
    drawn = []
    real = figures_module.render

    def render(plot, out_dir, formats, dpi):
        drawn.append((plot.name, tuple(formats)))
        return real(plot, out_dir, formats, dpi)

    monkeypatch.setattr(figures_module, "render", render)
    monkeypatch.setattr(figures_module, "_fork", lambda work: None)  # count in this process
    return drawn


def test_a_rerun_copies_the_same_bytes_without_drawing(tmp_path, monkeypatch):
    drawn = _counting(monkeypatch)
    render_plots([_plot()], tmp_path / "1", ("png", "svg"))
    render_plots([_plot()], tmp_path / "2", ("png", "svg"))  # equal data, new objects
    assert drawn == [("p", ("png", "svg"))]
    for f in ("p.png", "p.svg"):
        assert (tmp_path / "1" / f).read_bytes() == (tmp_path / "2" / f).read_bytes()


def test_other_data_format_or_dpi_is_drawn(tmp_path, monkeypatch):
    drawn = _counting(monkeypatch)
    render_plots([_plot()], tmp_path / "1", ("png",))
    render_plots([_plot(1.0 + 1e-12)], tmp_path / "2", ("png",))  # one rounding step of data
    render_plots([_plot()], tmp_path / "3", ("png", "svg"))  # svg is new, png is kept
    render_plots([_plot()], tmp_path / "4", ("png",), dpi=60)
    assert drawn == [("p", ("png",)), ("p", ("png",)), ("p", ("svg",)), ("p", ("png",))]
    assert (tmp_path / "1" / "p.png").read_bytes() != (tmp_path / "4" / "p.png").read_bytes()


def test_the_key_follows_content_not_identity():
    assert plot_key(_plot(), "png", 110) == plot_key(_plot(), "png", 110)
    assert plot_key(_plot(), "png", 110) != plot_key(_plot(2.0), "png", 110)
    assert plot_key(_plot(), "png", 110) != plot_key(_plot(name="q"), "png", 110)
    assert plot_key(_plot(), "png", 110) != plot_key(_plot(), "png", 111)


def test_an_unkeyable_value_is_refused():
    bad = Plot("p", object(), ())
    with pytest.raises(TypeError, match="cannot key"):
        plot_key(bad, "png", 110)


def test_the_cache_keeps_the_most_recently_used(tmp_path, monkeypatch):
    monkeypatch.setattr(figure_cache, "MAX_ENTRIES", 2)
    for k in range(4):
        render_plots([_plot(1.0 + k)], tmp_path / str(k), ("png",))
    kept = sorted(p.name for p in figure_cache.figure_cache_dir().iterdir())
    assert len(kept) == 2
    assert kept == sorted(f"{plot_key(_plot(1.0 + k), 'png', 110)}.png" for k in (2, 3))
