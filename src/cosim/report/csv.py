"""Recorded signals as CSV: a ``time`` column (s) then one column per signal, with units.

The header cell of a column is ``name [unit]`` (``time [s]``, ``plant.q1 [rad]``; a
signal without a unit is its bare name), quoted as RFC 4180 does where it holds a comma
(``"stack.y[2,1] [m]"``). Units ride in the header rather than a second row or a sidecar
file: a second row would make ``pandas.read_csv`` read every column as text, and a
sidecar is lost when one CSV is sent alone. :func:`split_header` reads a cell back (a
name's own brackets, ``y[2,1]``, have no space before them); every reader here and
:func:`cosim.logs.read_log` accept the bracketed and the plain (older) header.

Values are written as the shortest text that reads back as the same double (Arrow's C++
formatter, vectorised: about 6x faster per row than ``%.17g``), so the same run gives the
same bytes and a read file gives back the recorded doubles (``nan``, ``inf``, ``-0``
included). :class:`CsvWriter` writes a run chunk by chunk as it goes (a streamed run). Recorded Strings follow
the numbers, each quoted as RFC 4180 does (a quote inside doubled); :func:`read_csv` returns the
numeric columns, :func:`read_text_columns` the String ones, :func:`read_units` the units.
"""

from __future__ import annotations

import csv
import os
from pathlib import Path
from typing import Mapping

import numpy as np

from cosim.errors import CosimError
from cosim.logs import split_header
from cosim.master import Recording

__all__ = ["write_csv", "CsvWriter", "CsvResumeError", "format_rows", "read_csv", "read_text_columns", "read_units", "header_cell", "split_header"]


class CsvResumeError(CosimError, ValueError):
    """A recording that cannot be continued from a checkpoint (names the file)."""


def header_cell(name: str, unit: str = "") -> str:
    """The header text of one column: ``name [unit]``, or ``name`` without a unit."""
    return f"{name} [{unit}]" if unit else name


def _header_line(cells) -> str:
    return ",".join(_quoted(c) if any(ch in c for ch in ',"\n\r') else c for c in cells) + "\n"


def format_rows(time: np.ndarray, values: np.ndarray) -> bytes:
    """The CSV lines (UTF-8) of the points ``time`` (r,) and ``values`` (r, m): shortest
    round-trip text of every double, one line a point."""
    import pyarrow as pa
    import pyarrow.csv as pacsv

    from cosim.report.arrow import float64_column

    values = np.asarray(values, dtype=float).reshape(len(time), -1)
    cols = [float64_column(time)] + [float64_column(values[:, j]) for j in range(values.shape[1])]
    table = pa.Table.from_arrays(cols, names=[str(i) for i in range(len(cols))])
    sink = pa.BufferOutputStream()
    pacsv.write_csv(table, sink, pacsv.WriteOptions(include_header=False, quoting_style="none"))
    return sink.getvalue().to_pybytes()


def _header_of(names, units: Mapping[str, str]) -> str:
    return _header_line([header_cell("time", "s")] + [header_cell(n, units.get(n, "")) for n in names])


def write_csv(recording: Recording, path: str | Path, units: Mapping[str, str] | None = None) -> Path:
    """Write ``recording`` to ``path`` (header ``time [s],unit.var [its unit],...``;
    ``units``: the unit of each recorded name, missing ones written bare)."""
    path = Path(path)
    units = dict(units or {})
    text_names = tuple(getattr(recording, "text_names", ()))
    header = _header_of((*recording.names, *text_names), units).encode("utf-8")
    body = format_rows(recording.time, recording.values) if len(recording.time) else b""
    if text_names:
        lines = body.decode("utf-8").split("\n")
        body = "".join(line + "," + ",".join(_quoted(v) for v in texts) + "\n"
                       for line, texts in zip(lines, recording.text)).encode("utf-8")
    path.write_bytes(header + body)
    return path


class CsvWriter:
    """A :class:`~cosim.master.recording.Sink` writing the file of :func:`write_csv`
    (numeric columns) chunk by chunk: points are formatted every ``rows`` points, so
    memory stays at one such block."""

    suffix = ".csv"

    def __init__(self, path: str | Path, names, units: Mapping[str, str] | None = None,
                 rows: int = 16384) -> None:
        self.path = Path(path)
        self._f = self.path.open("wb")
        self._f.write(_header_of(tuple(names), dict(units or {})).encode("utf-8"))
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
        if self._n:
            self._f.write(format_rows(np.concatenate(self._t), np.concatenate(self._v)))
            self._t, self._v, self._n = [], [], 0

    def close(self) -> None:
        if not self._f.closed:
            self._flush()
            self._f.close()
            self.bytes_written = self.path.stat().st_size

    # -- resumable runs (cosim.master.checkpoint) ----------------------------------------
    def checkpoint(self) -> dict:
        """Write out every point so far (fsync) and give the file's length."""
        self._flush()
        self._f.flush()
        os.fsync(self._f.fileno())
        return {"bytes": self._f.tell()}

    @classmethod
    def reopen(cls, path: str | Path, names, units: Mapping[str, str] | None = None) -> "CsvWriter":
        """A writer for the existing file ``path`` of a run to resume, untouched until
        :meth:`restore`; the header it would write is checked against the file's there."""
        path = Path(path)
        scratch = path.with_name(f".{path.name}.{os.getpid()}.header")
        w = cls(scratch, names, units)  # every field as a new writer's; the header on scratch
        w._f.close()
        w._header_bytes = scratch.read_bytes()
        scratch.unlink()
        w.path = path
        return w

    def restore(self, state: dict) -> None:
        """Cut the file back to the checkpoint's length and append from there."""
        n = int(state["bytes"])
        header = getattr(self, "_header_bytes", None)
        try:
            f = self.path.open("r+b")
        except OSError as exc:
            raise CsvResumeError(f"{self.path}: cannot resume the recording: {exc.strerror or exc}") from None
        if header is not None and f.read(len(header)) != header:
            f.close()
            raise CsvResumeError(f"{self.path}: its header is not this run's columns; cannot resume into it")
        size = f.seek(0, os.SEEK_END)
        if size < n:
            f.close()
            raise CsvResumeError(f"{self.path}: {size} bytes, the checkpoint needs {n}; the file was cut")
        f.truncate(n)
        f.seek(n)
        if not self._f.closed:
            self._f.close()
        self._f = f


def _quoted(text: str) -> str:
    return '"' + text.replace('"', '""') + '"'


def _header(path: Path) -> list[tuple[str, str]]:
    with path.open(encoding="utf-8", newline="") as f:
        first = next(csv.reader(f), [])
    return [split_header(c) for c in first]


def read_units(path: str | Path) -> dict[str, str]:
    """``{column: unit}`` from the header of a file from :func:`write_csv` (``""``
    for a column written without one, and for every column of an older file)."""
    return dict(_header(Path(path)))


def read_text_columns(path: str | Path) -> dict[str, list[str]]:
    """The String columns of a file from :func:`write_csv` (quoted, after the numbers)."""
    with Path(path).open(encoding="utf-8", newline="") as f:
        rows = list(csv.reader(f))
    if len(rows) < 2:
        return {}
    with Path(path).open(encoding="utf-8") as f:
        f.readline()  # the header: one line (a name holds no line break)
        raw = f.readline().split(",")  # the first data line as written: Strings start with a quote
    n_numbers = next((i for i, field in enumerate(raw) if field.startswith('"')), len(raw))
    names = [split_header(c)[0] for c in rows[0]]
    return {names[i]: [r[i] for r in rows[1:]] for i in range(n_numbers, len(names))}


def read_csv(path: str | Path) -> tuple[tuple[str, ...], np.ndarray]:
    """(column names including ``time``, without units, and values (n, columns)) of the
    numeric columns of a file from :func:`write_csv`."""
    path = Path(path)
    texts = read_text_columns(path)
    names = tuple(n for n, _ in _header(path))
    with path.open(encoding="utf-8") as f:
        f.readline()
        if texts:  # String columns come last: keep the numeric ones
            names = names[:len(names) - len(texts)]
            data = np.loadtxt(f, delimiter=",", ndmin=2, usecols=range(len(names)))
        else:
            data = np.loadtxt(f, delimiter=",", ndmin=2)
    return names, data.reshape(-1, len(names))
