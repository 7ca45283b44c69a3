"""Streaming writers and metrics from chunks: exact round trip, the same metrics as in memory."""

import numpy as np
import pytest

from cosim.master.recording import Decimated, MemorySink
from cosim.report.csv import read_csv
from cosim.report.writers import FormatError, open_writer, suffix_of

NAMES = ("plant.q1", "stack.y[2,1]")
UNITS = {"plant.q1": "rad", "stack.y[2,1]": "m"}


def _points(n=5003):
    rng = np.random.default_rng(7)
    t = np.arange(n) * 1e-3
    v = rng.standard_normal((n, 2)) * np.array([1e-9, 1e7])
    v[3] = [np.nan, -0.0]
    v[4] = [np.inf, 5e-324]
    return t, v


def _write(fmt, path, t, v, chunk=997):
    w = open_writer(fmt, path, NAMES, UNITS)
    for i in range(0, len(t), chunk):
        w.append(t[i:i + chunk], v[i:i + chunk])
    w.close()
    return w


@pytest.mark.parametrize("fmt", ["csv", "parquet", "mat"])
def test_every_double_round_trips(tmp_path, fmt):
    t, v = _points()
    path = tmp_path / f"run{suffix_of(fmt)}"
    w = _write(fmt, path, t, v)
    assert w.bytes_written == path.stat().st_size > 0
    if fmt == "csv":
        names, data = read_csv(path)
        assert names == ("time", *NAMES)
        back = data
    elif fmt == "parquet":
        import pyarrow.parquet as pq
        table = pq.read_table(path)
        assert table.column_names == ["time [s]", "plant.q1 [rad]", "stack.y[2,1] [m]"]
        back = np.column_stack([table.column(i).to_numpy() for i in range(3)])
    else:
        from scipy.io import loadmat
        m = loadmat(path)
        back = np.column_stack([m["time"].ravel(), m["plant_q1"].ravel(), m["stack_y_2_1_"].ravel()])
        assert not (tmp_path / "run.mat.spool").exists()
    expected = np.column_stack([t, v])
    assert back.shape == expected.shape
    assert np.array_equal(back.view(np.int64), expected.view(np.int64))  # every bit, nan and -0 too


def test_unknown_format_is_refused():
    with pytest.raises(FormatError, match="output format 'hdf5'"):
        suffix_of("hdf5")


def test_decimated_keeps_every_nth_and_the_last_point():
    t, v = _points(23)
    mem = MemorySink(23, 2)
    d = Decimated(mem, 5)
    for a, b in [(0, 3), (3, 4), (4, 17), (17, 23)]:
        d.append(t[a:b], v[a:b])
    d.close()
    kept = mem.time[:mem.count]
    assert np.array_equal(kept, t[[0, 5, 10, 15, 20, 22]])
    with pytest.raises(ValueError, match="whole number"):
        Decimated(mem, 0)


def test_mat_file_is_scipys_bytes_after_a_fixed_header(tmp_path):
    import io

    from scipy.io import savemat

    t, v = _points(3001)
    path = tmp_path / "run.mat"
    _write("mat", path, t, v)
    ref = io.BytesIO()
    savemat(ref, {"time": t, "plant_q1": v[:, 0].copy(), "stack_y_2_1_": v[:, 1].copy(),
                  "names": np.array(NAMES, dtype=object), "units": np.array([UNITS[n] for n in NAMES], dtype=object)},
            do_compression=False, oned_as="column")
    ours = path.read_bytes()
    assert ours[128:] == ref.getvalue()[128:]  # every element as scipy writes it
    assert ours[124:128] == b"\x00\x01IM" and ours.startswith(b"MATLAB 5.0 MAT-file")
    _write("mat", tmp_path / "again.mat", t, v, chunk=128)
    assert (tmp_path / "again.mat").read_bytes() == ours  # no date: the same points, the same bytes


def test_parquet_row_groups_and_encoding(tmp_path):
    import pyarrow.parquet as pq

    from cosim.report.writers import ParquetWriter

    t, v = _points(5003)
    path = tmp_path / "run.parquet"
    w = ParquetWriter(path, NAMES, UNITS, rows=1000)
    for i in range(0, len(t), 997):
        w.append(t[i:i + 997], v[i:i + 997])
    w.close()
    meta = pq.ParquetFile(path).metadata
    assert [meta.row_group(i).num_rows for i in range(meta.num_row_groups)] == [1000] * 5 + [3]
    encodings = meta.row_group(0).column(1).encodings
    assert "BYTE_STREAM_SPLIT" in encodings and not any("DICTIONARY" in e for e in encodings)
    back = pq.read_table(path).column(2).to_numpy()
    assert np.array_equal(back.view(np.int64), v[:, 1].view(np.int64))
