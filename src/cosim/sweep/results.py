"""The results of a sweep on disk: ``runs.parquet`` and ``bands.parquet``, always whole.

``runs.parquet``: one row per run, columns ``run_id``, ``variant``, ``sample``,
``status`` (ok or failed), ``message``, ``end_time`` (s), each swept parameter
(``unit.parameter``) and every metric (NaN for a failed run). ``bands.parquet``:
``run_id`` and one list column per band (the series at every stride-th point; see
:mod:`cosim.sweep.tasks`).

:meth:`ResultsStore.flush` writes each file to a temporary name in the same folder and
renames it over the old one (``os.replace``, atomic on POSIX), bands first: a kill at
any moment leaves the previous or the new whole file, and every run in ``runs.parquet``
has its bands (failed runs have none). Ctrl-C during a flush waits for both files
(:func:`~cosim.report.atomic.deferred_interrupts`). Rows are sorted by variant and sample, so the
bytes of the table do not depend on the order in which results arrived.

A run that was lost with its worker (message starting with :data:`LOST`) is not
counted as done: a rerun tries it again.
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Iterable, Sequence

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from cosim.errors import CosimError
from cosim.report.atomic import deferred_interrupts
from cosim.sweep.design import Run
from cosim.sweep.tasks import RunResult

__all__ = ["ResultsStore", "ResultsError", "LOST", "RUNS_FILE", "BANDS_FILE", "read_rows"]

RUNS_FILE, BANDS_FILE = "runs.parquet", "bands.parquet"
LOST = "lost with its worker"
_FIXED = ("run_id", "variant", "sample", "status", "message", "end_time")


class ResultsError(CosimError, ValueError):
    """A results folder that holds another sweep's table."""


def read_rows(path: Path) -> list[dict]:
    return pq.read_table(path).to_pylist() if path.is_file() else []


class ResultsStore:
    """The rows of one sweep: those found in ``folder`` and those added since."""

    def __init__(self, folder: Path, parameters: Sequence[str], metrics: Sequence[str],
                 bands: Sequence[str], variant_order: Sequence[str]) -> None:
        self.folder = Path(folder)
        self.columns = (*_FIXED, *parameters, *metrics)
        clash = set(parameters) & set(metrics) | set(_FIXED) & (set(parameters) | set(metrics))
        if clash:
            raise ResultsError(f"column name used twice: {sorted(clash)[0]}")
        self.parameters, self.metrics, self.bands = tuple(parameters), tuple(metrics), tuple(bands)
        self._order = {v: i for i, v in enumerate(variant_order)}
        self.rows: dict[str, dict] = {}
        self.band_rows: dict[str, dict] = {}
        self._dirty = False
        old = read_rows(self.folder / RUNS_FILE)
        if old and tuple(old[0]) != self.columns:
            raise ResultsError(
                f"{self.folder / RUNS_FILE} holds another sweep (columns {', '.join(old[0])}); "
                "use another --out or remove it")
        self.rows = {r["run_id"]: r for r in old}
        self.band_rows = {r["run_id"]: r for r in read_rows(self.folder / BANDS_FILE) if r["run_id"] in self.rows}

    def done(self) -> set[str]:
        """Run ids with a result (lost runs excluded: they are tried again)."""
        return {i for i, r in self.rows.items() if not r["message"].startswith(LOST)}

    def add(self, run: Run, result: RunResult) -> None:
        row = {"run_id": run.run_id, "variant": run.variant, "sample": run.sample,
               "status": result.status, "message": result.message, "end_time": result.end_time}
        row.update(run.values)
        row.update({m: float(result.metrics.get(m, math.nan)) for m in self.metrics})
        self.rows[run.run_id] = row
        if result.bands:
            self.band_rows[run.run_id] = {"run_id": run.run_id,
                                          **{b: result.bands[b].tolist() for b in self.bands}}
        else:
            self.band_rows.pop(run.run_id, None)
        self._dirty = True

    def rows_of(self, runs: Iterable[Run]) -> list[dict]:
        """The rows of ``runs`` that have results, in design order."""
        return [self.rows[r.run_id] for r in runs if r.run_id in self.rows]

    def _sorted(self) -> list[dict]:
        return sorted(self.rows.values(),
                      key=lambda r: (self._order.get(r["variant"], len(self._order)), r["variant"], r["sample"], r["run_id"]))

    def flush(self) -> None:
        """Write both files whole (see the module docstring); nothing when unchanged."""
        if not self._dirty:
            return
        self.folder.mkdir(parents=True, exist_ok=True)
        rows = self._sorted()
        bands = [self.band_rows[r["run_id"]] for r in rows if r["run_id"] in self.band_rows]
        band_schema = pa.schema([("run_id", pa.string())] + [(b, pa.list_(pa.float32())) for b in self.bands])
        with deferred_interrupts():  # a Ctrl-C meanwhile waits for both files
            _write_atomic(pa.Table.from_pylist(bands, schema=band_schema), self.folder / BANDS_FILE)
            _write_atomic(pa.Table.from_pylist(rows, schema=self._schema()), self.folder / RUNS_FILE)
            self._dirty = False

    def _schema(self) -> pa.Schema:
        types = {"run_id": pa.string(), "variant": pa.string(), "sample": pa.int64(),
                 "status": pa.string(), "message": pa.string()}
        return pa.schema([(c, types.get(c, pa.float64())) for c in self.columns])

    def band_series(self, runs: Iterable[Run], band: str) -> dict[str, np.ndarray]:
        """Per variant, the series of ``band`` of its ok runs (runs x points)."""
        out: dict[str, list] = {}
        for r in runs:
            row = self.band_rows.get(r.run_id)
            if row is not None and self.rows[r.run_id]["status"] == "ok":
                out.setdefault(r.variant, []).append(row[band])
        return {v: np.asarray(s, dtype=float) for v, s in out.items()}


def _write_atomic(table: pa.Table, path: Path) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        pq.write_table(table, tmp)
        with open(tmp, "rb") as f:
            os.fsync(f.fileno())
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
