"""Recorded signals as CSV: a ``time`` column (s) then one column per signal.

Values are written with 17 significant digits (round-trip exact), so the same run gives
the same bytes and a read file gives back the recorded doubles.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from cosim.master import Recording

__all__ = ["write_csv", "read_csv"]


def write_csv(recording: Recording, path: str | Path) -> Path:
    """Write ``recording`` to ``path`` (header ``time,unit.var,...``)."""
    path = Path(path)
    table = np.column_stack([recording.time, recording.values])
    header = ",".join(("time",) + tuple(recording.names)) + "\n"
    row = ",".join(["%.17g"] * table.shape[1]) + "\n"
    # one formatting call for the whole table: the bytes np.savetxt(fmt="%.17g") writes,
    # about 5x faster
    path.write_text(header + (row * table.shape[0]) % tuple(table.ravel().tolist()), encoding="utf-8")
    return path


def read_csv(path: str | Path) -> tuple[tuple[str, ...], np.ndarray]:
    """(column names including ``time``, values (n, columns)) of a file from :func:`write_csv`."""
    path = Path(path)
    with path.open(encoding="utf-8") as f:
        names = tuple(f.readline().strip().split(","))
        data = np.loadtxt(f, delimiter=",", ndmin=2)
    return names, data.reshape(-1, len(names))
