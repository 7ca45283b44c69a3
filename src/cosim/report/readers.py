"""Reading back the recorded signals of a results folder, whatever the format it was written in.

:func:`signals_file` finds a variant's data file (the name ``run.json`` lists under
``output.files``, else ``VARIANT.csv``, ``.parquet`` or ``.mat``, the first found);
:func:`read_signals` reads any of the three formats of :mod:`cosim.report.writers` into
the column names (``time`` first, without units), the values (n, columns), exactly as
recorded, and the unit of each column. String columns exist in CSV only
(:func:`cosim.report.csv.read_text_columns`).
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Mapping

import numpy as np

from cosim.logs import split_header
from cosim.report.csv import read_csv, read_units
from cosim.report.writers import FORMATS

__all__ = ["signals_file", "read_signals"]


def signals_file(folder: str | Path, variant: str, files: Mapping[str, str] | None = None) -> Path | None:
    """The data file of ``variant`` in ``folder`` (``files``: run.json's ``output.files``),
    or None when there is none."""
    folder = Path(folder)
    if files and variant in files:
        return folder / files[variant]
    for fmt in FORMATS:
        path = folder / f"{variant}.{fmt}"
        if path.is_file():
            return path
    return None


def _parquet(path: Path):
    import pyarrow.parquet as pq

    table = pq.read_table(path)
    cells = [split_header(c) for c in table.column_names]
    data = np.column_stack([table.column(i).to_numpy() for i in range(table.num_columns)]) \
        if table.num_rows else np.zeros((0, table.num_columns))
    return tuple(n for n, _ in cells), data.astype(float, copy=False), dict(cells)


def _mat_name(name: str) -> str:
    # the variable name cosim.report.writers.MatWriter gives a signal (tests check the round trip)
    return re.sub(r"[^0-9A-Za-z_]", "_", name)


def _mat(path: Path):
    from scipy.io import loadmat

    mat = loadmat(path, squeeze_me=False)
    text = lambda cells: [str(np.squeeze(c)) if np.size(c) else "" for c in np.ravel(cells)]
    names = text(mat["names"]) if "names" in mat else []
    units = text(mat["units"]) if "units" in mat else [""] * len(names)
    columns = [np.ravel(mat["time"])] + [np.ravel(mat[_mat_name(n)]) for n in names]
    data = np.column_stack(columns).astype(float, copy=False)
    return ("time", *names), data, {"time": "s", **dict(zip(names, units))}


def read_signals(path: str | Path) -> tuple[tuple[str, ...], np.ndarray, dict[str, str]]:
    """(column names, ``time`` first; values (n, columns); ``{column: unit}``) of a data
    file written by ``cosim run`` in any format (by suffix). Raises ValueError for another
    suffix, OSError/ValueError for a file that cannot be read."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".csv":
        names, data = read_csv(path)
        return names, data, read_units(path)
    if suffix == ".parquet":
        return _parquet(path)
    if suffix == ".mat":
        return _mat(path)
    raise ValueError(f"{path}: not a data file of cosim run (suffix {suffix!r}; formats {', '.join(FORMATS)})")
