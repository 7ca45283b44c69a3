"""Recorded signals as CSV: a ``time`` column (s) then one column per signal.

Values are written with 17 significant digits (round-trip exact), so the same run gives
the same bytes and a read file gives back the recorded doubles. Recorded Strings follow
the numbers, each quoted as RFC 4180 does (a quote inside doubled); :func:`read_csv` returns the
numeric columns, :func:`read_text_columns` the String ones.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from cosim.master import Recording

__all__ = ["write_csv", "read_csv", "read_text_columns"]


def write_csv(recording: Recording, path: str | Path) -> Path:
    """Write ``recording`` to ``path`` (header ``time,unit.var,...``)."""
    path = Path(path)
    table = np.column_stack([recording.time, recording.values])
    text_names = tuple(getattr(recording, "text_names", ()))
    header = ",".join(("time",) + tuple(recording.names) + text_names) + "\n"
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


def read_text_columns(path: str | Path) -> dict[str, list[str]]:
    """The String columns of a file from :func:`write_csv` (quoted, after the numbers)."""
    import csv

    with Path(path).open(encoding="utf-8", newline="") as f:
        rows = list(csv.reader(f))
    if len(rows) < 2:
        return {}
    with Path(path).open(encoding="utf-8") as f:
        f.readline()
        raw = f.readline().split(",")
    n_numbers = next((i for i, field in enumerate(raw) if field.startswith('"')), len(raw))
    names = rows[0]
    return {names[i]: [r[i] for r in rows[1:]] for i in range(n_numbers, len(names))}


def read_csv(path: str | Path) -> tuple[tuple[str, ...], np.ndarray]:
    """(column names including ``time``, values (n, columns)) of the numeric columns of a
    file from :func:`write_csv`."""
    path = Path(path)
    texts = read_text_columns(path)
    with path.open(encoding="utf-8") as f:
        names = tuple(f.readline().strip().split(","))
        if texts:  # String columns come last: keep the numeric ones
            names = names[:len(names) - len(texts)]
            data = np.loadtxt(f, delimiter=",", ndmin=2, usecols=range(len(names)))
        else:
            data = np.loadtxt(f, delimiter=",", ndmin=2)
    return names, data.reshape(-1, len(names))
