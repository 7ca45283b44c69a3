"""``report.html`` of the other results folders, each from its JSON documents only (so
this layer needs nothing of the drivers above it):

* :func:`write_tune_report`: ``cosim tune``, one ``VARIANT.json`` document per variant;
* :func:`write_fit_report`: ``cosim fit``, the ``fit.json`` document and its figures;
* :func:`write_regress_report`: ``cosim regress``, one entry per scenario checked.

Each holds what ran (the scenario files, their sha256 and git commit, versions), the
numbers as tables, the verdicts where there are any, every figure of the folder (PNG/SVG
inlined) and the warnings.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Mapping, Sequence

from cosim.report.html.document import Section, element_id, write_report
from cosim.report.html.provenance import file_facts, versions
from cosim.report.html.run_report import metrics_section
from cosim.report.html.sections import (
    Verdict, facts_html, figures_section, table_html, verdicts_section, warnings_section,
)

__all__ = ["inputs_section", "write_tune_report", "write_fit_report", "write_regress_report"]


def _g(v) -> str:
    """A number as the terminal prints it (6 significant digits); text unchanged."""
    if isinstance(v, bool) or v is None:
        return "-" if v is None else str(v)
    return f"{v:.6g}" if isinstance(v, (int, float)) else str(v)


def inputs_section(paths: Sequence[str | os.PathLike], extra: Sequence[tuple[str, object]] = ()) -> Section:
    """The input files (path, sha256, git commit and dirty flag), ``extra`` facts, versions."""
    header = ["file", "sha256", "git commit"]
    rows = []
    for p in dict.fromkeys(str(p) for p in paths):
        f = file_facts(p)
        git = f["git"]
        rows.append([f["path"], f["sha256"] or "unreadable",
                     "not in a git repository" if git is None else git["commit"] + (" (dirty)" if git["dirty"] else "")])
    facts = list(extra) + list(versions().items())
    return Section("what-ran", "What ran", table_html(header, rows, numeric=False) + facts_html(facts))


def _figures(folder) -> list[Path]:
    return sorted(Path(folder).iterdir()) if folder is not None and Path(folder).is_dir() else []


def write_tune_report(path, scenario_path, documents: Sequence[Mapping], title: str) -> Path:
    """The tuning of each variant: objective, evaluations, parameters, parameters on a bound."""
    summary = [[d["variant"], _g(d["objective_initial"]), _g(d["objective_final"]), _g(d["evaluations"]),
                _g(d.get("wall_s")), str(d.get("method", ""))] for d in documents]
    sections = [inputs_section([scenario_path]),
                Section("objective", "Objective",
                        table_html(["variant", "initial", "final", "evaluations", "wall time (s)", "method"], summary))]
    warnings = []
    for d in documents:
        rows = [[name, _g(value), d.get("at_bounds", {}).get(name, "")] for name, value in d["parameters"].items()]
        body = table_html(["parameter", "tuned value", "on a bound"], rows)
        starts = d.get("starts") or []
        if len(starts) > 1:
            body += table_html(["start", "objective", "evaluations", "outcome"],
                               [[str(k), _g(s.get("objective")), _g(s.get("evaluations")), str(s.get("outcome", ""))]
                                for k, s in enumerate(starts, start=1)])
        sections.append(Section(element_id("variant", d["variant"]), f"Parameters of {d['variant']}", body))
        warnings += [f"{d['variant']}: {n} ended on its {side} bound" for n, side in d.get("at_bounds", {}).items()]
        if d.get("feasible") is False:
            warnings.append(f"{d['variant']}: the tuned parameters break a constraint")
    sections.append(warnings_section(warnings))
    return write_report(path, title, sections)


def write_fit_report(path, doc: Mapping, figures_dir=None, title: str = "") -> Path:
    """The estimates with their standard errors, the fit of each signal, the figures."""
    est = [[n, _g(doc["estimates"][n]), _g(doc["std_errors"].get(n)), _g(doc["relative_std_errors"].get(n)),
            _g(doc["nominal"].get(n)), " to ".join(_g(b) for b in doc["bounds"].get(n, [None, None]))]
           for n in doc["parameters"]]
    fits = [[e, s, _g(v)] for e, signals in doc.get("fit_percent", {}).items() for s, v in signals.items()]
    held = [[e, s, _g(v)] for e, signals in (doc.get("validation") or {}).get("fit_percent", {}).items()
            for s, v in signals.items()]
    facts = [("cost", f"{_g(doc.get('cost_initial'))} -> {_g(doc.get('cost'))}"),
             ("residuals", _g(doc.get("n_residuals"))), ("Jacobian rank", _g(doc.get("jacobian_rank"))),
             ("loss", doc.get("loss")), ("wall time (s)", _g(doc.get("wall_s")))]
    sections = [inputs_section([doc["scenario"]], facts),
                Section("estimates", "Estimates",
                        table_html(["parameter", "estimate", "std error", "relative", "nominal", "bounds"], est)),
                Section("fit", "Fit (%)", table_html(["experiment", "signal", "fit (%)"], fits)
                        + (table_html(["held-out experiment", "signal", "fit (%)"], held) if held else ""))]
    sections.append(verdicts_section([Verdict("the fit succeeded", bool(doc.get("succeeded")))]
                                     + ([Verdict("the validation runs succeeded", bool(doc["validation"]["runs_succeeded"]))]
                                        if doc.get("validation") else [])))
    figs = figures_section((), _figures(figures_dir))
    if figs is not None:
        sections.append(figs)
    sections.append(warnings_section([str(w) for w in doc.get("warnings", [])]))
    return write_report(path, title or f"fit: {doc['scenario']}", [s for s in sections if s is not None])


def write_regress_report(path, entries: Sequence[Mapping], title: str = "cosim regress",
                         figures: Sequence[str | os.PathLike] = ()) -> Path:
    """One entry per scenario: ``{"scenario", "scenario_path", "baseline", "variants",
    "metrics", "wall_s", "problems", "updated", "document", "signals", "changes"}``
    (``document``: the run's metrics document, shown as the run's table; ``signals``: the
    signals compared; ``changes``: what an update changed in the signal baseline);
    ``figures``: the PNGs of the failing signals."""
    def detail(e):
        if e.get("updated"):
            return "baseline rewritten"
        signals = f", {e['signals']} signals" if e.get("signals") else ""
        return f"{e['metrics']} values{signals}, {e['variants']} variants, {float(e['wall_s']):.1f} s"

    verdicts = [Verdict(f"{e['scenario']}: metrics{' and signals' if e.get('signals') else ''} within tolerance "
                        f"of {e['baseline']}", not e["problems"], detail(e))
                for e in entries]
    sections = [inputs_section([e["scenario_path"] for e in entries] + [e["baseline"] for e in entries]),
                verdicts_section(verdicts, "verdicts")]
    changed = [[e["scenario"], line] for e in entries for line in e.get("changes", ())]
    if changed:
        sections.append(Section("changes", "Signal baselines changed",
                                table_html(["scenario", "change"], changed, numeric=False)))
    figs = figures_section((), list(figures), "signal-figures", "Signals out of tolerance")
    if figs is not None:
        sections.append(figs)
    for e in entries:
        if e.get("document"):
            sections.append(metrics_section(e["document"], f"Metrics of {e['scenario']}",
                                            element_id("metrics", e["scenario"])))
    sections.append(warnings_section([p for e in entries for p in e["problems"]]))
    return write_report(path, title, [s for s in sections if s is not None])
