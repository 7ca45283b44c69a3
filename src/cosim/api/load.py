"""``cosim.load_results(DIR)``: a results folder written by ``cosim run`` (or
``cosim.run(..., out=DIR)``) read back into :class:`~cosim.api.results.Results`, equal
to what the run returned (the layout: :mod:`cosim.report.folder`).

Signal units come from ``run.json``; a folder from before it recorded them takes them from
the CSV headers (``name [unit]``), and reads with empty units where those have none. The
data files may be CSV, Parquet or MAT (``cosim run --format``; run.json names them,
:mod:`cosim.report.readers` reads them); String columns exist in CSV only.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

from cosim.api.results import Results, results_from_documents
from cosim.errors import CosimError
from cosim.report.csv import read_text_columns
from cosim.report.readers import read_signals, signals_file

__all__ = ["load_results", "ResultsFolderError"]


class ResultsFolderError(CosimError, FileNotFoundError):
    """A results folder, or a file in it, that is missing or unreadable (the message names it)."""


def _json(path: Path) -> dict:
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ResultsFolderError(f"{path}: missing (a results folder of cosim run holds run.json, "
                                 f"metrics.json and one CSV per variant)") from None
    except (OSError, ValueError) as exc:
        raise ResultsFolderError(f"{path}: cannot be read: {exc}") from None


def load_results(folder: "str | os.PathLike") -> Results:
    """The :class:`Results` stored in ``folder``; raises :class:`ResultsFolderError`
    naming the missing or unreadable file."""
    root = Path(folder)
    if not root.is_dir():
        raise ResultsFolderError(f"{root}: no such results folder")
    facts = _json(root / "run.json")
    metrics = _json(root / "metrics.json")
    recorded = {}
    files = (facts.get("output") or {}).get("files") or {}
    for name in facts.get("variants", {}):
        path = signals_file(root, name, files)
        if path is None or not path.is_file():
            path = path or root / f"{name}.csv"
            raise ResultsFolderError(f"{path}: missing (run.json lists variant {name!r})")
        try:
            names, data, units = read_signals(path)
            texts = read_text_columns(path) if path.suffix == ".csv" else {}
        except (OSError, ValueError, KeyError) as exc:
            raise ResultsFolderError(f"{path}: cannot be read: {exc}") from None
        if not names or names[0] != "time":
            raise ResultsFolderError(f"{path}: the first column is not 'time'")
        signals = {n: data[:, j] for j, n in enumerate(names) if j > 0}
        recorded[name] = (data[:, 0], signals, texts)
        facts["variants"][name].setdefault("signal_units", {n: u for n, u in units.items() if n != "time"})
    return results_from_documents(facts, metrics, recorded)
