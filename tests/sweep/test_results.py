"""runs.parquet and bands.parquet: whole files only, sorted rows, another sweep refused."""

import math

import numpy as np
import pyarrow.parquet as pq
import pytest

import cosim.sweep.results as results
from cosim.sweep.design import Run
from cosim.sweep.results import LOST, ResultsError, ResultsStore
from cosim.sweep.tasks import RunResult


def _store(folder):
    return ResultsStore(folder, ["plant.m1"], ["mse_A"], ["abs_e_A"], ["pd", "rbf"])


def _add(store, variant, sample, status="ok", message=""):
    run = Run(f"{variant}{sample}", variant, sample, (("plant.m1", 0.06 + sample * 1e-3),))
    bands = {"abs_e_A": np.arange(3, dtype=np.float32) * sample} if status == "ok" else {}
    store.add(run, RunResult(run.run_id, status, message, 0.5, {"mse_A": 1e-6 * sample} if bands else {}, bands))
    return run


def test_rows_are_sorted_by_variant_then_sample_whatever_the_arrival(tmp_path):
    s = _store(tmp_path)
    for v, k in [("rbf", 1), ("pd", 2), ("rbf", 0), ("pd", 0)]:
        _add(s, v, k)
    _add(s, "pd", 1, "failed", "plant: step failed")
    s.flush()
    rows = pq.read_table(tmp_path / "runs.parquet").to_pylist()
    assert [(r["variant"], r["sample"]) for r in rows] == [("pd", 0), ("pd", 1), ("pd", 2), ("rbf", 0), ("rbf", 1)]
    assert list(rows[0]) == ["run_id", "variant", "sample", "status", "message", "end_time", "plant.m1", "mse_A"]
    assert math.isnan(rows[1]["mse_A"]) and rows[1]["message"] == "plant: step failed"
    bands = pq.read_table(tmp_path / "bands.parquet").to_pylist()
    assert [b["run_id"] for b in bands] == ["pd0", "pd2", "rbf0", "rbf1"]  # failed runs have none
    assert bands[1]["abs_e_A"] == [0.0, 2.0, 4.0]
    again = _store(tmp_path)  # read back: the same rows, done except lost ones
    assert [repr(again.rows[r["run_id"]]) for r in rows] == [repr(r) for r in rows]  # repr: nan equals nan
    _add(again, "rbf", 2, "failed", f"{LOST} (twice): KilledWorker")
    assert again.done() == {"pd0", "pd1", "pd2", "rbf0", "rbf1"}


def test_a_write_that_fails_midway_leaves_the_old_file_whole(tmp_path, monkeypatch):
    s = _store(tmp_path)
    _add(s, "pd", 0)
    s.flush()
    before = (tmp_path / "runs.parquet").read_bytes()
    _add(s, "pd", 1)
    real = results.pq.write_table

    def dies_halfway(table, where, **kw):
        real(table, where, **kw)
        with open(where, "r+b") as f:  # a half-written file at the temporary name
            f.truncate(100)
        raise OSError("disk full")

    monkeypatch.setattr(results.pq, "write_table", dies_halfway)
    with pytest.raises(OSError, match="disk full"):
        s.flush()
    assert (tmp_path / "runs.parquet").read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bands.parquet", "runs.parquet"]  # no temporaries
    monkeypatch.setattr(results.pq, "write_table", real)
    s.flush()  # still dirty: the next flush writes both rows
    assert len(pq.read_table(tmp_path / "runs.parquet")) == 2


def test_a_folder_with_another_sweeps_table_is_refused(tmp_path):
    s = _store(tmp_path)
    _add(s, "pd", 0)
    s.flush()
    with pytest.raises(ResultsError, match=r"runs.parquet holds another sweep .*use another --out"):
        ResultsStore(tmp_path, ["plant.m2"], ["mse_A"], ["abs_e_A"], ["pd"])
