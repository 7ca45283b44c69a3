"""A Plot as the script's JSON: fields read by name, grid layout, decimation of long
traces (the min/max of each bin kept), non-finite points dropped, no way out of the
JSON script element."""

import json
import re

import numpy as np

from cosim.report.html.plots import MAX_POINTS, plot_html, plot_json

from plot_objects import Axes, Line, Plot, Trace, path_plot, time_plot


def test_fields_and_layout():
    doc = plot_json(time_plot())
    assert doc["cols"] == 1 and len(doc["axes"]) == 2
    assert doc["shared_x"] is True  # both panels over t (s)
    first = doc["axes"][0]
    assert [t["label"] for t in first["traces"]] == ["PD", "CMAC <sd>"]
    assert first["traces"][1]["style"] == "dashed" and first["traces"][1]["order"] == 1
    assert first["lines"] == [{"value": 4.0, "label": "disturbance on", "axis": "x"}]
    assert doc["axes"][1]["lines"][0]["axis"] == "y"


def test_time_shared_when_only_the_bottom_row_names_it():
    top = Axes("a", "", "y", (Trace("p", [0, 1], [0, 1]),))
    bottom = Axes("b", "t (s)", "y", (Trace("p", [0, 1], [0, 1]),))
    doc = plot_json(Plot("g", "g", ((top,), (bottom,))))
    assert doc["shared_x"] is True and doc["xname"] == "t (s)"
    other = Axes("c", "x (mm)", "y", (Trace("p", [0, 1], [0, 1]),))
    assert plot_json(Plot("g", "g", ((bottom,), (other,))))["shared_x"] is False


def test_path_is_not_time_shared():
    doc = plot_json(path_plot())
    assert doc["axes"][0]["equal"] is True and doc["shared_x"] is False


def test_ragged_grid_is_padded():
    a = Axes("a", "t (s)", "y", (Trace("p", [0, 1], [0, 1]),))
    doc = plot_json(Plot("g", "g", ((a, a), (a,))))
    assert doc["cols"] == 2 and len(doc["axes"]) == 4 and doc["axes"][3]["traces"] == []


def test_long_trace_decimated_keeping_extremes():
    t = np.linspace(0, 10, 100001)
    y = np.sin(t)
    y[54321] = 7.5  # a one-sample spike must survive
    doc = plot_json(Plot("p", "p", ((Axes("a", "t (s)", "y", (Trace("s", t, y),)),),)))
    tr = doc["axes"][0]["traces"][0]
    assert len(tr["x"]) <= MAX_POINTS
    assert max(tr["y"]) == 7.5 and min(tr["y"]) == round(float(y.min()), 6)  # 7 digits of 7.5
    assert tr["x"][0] == 0.0 and tr["x"][-1] == 10.0


def test_rounded_to_seven_digits_of_the_largest():
    tr = Trace("s", [0.0, 1.0], [123.456789123, 0.000123456789])
    doc = plot_json(Plot("p", "p", ((Axes("a", "t", "y", (tr,)),),)))
    assert doc["axes"][0]["traces"][0]["y"] == [123.4568, 0.0001]


def test_non_finite_points_dropped():
    tr = Trace("s", [0, 1, 2, 3], [0, np.nan, np.inf, 3])
    doc = plot_json(Plot("p", "p", ((Axes("a", "t", "y", (tr,), (Line(float("nan"), "x"),)),),)))
    assert doc["axes"][0]["traces"][0]["x"] == [0.0, 3.0] and doc["axes"][0]["lines"] == []


def test_json_cannot_close_its_script():
    evil = Trace("</script><script>alert(1)</script>", [0, 1], [0, 1])
    out = plot_html(Plot("p", "p", ((Axes("a", "t", "y", (evil,)),),)), 0)
    data = re.search(r'<script type="application/json" id="plot-0-p-data">(.*?)</script>', out, re.S).group(1)
    assert "<" not in data
    assert json.loads(data)["axes"][0]["traces"][0]["label"].startswith("</script>")
