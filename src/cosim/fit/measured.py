"""Measured data of one experiment: the log's compared columns at the communication points.

:func:`read_columns` reads the time column and the named columns of a log
(:func:`cosim.logs.read_log`: CSV, Parquet, MAT). :func:`aligned` samples a column at
the communication points ``t_k`` inside the experiment's window and the log's time range, linearly interpolated; points whose
value is NaN (a gap in the log, or next to one) are dropped, not an error, since a
compared signal is only read, never fed to the model.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from cosim.logs import LogError, read_log
from cosim.scenario.located import Problem, ScenarioError, Where

__all__ = ["Measured", "read_columns", "aligned"]


@dataclass(frozen=True)
class Measured:
    """One compared signal: ``index`` into the communication points, measured ``values``
    there, and the ``noise`` that divides the residual."""

    signal: str
    column: str
    index: np.ndarray
    values: np.ndarray
    noise: float


def read_columns(path: Path, time: str, columns: Sequence[str], where: Where) -> tuple[np.ndarray, dict]:
    """``(time, {column: values})`` of the log at ``path``; one-line :class:`ScenarioError`
    at ``where`` (the experiment's ``log:`` key) when it cannot be read or lacks a column."""
    names = list(dict.fromkeys([time, *columns]))
    if not path.is_file():
        raise ScenarioError(Problem(where, f"log {path} not found"))
    try:
        log = read_log(path, time=time, columns=[c for c in names if c != time])
    except LogError as exc:  # names the file, the column and what the file has
        raise ScenarioError(Problem(where, str(exc).splitlines()[0])) from None
    cols = {time: np.asarray(log.time, dtype=float)}
    cols.update({c: np.asarray(log.columns[c], dtype=float) for c in names if c != time})
    t = cols[time]
    if t.size < 2 or not np.all(np.isfinite(t)) or not np.all(np.diff(t) > 0):
        raise ScenarioError(Problem(where, f"log {path.name}: the time column {time!r} must hold at least "
                                           f"two finite, increasing values"))
    return t, {c: cols[c] for c in columns}


def aligned(times: np.ndarray, log_time: np.ndarray, log_values: Mapping[str, np.ndarray],
            compare: Sequence, start: float | None, stop: float | None) -> list[Measured]:
    """One :class:`Measured` per ``compare`` entry (:class:`~cosim.scenario.schema.FitSignal`):
    the points of ``times`` in the window and the log's range, measured value interpolated,
    NaN points dropped."""
    lo = log_time[0] if start is None else max(start, log_time[0])
    hi = log_time[-1] if stop is None else min(stop, log_time[-1])
    eps = 1e-9 * max(1.0, abs(hi))
    inside = np.flatnonzero((times >= lo - eps) & (times <= hi + eps))
    out = []
    for s in compare:
        y = np.interp(times[inside], log_time, log_values[s.column])
        keep = np.isfinite(y)
        out.append(Measured(s.signal, s.column, inside[keep], y[keep], s.noise))
    return out
