"""The tables of a sweep: ``summary.md`` in full, and the short summary for the terminal.

* :func:`summarise`: per metric and variant over the ok runs, the 5, 25, 50, 75 and 95th
  percentiles (numpy's linear interpolation), the mean, the ok and failed counts;
* :func:`display_units`: one display unit per metric (the engineering prefix of the
  median |value| over all ok rows) and the factor from the SI unit;
* :func:`format_markdown`: ``summary.md``: the percentiles, the paired differences
  against the baseline, the places (win rates, rank frequencies, modal order) and the
  sensitivity ranking (:mod:`cosim.sweep.ranking`, :mod:`cosim.sweep.sensitivity`);
* :func:`short_summary`: at most 15 lines: the ranking with win rates on the scenario's
  first metric group, the baseline comparison, the top parameters, where the files are.

Numbers are fixed-point with the decimals that give 3 significant figures to the
largest value of the row (one metric in one unit), never mixed with exponents.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from cosim.report.metrics import display_of
from cosim.scenario.schema import Scenario
from cosim.sweep.ranking import Paired, Ranking
from cosim.sweep.sensitivity import Sensitivity, ranked
from cosim.units import pretty

__all__ = ["Block", "summary_blocks", "PERCENTILES", "SHORT_LINES", "Summary", "Overview", "summarise", "display_unit", "display_units", "metric_units",
           "signal_units", "format_markdown", "write_summary", "short_summary", "fixed", "percent"]

PERCENTILES = (5, 25, 50, 75, 95)
SHORT_LINES = 15


def signal_units(scenario: Scenario) -> dict[str, str]:
    """The units of the recorded signals, from the first variant's description (nothing is
    built, loaded or run)."""
    import dataclasses

    from cosim.scenario.description import describe

    d = describe(dataclasses.replace(scenario, engine="python", backend="inprocess"), scenario.comparison()[0])
    return d.signal_units()


def metric_units(scenario: Scenario, names: Sequence[str], signals: Mapping[str, str] | None = None) -> dict[str, str]:
    """The SI unit of each metric column: the scenario's metric definitions with the units
    of the signals they read."""
    from cosim.report.metrics import metric_units as units_of

    units = units_of(scenario.metrics, signal_units(scenario) if signals is None else signals)
    return {n: units.get(n, "") for n in names}


def display_unit(unit: str, values) -> tuple[str, float]:
    """``(display unit, factor from unit)`` of values in ``unit`` with no metric
    definition (a parameter, a band): :func:`cosim.report.metrics.display_of`, the one
    rule (the engineering unit of the median magnitude)."""
    return display_of({"unit": unit}, np.asarray(values, dtype=float).ravel().tolist())


def display_units(rows: Sequence[dict], columns: Sequence[str], units: Mapping[str, str],
                  definitions: Mapping[str, Mapping] | None = None) -> dict[str, tuple[str, float]]:
    """The unit each metric column is shown in over the ok rows: its definition's
    (the scenario's ``unit:``, :func:`cosim.report.metrics.display_of`) where given, else
    :func:`display_unit` of its SI unit."""
    out = {}
    for c in columns:
        values = [r[c] for r in rows if r["status"] == "ok"]
        d = (definitions or {}).get(c) or {"unit": units.get(c, "")}
        out[c] = display_of(d, values)
    return out


@dataclass(frozen=True)
class Summary:
    """``stats[variant][metric]`` = {"p5": .., ..., "mean": ..} in SI units; ``failed[variant]``,
    ``ok[variant]``; ``units`` SI, ``display[metric]`` = (unit, factor)."""

    variants: tuple[str, ...]
    metrics: tuple[str, ...]
    units: Mapping[str, str]
    stats: Mapping[str, Mapping[str, Mapping[str, float]]]
    failed: Mapping[str, int]
    ok: Mapping[str, int]
    display: Mapping[str, tuple[str, float]] = field(default_factory=dict)

    def shown(self, metric: str) -> tuple[str, float]:
        return self.display.get(metric, (self.units.get(metric, ""), 1.0))


def summarise(rows: Sequence[dict], variants: Sequence[str], metrics: Sequence[str],
              units: Mapping[str, str], definitions: Mapping[str, Mapping] | None = None) -> Summary:
    stats, failed, ok = {}, {}, {}
    for v in variants:
        mine = [r for r in rows if r["variant"] == v]
        good = [r for r in mine if r["status"] == "ok"]
        failed[v], ok[v] = len(mine) - len(good), len(good)
        stats[v] = {}
        for m in metrics:
            x = np.array([r[m] for r in good], dtype=float)
            if len(x):
                q = np.percentile(x, PERCENTILES)
                stats[v][m] = {**{f"p{p}": float(val) for p, val in zip(PERCENTILES, q)}, "mean": float(x.mean())}
            else:
                stats[v][m] = {**{f"p{p}": float("nan") for p in PERCENTILES}, "mean": float("nan")}
    return Summary(tuple(variants), tuple(metrics), dict(units), stats, failed, ok,
                   display_units(rows, metrics, units, definitions))


@dataclass(frozen=True)
class Overview:
    """Everything the sweep's report shows, as data: the percentiles, the paired
    differences against ``baseline``, each metric's places, the rank correlations, and
    ``primary``: the metrics of the scenario's first group (the terminal's ranking)."""

    title: str
    summary: Summary
    baseline: str
    paired: Mapping[str, Mapping[str, Paired]]
    rankings: Mapping[str, Ranking]
    sensitivity: Sequence[Sensitivity]
    parameters: tuple[str, ...]
    primary: tuple[str, ...]
    samples: int
    notes: tuple[str, ...] = ()


def fixed(values: Sequence[float], digits: int = 3) -> list[str]:
    """``values`` with one number of decimals: ``digits`` significant figures on the
    largest |value|; NaN as ``-``."""
    a = np.array(values, dtype=float)
    finite = np.abs(a[np.isfinite(a)])
    top = finite.max() if len(finite) else 0.0
    decimals = 0 if top == 0 else int(min(9, max(0, digits - 1 - math.floor(math.log10(top)))))
    text = ["-" if not math.isfinite(x) else f"{x:.{decimals}f}" for x in a.tolist()]
    return [t[1:] if len(t) > 1 and t[0] == "-" and not t.strip("-0.") else t for t in text]  # no "-0.000"


def percent(x: float, signed: bool = False) -> str:
    """A share or relative difference in %: whole percent, 2 significant figures below 10 %."""
    if not math.isfinite(x):
        return "-"
    sign = "+" if signed else ""
    return f"{100 * x:{sign}.0f} %" if abs(x) >= 0.1 or not signed else f"{100 * x:{sign}.2g} %"


@dataclass(frozen=True)
class Block:
    """One piece of the summary, for markdown (``summary.md``) and the HTML report alike:
    a heading (``level`` 2 or 3), a paragraph, or a table of final text cells."""

    kind: str  # "heading", "text" or "table"
    text: str = ""
    level: int = 2
    head: tuple[str, ...] = ()
    rows: tuple[tuple[str, ...], ...] = ()


def _h(text: str, level: int = 2) -> Block:
    return Block("heading", text, level)


def _p(text: str) -> Block:
    return Block("text", text)


def _table(head: Sequence[str], rows: Sequence[Sequence[str]]) -> Block:
    return Block("table", head=tuple(head), rows=tuple(tuple(r) for r in rows))


def _markdown(b: Block) -> list[str]:
    if b.kind == "heading":
        return ["#" * b.level + " " + b.text, ""]
    if b.kind == "text":
        return [b.text, ""]
    return ["| " + " | ".join(b.head) + " |", "|" + "---|" * len(b.head),
            *("| " + " | ".join(r) + " |" for r in b.rows), ""]


def _unit_text(unit: str) -> str:
    return f" ({pretty(unit)})" if unit else ""


def _percentiles(s: Summary) -> list[Block]:
    lines = [_h("Distributions"),
             _p("Over each variant's ok runs; percentiles p5..p95 and the mean, in the unit after the metric.")]
    for m in s.metrics:
        unit, f = s.shown(m)
        lines.append(_h(f"{m}{_unit_text(unit)}", 3))
        cells = [[*(f * s.stats[v][m][f"p{p}"] for p in PERCENTILES), f * s.stats[v][m]["mean"]] for v in s.variants]
        flat = fixed([x for row in cells for x in row])
        width = len(PERCENTILES) + 1
        body = [[v, *flat[i * width:(i + 1) * width], str(s.ok[v]), str(s.failed[v])] for i, v in enumerate(s.variants)]
        lines.append(_table(["variant", *(f"p{p}" for p in PERCENTILES), "mean", "ok", "failed"], body))
    return lines


def _paired(o: Overview) -> list[Block]:
    s = o.summary
    lines = [_h(f"Paired differences against {o.baseline}"),
             _p(f"Per sample (the same plant for every variant): variant - {o.baseline}. `median rel.`: the median "
             f"of (|variant| - |{o.baseline}|) / |{o.baseline}| (negative: better than {o.baseline}); `better`: the share of samples where the variant is closer "
             f"to zero than {o.baseline}.")]
    body = []
    for m in s.metrics:
        unit, f = s.shown(m)
        items = list(o.paired[m].values())
        nums = [[f * float(np.percentile(p.differences, q)) if len(p.differences) else math.nan for q in (5, 50, 95)]
                + [f * float(p.differences.mean()) if len(p.differences) else math.nan] for p in items]
        flat = fixed([x for row in nums for x in row])
        for i, p in enumerate(items):
            body.append([m, pretty(unit), p.variant, *flat[4 * i:4 * i + 4], percent(p.relative, True),
                         percent(p.better), str(len(p.differences))])
    return [*lines, _table(["metric", "unit", "variant", "p5", "median", "p95", "mean", "median rel.", "better", "n"],
                           body)]


def _places(o: Overview) -> list[Block]:
    k = len(o.summary.variants)
    lines = [_h("Places: win rates and rank frequencies"),
             _p("Per metric, on the samples where every variant ran ok: the share of samples in which each variant "
             "took each place (closer to zero is better; equal values share the better place), its mean place, and "
             "the most frequent full order with its share.")]
    body = []
    for m, r in o.rankings.items():
        shares, mean = r.shares(), r.mean_ranks
        modal = f"{' > '.join(r.modal_order)} ({percent(r.modal_count / r.samples)})" if r.samples else "-"
        for i, v in enumerate(r.variants):
            body.append([m if i == 0 else "", v, *(percent(x) for x in shares[i]), f"{mean[v]:.2f}",
                         modal if i == 0 else ""])
    places = [f"{j + 1}{'st' if j == 0 else 'nd' if j == 1 else 'rd' if j == 2 else 'th'}" for j in range(k)]
    return [*lines, _table(["metric", "variant", *places, "mean place", "modal order (share)"], body)]


def _sensitivity(o: Overview) -> list[Block]:
    variants = o.summary.variants
    threshold = o.sensitivity[0].threshold if o.sensitivity else math.nan
    lines = [_h("Sensitivity: rank correlations of the sampled parameters"),
             _p(f"Spearman's rho / PRCC (partial rank correlation) per variant over its ok runs; parameters by "
             f"decreasing |rho|; `n.s.`: not significant (p >= {threshold:.2g}, 0.05 over the "
             f"{len(o.parameters)} parameters) at this sample size.")]
    by = {(s.metric, s.variant, s.parameter): s for s in o.sensitivity}
    for m in o.summary.metrics:
        body = []
        for p in ranked(o.sensitivity, m):
            cells = []
            for v in variants:
                s = by.get((m, v, p))
                if s is None or not math.isfinite(s.spearman):
                    cells.append("-")
                else:
                    pr = f"{s.prcc:+.2f}" if math.isfinite(s.prcc) else "-"
                    cells.append(f"{s.spearman:+.2f} / {pr}{'' if s.significant else ' n.s.'}")
            body.append([p, *cells])
        lines += [_h(m, 3), _table(["parameter", *variants], body)]
    return lines


def summary_blocks(o: Overview) -> list[Block]:
    """Every table of the overview, in order (``summary.md`` and the sweep's report.html)."""
    s = o.summary
    runs = ", ".join(f"{v}: {s.ok[v]} ok, {s.failed[v]} failed" for v in s.variants)
    return [_p(f"Runs: {runs}."), *_places(o), *_paired(o), *_sensitivity(o), *_percentiles(s)]


def format_markdown(o: Overview) -> str:
    """``summary.md``: every table of the overview."""
    lines = [f"# {o.title}", ""]
    for b in summary_blocks(o):
        lines += _markdown(b)
    if o.notes:
        lines += ["## Notes", "", *o.notes, ""]
    return "\n".join(lines)


def write_summary(o: Overview, path: Path) -> Path:
    Path(path).write_text(format_markdown(o), encoding="utf-8")
    return Path(path)


def short_summary(o: Overview, folder: Path, files: Sequence[str] = (), run_note: str = "") -> str:
    """The terminal's summary (at most :data:`SHORT_LINES` lines); ``run_note`` ends the
    first line (runs made now, wall time)."""
    s = o.summary
    ok, failed = sum(s.ok.values()), sum(s.failed.values())
    lines = [f"{o.title}: {o.samples} samples x {len(s.variants)} variants, {ok} ok, {failed} failed"
             + (f" ({run_note})" if run_note else "")]
    metrics = o.primary[:5]
    if metrics:
        lines.append("places by mean place (win rate: share of samples where best; then how often that order holds):")
    for m in metrics:
        r = o.rankings[m]
        if not r.samples:
            lines.append(f"  {m}: no sample where every variant ran ok")
            continue
        win, order = r.win_rates, r.order()
        lines.append(f"  {m}: {' > '.join(f'{v} {percent(win[v])}' for v in order)}; "
                     f"this order in {percent(r.order_share(order))}")
    if metrics:
        m = metrics[0]
        parts = [f"{v} {percent(p.relative, True)} (better in {percent(p.better)})" for v, p in o.paired[m].items()]
        if parts:
            lines.append(f"against {o.baseline}, |{m}| (median paired change): {', '.join(parts)}")
        lines.append("top parameters (Spearman rho, largest |rho| over the variants; n.s. left out):")
    by = {(x.metric, x.variant, x.parameter): x for x in o.sensitivity}
    for m in metrics[:3]:
        tops = []
        for p in ranked(o.sensitivity, m)[:3]:
            found = [by[(m, v, p)] for v in s.variants if (m, v, p) in by and math.isfinite(by[(m, v, p)].spearman)]
            best = max(found, key=lambda x: abs(x.spearman), default=None)
            if best is not None and best.significant:
                tops.append(f"{p} {best.spearman:+.2f} ({best.variant})")
        lines.append(f"  {m}: {', '.join(tops) if tops else 'none significant'}")
    shown = ", ".join(files) if files else "summary.md"
    lines.append(f"results in {folder}/ ({shown})")
    if len(lines) > SHORT_LINES:  # the folder's line always stays
        lines = lines[:SHORT_LINES - 1] + lines[-1:]
    return "\n".join(lines) + "\n"
