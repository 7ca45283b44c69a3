"""CSV round trip, table layout, figures, folder contents."""

import json

import numpy as np

from cosim.master import Recording
from cosim.report import format_table, read_csv, write_csv, write_figures, write_results
from cosim.scenario import JointMetrics, MetricsSpec, PathMetrics, Variant, VariantRun
from cosim.scenario.loader import parse_endpoint as ep

SPEC = MetricsSpec(
    (JointMetrics("A", ep("p.q1"), ep("r.q1_ref"), ep("c.tau1")),),
    PathMetrics(ep("p.x"), ep("p.y"), ep("r.x_ref"), ep("r.y_ref")),
)
NAMES = ("p.q1", "r.q1_ref", "c.tau1", "p.x", "p.y", "r.x_ref", "r.y_ref")


def _run(name, label, scale):
    t = np.arange(101) * 0.01
    v = np.column_stack([np.sin(t), np.sin(t) + scale * 1e-3, scale * np.cos(t),
                         np.cos(t), np.sin(t), np.cos(t) + scale * 1e-4, np.sin(t)])
    return VariantRun(Variant(name, label), Recording(NAMES, t, v))


def test_csv_round_trip_is_exact(tmp_path):
    rec = _run("a", "A", 1.0).recording
    path = write_csv(rec, tmp_path / "a.csv")
    names, data = read_csv(path)
    assert names == ("time",) + NAMES
    assert np.array_equal(data[:, 0], rec.time) and np.array_equal(data[:, 1:], rec.values)


def test_table_lists_paper_rows_in_units_of_1e3(tmp_path):
    class S:  # the attributes write_results reads
        name, description, path, algorithm, step_size, stop_time = "demo", "test", tmp_path / "d.yaml", "gauss_seidel", 0.01, 1.0
        metrics = SPEC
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
        "a.csv", "b.csv", "metrics.json", "run.json", "table.txt"]
    saved = json.loads((tmp_path / "out" / "metrics.json").read_text())
    assert saved["variants"]["b"]["joints"]["A"]["e"] == doc["variants"]["b"]["joints"]["A"]["e"]


def test_figures_are_png(tmp_path):
    paths = write_figures([_run("a", "A", 1.0), _run("b", "B", 2.0)], SPEC, tmp_path, "demo")
    assert [p.name for p in paths] == ["joints.png", "errors.png", "torques.png", "path.png"]
    for p in paths:
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and p.stat().st_size > 5000
