"""Recorded signals as CSV: a ``time`` column (s) then one column per signal, with units.

The header cell of a column is ``name [unit]`` (``time [s]``, ``plant.q1 [rad]``; a
signal without a unit is its bare name), quoted as RFC 4180 does where it holds a comma
(``"stack.y[2,1] [m]"``). Units ride in the header rather than a second row or a sidecar
file: a second row would make ``pandas.read_csv`` read every column as text, and a
sidecar is lost when one CSV is sent alone. :func:`split_header` reads a cell back (a
name's own brackets, ``y[2,1]``, have no space before them); every reader here and
:func:`cosim.logs.read_log` accept the bracketed and the plain (older) header.

Values are written with 17 significant digits (round-trip exact), so the same run gives
the same bytes and a read file gives back the recorded doubles. Recorded Strings follow
the numbers, each quoted as RFC 4180 does (a quote inside doubled); :func:`read_csv` returns the
numeric columns, :func:`read_text_columns` the String ones, :func:`read_units` the units.
"""

from __future__ import annotations

import csv
from pathlib import Path
from typing import Mapping

import numpy as np

from cosim.logs import split_header
from cosim.master import Recording

__all__ = ["write_csv", "read_csv", "read_text_columns", "read_units", "header_cell", "split_header"]


def header_cell(name: str, unit: str = "") -> str:
    """The header text of one column: ``name [unit]``, or ``name`` without a unit."""
    return f"{name} [{unit}]" if unit else name


def _header_line(cells) -> str:
    return ",".join(_quoted(c) if any(ch in c for ch in ',"\n\r') else c for c in cells) + "\n"


def write_csv(recording: Recording, path: str | Path, units: Mapping[str, str] | None = None) -> Path:
    """Write ``recording`` to ``path`` (header ``time [s],unit.var [its unit],...``;
    ``units``: the unit of each recorded name, missing ones written bare)."""
    path = Path(path)
    units = dict(units or {})
    table = np.column_stack([recording.time, recording.values])
    text_names = tuple(getattr(recording, "text_names", ()))
    header = _header_line([header_cell("time", "s")]
                          + [header_cell(n, units.get(n, "")) for n in (*recording.names, *text_names)])
    row = ",".join(["%.17g"] * table.shape[1]) + "\n"
    # one formatting call for the whole table: the bytes np.savetxt(fmt="%.17g") writes,
    # about 5x faster
    body = (row * table.shape[0]) % tuple(table.ravel().tolist())
    if text_names:
        lines = body.split("\n")
        body = "".join(line + "," + ",".join(_quoted(v) for v in texts) + "\n"
                       for line, texts in zip(lines, recording.text))
    path.write_text(header + body, encoding="utf-8")
    return path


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
