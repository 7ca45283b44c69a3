"""What a scenario run leaves: one results folder.

    OUT/VARIANT.csv      recorded signals of each variant (time column first), header ``name [unit]``
    OUT/metrics.json     the scenario's metrics per variant, with their definitions and units,
                         and its requirements' verdicts (:mod:`cosim.report.requirements`)
    OUT/table.txt        the terminal table (one row per metric)
    OUT/run.json         scenario file, engine asked for and used, --set overrides, backend
                         of each unit, order, the parameters and constant inputs set on
                         each unit, the unit of each recorded signal, wall time, failures
    OUT/figures/*.png    the scenario's figures (or one per unit), also .svg/.pdf if asked
    OUT/report.html      all of the above in one self-contained page (:mod:`cosim.report.html`),
                         the figures interactive from the same plot data

The CSV and metrics files depend only on the scenario (bit-identical run to run);
run.json and report.html also hold wall times. The folder is written whole beside ``OUT`` and swapped in
atomically (:mod:`cosim.report.atomic`): a run killed at any moment leaves the previous
complete folder or the new one. Ctrl-C or SIGTERM during the write is held until the
folder is in, then raised as :class:`~cosim.report.atomic.WriteInterrupted`.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path
from typing import Callable, Sequence

from cosim.report.atomic import deferred_interrupts, staging_folder, swap_in
from cosim.report.csv import write_csv
from cosim.report.figures import figure_plots, render_plots
from cosim.report.html.run_report import write_run_report
from cosim.report.plot_data import plot_context
from cosim.errors import CosimError
from cosim.report.metrics import metrics_document, write_metrics
from cosim.report.requirements import requirements_document
from cosim.report.table import format_table

__all__ = ["write_results", "run_document", "scenario_title"]


def scenario_title(scenario) -> str:
    return f"{scenario.name}: {scenario.description}" if scenario.description else scenario.name


def write_results(scenario, runs: Sequence, out_dir: str | Path, figures: bool = True,
                  not_run: Sequence[str] = (), figure_formats: Sequence[str] = ("png",),
                  dpi: float = 110, warnings: Sequence[str] = (),
                  warn: Callable[[str], None] | None = None) -> dict:
    """Write the folder for ``runs`` of ``scenario`` and swap it in atomically
    (:mod:`cosim.report.atomic`); returns the metrics document. ``not_run``: variants an
    interruption left out (listed in run.json); ``figure_formats`` (png, svg, pdf) and
    ``dpi``: the figures'; ``warnings``: lines collected while running (run.json and
    report.html, with a figure these runs cannot give, which is left out and passed to
    ``warn`` too: the results are never lost to a figure). A SIGINT or SIGTERM meanwhile
    is raised as :class:`~cosim.report.atomic.WriteInterrupted` once the folder is in."""
    out = Path(out_dir)
    with deferred_interrupts():  # a Ctrl-C now waits for the folder to be in
        return _write(scenario, runs, out, figures, not_run, figure_formats, dpi, warnings, warn)


def _write(scenario, runs, out: Path, figures, not_run, figure_formats, dpi, warnings, warn) -> dict:
    stage = staging_folder(out)
    try:
        for r in runs:
            write_csv(r.recording, stage / f"{r.name}.csv", r.signal_units)
        doc = metrics_document(scenario.name, runs, scenario.metrics)
        problems: list[str] = []
        try:  # checked before the run by the CLI; never lose a run's results to a requirement
            if reqs := requirements_document(scenario, runs, doc):
                doc["requirements"] = reqs
        except CosimError as exc:
            problems.append(f"requirements not checked: {exc}")
        write_metrics(doc, stage / "metrics.json")
        (stage / "table.txt").write_text(format_table(doc, scenario_title(scenario)), encoding="utf-8")
        plots: list = []
        if figures and runs:
            plots, drawn = figure_plots(runs, scenario.figures, plot_context(scenario, runs))
            problems += drawn
            render_plots(plots, stage / "figures", figure_formats, dpi, scenario.name)
        for line in problems:
            if warn is not None:
                warn(line)
        info = run_document(scenario, runs, not_run)
        info["warnings"] = [*warnings, *problems]
        (stage / "run.json").write_text(json.dumps(info, indent=2) + "\n", encoding="utf-8")
        write_run_report(stage / "report.html", scenario_title(scenario), scenario.path, info, doc,
                         plots, stage / "figures", info["warnings"])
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
