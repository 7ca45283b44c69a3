"""Reading back a data file of any format: exact values, names with brackets, units."""

import numpy as np
import pytest

from cosim.report.readers import read_signals, signals_file
from cosim.report.writers import open_writer

NAMES = ("plant.q1", "stack.y[2,1]", "c.tau")
UNITS = {"plant.q1": "rad", "stack.y[2,1]": "m", "c.tau": ""}


@pytest.mark.parametrize("fmt", ["csv", "parquet", "mat"])
def test_every_format_reads_back_exactly(tmp_path, fmt):
    t = np.arange(5) * 0.1
    v = np.column_stack([np.sin(t), [np.nan, np.inf, -0.0, 1e-300, -5.0], np.cos(t) / 3])
    w = open_writer(fmt, tmp_path / f"a.{fmt}", NAMES, UNITS)
    w.append(t[:2], v[:2])
    w.append(t[2:], v[2:])
    w.close()
    names, data, units = read_signals(tmp_path / f"a.{fmt}")
    assert names == ("time", *NAMES)
    assert np.array_equal(data[:, 0], t) and np.array_equal(data[:, 1:], v, equal_nan=True)
    assert np.signbit(data[2, 2])  # -0 kept
    assert units == {"time": "s", **UNITS}
    assert signals_file(tmp_path, "a") == tmp_path / f"a.{fmt}"


def test_another_suffix_is_refused_naming_the_file(tmp_path):
    with pytest.raises(ValueError, match=r"a\.xlsx: not a data file of cosim run"):
        read_signals(tmp_path / "a.xlsx")
    assert signals_file(tmp_path, "a") is None
    assert signals_file(tmp_path, "a", {"a": "x.parquet"}) == tmp_path / "x.parquet"  # as run.json names it
