"""Recordings as CSV with units in the header: exact round trip through every reader of
the project (report.csv, cosim.logs, pandas), the older plain header still read."""

import numpy as np
import pytest

from cosim.logs import read_log, split_header
from cosim.master import Recording
from cosim.report.csv import read_csv, read_text_columns, read_units, write_csv

UNITS = {"plant.q1": "rad", "controller.tau1": "N.m", "stack.y[2,1]": "m"}


def _recording():
    t = np.arange(5) * 0.001
    values = np.column_stack([np.sin(t) + 1 / 3, 0.1 * np.cos(t), t ** 2 + 1e-17, np.full(5, 7.0)])
    return Recording(("plant.q1", "controller.tau1", "stack.y[2,1]", "gain.k"), t, values,
                     text_names=("log.state",), text=[("a, b",), ('say "x"',), ("",), ("z",), ("q",)])


def test_header_cells_carry_units_and_values_come_back_exact(tmp_path):
    rec = _recording()
    path = write_csv(rec, tmp_path / "r.csv", UNITS)
    header = path.read_text().splitlines()[0]
    assert header == 'time [s],plant.q1 [rad],controller.tau1 [N.m],"stack.y[2,1] [m]",gain.k,log.state'
    names, data = read_csv(path)
    assert names == ("time", *rec.names)
    assert np.array_equal(data[:, 0], rec.time) and np.array_equal(data[:, 1:], rec.values)
    assert read_units(path) == {"time": "s", **UNITS, "gain.k": "", "log.state": ""}
    assert read_text_columns(path) == {"log.state": ["a, b", 'say "x"', "", "z", "q"]}


def test_split_header_keeps_a_names_own_brackets():
    assert split_header("plant.q1 [rad]") == ("plant.q1", "rad")
    assert split_header("stack.y[2,1]") == ("stack.y[2,1]", "")
    assert split_header("stack.y[2,1] [m/s2]") == ("stack.y[2,1]", "m/s2")
    assert split_header(" time ") == ("time", "")


def test_a_results_csv_is_a_log_with_its_units(tmp_path):
    rec = Recording(("plant.q1", "controller.tau1"), np.arange(4) * 0.5,
                    np.column_stack([np.arange(4) / 7, -np.arange(4) / 3]))
    path = write_csv(rec, tmp_path / "r.csv", UNITS)
    log = read_log(path, columns=["plant.q1"])
    assert log.units == {"time": "s", "plant.q1": "rad"}
    assert np.array_equal(log.columns["plant.q1"], rec.values[:, 0]) and np.array_equal(log.time, rec.time)


def test_pandas_reads_float_columns(tmp_path):
    pd = pytest.importorskip("pandas")
    rec = Recording(("plant.q1", "controller.tau1"), np.arange(3) * 0.1, np.array([[0.1, 2.0], [0.2, 3.0], [1e-9, 4.0]]))
    frame = pd.read_csv(write_csv(rec, tmp_path / "r.csv", UNITS))
    assert list(frame.columns) == ["time [s]", "plant.q1 [rad]", "controller.tau1 [N.m]"]
    # numbers, not text (a units row would make every column object); a column of whole
    # numbers written as "2" reads as int64, which pandas does for any CSV
    assert [str(d) for d in frame.dtypes] == ["float64", "float64", "int64"]
    assert np.array_equal(frame["plant.q1 [rad]"].to_numpy(), rec.values[:, 0])


def test_an_older_plain_header_is_still_read(tmp_path):
    path = tmp_path / "old.csv"
    path.write_text("time,plant.q1,controller.tau1\n0,0.5,1\n0.001,0.25,2\n")
    names, data = read_csv(path)
    assert names == ("time", "plant.q1", "controller.tau1") and data.tolist() == [[0, 0.5, 1], [0.001, 0.25, 2]]
    assert set(read_units(path).values()) == {""}
    log = read_log(path)
    assert log.columns["plant.q1"].tolist() == [0.5, 0.25] and log.units["plant.q1"] == ""
