"""The report of a finished sweep, from the rows of the current design: the overview's
data (:func:`sweep_overview`), ``summary.md`` and the figure files (:func:`write_report`).

Files in the results folder: ``summary.md``; ``overview``, ``bands`` (when the sweep has
bands) and ``sensitive`` in each figure format (png by default). The one-scatter-file-
per-parameter figures are gone: ``sensitive`` shows the first metrics against the 3
parameters with the largest |rho|, and the overview ranks all of them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping, Sequence

from cosim.master.experiment import Experiment
from cosim.report.metrics import metric_definitions
from cosim.scenario.schema import Scenario
from cosim.sweep.design import nominal_values, sweep_variants
from cosim.sweep.execute import SweepRun
from cosim.sweep.figures import band_figure, overview_figure, save, scaled, sensitive_figure
from cosim.sweep.ranking import baseline_of, paired_differences, rankings
from cosim.sweep.sensitivity import sensitivities
from cosim.sweep.spec import SweepSpec
from cosim.sweep.summary import (
    Overview, display_unit, metric_units, signal_units, summarise, summary_blocks, write_summary,
)
from cosim.sweep.tasks import band_stride

__all__ = ["SweepReport", "sweep_overview", "write_report", "SUMMARY_FILE", "REPORT_FILE", "TOP_PARAMETERS"]

SUMMARY_FILE = "summary.md"
REPORT_FILE = "report.html"
TOP_PARAMETERS = 3  # columns of the ``sensitive`` figure


@dataclass(frozen=True)
class SweepReport:
    """What :func:`write_report` made: the overview's data and the files, by name."""

    overview: Overview
    files: tuple[Path, ...]

    @property
    def summary(self):
        return self.overview.summary


def _primary(scenario: Scenario, metrics: Sequence[str]) -> tuple[str, ...]:
    """The metrics of the scenario's first group (all of them when none is grouped)."""
    groups = {m.name: m.group for m in scenario.metrics.metrics}
    first = next((groups[m] for m in metrics if m in groups), "")
    return tuple(m for m in metrics if groups.get(m, "") == first)


def sweep_overview(rows: Sequence[dict], variants: Sequence[str], parameters: Sequence[str],
                   metrics: Sequence[str], units, baseline: str | None = None, title: str = "",
                   primary: Sequence[str] = (), notes: Sequence[str] = (),
                   definitions: Mapping | None = None) -> Overview:
    """The overview of ``rows`` (the runs' table): percentiles, paired differences against
    ``baseline`` (default the first variant), places and rank correlations; each metric
    shown in its ``definitions``' unit (metrics.json's, the scenario's ``unit:``)."""
    base = baseline_of(variants, baseline)
    samples = len({r["sample"] for r in rows})
    return Overview(title, summarise(rows, variants, metrics, units, definitions), base,
                    paired_differences(rows, variants, metrics, base), rankings(rows, variants, metrics),
                    sensitivities(rows, variants, parameters, metrics), tuple(parameters),
                    tuple(primary) or tuple(metrics[:4]), samples, tuple(notes))


def _parameter_axes(scenario: Scenario, spec: SweepSpec, variant: str, rows: Sequence[dict]) -> dict:
    from cosim.scenario.description import describe

    d = describe(scenario, variant).check()
    nominal = nominal_values(scenario, variant, spec, d)
    out = {}
    for p in spec.parameters:
        if p.relative and nominal.get(p.name) and math.isfinite(nominal[p.name]):
            out[p.name] = (f"{p.name} (% from nominal)", nominal[p.name], 1.0)
            continue
        unit = d.unit(p.target.unit).variables[p.target.variable].unit
        values = [r[p.name] for r in rows if r["status"] == "ok"]
        shown, f = display_unit(unit, values)
        label_unit, g = scaled(shown, f, values)
        out[p.name] = (f"{p.name} ({label_unit})" if label_unit else p.name, None, g)
    return out


def write_report(scenario: Scenario, spec: SweepSpec, result: SweepRun, out: Path, figures: bool = True,
                 formats: Sequence[str] = ("png",), dpi: float | None = None) -> SweepReport:
    out = Path(out)
    store = result.store
    rows = store.rows_of(result.runs)
    variants = sweep_variants(scenario, spec)
    signals = signal_units(scenario)
    units = metric_units(scenario, store.metrics, signals)
    example = next((r for r in result.runs if r.run_id in store.rows), None)
    notes = [f"{len(rows)} runs of {len(result.runs)} in the design; scenario {spec.scenario_path}; seed {spec.seed}."]
    if example is not None:
        sets = " ".join(f"--set {s}" for s in example.set_args())
        notes.append(f"Reproduce a row: `cosim run {spec.scenario_path} --variant {example.variant} {sets}` "
                     f"(values from runs.parquet; run {example.run_id}).")
    failures = sorted({r["message"] for r in rows if r["status"] != "ok"})[:5]
    notes += [f"- failed: {m}" for m in failures]
    params = [p.name for p in spec.parameters]
    primary = _primary(scenario, store.metrics)
    definitions = metric_definitions(scenario.metrics, signals)
    o = sweep_overview(rows, variants, params, store.metrics, units, spec.baseline, f"Sweep of {scenario.name}",
                       primary, notes, definitions)
    files = [write_summary(o, out / SUMMARY_FILE)]
    if figures and rows:
        render = {"dpi": dpi} if dpi else {}
        files += save(overview_figure(o, rows, **render), out, "overview", formats, dpi)
        if spec.bands:
            times = Experiment.between(scenario.start_time, scenario.stop_time, scenario.step_size).times()
            t = times[::band_stride(len(times))]
            series = {b.name: store.band_series(result.runs, b.name) for b in spec.bands}
            band_units = {}
            for b in spec.bands:
                every = [s.ravel() for s in series[b.name].values() if len(s)]
                band_units[b.name] = display_unit(b.expression.unit(signals), [x for s in every for x in s])
            files += save(band_figure(series, t, band_units, variants, scenario.name, **render), out, "bands",
                          formats, dpi)
        score: dict[str, float] = {}  # the largest |rho| on the first metrics, over the variants
        for x in o.sensitivity:
            if x.metric in primary and math.isfinite(x.spearman):
                score[x.parameter] = max(score.get(x.parameter, 0.0), abs(x.spearman))
        top = sorted(score, key=lambda p: -score[p])[:TOP_PARAMETERS]
        if top:
            axes = _parameter_axes(scenario, spec, variants[0], rows)
            fig = sensitive_figure(rows, variants, primary, top, o.summary.display, axes,
                                   scenario.name, **render)
            files += save(fig, out, "sensitive", formats, dpi)
    failed = [f"{r['variant']} sample {r['sample']}: {r['message']}" for r in rows if r["status"] != "ok"]
    files.append(write_report_html(out / REPORT_FILE, o, [spec.where.file, spec.scenario_path],
                                   [("samples", o.samples), ("seed", spec.seed), ("baseline", o.baseline),
                                    ("runs", len(rows))], [f for f in files if f.suffix in (".png", ".svg")],
                                   failed))
    return SweepReport(o, tuple(files))


def write_report_html(path: Path, o: Overview, inputs: Sequence, facts: Sequence[tuple[str, object]],
                      figures: Sequence[Path], warnings: Sequence[str]) -> Path:
    """The sweep's ``report.html``: what ran, the overview's tables (the same blocks as
    summary.md: places first, the question a sweep asks), its figures, failed runs."""
    from cosim.report.html import Section, figures_section, table_html, warnings_section, write_report
    from cosim.report.html.document import escape, element_id
    from cosim.report.html.studies import inputs_section

    sections = [inputs_section([str(i) for i in inputs if i], facts)]
    title, body = "Summary", []

    def close():
        if body:
            sections.append(Section(element_id("sweep", len(sections), title), title, "".join(body)))

    for b in summary_blocks(o):
        if b.kind == "heading" and b.level == 2:
            close()
            title, body = b.text, []
        elif b.kind == "heading":
            body.append(f"<h3>{escape(b.text)}</h3>")
        elif b.kind == "text":
            body.append(f"<p>{escape(b.text)}</p>")
        else:
            body.append(table_html(b.head, b.rows))
    close()
    shown = figures_section((), figures)
    sections += [x for x in (shown, warnings_section(list(warnings[:50]))) if x is not None]
    if o.notes:
        sections.append(Section("notes", "Notes", "".join(f"<p>{escape(n)}</p>" for n in o.notes)))
    return write_report(path, o.title, sections)
