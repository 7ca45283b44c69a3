"""Recorded signals written as a run goes: one writer per output format.

Each writer is a :class:`~cosim.master.recording.Sink` (``append(time, values)``,
``close()``) opened on a path with the recorded names and their units, so an engine's
chunks go to disk as they come and memory does not grow with the stop time:

* ``csv``: :class:`cosim.report.csv.CsvWriter` (header ``name [unit]``, shortest
  round-trip text);
* ``parquet``: columns ``time [s]``, ``name [unit]`` (the CSV's header cells, so
  :func:`cosim.logs.read_log` reads both), float64, byte stream split and
  zstd-compressed, no dictionary, one row group per ``rows`` points; every double is
  kept exactly;
* ``mat``: MAT v5: the points are spooled to a raw temporary file and the MAT file is
  written at close, each column's block of the spool at its place (MAT v5 has no
  appendable layout; memory stays at one block; up to 4 GB a variable); variables ``time`` and one per signal with ``.``/``[``/``]``/``,``
  made ``_`` (``plant_q1``), and ``names``/``units`` cell arrays.
"""

from __future__ import annotations

import io
import os
import re
import struct
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from cosim.errors import CosimError
from cosim.report.arrow import float64_column
from cosim.report.csv import CsvWriter, header_cell

__all__ = ["FORMATS", "FormatError", "ParquetWriter", "MatWriter", "open_writer", "reopen_writer", "suffix_of"]

#: output formats, the default first
FORMATS = ("csv", "parquet", "mat")


class FormatError(CosimError, ValueError):
    """An output format this toolkit does not write."""


def suffix_of(fmt: str) -> str:
    """The file suffix of format ``fmt``."""
    if fmt not in FORMATS:
        raise FormatError(f"output format {fmt!r}: use one of {', '.join(FORMATS)}")
    return "." + fmt


#: how every Parquet file of a run is written (its parts and their join too: the same bytes)
_PARQUET_OPTIONS = dict(compression="zstd", use_dictionary=False, use_byte_stream_split=True)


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
        # dictionary encoding finds no repeats in recorded doubles (4x the cost, and
        # larger); byte stream split groups each byte position of the doubles, so zstd
        # compresses the signs and exponents (about 57 % of the raw bytes, not 96 %)
        self._writer = pq.ParquetWriter(str(self.path), self._schema, **_PARQUET_OPTIONS)
        self._rows = rows
        # the pending points column by column (time first), contiguous: Arrow takes each
        # row of it without a copy, and row groups are exactly ``rows`` points
        self._cols = np.empty((len(self._columns), rows))
        self._n = 0
        self.bytes_written = 0

    def append(self, time: np.ndarray, values: np.ndarray) -> None:
        values = np.asarray(values, dtype=float).reshape(len(time), -1)
        i, r = 0, len(time)
        while i < r:
            take = min(self._rows - self._n, r - i)
            self._cols[0, self._n:self._n + take] = time[i:i + take]
            self._cols[1:, self._n:self._n + take] = values[i:i + take].T
            self._n += take
            i += take
            if self._n == self._rows:
                self._flush()

    def _flush(self) -> None:
        if not self._n:
            return
        arrays = [float64_column(c[:self._n]) for c in self._cols]
        self._writer.write_table(self._pa.Table.from_arrays(arrays, schema=self._schema))
        self._n = 0

    def close(self) -> None:
        if self._writer is not None:
            self._flush()
            self._writer.close()
            self._writer = None
            if getattr(self, "_parts", None) is not None:
                self._join()
            self.bytes_written = self.path.stat().st_size

    # -- resumable runs (cosim.master.checkpoint) ----------------------------------------
    # A Parquet file cannot be appended to once closed, nor read before: from the first
    # checkpoint on, the row groups go to part files (PATH.partN, closed at each
    # checkpoint) and the points of the row group not yet full to PATH.pendingN (raw
    # float64); close joins the parts' row groups into PATH, the same row groups as an
    # uninterrupted run's.
    def _part(self, i: int) -> Path:
        return self.path.with_name(f"{self.path.name}.part{i}")

    def _pending(self, i: int) -> Path:
        return self.path.with_name(f"{self.path.name}.pending{i}")

    def _open_part(self, i: int) -> None:
        import pyarrow.parquet as pq

        self._writer = pq.ParquetWriter(str(self._part(i)), self._schema, **_PARQUET_OPTIONS)

    def checkpoint(self) -> dict:
        """Close the current part (the file itself before the first checkpoint), spool
        the row group not yet full, and give both counts."""
        self._writer.close()
        if getattr(self, "_parts", None) is None:
            self._remove_parts()  # of an earlier run killed before its first checkpoint
            os.replace(self.path, self._part(0))
            self._parts = 0
        _fsync(self._part(self._parts))
        self._parts += 1
        rows = self._cols[:, :self._n].T  # (points, columns), time first
        with open(self._pending(self._parts), "wb") as f:
            f.write(np.ascontiguousarray(rows, dtype="<f8").tobytes())
            f.flush()
            os.fsync(f.fileno())
        stale = self._pending(self._parts - 2)  # the checkpoint before the last needs no more
        stale.unlink(missing_ok=True)
        self._open_part(self._parts)
        return {"parts": self._parts, "pending": self._n}

    @classmethod
    def reopen(cls, path: str | Path, names: Sequence[str], units: Mapping[str, str] | None = None,
               rows: int = 65536) -> "ParquetWriter":
        """A writer for the parts of a run to resume, untouched until :meth:`restore`."""
        path = Path(path)
        scratch = path.with_name(f".{path.name}.{os.getpid()}.scratch")
        w = cls(scratch, names, units, rows)  # every field as a new writer's
        w._writer.close()
        scratch.unlink()
        w.path, w._writer = path, None
        return w

    def restore(self, state: dict) -> None:
        """Drop what was written after the checkpoint, take its spooled points back."""
        parts, n = int(state["parts"]), int(state["pending"])
        try:
            raw = self._pending(parts).read_bytes()
            for i in range(parts):
                if not self._part(i).is_file():
                    raise FileNotFoundError(str(self._part(i)))
        except OSError as exc:
            raise FormatError(f"{self.path}: cannot resume the recording: {exc.strerror or exc}: "
                              f"{exc.filename or ''}".rstrip(": ")) from None
        rows = np.frombuffer(raw, dtype="<f8").reshape(-1, len(self._columns))
        if len(rows) != n:
            raise FormatError(f"{self.path}: {self._pending(parts).name} holds {len(rows)} points, "
                              f"the checkpoint {n}; cannot resume")
        for later in self.path.parent.glob(f"{self.path.name}.part*"):
            if int(later.name.rpartition(".part")[2] or -1) >= parts:
                later.unlink()
        self._cols[:, :n] = rows.T
        self._n = n
        self._parts = parts
        self._open_part(parts)

    def _join(self) -> None:
        import pyarrow.parquet as pq

        tmp = self.path.with_name(f".{self.path.name}.{os.getpid()}.joining")
        out = pq.ParquetWriter(str(tmp), self._schema, **_PARQUET_OPTIONS)
        for i in range(self._parts + 1):
            part = pq.ParquetFile(str(self._part(i)))
            for g in range(part.num_row_groups):
                table = part.read_row_group(g)
                out.write_table(self._pa.Table.from_arrays(table.columns, schema=self._schema))
            part.close()
        out.close()
        os.replace(tmp, self.path)
        self._remove_parts()
        self._parts = None

    def _remove_parts(self) -> None:
        for kind in ("part", "pending"):
            for p in self.path.parent.glob(f"{self.path.name}.{kind}*"):
                p.unlink(missing_ok=True)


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
        n, columns = self._n, ["time"] + [_mat_name(x) for x in self.names]
        heads = [_column_head(c, n) for c in columns]
        if any(len(h) - 8 + 8 * n >= 2**32 for h in heads):
            raise FormatError(f"{self.path}: {n} points exceed MAT v5's 4 GB a variable; use parquet")
        # names and units (cell arrays) as scipy writes them, after our header
        meta = io.BytesIO()
        savemat(meta, {"names": np.array(self.names, dtype=object),
                       "units": np.array([self.units.get(x, "") for x in self.names], dtype=object)},
                do_compression=False, oned_as="column")
        data_at, pos = [], _MAT_HEADER_BYTES
        for h in heads:
            data_at.append(pos + len(h))
            pos += len(h) + 8 * n
        # each column is contiguous in the file: the spool is read a block of rows at a
        # time and each block's column written at its place (memory: one block)
        with self.path.open("wb") as out, self._spool_path.open("rb") as spool:
            out.write(_mat_header())
            for h, at in zip(heads, data_at):
                out.seek(at - len(h))
                out.write(h)
            block = max(1, _MAT_BLOCK_BYTES // (8 * len(columns)))
            done = 0
            while done < n:
                rows = np.fromfile(spool, dtype=float, count=min(block, n - done) * len(columns))
                rows = rows.reshape(-1, len(columns))
                for j, at in enumerate(data_at):
                    out.seek(at + 8 * done)
                    out.write(np.ascontiguousarray(rows[:, j]).tobytes())
                done += len(rows)
            out.seek(pos)
            out.write(meta.getvalue()[_MAT_HEADER_BYTES:])
        self._spool_path.unlink()
        self.bytes_written = self.path.stat().st_size

    # -- resumable runs (cosim.master.checkpoint): the spool is cut back ---------------
    def checkpoint(self) -> dict:
        """Write the spool out (fsync) and give its length."""
        self._spool.flush()
        os.fsync(self._spool.fileno())
        return {"points": self._n, "bytes": self._spool.tell()}

    @classmethod
    def reopen(cls, path: str | Path, names: Sequence[str], units: Mapping[str, str] | None = None) -> "MatWriter":
        """A writer for the spool of a run to resume, untouched until :meth:`restore`."""
        path = Path(path)
        w = cls(path.with_name(f".{path.name}.{os.getpid()}.scratch"), names, units)
        w._spool.close()
        w._spool_path.unlink()
        w.path, w._spool_path = path, path.with_name(path.name + ".spool")
        return w

    def restore(self, state: dict) -> None:
        n, size = int(state["points"]), int(state["bytes"])
        try:
            f = self._spool_path.open("r+b")
        except OSError as exc:
            raise FormatError(f"{self.path}: cannot resume the recording: {exc.strerror or exc}: "
                              f"{self._spool_path}") from None
        if f.seek(0, os.SEEK_END) < size:
            f.close()
            raise FormatError(f"{self._spool_path}: shorter than the checkpoint's {size} bytes; cannot resume")
        f.truncate(size)
        f.seek(size)
        self._spool, self._n = f, n


def _fsync(path: Path) -> None:
    with open(path, "rb") as f:
        os.fsync(f.fileno())


def reopen_writer(fmt: str, path: str | Path, names: Sequence[str], units: Mapping[str, str] | None = None):
    """The writer of format ``fmt`` for the file of a run to resume from a checkpoint: it
    leaves the file as it is until the checkpoint restores it (``restore(state)``)."""
    suffix_of(fmt)
    cls = {"csv": CsvWriter, "parquet": ParquetWriter, "mat": MatWriter}[fmt]
    return cls.reopen(path, names, units)


_MAT_HEADER_BYTES = 128
_MAT_BLOCK_BYTES = 8 << 20  # spool read per block at close


def _mat_header() -> bytes:
    """MAT v5's 128-byte header: text, no subsystem data, version 0x0100, little-endian
    (fixed text, no date: the same run gives the same bytes)."""
    text = b"MATLAB 5.0 MAT-file, written by cosim".ljust(116, b" ")
    return text + b"\0" * 8 + struct.pack("<H", 0x0100) + b"IM"


def _column_head(name: str, n: int) -> bytes:
    """The bytes of an n x 1 double matrix element up to its data (MAT v5: miMATRIX,
    array flags mxDOUBLE_CLASS, dimensions, name, miDOUBLE tag)."""
    raw = name.encode("ascii")
    if len(raw) <= 4:  # the small data element form
        named = struct.pack("<HH", 1, len(raw)) + raw.ljust(4, b"\0")
    else:
        named = struct.pack("<II", 1, len(raw)) + raw + b"\0" * (-len(raw) % 8)
    body = (struct.pack("<IIII", 6, 8, 6, 0) + struct.pack("<IIii", 5, 8, n, 1) + named
            + struct.pack("<II", 9, 8 * n))
    return struct.pack("<II", 14, len(body) + 8 * n) + body


def open_writer(fmt: str, path: str | Path, names: Sequence[str], units: Mapping[str, str] | None = None):
    """The writer of format ``fmt`` on ``path`` (``FormatError`` for an unknown one)."""
    suffix_of(fmt)
    cls = {"csv": CsvWriter, "parquet": ParquetWriter, "mat": MatWriter}[fmt]
    return cls(path, names, units)
