"""The sweep's figures, read as matplotlib Figures before saving: units, colours, no offsets."""

import numpy as np
import pytest
from matplotlib.colors import to_hex

from cosim.sweep.figures import band_figure, colours, overview_figure, save, scaled, sensitive_figure
from test_summary import VARIANTS, _overview, constructed_rows


def _no_offset_texts(fig):
    fig.canvas.draw()
    for ax in fig.axes:
        for axis in (ax.xaxis, ax.yaxis):
            assert axis.get_offset_text().get_text() == "", (ax.get_xlabel(), axis.get_offset_text().get_text())


def test_overview_axes_carry_display_units_and_each_variant_its_colour(tmp_path):
    fig = overview_figure(_overview(), constructed_rows())
    labels = [ax.get_xlabel() for ax in fig.axes]
    assert "mse (mrad^2)" in labels and "e (mrad)" in labels
    assert "mse - fast (mrad^2)" in labels and "share of 40 samples (%)" in labels
    dist = next(ax for ax in fig.axes if ax.get_xlabel() == "mse (mrad^2)")
    assert [t.get_text() for t in dist.get_yticklabels()] == list(VARIANTS)
    assert [to_hex(t.get_color()) for t in dist.get_yticklabels()] == [colours(VARIANTS)[v] for v in VARIANTS]
    heat = fig.axes[3]
    assert [t.get_text() for t in heat.get_xticklabels()] == ["p.gain", "p.other"]
    cells = [t.get_text() for t in heat.texts]
    assert "+1.00" in cells[0::2] and all(c.startswith("(") for c in cells[1::2])  # p.other: n.s.
    _no_offset_texts(fig)
    paths = save(fig, tmp_path, "overview", ("png", "svg"), dpi=40)
    assert [p.name for p in paths] == ["overview.png", "overview.svg"] and all(p.stat().st_size > 1000 for p in paths)


def test_colours_follow_the_sweeps_order_and_differ():
    c = colours(["a", "b", "c", "d"])
    assert len(set(c.values())) == 4 and colours(["a", "b"]) == {"a": c["a"], "b": c["b"]}


def test_values_a_unit_cannot_prefix_get_a_power_of_ten_not_an_offset():
    label, factor = scaled("kg.m2", 1.0, [8.7e-5, 9e-5])
    assert label == "1e-5 kg.m^2" and factor == pytest.approx(1e5)
    assert scaled("mrad", 1e3, [2e-3]) == ("mrad", 1e3)


def test_bands_one_panel_per_variant_with_the_unit():
    t = np.linspace(0, 1, 50)
    series = {"abs_e": {v: (i + 1) * 1e-3 * (1 + np.outer(np.arange(5), np.ones(50))) for i, v in enumerate(VARIANTS)}}
    fig = band_figure(series, t, {"abs_e": ("mrad", 1e3)}, VARIANTS, "toy")
    assert len(fig.axes) == 3 and fig.axes[0].get_ylabel() == "abs_e (mrad)"
    assert [ax.get_title() for ax in fig.axes] == [f"{v} (5 runs)" for v in VARIANTS]
    own = [line for line in fig.axes[1].lines if to_hex(line.get_color()) == colours(VARIANTS)["slow"]]
    assert len(own) == 1 and np.allclose(own[0].get_ydata(), 2e-3 * 3 * 1e3)  # median of 1..5 times 2 mrad
    _no_offset_texts(fig)


def test_sensitive_grid_shows_parameters_from_nominal_and_every_variant():
    rows = constructed_rows()
    fig = sensitive_figure(rows, VARIANTS, ["mse"], ["p.gain"], {"mse": ("mrad2", 1e6)},
                           {"p.gain": ("p.gain (% from nominal)", 1.0, 1.0)}, "toy")
    ax = fig.axes[0]
    assert ax.get_xlabel() == "p.gain (% from nominal)" and ax.get_ylabel() == "mse (mrad^2)"
    assert len(ax.collections) == len(VARIANTS)
    sizes = [c.get_sizes()[0] for c in ax.collections]
    assert sizes == sorted(sizes, reverse=True)  # earlier variants larger rings: coinciding runs stay visible
    x = ax.collections[0].get_offsets()[:, 0]
    gain = np.array([r["p.gain"] for r in rows if r["variant"] == "fast"])
    assert np.allclose(x, 100 * (gain - 1.0))
    _no_offset_texts(fig)
