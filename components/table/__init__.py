"""A log played as outputs: ``y_c(t) = column_c(t - offset)`` (see readme.md).

No inputs, no state, no parameters: time enters through ``t``. Each column is a CasADi
``linear`` interpolant over the log's time (SX graphs call it, so the fused engine and
its gradients go through), or ``hold``: the linear interpolant of the sample index,
floored, then the linear interpolant over the index at that integer, which is the sample
itself (weights 1 and 0). Outside the log's range the time is clamped (``hold``); with
``outside: error`` the status fails, naming the range.

The samples are data, not code (:class:`~cosim.component.ComponentData`): the
in-process functions carry them as interpolant constants, the FMU's functions take them
as parameters loaded from ``resources/table_data.bin`` at instantiation. Both are made by
:func:`_functions` from the same arrays.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import casadi as ca
import numpy as np

from cosim.component import Component, ComponentData, Variable
from cosim.logs import INTERPOLATIONS, OUTSIDE, Log, LogError, read_log
from cosim.options import OptionsError, parse_options

__all__ = ["TableOptions", "TableOptionsError", "component", "RESOURCE", "data_layout"]

RESOURCE = "table_data.bin"
_LOOKUP = {"lookup_mode": ["binary"]}  # the same search for both forms (and Log.at)


class TableOptionsError(OptionsError):
    """An unknown or invalid option of the table component (names the key and the file)."""


@dataclass(frozen=True)
class TableOptions:
    """``file`` (.csv, .parquet, .mat), ``time`` its time column, ``columns`` the outputs
    (default: all but the time), ``interpolation`` linear | hold or a mapping column ->
    either, ``outside`` hold | error, ``offset`` (s): y(t) = column(t - offset),
    ``units`` (column -> unit), ``variable`` and ``rows`` (MAT matrix)."""

    file: Any = None
    time: str = "time"
    columns: Any = None
    interpolation: Any = "linear"
    outside: str = "hold"
    offset: "float | int" = 0.0
    units: Any = None
    variable: Any = None
    rows: Any = None


def _options(options: Mapping[str, Any]) -> TableOptions:
    o = parse_options(TableOptions, "table", options, error=TableOptionsError)
    if not isinstance(o.file, (str, Path)) or not str(o.file):
        raise TableOptionsError("component 'table': option file (the log's path) is required")
    if o.outside not in OUTSIDE:
        raise TableOptionsError(f"component 'table': option outside must be one of "
                                f"{', '.join(OUTSIDE)}, got {o.outside!r}")
    if isinstance(o.offset, bool) or not isinstance(o.offset, (int, float)) or not math.isfinite(o.offset):
        raise TableOptionsError(f"component 'table': option offset must be a finite number (s), got {o.offset!r}")
    if o.columns is not None and (isinstance(o.columns, str) or not all(isinstance(c, str) for c in o.columns)):
        raise TableOptionsError(f"component 'table': option columns must be a list of names, got {o.columns!r}")
    if o.units is not None and not isinstance(o.units, Mapping):
        raise TableOptionsError(f"component 'table': option units must map columns to units, got {o.units!r}")
    return o


def _modes(o: TableOptions, log: Log) -> dict[str, str]:
    """Interpolation of each column."""
    given = o.interpolation
    if isinstance(given, str):
        given = {c: given for c in log.columns}
    elif isinstance(given, Mapping):
        extra = [c for c in given if c not in log.columns]
        if extra:
            raise TableOptionsError(f"component 'table' ({log.source}): option interpolation names "
                                    f"{extra[0]!r}, not an output; outputs: {', '.join(log.columns)}")
        given = {c: given.get(c, "linear") for c in log.columns}
    else:
        raise TableOptionsError(f"component 'table': option interpolation must be linear, hold "
                                f"or a mapping column -> either, got {given!r}")
    for c, m in given.items():
        if m not in INTERPOLATIONS:
            raise TableOptionsError(f"component 'table' ({log.source}): interpolation of {c!r} must be "
                                    f"one of {', '.join(INTERPOLATIONS)}, got {m!r}")
    return given


def data_layout(log: Log, modes: Mapping[str, str]) -> tuple[np.ndarray, list[str], list[str]]:
    """The data block ``[time; 0..N-1; linear columns; hold columns]`` (each group of
    columns sample-major: the m values of a sample together, as CasADi's interpolant
    takes them) and the names of the linear and the hold columns, in that order."""
    lin = [c for c in log.columns if modes[c] == "linear"]
    hold = [c for c in log.columns if modes[c] == "hold"]
    n = len(log.time)
    parts = [log.time, np.arange(n, dtype=float)]
    for group in (lin, hold):
        if group:
            parts.append(np.column_stack([log.columns[c] for c in group]).ravel())
    return np.concatenate(parts), lin, hold


def _functions(n: int, lin: list[str], hold: list[str], order: list[str], d, offset: float,
               outside: str, name: str):
    """(initial_state, step, output, status) of the table; ``d`` is the data block, a
    numpy array (built into the interpolants) or an SX symbol (the FMU's parameters)."""
    parametric = not isinstance(d, np.ndarray)
    t, h = ca.SX.sym("t"), ca.SX.sym("h")
    x, u = ca.SX.sym("x", 0), ca.SX.sym("u", 0)
    p = d if parametric else ca.SX.sym("p", 0)
    time, index = d[0:n], d[n:2 * n]
    start = 2 * n

    def lookup(tag: str, grid, m: int):
        """x -> the m values of the next block of d interpolated over ``grid``."""
        nonlocal start
        values = d[start:start + n * m]
        start += n * m
        if parametric:
            f = ca.interpolant(f"{name}_{tag}", "linear", [n], m, _LOOKUP)
            return lambda xi: f(xi, grid, values)
        f = ca.interpolant(f"{name}_{tag}", "linear", [np.asarray(grid)], np.asarray(values), _LOOKUP)
        return f

    t0, t1 = time[0], time[n - 1]
    te = t - offset
    tc = ca.fmin(ca.fmax(te, t0), t1)
    y = {}
    if lin:
        vals = lookup("linear", time, len(lin))(tc)
        y.update({c: vals[i] for i, c in enumerate(lin)})
    if hold:
        idx = (ca.interpolant(f"{name}_index", "linear", [n], 1, _LOOKUP)(tc, time, index) if parametric
               else ca.interpolant(f"{name}_index", "linear", [np.asarray(time)], np.asarray(index), _LOOKUP)(tc))
        vals = lookup("hold", index, len(hold))(ca.floor(idx))
        y.update({c: vals[i] for i, c in enumerate(hold)})
    out = ca.vertcat(*[y[c] for c in order])
    code = ca.SX(0) if outside == "hold" else ca.if_else(ca.logic_and(te >= t0, te <= t1), 0, 1)
    args = ["t", "x", "u", "p"]
    return (ca.Function(f"{name}_initial_state", [p], [ca.SX(0, 1)], ["p"], ["x0"]),
            ca.Function(f"{name}_step", [t, x, u, p, h], [x], args + ["h"], ["x_next"]),
            ca.Function(f"{name}_output", [t, x, u, p], [out], args, ["y"]),
            ca.Function(f"{name}_status", [t, x, u, p], [code], args, ["code"]))


def component(**options) -> Component:
    """The table playing ``options['file']`` (see :class:`TableOptions`)."""
    o = _options(options)
    try:
        log = read_log(o.file, time=o.time, columns=o.columns, rows=o.rows, variable=o.variable,
                       units=o.units)
    except LogError as exc:
        raise TableOptionsError(f"component 'table': {exc}") from None
    names = list(log.columns)
    if not names:
        raise TableOptionsError(f"component 'table': {log.source} has no column besides the time {o.time!r}")
    bad = [c for c in names if not c.isidentifier()]
    if bad:
        raise TableOptionsError(f"component 'table': column {bad[0]!r} of {log.source} is not an identifier, "
                                "so it cannot be an output; rename it in the file or leave it out with 'columns'")
    if o.time in names:
        raise TableOptionsError(f"component 'table': the time column {o.time!r} cannot be an output")
    for c in names:  # an output drives something: a gap in it has no value to give
        gaps = np.flatnonzero(np.isnan(log.columns[c]))
        if gaps.size:
            raise TableOptionsError(f"component 'table': column {c!r} of {log.source} is NaN at "
                                    f"t={float(log.time[gaps[0]])!r} s; an output cannot have gaps "
                                    "(fill them, or leave the column out with 'columns')")
        if not np.all(np.isfinite(log.columns[c])):
            k = int(np.flatnonzero(~np.isfinite(log.columns[c]))[0])
            raise TableOptionsError(f"component 'table': column {c!r} of {log.source} is "
                                    f"{log.columns[c][k]} at t={float(log.time[k])!r} s")
    modes = _modes(o, log)
    data, lin, hold = data_layout(log, modes)
    n = len(log.time)
    offset = float(o.offset)
    built = _functions(n, lin, hold, names, data, offset, o.outside, "table")
    parametric = _functions(n, lin, hold, names, ca.SX.sym("p", data.size), offset, o.outside, "table")
    t0, t1 = log.time_range
    shifted = f" (offset {offset!r} s: [{t0 + offset!r}, {t1 + offset!r}] s of the run)" if offset else ""
    messages = ((f"time outside the range [{t0!r}, {t1!r}] s of the log {log.source}{shifted}",)
                if o.outside == "error" else ())
    slots = ("initial_state", "step", "output", "status")
    return Component(
        name="table",
        description=f"the log {log.source} played as outputs",
        inputs=(),
        outputs=tuple(Variable(c, float(log.columns[c][0]), log.units.get(c, ""),
                               f"column {c} of {Path(log.source).name} ({modes[c]})") for c in names),
        parameters=(),
        states=(),
        **dict(zip(slots, built)),
        status_messages=messages,
        max_step=1.0,
        data=ComponentData(RESOURCE, tuple(float(v) for v in data), tuple(zip(slots, parametric))),
    )
