"""What a scenario run leaves: one results folder.

    OUT/VARIANT.csv      recorded signals of each variant (time column first), header ``name [unit]``
                         (or VARIANT.parquet / VARIANT.mat: the run's output format, docs/output.md)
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

A streamed run (``cosim run``) opens a :class:`ResultsStream` before the first step: its
staging folder takes each variant's points as they come (through
:class:`~cosim.master.recording.Decimated` when only every N-th is written) and a
:class:`~cosim.report.stream_metrics.MetricSink` sees every point; the figures and the
report get a bounded copy (:class:`FigureCopy`: at most ``figure_points`` points over the
run, every point inside the figures' zoom windows). ``write_results(..., stream=...)``
then writes the rest and swaps the folder in; the signal files are not written twice.
"""

from __future__ import annotations

import dataclasses
import json
import math
import shutil
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from cosim.master.recording import Decimated, MemorySink, Recording
from cosim.report.atomic import deferred_interrupts, staging_folder, swap_in
from cosim.report.csv import write_csv
from cosim.report.stream_metrics import MetricSink
from cosim.report.writers import FormatError, open_writer, reopen_writer, suffix_of
from cosim.scenario.output_section import OutputPlan, output_plan
from cosim.report.figures import figure_plots, render_plots
from cosim.report.html.run_report import write_run_report
from cosim.report.plot_data import plot_context
from cosim.errors import CosimError
from cosim.report.metrics import metric_row, metrics_document, write_metrics
from cosim.report.requirements import requirements_document, variant_checks
from cosim.report.table import format_table

__all__ = ["write_results", "run_document", "scenario_title", "ResultsStream", "FigureCopy", "FIGURE_POINTS"]

#: the most points over a whole run that the figures and report.html get per variant
FIGURE_POINTS = 20_000


def scenario_title(scenario) -> str:
    return f"{scenario.name}: {scenario.description}" if scenario.description else scenario.name


class _Windows:
    """Every point inside the time windows ``windows`` (s), kept whole."""

    def __init__(self, windows) -> None:
        self.windows = tuple(windows)
        self.time: list[np.ndarray] = []
        self.values: list[np.ndarray] = []

    def append(self, time: np.ndarray, values: np.ndarray) -> None:
        keep = np.zeros(len(time), dtype=bool)
        for a, b in self.windows:
            keep |= (time >= a) & (time <= b)
        if keep.any():
            self.time.append(time[keep].copy())
            self.values.append(values[keep].copy())

    def close(self) -> None:
        pass

    def checkpoint(self) -> dict:
        return {"time": list(self.time), "values": list(self.values)}

    def restore(self, state: dict) -> None:
        self.time, self.values = list(state["time"]), list(state["values"])


class _CopyMemory(MemorySink):
    """The figure copy's points in memory, kept in checkpoints (it is bounded)."""

    def checkpoint(self) -> dict:
        return {"time": self.time[:self.count].copy(), "data": self.data[:self.count].copy()}

    def restore(self, state: dict) -> None:
        self.count = len(state["time"])
        self.time[:self.count] = state["time"]
        self.data[:self.count] = state["data"]


class FigureCopy:
    """The bounded copy of a variant's points that its figures are drawn from: every
    ``every``-th point of ``points`` (and the last, :class:`Decimated`), plus every point
    inside ``windows`` (the figures' zoom windows) when ``every`` > 1. With ``points`` <=
    ``limit`` it is every point: the figures of today's in-memory runs, exactly."""

    def __init__(self, points: int, columns: int, limit: int = FIGURE_POINTS, windows=()) -> None:
        self.points = points
        self.every = max(1, math.ceil(points / max(1, limit)))
        self.memory = _CopyMemory((points - 1) // self.every + 2, columns)
        self.windows = _Windows(windows) if self.every > 1 and windows else None
        self.sinks = [Decimated(self.memory, self.every)] + ([self.windows] if self.windows else [])

    def arrays(self) -> tuple[np.ndarray, np.ndarray]:
        """``(time, values)`` of the copy, in time order (window points merged in)."""
        m = self.memory
        t, v = m.time[:m.count], m.data[:m.count]
        if self.windows is not None and self.windows.time:
            t = np.concatenate([t, *self.windows.time])
            v = np.concatenate([v, *self.windows.values])
            t, first = np.unique(t, return_index=True)  # one point each, sorted by time
            v = v[first]
        return t, v

    def note(self, name: str) -> str | None:
        """The line that says how the figures of variant ``name`` were decimated, or None."""
        if self.every == 1:
            return None
        zoom = "; every point inside the zoom windows" if self.windows is not None else ""
        return (f"figures of {name}: drawn from one point in {self.every} of its {self.points}{zoom}; "
                f"the data file and the metrics are not affected")


class _Streamed:
    """One variant's sinks in a :class:`ResultsStream`."""

    def __init__(self, file: Path, writer, metrics: MetricSink, copy: FigureCopy, requirements=None) -> None:
        self.file, self.writer, self.metrics, self.copy = file, writer, metrics, copy
        self.requirements = requirements  # a RequirementSink, or None (no signal requirement)


class ResultsStream:
    """The results folder of a streamed run, staged beside ``out`` from the start (see the
    module docstring): pass :meth:`sinks` to :func:`cosim.scenario.run_scenario`, then
    ``write_results(..., stream=this)``; :meth:`abort` removes the staging folder of a run
    that writes nothing. ``plan``: format and decimation of the data files;
    ``figure_points``: the bound of :class:`FigureCopy`."""

    def __init__(self, scenario, out: str | Path, plan: OutputPlan | None = None,
                 figure_points: int = FIGURE_POINTS, work: Path | None = None, resume: bool = False) -> None:
        self.scenario = scenario
        self.out = Path(out)
        self.plan = plan or OutputPlan()
        suffix_of(self.plan.format)  # an unknown format fails before any step
        self.figure_points = figure_points
        self.windows = tuple(z for f in (scenario.figures or ()) for z in f.zoom)
        if work is None:
            self.stage = staging_folder(self.out)
        else:  # a run with checkpoints: its files stay in ``work`` until the run is written
            self.stage = Path(work)
            self.stage.mkdir(parents=True, exist_ok=True)
        self.resume = resume  # reopen the files of ``work`` (their checkpoint cuts them back)
        self.persistent = work is not None
        self.variants: dict[str, _Streamed] = {}
        self.in_memory: set[str] = set()  # variants with Strings: written from memory at the end

    def sinks(self, variant, layout) -> list | None:
        """The sinks of ``variant`` (a :class:`~cosim.scenario.execute.SinkFactory`)."""
        if layout.text_names:  # Strings: only the CSV of write_csv holds them, from memory
            if self.plan.format != "csv":
                raise FormatError(f"variant {variant.name}: records Strings ({', '.join(layout.text_names)}), "
                                  f"which only the csv format holds; use --format csv")
            self.in_memory.add(variant.name)
            return None
        file = self.stage / f"{variant.name}{suffix_of(self.plan.format)}"
        writer = (reopen_writer if self.resume else open_writer)(self.plan.format, file, layout.names, layout.units)
        data = Decimated(writer, self.plan.every) if self.plan.every > 1 else writer
        metrics = MetricSink(self.scenario.metrics, layout.names)
        copy = FigureCopy(layout.points, len(layout.names), self.figure_points, self.windows)
        requirements = _requirement_sink(self.scenario, variant.name, layout)
        self.variants[variant.name] = _Streamed(file, writer, metrics, copy, requirements)
        # the recorder hands chunks of CHUNK_POINTS: a MetricSink's cost is per call
        return [data, metrics, *([requirements] if requirements is not None else []), *copy.sinks]

    def verdicts(self, runs) -> dict:
        """Per streamed variant of ``runs``, its signal requirements' verdicts (fed every point)."""
        return {r.name: s.requirements.verdicts(r.recording.completed) for r in runs
                if (s := self.variants.get(r.name)) is not None and s.requirements is not None}

    def discard(self, name: str) -> None:
        """Drop the files of variant ``name`` (interrupted: not a result)."""
        s = self.variants.pop(name, None)
        if s is None:
            return
        if s.file.suffix != ".mat":  # a MAT file is written at close: never for a partial run
            try:
                s.writer.close()
            except OSError:
                pass
        for p in self.stage.glob(f"{name}.*"):
            p.unlink(missing_ok=True)

    def abort(self) -> None:
        """Remove the staging folder (nothing of this run is kept); a run with checkpoints
        keeps its work folder (``cosim run --resume`` goes on from it)."""
        if self.persistent:
            return
        for name in list(self.variants):
            self.discard(name)
        shutil.rmtree(self.stage, ignore_errors=True)

    def figure_run(self, run):
        """``run`` with its recording replaced by the bounded copy (for figures, metrics
        document facts and the report); a run kept in memory as it is."""
        s = self.variants.get(run.name)
        if s is None:
            return run
        rec = run.recording
        t, v = s.copy.arrays()
        copy = Recording(rec.names, t, v, rec.failure, rec.engine, rec.ended_by, rec.text_names, rec.text)
        return dataclasses.replace(run, recording=copy)


def _requirement_sink(scenario, variant: str, layout):
    """A RequirementSink of the variant's signal requirements, or None (none, or they cannot
    be resolved: :func:`write_results` then files the problem as a warning)."""
    if not getattr(scenario, "requirements", ()):
        return None
    from cosim.scenario.metrics_section import metric_units
    from cosim.signals.requirements import RequirementSink

    try:
        checks = variant_checks(scenario, variant, layout.units, metric_units(scenario.metrics, layout.units))
    except (CosimError, KeyError):
        return None
    return RequirementSink(checks.signal, layout.names) if checks.signal else None


def _plan_of(scenario) -> OutputPlan:
    return output_plan(getattr(scenario, "output", None), scenario.step_size)


def write_results(scenario, runs: Sequence, out_dir: str | Path, figures: bool = True,
                  not_run: Sequence[str] = (), figure_formats: Sequence[str] = ("png",),
                  dpi: float = 110, warnings: Sequence[str] = (),
                  warn: Callable[[str], None] | None = None, stream: ResultsStream | None = None) -> dict:
    """Write the folder for ``runs`` of ``scenario`` and swap it in atomically
    (:mod:`cosim.report.atomic`); returns the metrics document. ``not_run``: variants an
    interruption left out (listed in run.json); ``figure_formats`` (png, svg, pdf) and
    ``dpi``: the figures'; ``warnings``: lines collected while running (run.json and
    report.html, with a figure these runs cannot give, which is left out and passed to
    ``warn`` too: the results are never lost to a figure). ``stream``: the
    :class:`ResultsStream` the runs were recorded into (their data files and metrics are
    already in its staging folder; any other variant's files there are dropped); without
    it the runs' recordings are in memory and written here in the scenario's ``output:``
    format. A SIGINT or SIGTERM meanwhile is raised as
    :class:`~cosim.report.atomic.WriteInterrupted` once the folder is in."""
    out = Path(out_dir)
    with deferred_interrupts():  # a Ctrl-C now waits for the folder to be in
        return _write(scenario, runs, out, figures, not_run, figure_formats, dpi, warnings, warn, stream)


def _write_memory(run, stage: Path, plan: OutputPlan) -> str:
    """The data file of a run held in memory, in ``plan``'s format; its name."""
    rec = run.recording
    if plan.format == "csv" and plan.every == 1 or rec.text_names:
        if rec.text_names and (plan.format != "csv" or plan.every != 1):
            raise FormatError(f"variant {run.name}: records Strings ({', '.join(rec.text_names)}), "
                              f"which only the csv format of every point holds")
        return write_csv(rec, stage / f"{run.name}.csv", run.signal_units).name
    path = stage / f"{run.name}{suffix_of(plan.format)}"
    writer = open_writer(plan.format, path, rec.names, run.signal_units)
    sink = Decimated(writer, plan.every) if plan.every > 1 else writer
    sink.append(rec.time, rec.values)
    sink.close()
    return path.name


def _write(scenario, runs, out: Path, figures, not_run, figure_formats, dpi, warnings, warn, stream) -> dict:
    plan = stream.plan if stream is not None else _plan_of(scenario)
    stage = stream.stage if stream is not None else staging_folder(out)
    try:
        files: dict[str, str] = {}
        values = None
        notes: list[str] = []
        if stream is not None:
            kept = {r.name for r in runs}
            for name in [n for n in stream.variants if n not in kept]:
                stream.discard(name)  # the variant an interruption stopped
            values = {}
            for r in runs:
                s = stream.variants.get(r.name)
                if s is None:
                    files[r.name] = _write_memory(r, stage, OutputPlan())
                    values[r.name] = metric_row(scenario.metrics, r.recording)
                else:
                    files[r.name] = s.file.name
                    values[r.name] = s.metrics.values()
                    if (line := s.copy.note(r.name)) is not None:
                        notes.append(line)
            for p in stage.iterdir():  # a file an interruption left untracked (opened, not registered)
                if p.name not in files.values():
                    p.unlink() if p.is_file() else shutil.rmtree(p, ignore_errors=True)
            runs = [stream.figure_run(r) for r in runs]
        else:
            for r in runs:
                files[r.name] = _write_memory(r, stage, plan)
        doc = metrics_document(scenario.name, runs, scenario.metrics, values)
        problems: list[str] = []
        try:  # checked before the run by the CLI; never lose a run's results to a requirement
            verdicts = stream.verdicts(runs) if stream is not None else None
            if reqs := requirements_document(scenario, runs, doc, verdicts):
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
        else:
            notes = []  # no figures: nothing was drawn from the copies
        for line in problems:
            if warn is not None:
                warn(line)
        info = run_document(scenario, runs, not_run)
        info["output"] = {"format": plan.format, "every": plan.every, "interval": plan.interval, "files": files}
        info["warnings"] = [*warnings, *problems, *notes]
        (stage / "run.json").write_text(json.dumps(info, indent=2) + "\n", encoding="utf-8")
        write_run_report(stage / "report.html", scenario_title(scenario), scenario.path, info, doc,
                         plots, stage / "figures", info["warnings"])
        swap_in(stage, out)
    except BaseException:
        if stream is not None:
            stream.abort()
        else:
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
