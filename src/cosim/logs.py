"""Measured logs: read and write time series (CSV, Parquet, MAT v5) as one :class:`Log`.

A :class:`Log` is a strictly increasing, finite ``time`` (s) and named columns of the
same length (NaN allowed: a gap), with a unit per column ("" unknown) and the file it
came from, named by every message.

* CSV: a header row of names, each with an optional unit in brackets (``time [s],v1 [V]``,
  what ``cosim run`` writes), or without them an optional second row of units, recognised
  when none of its cells is a number (``s,V,V``); an empty cell is NaN.
* Parquet (pyarrow): one float column per name; units from the field metadata ``unit``.
* MAT v5 (scipy.io): named vector variables (``time`` one of them), or one matrix
  ``variable`` whose rows (QUARC "To File" style: row 0 the time) are named by ``rows``.
  :func:`write_log` stores units in a struct ``cosim_units``, read back by :func:`read_log`.

:meth:`Log.at` interpolates exactly as the ``table`` component's CasADi interpolant does
(the same weights formula), so a table's output and ``Log.at`` agree bit for bit.
"""

from __future__ import annotations

import csv
import math
import os
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cosim.errors import CosimError

__all__ = ["Log", "LogError", "read_log", "write_log", "FORMATS", "INTERPOLATIONS", "OUTSIDE",
           "hold_indices", "linear_weights", "split_header"]

FORMATS = (".csv", ".parquet", ".mat")
INTERPOLATIONS = ("linear", "hold")
OUTSIDE = ("hold", "error")
_MAT_UNITS = "cosim_units"


class LogError(CosimError, ValueError):
    """A log that cannot be read or used: the message names the file, column or row."""


def linear_weights(time: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(left index j, fraction alpha) of each ``t`` on the grid ``time``, as CasADi's
    ``casadi_interpn_weights``: alpha = (t - time[j]) / (time[j+1] - time[j]), j the
    interval holding t (the last one at and beyond the end, the first before the start)."""
    j = np.clip(np.searchsorted(time, t, side="right") - 1, 0, len(time) - 2)
    return j, (t - time[j]) / (time[j + 1] - time[j])


def _linear(values: np.ndarray, j: np.ndarray, alpha: np.ndarray) -> np.ndarray:
    # CasADi's casadi_interpn_interpolate: v0 (1 - a) + v1 a, summed from 0 in that order
    return (0.0 + values[j] * (1 - alpha)) + values[j + 1] * alpha


def hold_indices(time: np.ndarray, t: np.ndarray) -> np.ndarray:
    """The sample index held at each ``t``: floor of the linear interpolant of the
    index 0..N-1 over ``time`` (exact at sample times: alpha is 0 there)."""
    j, alpha = linear_weights(time, t)
    index = np.arange(len(time), dtype=float)
    return np.floor(_linear(index, j, alpha)).astype(int)


@dataclass(frozen=True)
class Log:
    """Samples of named signals at strictly increasing, finite times (s)."""

    time: np.ndarray
    columns: Mapping[str, np.ndarray]
    units: Mapping[str, str]
    source: str

    def column(self, name: str) -> np.ndarray:
        """The values of column ``name``; LogError naming the file and its columns."""
        try:
            return self.columns[name]
        except KeyError:
            raise LogError(f"{self.source}: no column {name!r}; it has "
                           f"{', '.join(self.columns) or 'none'}") from None

    @property
    def time_range(self) -> tuple[float, float]:
        return float(self.time[0]), float(self.time[-1])

    def at(self, name: str, times, interpolation: str = "linear", outside: str = "hold") -> np.ndarray:
        """Column ``name`` at ``times``: ``linear`` between samples or ``hold`` (the last
        sample at or before t); outside the log's range ``hold`` keeps the first/last
        value, ``error`` raises naming the first time outside."""
        values = self.column(name)
        if interpolation not in INTERPOLATIONS:
            raise LogError(f"{self.source}: interpolation {interpolation!r} for {name!r}; "
                           f"give one of {', '.join(INTERPOLATIONS)}")
        if outside not in OUTSIDE:
            raise LogError(f"{self.source}: outside {outside!r}; give one of {', '.join(OUTSIDE)}")
        t = np.asarray(times, dtype=float)
        t0, t1 = self.time_range
        if outside == "error":
            bad = np.flatnonzero(~((t >= t0) & (t <= t1)))
            if bad.size:
                raise LogError(f"{self.source}: t={float(t.ravel()[bad[0]])!r} s is outside the "
                               f"log's time range [{t0!r}, {t1!r}] s")
        tc = np.minimum(np.maximum(t, t0), t1)
        if interpolation == "hold":
            return values[hold_indices(self.time, tc)]
        j, alpha = linear_weights(self.time, tc)
        return _linear(values, j, alpha)


# -- checks ------------------------------------------------------------------------------

def _checked(source: str, time_name: str, data: dict[str, np.ndarray], units: dict[str, str],
             columns: Iterable[str] | None, row_base: int, row_word: str = "row") -> Log:
    """The Log of ``data`` (name -> vector, the time among them), checked."""
    if time_name not in data:
        raise LogError(f"{source}: no time column {time_name!r}; it has {', '.join(data) or 'none'}")
    lengths = {n: len(v) for n, v in data.items()}
    n = lengths[time_name]
    for name, length in lengths.items():
        if length != n:
            raise LogError(f"{source}: column {name!r} has {length} values, the time {time_name!r} has {n}")
    if n < 2:
        raise LogError(f"{source}: {n} sample(s); a log needs at least 2")
    time = np.ascontiguousarray(data[time_name], dtype=float)
    bad = np.flatnonzero(~np.isfinite(time))
    if bad.size:
        raise LogError(f"{source}: time {time_name!r} is {time[bad[0]]} at {row_word} {bad[0] + row_base}")
    back = np.flatnonzero(~(np.diff(time) > 0))
    if back.size:
        k = back[0] + 1
        raise LogError(f"{source}: time {time_name!r} is not strictly increasing at {row_word} "
                       f"{k + row_base} ({time[k]!r} after {time[k - 1]!r})")
    names = [c for c in data if c != time_name] if columns is None else list(columns)
    missing = [c for c in names if c not in data or c == time_name]
    if missing:
        have = [c for c in data if c != time_name]
        raise LogError(f"{source}: no column {missing[0]!r}; it has {', '.join(have) or 'none'}")
    cols = {}
    for c in names:
        v = np.array(data[c], dtype=float)
        v.flags.writeable = False
        cols[c] = v
    time.flags.writeable = False
    return Log(time, cols, {c: units.get(c, "") for c in (time_name, *names)}, source)


def _number(cell: str) -> float | None:
    try:
        return float(cell)
    except ValueError:
        return None


# -- readers -----------------------------------------------------------------------------

def split_header(cell: str) -> tuple[str, str]:
    """``(name, unit)`` of a CSV header cell: ``"plant.q1 [rad]"`` -> ``("plant.q1",
    "rad")`` (as :mod:`cosim.report.csv` writes it); ``"stack.y[2,1]"`` (no space before
    its brackets) -> (itself, ``""``)."""
    cell = cell.strip()
    if cell.endswith("]") and " [" in cell:
        name, unit = cell[:-1].rsplit(" [", 1)
        return name.rstrip(), unit.strip()
    return cell, ""


def _read_csv(path: Path, source: str, time_name: str, columns):
    try:
        with open(path, newline="", encoding="utf-8") as f:
            rows = list(csv.reader(f))
    except UnicodeDecodeError as exc:
        raise LogError(f"{source}: not UTF-8 text ({exc.reason} at byte {exc.start})") from None
    if not rows or not rows[0]:
        raise LogError(f"{source}: empty; a CSV log starts with a header row of names")
    names, header_units = zip(*(split_header(c) for c in rows[0]))
    names = list(names)
    if len(set(names)) != len(names):
        dup = next(n for n in names if names.count(n) > 1)
        raise LogError(f"{source}: column {dup!r} appears twice in the header")
    units = {n: u for n, u in zip(names, header_units) if u}
    first = 1
    if not units and len(rows) > 1 and all(_number(c) is None for c in rows[1]):
        if len(rows[1]) != len(names):
            raise LogError(f"{source}: line 2 (units) has {len(rows[1])} cells, the header {len(names)}")
        units = {n: u.strip() for n, u in zip(names, rows[1])}
        first = 2
    wanted = set(names) if columns is None else {time_name, *columns}
    keep = [i for i, n in enumerate(names) if n in wanted]
    data = {names[i]: np.empty(len(rows) - first) for i in keep}
    for r, row in enumerate(rows[first:]):
        if len(row) != len(names):
            raise LogError(f"{source}: line {r + first + 1} has {len(row)} cells, the header {len(names)}")
        for i in keep:
            cell = row[i].strip()
            v = math.nan if cell == "" else _number(cell)
            if v is None:
                raise LogError(f"{source}: line {r + first + 1}, column {names[i]!r}: {cell!r} is not a number")
            data[names[i]][r] = v
    for c in columns or ():  # listed here: only the columns asked for were read
        if c not in names or c == time_name:
            raise LogError(f"{source}: no column {c!r}; it has "
                           f"{', '.join(n for n in names if n != time_name) or 'none'}")
    return data, units, first + 1, "line"


def _read_parquet(path: Path, source: str, columns):
    import pyarrow.parquet as pq

    try:
        table = pq.read_table(path)
    except Exception as exc:  # pyarrow raises its own ArrowInvalid and OSErrors
        raise LogError(f"{source}: not a readable Parquet file ({exc})") from None
    data, units = {}, {}
    for field, col in zip(table.schema, table.columns):
        try:
            data[field.name] = np.asarray(col.to_numpy(zero_copy_only=False), dtype=float)
        except (TypeError, ValueError):
            if columns is None or field.name in columns:
                raise LogError(f"{source}: column {field.name!r} is {field.type}, not numbers") from None
            continue
        meta = field.metadata or {}
        units[field.name] = meta.get(b"unit", b"").decode("utf-8", "replace")
    return data, units


def _read_mat(path: Path, source: str, variable, rows):
    import scipy.io

    try:
        mat = scipy.io.loadmat(path, squeeze_me=False, struct_as_record=False)
    except Exception as exc:  # scipy raises ValueError, MatReadError, NotImplementedError (v7.3)
        raise LogError(f"{source}: not a readable MAT v5 file ({exc})") from None
    names = [k for k in mat if not k.startswith("__")]
    units: dict[str, str] = {}
    if _MAT_UNITS in mat:
        s = mat[_MAT_UNITS][0, 0]
        units = {f: str(np.asarray(getattr(s, f)).ravel()[0]) if np.asarray(getattr(s, f)).size else ""
                 for f in s._fieldnames}
        names.remove(_MAT_UNITS)
    if variable is None:
        if rows is not None:
            raise LogError(f"{source}: 'rows' names the rows of a matrix: give 'variable' too")
        data = {}
        for k in names:
            a = np.asarray(mat[k])
            if a.dtype.kind not in "fiub" or (a.ndim == 2 and min(a.shape) > 1):
                continue  # not a numeric vector: not a column (listed by nothing)
            data[k] = a.astype(float).ravel()
        return data, units
    if variable not in mat:
        raise LogError(f"{source}: no variable {variable!r}; it has {', '.join(names) or 'none'}")
    a = np.asarray(mat[variable])
    if a.dtype.kind not in "fiub" or a.ndim != 2:
        raise LogError(f"{source}: variable {variable!r} is not a numeric matrix")
    if rows is None:
        raise LogError(f"{source}: variable {variable!r}: give 'rows', the names of its rows "
                       f"(QUARC style: row 0 the time)")
    rows = list(rows)
    if a.shape[0] != len(rows):
        if a.shape[1] == len(rows):
            a = a.T  # samples as rows: the names are of its columns
        else:
            raise LogError(f"{source}: variable {variable!r} is {a.shape[0]}x{a.shape[1]}, "
                           f"but 'rows' names {len(rows)} rows")
    return {r: a[i].astype(float) for i, r in enumerate(rows)}, units


def read_log(path, *, time: str = "time", columns: Iterable[str] | None = None,
             rows: Iterable[str] | None = None, variable: str | None = None,
             units: Mapping[str, str] | None = None) -> Log:
    """The log in ``path`` (.csv, .parquet, .mat by suffix), its time the column ``time``,
    with ``columns`` (default: all but the time); ``units`` adds or overrides units."""
    path = Path(path)
    source = str(path)
    suffix = path.suffix.lower()
    if suffix not in FORMATS:
        raise LogError(f"{source}: unknown log format {path.suffix!r}; give {', '.join(FORMATS)}")
    if not path.is_file():
        raise LogError(f"{source}: no such file")
    columns = None if columns is None else list(columns)
    if suffix != ".mat" and (rows is not None or variable is not None):
        raise LogError(f"{source}: 'rows' and 'variable' apply to MAT files only")
    base, word = 0, "row"
    if suffix == ".csv":
        data, found_units, base, word = _read_csv(path, source, time, columns)
    elif suffix == ".parquet":
        data, found_units = _read_parquet(path, source, columns)
    else:
        data, found_units = _read_mat(path, source, variable, rows)
    unit_map = {**found_units, **dict(units or {})}
    for name, u in (units or {}).items():
        if not isinstance(u, str):
            raise LogError(f"{source}: unit of {name!r} must be a string, got {u!r}")
    return _checked(source, time, data, unit_map, columns, base, word)


# -- writer ------------------------------------------------------------------------------

def _csv_cell(x: float) -> str:
    return "" if math.isnan(x) else float.__repr__(float(x))  # repr: the exact double back


def write_log(path, log: Log, *, time: str = "time") -> None:
    """Write ``log`` to ``path`` (.csv, .parquet, .mat by suffix), replacing it atomically;
    reading it back with :func:`read_log` gives the same values exactly. The time column
    is named ``time`` (also the default name :func:`read_log` looks for)."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in FORMATS:
        raise LogError(f"{path}: unknown log format {path.suffix!r}; give {', '.join(FORMATS)}")
    names = [time, *[c for c in log.columns if c != time]]
    if len(names) != len(log.columns) + 1:
        raise LogError(f"{path}: a column is named {time!r}, like the time")
    values = [np.asarray(log.time, dtype=float)] + [np.asarray(log.columns[c], dtype=float) for c in names[1:]]
    units = [log.units.get(n, "") for n in names]
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp{path.suffix}")
    try:
        if suffix == ".csv":
            with open(tmp, "w", newline="", encoding="utf-8") as f:
                w = csv.writer(f, lineterminator="\n")
                w.writerow(names)
                if any(units):
                    numeric = [u for u in units if _number(u) is not None]
                    if numeric:  # a units row is told from data by holding no number
                        raise LogError(f"{path}: unit {numeric[0]!r} is a number; a CSV units row cannot hold it")
                    w.writerow(units)
                for row in zip(*values):
                    w.writerow([_csv_cell(x) for x in row])
        elif suffix == ".parquet":
            import pyarrow as pa
            import pyarrow.parquet as pq

            fields = [pa.field(n, pa.float64(), metadata={"unit": u} if u else None)
                      for n, u in zip(names, units)]
            pq.write_table(pa.table(values, schema=pa.schema(fields)), tmp)
        else:
            import scipy.io

            bad = [n for n in names if not (n.isidentifier() and n.isascii()) or n == _MAT_UNITS]
            if bad:
                raise LogError(f"{path}: column {bad[0]!r} cannot be a MAT variable name")
            content = {n: v.reshape(-1, 1) for n, v in zip(names, values)}
            content[_MAT_UNITS] = {n: u for n, u in zip(names, units)}
            scipy.io.savemat(tmp, content, format="5")
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
