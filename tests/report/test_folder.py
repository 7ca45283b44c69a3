"""CSV round trip, table layout, figures, folder contents."""

import json

import numpy as np

from cosim.master import Recording
from cosim.report import format_table, read_csv, write_csv, write_figures, write_results
from cosim.report.figures import default_figures
from cosim.scenario import FigureSpec, MetricSpec, MetricsSpec, PanelSpec, Variant, VariantRun, XYSpec
from cosim.signals import parse_expression as px

SPEC = MetricsSpec((MetricSpec("e_A", "mean", px("r.q1_ref - p.q1"), scale=1e-3),
                    MetricSpec("tv", "total_variation_rate", px("c.tau1"), group="more")))
FIGURES = (FigureSpec("joints", "q", (PanelSpec((px("p.q1"),), (px("r.q1_ref"),)),)),
           FigureSpec("path", "", (), XYSpec(px("p.x"), px("p.y"), px("r.x_ref"), px("r.y_ref"), 1e3)))
UNITS = {"p.q1": "rad", "r.q1_ref": "rad", "c.tau1": "N.m", "p.x": "m", "p.y": "m", "r.x_ref": "m", "r.y_ref": "m"}
NAMES = ("p.q1", "r.q1_ref", "c.tau1", "p.x", "p.y", "r.x_ref", "r.y_ref")


def _run(name, label, scale):
    t = np.arange(101) * 0.01
    v = np.column_stack([np.sin(t), np.sin(t) + scale * 1e-3, scale * np.cos(t),
                         np.cos(t), np.sin(t), np.cos(t) + scale * 1e-4, np.sin(t)])
    return VariantRun(Variant(name, label), Recording(NAMES, t, v), signal_units=UNITS)


def test_csv_round_trip_is_exact(tmp_path):
    rec = _run("a", "A", 1.0).recording
    path = write_csv(rec, tmp_path / "a.csv")
    names, data = read_csv(path)
    assert names == ("time",) + NAMES
    assert np.array_equal(data[:, 0], rec.time) and np.array_equal(data[:, 1:], rec.values)


def test_table_lists_paper_rows_in_units_of_1e3(tmp_path):
    class S:  # the attributes write_results reads
        name, description, path, algorithm, step_size, stop_time = "demo", "test", tmp_path / "d.yaml", "gauss_seidel", 0.01, 1.0
        start_time = 0.0
        metrics, figures = SPEC, FIGURES
        engine, overrides = "auto", ()

    runs = [_run("a", "Alpha", 1.0), _run("b", "Beta", 2.0)]
    doc = write_results(S, runs, tmp_path / "out", figures=False)
    text = format_table(doc)
    lines = text.splitlines()
    header = [l for l in lines if l.startswith("Symbol")][0]
    assert header.split()[1:] == ["Alpha", "Beta"]
    row = [l for l in lines if l.startswith("e_A (1e-3 rad)")][0]
    assert [float(x) for x in row.split()[3:]] == [1.0, 2.0]  # e = 1e-3 and 2e-3 rad
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == [
        "a.csv", "b.csv", "metrics.json", "report.html", "run.json", "table.txt"]
    saved = json.loads((tmp_path / "out" / "metrics.json").read_text())
    assert saved["variants"]["b"]["values"]["e_A"] == doc["variants"]["b"]["values"]["e_A"]
    assert saved["metrics"]["e_A"]["unit"] == "rad" and saved["metrics"]["tv"]["unit"] == "N.m/s"
    rule = [i for i, l in enumerate(lines) if set(l) == {"-"}]
    assert len(rule) == 4  # above and below the header, between the groups, at the end


def test_figures_are_png(tmp_path):
    paths = write_figures([_run("a", "A", 1.0), _run("b", "B", 2.0)], FIGURES, tmp_path, "demo")
    assert [p.name for p in paths] == ["joints.png", "path.png"]
    for p in paths:
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and p.stat().st_size > 5000


def test_without_figures_every_recorded_signal_is_plotted_per_unit(tmp_path):
    paths = write_figures([_run("a", "A", 1.0)], None, tmp_path)
    assert sorted(p.name for p in paths) == ["c.png", "p.png", "r.png"]
    figs = {f.name: f for f in default_figures(NAMES, UNITS)}
    assert [pn.ylabel for pn in figs["p"].panels] == ["q1 (rad)", "x (m)", "y (m)"]
    many = tuple(f"u.s{i}" for i in range(11))
    assert [f.name for f in default_figures(many, {})] == ["u_1", "u_2"]  # 8 panels at most


def test_figures_are_the_same_bytes_drawn_in_one_process_or_two(tmp_path, monkeypatch):
    runs = [_run("a", "A", 1.0), _run("b", "B", 2.0)]
    write_figures(runs, FIGURES, tmp_path / "two")
    import os
    monkeypatch.setattr(os, "cpu_count", lambda: 1)
    write_figures(runs, FIGURES, tmp_path / "one")
    for name in ("joints.png", "path.png"):
        assert (tmp_path / "one" / name).read_bytes() == (tmp_path / "two" / name).read_bytes()
