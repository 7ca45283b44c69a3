"""Logs: CSV / Parquet / MAT read and written back exactly, checks naming file and row,
and Log.at interpolating as described (linear, hold, outside)."""

import math

import numpy as np
import pytest
import scipy.io

from cosim.errors import CosimError
from cosim.logs import Log, LogError, read_log, write_log


def _log(n=50, seed=1):
    rng = np.random.default_rng(seed)
    t = np.cumsum(rng.uniform(1e-3, 2e-3, n))  # uneven steps, awkward doubles
    v = rng.normal(size=n) * 1e3
    w = np.sin(t) / 3
    w[7] = math.nan
    return Log(t, {"v": v, "w": w}, {"time": "s", "v": "V", "w": ""}, "made")


@pytest.mark.parametrize("suffix", [".csv", ".parquet", ".mat"])
def test_written_logs_read_back_exactly(tmp_path, suffix):
    log = _log()
    path = tmp_path / f"a{suffix}"
    write_log(path, log)
    back = read_log(path)
    assert np.array_equal(back.time, log.time)
    assert list(back.columns) == ["v", "w"]
    for c in ("v", "w"):
        assert np.array_equal(back.column(c), log.columns[c], equal_nan=True)
    assert back.units["v"] == "V" and back.units["time"] == "s" and back.units["w"] == ""
    assert back.source == str(path)
    assert list(tmp_path.iterdir()) == [path]  # the temporary file is gone


def test_csv_units_row_is_recognised_only_without_numbers(tmp_path):
    p = tmp_path / "u.csv"
    p.write_text("time,a,b\ns,V,\n0,1,2\n1,3,\n")
    log = read_log(p)
    assert log.units == {"time": "s", "a": "V", "b": ""}
    assert np.array_equal(log.column("a"), [1, 3]) and math.isnan(log.column("b")[1])
    p.write_text("time,a\n0,1\n1,3\n")
    log = read_log(p, units={"a": "rad"})
    assert np.array_equal(log.time, [0, 1]) and log.units["a"] == "rad"


def test_csv_units_in_header_brackets_as_cosim_run_writes_them(tmp_path):
    p = tmp_path / "h.csv"
    p.write_text('time [s],a [V],"y[2,1] [m]",b\n0,1,2,3\n1,3,4,\n')
    log = read_log(p)
    assert log.units == {"time": "s", "a": "V", "y[2,1]": "m", "b": ""}
    assert np.array_equal(log.column("y[2,1]"), [2, 4]) and math.isnan(log.column("b")[1])
    # a column asked for by its name, without the unit; a duplicate name is one even with units
    assert read_log(p, columns=["a"]).units == {"time": "s", "a": "V"}
    p.write_text("time [s],a [V],a [mV]\n0,1,2\n")
    with pytest.raises(LogError, match=r"column 'a' appears twice"):
        read_log(p)


def test_csv_problems_name_file_line_and_column(tmp_path):
    p = tmp_path / "bad.csv"
    p.write_text("time,a\n0,1\n0.001,x\n")
    with pytest.raises(LogError, match=r"bad\.csv: line 3, column 'a': 'x' is not a number"):
        read_log(p)
    p.write_text("time,a\ns,V\n0,1\n0.002,1\n0.001,1\n")
    with pytest.raises(LogError, match=r"bad\.csv: time 'time' is not strictly increasing at line 5"):
        read_log(p)
    p.write_text("time,a\n0,1\n,1\n")
    with pytest.raises(LogError, match=r"time 'time' is nan at line 3"):
        read_log(p)
    p.write_text("t,a\n0,1\n1,2\n")
    with pytest.raises(LogError, match=r"no time column 'time'; it has t, a"):
        read_log(p)
    with pytest.raises(LogError, match=r"bad\.csv: no column 'b'; it has a"):
        read_log(p, time="t", columns=["b"])
    assert read_log(p, time="t", columns=["a"]).columns.keys() == {"a"}
    with pytest.raises(CosimError):
        read_log(tmp_path / "missing.csv")
    with pytest.raises(LogError, match="unknown log format"):
        read_log(tmp_path / "x.txt")


def test_parquet_units_from_field_metadata(tmp_path):
    import pyarrow as pa
    import pyarrow.parquet as pq

    p = tmp_path / "m.parquet"
    schema = pa.schema([pa.field("time", pa.float64()), pa.field("q", pa.float64(), metadata={"unit": "rad"})])
    pq.write_table(pa.table([[0.0, 0.5, 1.0], [1.0, 2.0, 4.0]], schema=schema), p)
    log = read_log(p, units={"time": "s"})
    assert log.units == {"time": "s", "q": "rad"}
    assert np.array_equal(log.column("q"), [1, 2, 4])


def test_mat_quarc_matrix_with_named_rows(tmp_path):
    p = tmp_path / "q.mat"
    t = np.arange(5) * 0.002
    m = np.vstack([t, 10 * t, -t])  # QUARC To File: row 0 the time
    scipy.io.savemat(p, {"data": m})
    log = read_log(p, variable="data", rows=["time", "q1", "q2"], units={"q1": "rad"})
    assert np.array_equal(log.column("q1"), 10 * t) and np.array_equal(log.time, t)
    assert log.units["q1"] == "rad"
    scipy.io.savemat(p, {"data": m.T})  # samples as rows: the same names, of its columns
    assert np.array_equal(read_log(p, variable="data", rows=["time", "q1", "q2"]).column("q2"), -t)
    with pytest.raises(LogError, match=r"q\.mat: variable 'data' is 5x3, but 'rows' names 2 rows"):
        read_log(p, variable="data", rows=["time", "q1"])
    with pytest.raises(LogError, match=r"no variable 'nope'; it has data"):
        read_log(p, variable="nope", rows=["time"])
    scipy.io.savemat(p, {"time": t, "q": 2 * t})  # named vectors
    assert np.array_equal(read_log(p).column("q"), 2 * t)


def test_lengths_must_agree(tmp_path):
    p = tmp_path / "n.mat"
    scipy.io.savemat(p, {"time": np.arange(4.0), "q": np.arange(3.0)})
    with pytest.raises(LogError, match=r"column 'q' has 3 values, the time 'time' has 4"):
        read_log(p)


def test_at_linear_hold_and_outside():
    log = Log(np.array([0.0, 1.0, 3.0]), {"a": np.array([0.0, 10.0, 30.0])}, {}, "f.csv")
    t = np.array([-1.0, 0.0, 0.5, 1.0, 2.0, 2.999, 3.0, 4.0])
    assert log.at("a", t) == pytest.approx([0, 0, 5, 10, 20, 29.99, 30, 30], rel=1e-14, abs=0)
    assert np.array_equal(log.at("a", t, "hold"), [0, 0, 0, 10, 10, 10, 30, 30])
    with pytest.raises(LogError, match=r"f\.csv: t=-1\.0 s is outside the log's time range \[0\.0, 3\.0\] s"):
        log.at("a", t, outside="error")
    assert np.array_equal(log.at("a", [0.0, 3.0], outside="error"), [0, 30])
    with pytest.raises(LogError, match=r"f\.csv: no column 'b'; it has a"):
        log.at("b", t)


def test_hold_is_exact_at_every_sample_time():
    log = _log(400, seed=3)
    v = log.columns["v"]
    assert np.array_equal(log.at("v", log.time, "hold"), v)
    assert np.array_equal(log.at("v", log.time, "linear"), v)
    mid = (log.time[:-1] + log.time[1:]) / 2
    assert np.array_equal(log.at("v", mid, "hold"), v[:-1])
