"""The report of a finished sweep: the percentile table (terminal and ``summary.md``)
and the figures, from the rows of the current design."""

from __future__ import annotations

from pathlib import Path

from cosim.master.experiment import Experiment
from cosim.scenario.schema import Scenario
from cosim.sweep.design import sweep_variants
from cosim.sweep.execute import SweepRun
from cosim.sweep.figures import band_figure, distribution_figure, scatter_figures
from cosim.sweep.spec import SweepSpec
from cosim.sweep.summary import Summary, metric_units, summarise, write_summary
from cosim.sweep.tasks import band_stride

__all__ = ["write_report", "SUMMARY_FILE"]

SUMMARY_FILE = "summary.md"


def write_report(scenario: Scenario, spec: SweepSpec, result: SweepRun, out: Path,
                 figures: bool = True) -> Summary:
    out = Path(out)
    store = result.store
    rows = store.rows_of(result.runs)
    variants = sweep_variants(scenario, spec)
    units = metric_units(scenario, store.metrics)
    summary = summarise(rows, variants, store.metrics, units)
    example = next((r for r in result.runs if r.run_id in store.rows), None)
    notes = [f"{len(rows)} runs of {len(result.runs)} in the design; scenario {spec.scenario_path}; seed {spec.seed}."]
    if example is not None:
        sets = " ".join(f"--set {s}" for s in example.set_args())
        notes.append(f"Reproduce a row: `cosim run {spec.scenario_path} --variant {example.variant} {sets}` "
                     f"(values from runs.parquet; run {example.run_id}).")
    failures = sorted({r["message"] for r in rows if r["status"] != "ok"})[:5]
    notes += [f"- failed: {m}" for m in failures]
    write_summary(summary, out / SUMMARY_FILE, f"Sweep of {scenario.name}", notes)
    if figures and rows:
        title = scenario.name
        distribution_figure(rows, variants, store.metrics, units, out / "distributions.png", title)
        if spec.bands:
            times = Experiment.between(scenario.start_time, scenario.stop_time, scenario.step_size).times()
            t = times[::band_stride(len(times))]
            series = {b.name: store.band_series(result.runs, b.name) for b in spec.bands}
            band_figure(series, t, out / "bands.png", title)
        scatter_figures(rows, variants, [p.name for p in spec.parameters], store.metrics, units, out, title)
    return summary
