"""Two results compared signal by signal within the tolerance tube (``cosim compare``).

A result is any of:

* one of our results: ``DIR/VARIANT.csv`` (header ``name [unit]``), ``.parquet``
  (columns ``time [s]``, ``name [unit]``) or ``.mat`` (``time``, one variable per signal,
  ``names``/``units`` mapping them back), or ``DIR::VARIANT`` (whichever of those exists);
  a folder holding one result file is that file;
* a CSV written by fmpy (``"time","a","b"``) or OMSimulator (a ``time`` column);
* a MAT file (Simulink and others): a time vector (``time``, ``t`` or ``tout``) and one
  vector per signal, or a structure with time (``s.time``, ``s.signals.values`` with
  ``s.signals.label``); a struct's signals are named ``s.label`` (``s.1`` unlabelled).

A (the reference) and B are matched by name (``mapping`` renames A's signals to B's);
B is checked at its own times within the time range both cover, A interpolated linearly
there where the grids differ (:attr:`Comparison.resampled` says so). Each signal is one
:func:`cosim.signals.tube.check_tube` with the given tolerance, or its unit's default.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from cosim.errors import CosimError
from cosim.signals.tube import Tolerance, TubeResult, check_tube, default_tolerance

__all__ = ["CompareError", "Result", "Comparison", "load_result", "compare_results"]

_SUFFIXES = (".csv", ".parquet", ".mat")
_MAT_TIMES = ("time", "t", "tout")


class CompareError(CosimError, ValueError):
    """A result that cannot be read or matched (the message names the file or signal)."""


@dataclass(frozen=True)
class Result:
    """Signals at strictly increasing times, with units ("" unknown) and where they came from."""

    time: np.ndarray
    signals: Mapping[str, np.ndarray]
    units: Mapping[str, str]
    source: str


def _split(cell: str) -> tuple[str, str]:
    from cosim.logs import split_header

    return split_header(cell)


def _pick(spec: str) -> Path:
    """The file a result spec names (see the module docstring)."""
    if "::" in spec:
        folder, variant = spec.rsplit("::", 1)
        found = [Path(folder) / f"{variant}{s}" for s in _SUFFIXES if (Path(folder) / f"{variant}{s}").is_file()]
        if not found:
            have = sorted(p.stem for p in Path(folder).glob("*") if p.suffix in _SUFFIXES) if Path(folder).is_dir() else []
            raise CompareError(f"{folder}: no variant {variant!r} (.csv, .parquet or .mat); "
                               f"it has {', '.join(have) or 'none'}")
        return found[0]
    p = Path(spec)
    if p.is_dir():
        files = sorted(f for f in p.iterdir() if f.suffix.lower() in _SUFFIXES)
        if len(files) != 1:
            raise CompareError(f"{p}: a folder of {len(files)} results; pick one: "
                               f"{', '.join(f'{p}::{f.stem}' for f in files) or 'none found'}")
        return files[0]
    if not p.is_file():
        raise CompareError(f"{p}: no such file")
    if p.suffix.lower() not in _SUFFIXES:
        raise CompareError(f"{p}: unknown result format {p.suffix!r}; give .csv, .parquet or .mat")
    return p


def _checked(source: str, time: np.ndarray, signals: dict, units: dict) -> Result:
    time = np.asarray(time, dtype=float).ravel()
    if len(time) < 2:
        raise CompareError(f"{source}: {len(time)} sample(s); a result needs at least 2")
    if not np.all(np.isfinite(time)) or np.any(np.diff(time) <= 0):
        k = int(np.flatnonzero(~(np.diff(time) > 0))[0]) + 1 if np.any(np.diff(time) <= 0) else 0
        raise CompareError(f"{source}: time is not finite and strictly increasing (sample {k})")
    for name, v in signals.items():
        if len(v) != len(time):
            raise CompareError(f"{source}: signal {name!r} has {len(v)} values, the time {len(time)}")
    if not signals:
        raise CompareError(f"{source}: no signals besides the time")
    return Result(time, signals, units, source)


def _read_csv(path: Path) -> Result:
    from cosim.logs import LogError, read_log

    try:
        log = read_log(path, time=_csv_time(path))
    except LogError as exc:
        raise CompareError(str(exc)) from None
    return _checked(str(path), log.time, dict(log.columns), {k: u for k, u in log.units.items() if k in log.columns})


def _csv_time(path: Path) -> str:
    import csv

    with open(path, newline="", encoding="utf-8", errors="replace") as f:
        header = next(csv.reader(f), [])
    names = [_split(c)[0] for c in header]
    for n in names:
        if n.lower() == "time":
            return n
    raise CompareError(f"{path}: no time column; it has {', '.join(names) or 'none'}")


def _read_parquet(path: Path) -> Result:
    import pyarrow.parquet as pq

    try:
        table = pq.read_table(path)
    except Exception as exc:  # pyarrow raises its own ArrowInvalid and OSErrors
        raise CompareError(f"{path}: not a readable Parquet file ({exc})") from None
    time, signals, units = None, {}, {}
    for fld, col in zip(table.schema, table.columns):
        name, unit = _split(fld.name)
        unit = unit or (fld.metadata or {}).get(b"unit", b"").decode("utf-8", "replace")
        try:
            values = np.asarray(col.to_numpy(zero_copy_only=False), dtype=float)
        except (TypeError, ValueError):
            continue  # a text column: not a signal
        if name.lower() == "time" and time is None:
            time = values
        else:
            signals[name], units[name] = values, unit
    if time is None:
        raise CompareError(f"{path}: no time column; it has {', '.join(table.column_names) or 'none'}")
    return _checked(str(path), time, signals, units)


def _texts(a) -> list[str]:
    return [str(np.asarray(x).ravel()[0]) if np.asarray(x).size else "" for x in np.asarray(a, dtype=object).ravel()]


def _read_mat(path: Path) -> Result:
    import scipy.io

    try:
        mat = scipy.io.loadmat(path, squeeze_me=False, struct_as_record=False)
    except Exception as exc:  # scipy raises ValueError, MatReadError, NotImplementedError (v7.3)
        raise CompareError(f"{path}: not a readable MAT v5 file ({exc})") from None
    keys = [k for k in mat if not k.startswith("__")]
    time = next((np.asarray(mat[k], dtype=float).ravel() for k in _MAT_TIMES if k in mat), None)
    signals, units = {}, {}
    ours = {}
    if "names" in mat and np.asarray(mat["names"]).dtype == object:  # cosim's writer: names, units
        names = _texts(mat["names"])
        unit_list = _texts(mat["units"]) if "units" in mat else [""] * len(names)
        ours = {re.sub(r"[^0-9A-Za-z_]", "_", n): (n, u) for n, u in zip(names, unit_list)}
    for k in keys:
        if k in _MAT_TIMES or k in ("names", "units"):
            continue
        a = mat[k]
        if isinstance(a, np.ndarray) and a.dtype == object and a.size == 1 and hasattr(a.ravel()[0], "_fieldnames"):
            s = a.ravel()[0]
            if "time" in s._fieldnames and "signals" in s._fieldnames:  # Simulink structure with time
                t = np.asarray(s.time, dtype=float).ravel()
                time = t if time is None or time.size == 0 else time
                sig = np.asarray(s.signals).ravel()[0]
                vals = np.asarray(sig.values, dtype=float)
                vals = vals.reshape(len(t), -1) if vals.size else vals
                labels = _texts(sig.label) if "label" in sig._fieldnames else []
                for j in range(vals.shape[1]):
                    label = labels[j] if j < len(labels) and labels[j] else str(j + 1)
                    signals[f"{k}.{label}"] = vals[:, j]
            continue
        arr = np.asarray(a)
        if arr.dtype.kind not in "fiub" or (arr.ndim == 2 and min(arr.shape) > 1):
            continue  # not a numeric vector
        name, unit = ours.get(k, (k, ""))
        signals[name], units[name] = arr.astype(float).ravel(), unit
    if time is None:
        raise CompareError(f"{path}: no time vector ({', '.join(_MAT_TIMES)}, or a structure with time); "
                           f"it has {', '.join(keys) or 'none'}")
    return _checked(str(path), time, signals, units)


def load_result(spec: str | Path) -> Result:
    """The :class:`Result` a spec names (a file, ``DIR::VARIANT``, a one-result folder)."""
    path = _pick(str(spec))
    suffix = path.suffix.lower()
    if suffix == ".csv":
        return _read_csv(path)
    if suffix == ".parquet":
        return _read_parquet(path)
    return _read_mat(path)


@dataclass(frozen=True)
class Comparison:
    """Every signal compared (``results``, in A's order), the names only one side has,
    and how the times were taken (``resampled``: A interpolated at B's times)."""

    results: tuple[TubeResult, ...]
    units: Mapping[str, str]
    only_a: tuple[str, ...]
    only_b: tuple[str, ...]
    resampled: bool
    time_range: tuple[float, float]
    points: int
    mapping: Mapping[str, str] = field(default_factory=dict)

    @property
    def passed(self) -> bool:
        return all(r.passed for r in self.results)


def compare_results(a: Result, b: Result, signals: Sequence[str] = (), mapping: Mapping[str, str] | None = None,
                    tolerance: Mapping[str, float] | None = None) -> Comparison:
    """Compare ``b`` against ``a`` (see the module docstring). ``signals``: A's names to
    compare (default: every one both have); ``mapping``: A's name -> B's name;
    ``tolerance``: ``abs``/``rel``/``time`` replacing each unit's default."""
    mapping = dict(mapping or {})
    for name_a, name_b in mapping.items():
        if name_a not in a.signals:
            raise CompareError(f"{a.source}: --map {name_a}={name_b}: no signal {name_a!r} in A")
        if name_b not in b.signals:
            raise CompareError(f"{b.source}: --map {name_a}={name_b}: no signal {name_b!r} in B")
    to_b = {n: mapping.get(n, n) for n in a.signals}
    if signals:
        for n in signals:
            if n not in a.signals:
                raise CompareError(f"{a.source}: no signal {n!r}; it has {', '.join(a.signals)}")
            if to_b[n] not in b.signals:
                raise CompareError(f"{b.source}: no signal {to_b[n]!r} (for {n!r} of A); it has {', '.join(b.signals)}")
        chosen = list(signals)
    else:
        chosen = [n for n in a.signals if to_b[n] in b.signals]
        if not chosen:
            raise CompareError(f"{a.source} and {b.source} have no signal in common (A: {', '.join(a.signals)}; "
                               f"B: {', '.join(b.signals)}); map names with --map A_NAME=B_NAME")
    t0, t1 = max(a.time[0], b.time[0]), min(a.time[-1], b.time[-1])
    if not t0 < t1:
        raise CompareError(f"{a.source} ([{a.time[0]:g}, {a.time[-1]:g}] s) and {b.source} "
                           f"([{b.time[0]:g}, {b.time[-1]:g}] s) share no time range")
    inside = (b.time >= t0) & (b.time <= t1)
    t = b.time[inside]
    same_grid = len(a.time) == len(b.time) and np.array_equal(a.time, b.time)
    results, units = [], {}
    for n in chosen:
        unit = a.units.get(n) or b.units.get(to_b[n], "")
        tol = default_tolerance(unit).replace(**dict(tolerance or {}))
        results.append(check_tube(n if to_b[n] == n else f"{n}={to_b[n]}", t, b.signals[to_b[n]][inside],
                                  a.time, a.signals[n], tol))
        units[results[-1].name] = unit
    matched = set(to_b.values()) & set(b.signals)  # only_a/only_b: no counterpart (not: not chosen)
    return Comparison(tuple(results), units, tuple(n for n in a.signals if to_b[n] not in b.signals),
                      tuple(n for n in b.signals if n not in matched), not same_grid, (float(t0), float(t1)),
                      len(t), mapping)
