"""`cosim run` output options: --format, --output-interval, --record-every and the scenario's
output: section; run.json records them; bad values are one line with exit 2.

(Named test_run_output.py, not test_run.py: tests/api/test_run.py holds that module name.)"""

import json

import numpy as np
import pytest

from cosim.cli import main
from cosim.report.readers import read_signals
from test_run_cli import SHORT, _scenario

BASE = ["--quiet", "--no-figures", "--engine", "python"]


def _error(argv, capsys) -> str:
    capsys.readouterr()
    assert main(argv) == 2
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in captured.err, captured.err
    return lines[0]


def test_format_and_record_every_and_run_json(tmp_path, capsys):
    path, out = _scenario(tmp_path), tmp_path / "out"
    assert main(["run", str(path), "--out", str(out), "--format", "parquet", "--record-every", "20", *BASE]) == 0
    assert sorted(p.name for p in out.iterdir()) == [
        "cmac_sd.parquet", "metrics.json", "pd.parquet", "report.html", "run.json", "table.txt"]
    info = json.loads((out / "run.json").read_text())
    assert info["output"] == {"format": "parquet", "every": 20, "interval": None,
                              "files": {"pd": "pd.parquet", "cmac_sd": "cmac_sd.parquet"}}
    names, data, units = read_signals(out / "pd.parquet")
    assert np.array_equal(data[:, 0], np.arange(0, 201, 20) * 0.001)  # 0, 20, ..., 200 of 201 points
    assert units["plant.q1"] == "rad"
    # the metrics are those of every point: the same as a full-resolution CSV run's
    full = tmp_path / "full"
    assert main(["run", str(path), "--out", str(full), *BASE]) == 0
    assert (out / "metrics.json").read_bytes() == (full / "metrics.json").read_bytes()
    _, csv_data, _ = read_signals(full / "pd.csv")
    assert np.array_equal(data, csv_data[::20])


def test_an_interval_becomes_every_n_steps(tmp_path, capsys):
    path, out = _scenario(tmp_path), tmp_path / "out"
    assert main(["run", str(path), "--out", str(out), "--output-interval", "0.003", "--format", "mat", *BASE]) == 0
    info = json.loads((out / "run.json").read_text())
    assert (info["output"]["every"], info["output"]["interval"]) == (3, 0.003)
    _, data, _ = read_signals(out / "cmac_sd.mat")
    assert np.array_equal(data[:, 0], np.array([*range(0, 201, 3), 200]) * 0.001)  # and the last point


def test_the_command_line_overrides_the_scenario_section(tmp_path, capsys):
    path = _scenario(tmp_path, SHORT + "output: {format: mat, every: 50}\n")
    assert main(["run", str(path), "--out", str(tmp_path / "a"), *BASE]) == 0
    a = json.loads((tmp_path / "a" / "run.json").read_text())["output"]
    assert (a["format"], a["every"], a["files"]["pd"]) == ("mat", 50, "pd.mat")
    assert main(["run", str(path), "--out", str(tmp_path / "b"), "--format", "csv", "--output-interval", "0.01",
                 *BASE]) == 0
    b = json.loads((tmp_path / "b" / "run.json").read_text())["output"]
    assert (b["format"], b["every"], b["interval"]) == ("csv", 10, 0.01)
    _, data, _ = read_signals(tmp_path / "b" / "pd.csv")
    assert len(data) == 21


def test_load_results_reads_every_format(tmp_path, capsys):
    import cosim

    path = _scenario(tmp_path)
    for fmt in ("csv", "parquet", "mat"):
        assert main(["run", str(path), "--out", str(tmp_path / fmt), "--format", fmt, *BASE]) == 0
    results = {fmt: cosim.load_results(tmp_path / fmt) for fmt in ("csv", "parquet", "mat")}
    assert results["parquet"] == results["csv"] and results["mat"] == results["csv"]
    q1 = results["mat"]["cmac_sd"].signals["plant.q1"]
    assert len(q1) == 201 and np.ptp(q1) > 0


@pytest.mark.parametrize("options, message", [
    (["--output-interval", "0.0015"], "--output-interval 0.0015: not a whole number of steps of 0.001 s"),
    (["--output-interval", "0.01", "--record-every", "3"], "--output-interval and --record-every: give one, not both"),
    (["--record-every", "0"], "--record-every 0: a whole number >= 1"),
    (["--format", "xlsx"], "--format 'xlsx': use one of csv, parquet, mat"),
])
def test_bad_options_are_one_line_with_exit_2(tmp_path, capsys, options, message):
    path, out = _scenario(tmp_path), tmp_path / "out"
    assert _error(["run", str(path), "--out", str(out), *options, *BASE], capsys) == f"cosim: error: {message}"
    assert not out.exists() and not list(tmp_path.glob(".out.*"))  # nothing staged


def test_an_interval_off_a_changed_step_is_refused(tmp_path, capsys):
    path = _scenario(tmp_path)
    line = _error(["run", str(path), "--step-size", "0.002", "--output-interval", "0.003", *BASE], capsys)
    assert line == "cosim: error: --output-interval 0.003: not a whole number of steps of 0.002 s"


def test_a_bad_output_section_names_file_line_and_key(tmp_path, capsys):
    path = _scenario(tmp_path, SHORT + "output: {interval: 0.0025}\n")
    capsys.readouterr()
    assert main(["run", str(path), *BASE]) == 1  # as every other problem of a scenario file
    err = capsys.readouterr().err.strip()
    n = SHORT.count("\n") + 1
    assert err == f"cosim: error: {path}:{n}: output.interval: 0.0025 s is not a whole number of steps of 0.001 s"


def test_the_dpi_default_is_the_reports():
    from cosim.cli.run import DEFAULT_DPI
    from cosim.report.figure_render import DEFAULT_DPI as REPORT_DPI

    assert DEFAULT_DPI == REPORT_DPI
