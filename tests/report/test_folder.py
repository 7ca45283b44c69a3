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


# --- a streamed run (cosim run): the same folder as in memory, formats, decimation, bounded copies

from pathlib import Path  # noqa: E402

import pytest  # noqa: E402

from cosim.report.folder import FigureCopy, ResultsStream  # noqa: E402
from cosim.report.readers import read_signals  # noqa: E402
from cosim.scenario import load_scenario, run_scenario  # noqa: E402
from cosim.scenario.output_section import OutputPlan  # noqa: E402



def _short(tmp_path: Path, zoom: str = ""):
    from scenario_yaml import short_loop, tracking_metrics, write_scenario

    text = short_loop(0.2, 0.05, "variants:\n  pd: {label: PD}\n  cmac_sd:\n    label: CMAC-SD\n"
                                 "    components: {controller: {component: cmac_sd}}\n") + tracking_metrics()
    if zoom:
        text = text.replace("  errors:\n    panels:\n", f"  errors:\n    zoom: {zoom}\n    panels:\n")
    return load_scenario(write_scenario(tmp_path, text))


def _streamed(sc, out: Path, plan=None, figures=False, figure_points=20_000):
    stream = ResultsStream(sc, out, plan, figure_points)
    runs = run_scenario(sc, sinks=stream.sinks)
    doc = write_results(sc, runs, out, figures=figures, stream=stream)
    return stream, runs, doc


def test_a_streamed_folder_is_the_in_memory_folder(tmp_path):
    sc = _short(tmp_path)
    memory_runs = run_scenario(sc)
    write_results(sc, memory_runs, tmp_path / "memory", figures=False)
    stream, runs, doc = _streamed(sc, tmp_path / "streamed")
    assert all(r.recording.streamed == (201, r.recording.last_time) and not len(r.recording.values) for r in runs)
    for name in ("pd.csv", "cmac_sd.csv", "metrics.json", "table.txt"):
        assert (tmp_path / "streamed" / name).read_bytes() == (tmp_path / "memory" / name).read_bytes(), name
    m = json.loads((tmp_path / "memory" / "metrics.json").read_text())
    assert doc["variants"]["cmac_sd"]["values"]["mse_A"] == m["variants"]["cmac_sd"]["values"]["mse_A"] > 0
    info = json.loads((tmp_path / "streamed" / "run.json").read_text())
    assert info["output"] == {"format": "csv", "every": 1, "interval": None,
                              "files": {"pd": "pd.csv", "cmac_sd": "cmac_sd.csv"}}
    assert not list(tmp_path.glob(".streamed.*"))  # the staging folder became the folder


@pytest.mark.parametrize("fmt", ["parquet", "mat"])
def test_parquet_and_mat_read_back_exactly(tmp_path, fmt):
    sc = _short(tmp_path)
    memory = {r.name: r.recording for r in run_scenario(sc)}
    _streamed(sc, tmp_path / "out", OutputPlan(fmt))
    files = sorted(p.name for p in (tmp_path / "out").iterdir())
    assert files == sorted([f"pd.{fmt}", f"cmac_sd.{fmt}", "metrics.json", "report.html", "run.json", "table.txt"])
    for name, rec in memory.items():
        names, data, units = read_signals(tmp_path / "out" / f"{name}.{fmt}")
        assert names == ("time", *rec.names) and units["plant.q1"] == "rad" and units["time"] == "s"
        assert np.array_equal(data[:, 0], rec.time) and np.array_equal(data[:, 1:], rec.values)


def test_decimation_writes_points_0_n_2n_and_the_last_and_metrics_see_every_point(tmp_path):
    sc = _short(tmp_path)
    memory = {r.name: r.recording for r in run_scenario(sc)}
    write_results(sc, list(run_scenario(sc)), tmp_path / "memory", figures=False)
    _streamed(sc, tmp_path / "out", OutputPlan("csv", 7, 0.007))
    kept = [*range(0, 201, 7), 200]  # 196 is the last multiple of 7; 200 is the run's last point
    for name, rec in memory.items():
        names, data, _ = read_signals(tmp_path / "out" / f"{name}.csv")
        assert np.array_equal(data[:, 0], rec.time[kept]) and np.array_equal(data[:, 1:], rec.values[kept])
    # the metrics are every point's, not the written ones'
    assert (tmp_path / "out" / "metrics.json").read_bytes() == (tmp_path / "memory" / "metrics.json").read_bytes()
    info = json.loads((tmp_path / "out" / "run.json").read_text())
    assert (info["output"]["every"], info["output"]["interval"]) == (7, 0.007)


def test_the_recorder_keeps_no_full_length_array(tmp_path):
    """Memory that does not grow with the stop time, checked by what is kept rather
    than timed: the run's Recording holds no values, the figure copy is bounded (every
    5th of 201 points) and whole inside the zoom window only."""
    sc = _short(tmp_path, zoom="[[0.1, 0.12]]")
    memory = {r.name: r.recording for r in run_scenario(sc)}
    stream, runs, _ = _streamed(sc, tmp_path / "out", figures=True, figure_points=50)
    for r in runs:
        assert r.recording.streamed is not None and r.recording.values.shape == (0, len(r.recording.names))
    copy = stream.variants["cmac_sd"].copy
    assert copy.every == 5 and copy.memory.data.shape[0] == 42  # 0, 5, ..., 200 and room for an off-grid last
    t, v = copy.arrays()
    rec = memory["cmac_sd"]
    k = np.round((t - rec.time[0]) / 0.001).astype(int)
    inside = (rec.time >= 0.1) & (rec.time <= 0.12)
    assert set(k) == set(range(0, 201, 5)) | set(np.flatnonzero(inside))  # the window whole, the rest every 5th
    assert np.array_equal(v, rec.values[k]) and np.all(np.diff(t) > 0)
    info = json.loads((tmp_path / "out" / "run.json").read_text())
    assert "figures of cmac_sd: drawn from one point in 5 of its 201; every point inside the zoom windows" in " ".join(info["warnings"])


def test_short_runs_draw_figures_from_every_point():
    copy = FigureCopy(20_000, 3)
    assert copy.every == 1 and copy.note("x") is None and copy.windows is None
    assert FigureCopy(20_001, 3).every == 2


def test_a_variant_not_finished_leaves_no_file(tmp_path):
    sc = _short(tmp_path)
    stream = ResultsStream(sc, tmp_path / "out")
    runs = run_scenario(sc, only="pd", sinks=stream.sinks)
    from cosim.scenario.execute import RecordedLayout

    stream.sinks(sc.variant("cmac_sd"), RecordedLayout(runs[0].recording.names, (), {}, 201, 0.0, 0.001))
    assert (stream.stage / "cmac_sd.csv").exists()  # opened as an interrupted variant's would be
    write_results(sc, runs, tmp_path / "out", figures=False, not_run=("cmac_sd",), stream=stream)
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == [
        "metrics.json", "pd.csv", "report.html", "run.json", "table.txt"]


def test_abort_leaves_nothing_beside_the_folder(tmp_path):
    sc = _short(tmp_path)
    stream = ResultsStream(sc, tmp_path / "out", OutputPlan("mat"))
    run_scenario(sc, only="pd", sinks=stream.sinks)
    stream.abort()
    assert not (tmp_path / "out").exists() and not list(tmp_path.glob(".out.*"))

