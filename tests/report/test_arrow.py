"""Arrow columns from numpy buffers: the same values as ``pyarrow.array``, strided input
copied, and no pandas import (which ``pyarrow.array`` pays for on every run)."""

import subprocess
import sys

import numpy as np
import pyarrow as pa

from cosim.report.arrow import float64_column


def test_the_column_holds_the_values_of_pyarrow_array_including_strided_and_special():
    m = np.array([[0.1, -0.0], [np.inf, np.nan], [1e-310, 2.5]])
    for column in (m[:, 0], m[:, 1], m.ravel()):
        got, want = float64_column(column), pa.array(np.asarray(column))
        assert got.type == pa.float64() and got.null_count == 0
        assert np.array_equal(got.to_numpy(), want.to_numpy(), equal_nan=True)
        assert np.array_equal(np.signbit(got.to_numpy()), np.signbit(want.to_numpy()))


def test_building_columns_and_writing_csv_and_parquet_imports_no_pandas(tmp_path):
    code = f"""
import sys, numpy as np
from cosim.report.csv import format_rows
from cosim.report.writers import open_writer
format_rows(np.arange(3.0), np.ones((3, 2)))
w = open_writer("parquet", {str(tmp_path / 'a.parquet')!r}, ["x"])
w.append(np.arange(3.0), np.ones((3, 1)))
w.close()
print("pandas" in sys.modules)
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
