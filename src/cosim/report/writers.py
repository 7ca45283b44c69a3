"""Recorded signals written as a run goes: one writer per output format.

Each writer is a :class:`~cosim.master.recording.Sink` (``append(time, values)``,
``close()``) opened on a path with the recorded names and their units, so an engine's
chunks go to disk as they come and memory does not grow with the stop time:

* ``csv``: :class:`cosim.report.csv.CsvWriter` (header ``name [unit]``, shortest
  round-trip text);
* ``parquet``: columns ``time [s]``, ``name [unit]`` (the CSV's header cells, so
  :func:`cosim.logs.read_log` reads both), float64, zstd-compressed, one row group per
  ``rows`` points; every double is kept exactly;
* ``mat``: MAT v5 (``scipy.io.savemat``): the points are spooled to a raw temporary
  file and the MAT file is written at close from a memory map of it (MAT v5 has no
  appendable layout); variables ``time`` and one per signal with ``.``/``[``/``]``/``,``
  made ``_`` (``plant_q1``), and ``names``/``units`` cell arrays.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from cosim.errors import CosimError
from cosim.report.csv import CsvWriter, header_cell

__all__ = ["FORMATS", "FormatError", "ParquetWriter", "MatWriter", "open_writer", "suffix_of"]

#: output formats, the default first
FORMATS = ("csv", "parquet", "mat")


class FormatError(CosimError, ValueError):
    """An output format this toolkit does not write."""


def suffix_of(fmt: str) -> str:
    """The file suffix of format ``fmt``."""
    if fmt not in FORMATS:
        raise FormatError(f"output format {fmt!r}: use one of {', '.join(FORMATS)}")
    return "." + fmt


class ParquetWriter:
    """Parquet, one row group per ``rows`` points (see the module docstring)."""

    suffix = ".parquet"

    def __init__(self, path: str | Path, names: Sequence[str], units: Mapping[str, str] | None = None,
                 rows: int = 65536) -> None:
        import pyarrow as pa
        import pyarrow.parquet as pq

        self._pa = pa
        self.path = Path(path)
        units = dict(units or {})
        self._columns = [header_cell("time", "s")] + [header_cell(n, units.get(n, "")) for n in names]
        self._schema = pa.schema([pa.field(c, pa.float64()) for c in self._columns])
        self._writer = pq.ParquetWriter(str(self.path), self._schema, compression="zstd")
        self._rows = rows
        self._t: list[np.ndarray] = []
        self._v: list[np.ndarray] = []
        self._n = 0
        self.bytes_written = 0

    def append(self, time: np.ndarray, values: np.ndarray) -> None:
        self._t.append(np.array(time, dtype=float))
        self._v.append(np.array(values, dtype=float))
        self._n += len(time)
        if self._n >= self._rows:
            self._flush()

    def _flush(self) -> None:
        if not self._n:
            return
        t, v = np.concatenate(self._t), np.concatenate(self._v)
        arrays = [self._pa.array(t)] + [self._pa.array(v[:, j]) for j in range(v.shape[1])]
        self._writer.write_table(self._pa.Table.from_arrays(arrays, schema=self._schema))
        self._t, self._v, self._n = [], [], 0

    def close(self) -> None:
        if self._writer is not None:
            self._flush()
            self._writer.close()
            self._writer = None
            self.bytes_written = self.path.stat().st_size


def _mat_name(name: str) -> str:
    return re.sub(r"[^0-9A-Za-z_]", "_", name)


class MatWriter:
    """MAT v5 (see the module docstring): spooled, written at close."""

    suffix = ".mat"

    def __init__(self, path: str | Path, names: Sequence[str], units: Mapping[str, str] | None = None) -> None:
        self.path = Path(path)
        self.names = tuple(names)
        self.units = dict(units or {})
        mapped = [_mat_name(n) for n in self.names]
        clash = {m for m in mapped if mapped.count(m) > 1 or m == "time"}
        if clash:
            raise FormatError(f"{self.path}: signals {', '.join(sorted(clash))} share a MAT variable name")
        self._spool_path = self.path.with_name(self.path.name + ".spool")
        self._spool = self._spool_path.open("wb")
        self._n = 0
        self.bytes_written = 0

    def append(self, time: np.ndarray, values: np.ndarray) -> None:
        rows = np.column_stack([np.asarray(time, dtype=float), np.asarray(values, dtype=float)])
        self._spool.write(np.ascontiguousarray(rows).tobytes())
        self._n += len(time)

    def close(self) -> None:
        if self._spool.closed:
            return
        from scipy.io import savemat

        self._spool.close()
        m = len(self.names) + 1
        data = (np.memmap(self._spool_path, dtype=float, mode="r", shape=(self._n, m))
                if self._n else np.zeros((0, m)))
        out = {"time": np.asarray(data[:, 0])}
        for j, n in enumerate(self.names):
            out[_mat_name(n)] = np.asarray(data[:, j + 1])
        out["names"] = np.array(self.names, dtype=object)
        out["units"] = np.array([self.units.get(n, "") for n in self.names], dtype=object)
        savemat(str(self.path), out, do_compression=False, oned_as="column")
        del data, out
        self._spool_path.unlink()
        self.bytes_written = self.path.stat().st_size


def open_writer(fmt: str, path: str | Path, names: Sequence[str], units: Mapping[str, str] | None = None):
    """The writer of format ``fmt`` on ``path`` (``FormatError`` for an unknown one)."""
    suffix_of(fmt)
    cls = {"csv": CsvWriter, "parquet": ParquetWriter, "mat": MatWriter}[fmt]
    return cls(path, names, units)
