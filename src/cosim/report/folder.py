"""What a scenario run leaves: one results folder.

    OUT/VARIANT.csv      recorded signals of each variant (time column first), header ``name [unit]``
    OUT/metrics.json     the scenario's metrics per variant, with their definitions and units
    OUT/table.txt        the terminal table (one row per metric)
    OUT/run.json         scenario file, engine asked for and used, --set overrides, backend
                         of each unit, order, the parameters and constant inputs set on
                         each unit, the unit of each recorded signal, wall time, failures
    OUT/figures/*.png    the scenario's figures (or one per unit): every variant on shared axes

The CSV and metrics files depend only on the scenario (bit-identical run to run);
run.json also holds wall times. The folder is written whole beside ``OUT`` and swapped in
atomically (:mod:`cosim.report.atomic`): a run killed at any moment leaves the previous
complete folder or the new one.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path
from typing import Sequence

from cosim.report.atomic import staging_folder, swap_in
from cosim.report.csv import write_csv
from cosim.report.figures import write_figures
from cosim.report.metrics import metrics_document, write_metrics
from cosim.report.table import format_table

__all__ = ["write_results", "run_document", "scenario_title"]


def scenario_title(scenario) -> str:
    return f"{scenario.name}: {scenario.description}" if scenario.description else scenario.name


def write_results(scenario, runs: Sequence, out_dir: str | Path, figures: bool = True,
                  not_run: Sequence[str] = ()) -> dict:
    """Write the folder for ``runs`` of ``scenario`` and swap it in atomically
    (:mod:`cosim.report.atomic`); returns the metrics document. ``not_run``: variants an
    interruption left out (listed in run.json)."""
    out = Path(out_dir)
    stage = staging_folder(out)
    try:
        for r in runs:
            write_csv(r.recording, stage / f"{r.name}.csv", r.signal_units)
        doc = metrics_document(scenario.name, runs, scenario.metrics)
        write_metrics(doc, stage / "metrics.json")
        (stage / "table.txt").write_text(format_table(doc, scenario_title(scenario)), encoding="utf-8")
        info = run_document(scenario, runs, not_run)
        (stage / "run.json").write_text(json.dumps(info, indent=2) + "\n", encoding="utf-8")
        if figures and runs:
            write_figures(runs, scenario.figures, stage / "figures", scenario.name)
        swap_in(stage, out)
    except BaseException:
        shutil.rmtree(stage, ignore_errors=True)
        raise
    return doc


def run_document(scenario, runs: Sequence, not_run: Sequence[str] = ()) -> dict:
    """The content of ``run.json``: the run's facts (see the module docstring)."""
    return {
        "scenario": str(scenario.path),
        "algorithm": scenario.algorithm,
        "start_time": scenario.start_time,
        "step_size": scenario.step_size,
        "stop_time": scenario.stop_time,
        "engine": scenario.engine,
        "overrides": {o.name: o.value for o in scenario.overrides},
        "not_run": list(not_run),
        "notes": list(scenario.metrics.notes),  # the scenario's notes:, printed under the table
        "variants": {
            r.name: {
                "label": r.label,
                "engine": r.engine,
                "backends": r.backends,
                "order": list(r.order),
                "settings": r.settings,
                "signal_units": dict(r.signal_units),  # so a folder read back has them
                "wall_time_s": round(r.wall_time, 3),
                "completed": r.recording.completed,
                "ended_by": r.recording.ended_by or None,  # a unit that ended the run itself
                "failure": None if r.recording.failure is None else str(r.recording.failure),
            }
            for r in runs
        },
    }
