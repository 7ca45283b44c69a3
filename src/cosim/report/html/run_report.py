"""``report.html`` of a scenario run's results folder (``cosim run``, ``cosim.run(out=)``).

Sections: what ran (the scenario file, its sha256 and git commit, engine asked for, times,
``--set`` overrides, versions; per variant: engine used, backend of each unit, seeds,
wall time, outcome), the metrics table (the cells of
:func:`cosim.report.table.table_cells`, never reformatted), requirement verdicts when the
metrics document carries any (:mod:`cosim.report.requirements`), every
figure (interactive from plot data, else the PNG/SVG files inlined) and the warnings of
the run.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Mapping, Sequence

from cosim.report.html.document import Section, write_report
from cosim.report.html.provenance import file_facts, versions
from cosim.report.html.sections import (
    Verdict, facts_html, figures_section, table_html, verdicts_section, warnings_section,
)
from cosim.report.table import table_cells

__all__ = ["run_sections", "run_warnings", "what_ran_section", "metrics_section", "document_verdicts",
           "write_run_report", "seeds_of"]


def seeds_of(settings: Mapping[str, Mapping[str, object]]) -> dict[str, object]:
    """The parameters set on the units whose name says they are a seed (``unit.seed``)."""
    return {f"{u}.{p}": v for u, values in settings.items() for p, v in values.items() if "seed" in p.lower()}


def _join(mapping: Mapping) -> str:
    return ", ".join(f"{k} = {v}" for k, v in mapping.items()) or "none"


def what_ran_section(scenario_path, info: Mapping, extra: Sequence[tuple[str, object]] = ()) -> Section:
    """The facts of ``info`` (a ``run.json`` document: :func:`cosim.report.folder.run_document`)
    and of the scenario file, the versions, and one row per variant."""
    f = file_facts(scenario_path)
    git = f["git"]
    git_text = (None if git is None else
                f"{git['commit']}" + {True: " (dirty: uncommitted changes)", False: " (clean)", None: ""}[git["dirty"]])
    rows: list[tuple[str, object]] = [
        ("scenario file", f["path"]), ("sha256", f["sha256"]),
        ("git commit", git_text or "not in a git repository"),
        ("engine asked", info.get("engine")), ("algorithm", info.get("algorithm")),
        ("time (s)", f"{info.get('start_time')} to {info.get('stop_time')}, step {info.get('step_size')}"),
        ("overrides (--set)", _join(info.get("overrides", {}))),
    ]
    rows += list(extra)
    rows += [(name, v) for name, v in versions().items()]
    variants = info.get("variants", {})
    total = sum(float(v.get("wall_time_s", 0.0)) for v in variants.values())
    rows.append(("wall time (s)", f"{total:.3f} (all variants)"))
    header = ["variant", "label", "engine used", "backends", "seeds", "wall time (s)", "outcome"]
    body = []
    for name, v in variants.items():
        outcome = ("completed" if v.get("completed", True) else f"stopped: {v.get('failure')}")
        if v.get("ended_by"):
            outcome += f" (ended by {v['ended_by']})"
        body.append([name, v.get("label", name), v.get("engine", ""), _join(v.get("backends", {})),
                     _join(seeds_of(v.get("settings", {}))), f"{float(v.get('wall_time_s', 0.0)):.3f}", outcome])
    return Section("what-ran", "What ran", facts_html(rows) + table_html(header, body, numeric=False))


def metrics_section(document: Mapping, title: str = "Metrics", id: str = "metrics") -> Section:
    """The metrics table of a metrics document, cells as the terminal prints them."""
    cells = table_cells(document)
    return Section(id, title, table_html(cells.header, cells.rows, cells.notes))


def document_verdicts(document: Mapping) -> list[Verdict]:
    """One verdict per requirement and variant of the metrics document
    (:mod:`cosim.report.requirements`): margin, where, the check and its text."""
    out = []
    for r in document.get("requirements", ()):
        unit = r.get("unit") or ""
        for name, v in r["variants"].items():
            m = v["margin"]
            margin = "nan" if m is None or m != m else f"{m:+.4g}{' ' + unit if unit else ''}"
            out.append(Verdict(f"{r['id']} / {name}", bool(v["passed"]),
                               f"margin {margin}; {v['message']}; {r['check']}: {r['text']}"))
    return out


def run_warnings(info: Mapping, warnings: Sequence[str] = ()) -> list[str]:
    """Failures, early ends and variants not run (from ``run.json``), then ``warnings``."""
    out = []
    for name, v in info.get("variants", {}).items():
        if not v.get("completed", True):
            out.append(f"{name}: failed: {v.get('failure')}")
        if v.get("ended_by"):
            out.append(f"{name}: {v['ended_by']} ended the simulation before the stop time")
    out += [f"{name}: not run (interrupted)" for name in info.get("not_run", ())]
    return out + [str(w) for w in warnings]


def run_sections(scenario_path, info: Mapping, document: Mapping, plots: Sequence = (),
                 static: Sequence[str | os.PathLike] = (), warnings: Sequence[str] = ()) -> list[Section]:
    """The sections of a run's report, in order (empty ones left out)."""
    out = [what_ran_section(scenario_path, info), metrics_section(document),
           verdicts_section(document_verdicts(document)), figures_section(plots, static),
           warnings_section(run_warnings(info, warnings))]
    return [s for s in out if s is not None]


def write_run_report(path: str | os.PathLike, title: str, scenario_path, info: Mapping, document: Mapping,
                     plots: Sequence = (), figures_dir: str | os.PathLike | None = None,
                     warnings: Sequence[str] = ()) -> Path:
    """``report.html`` of one run. ``plots``: the figures as plot data (interactive);
    ``figures_dir``: image files (PNG/SVG) for the figures that have no plot data."""
    have = {getattr(p, "name", None) for p in plots}
    static = []
    if figures_dir is not None and Path(figures_dir).is_dir():
        static = [p for p in sorted(Path(figures_dir).iterdir()) if p.stem not in have]
    return write_report(path, title, run_sections(scenario_path, info, document, plots, static, warnings))
