"""The percentile table of a sweep: per variant and metric, over its ok runs.

Columns: the 5, 25, 50, 75 and 95th percentiles (numpy's default linear
interpolation), the mean, the number of ok runs and of failed runs. Printed on the
terminal and written to ``DIR/summary.md`` with the unit of each metric.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from cosim.scenario.schema import Scenario

__all__ = ["PERCENTILES", "Summary", "summarise", "format_summary", "write_summary", "metric_units"]

PERCENTILES = (5, 25, 50, 75, 95)


def metric_units(scenario: Scenario, names: Sequence[str]) -> dict[str, str]:
    """The unit of each metric column: the scenario's metric definitions with the units
    of the signals they read (from the first variant's description: nothing is built,
    loaded or run)."""
    import dataclasses

    from cosim.report.metrics import metric_units as units_of
    from cosim.scenario.description import describe

    d = describe(dataclasses.replace(scenario, engine="python", backend="inprocess"), scenario.comparison()[0])
    units = units_of(scenario.metrics, d.signal_units())
    return {n: units.get(n, "") for n in names}


@dataclass(frozen=True)
class Summary:
    """``stats[variant][metric]`` = {"p5": .., ..., "mean": .., "ok": n}; ``failed[variant]``."""

    variants: tuple[str, ...]
    metrics: tuple[str, ...]
    units: Mapping[str, str]
    stats: Mapping[str, Mapping[str, Mapping[str, float]]]
    failed: Mapping[str, int]
    ok: Mapping[str, int]


def summarise(rows: Sequence[dict], variants: Sequence[str], metrics: Sequence[str],
              units: Mapping[str, str]) -> Summary:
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
    return Summary(tuple(variants), tuple(metrics), dict(units), stats, failed, ok)


def format_summary(s: Summary, title: str = "") -> str:
    """The table as Markdown (also readable on a terminal)."""
    head = ["metric", "unit", *(f"p{p}" for p in PERCENTILES), "mean"]
    lines = [f"# {title}", ""] if title else []
    for v in s.variants:
        lines += [f"## {v}: {s.ok[v]} ok, {s.failed[v]} failed", "",
                  "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        for m in s.metrics:
            st = s.stats[v][m]
            cells = [m, s.units.get(m, ""), *(f"{st[f'p{p}']:.4g}" for p in PERCENTILES), f"{st['mean']:.4g}"]
            lines.append("| " + " | ".join(cells) + " |")
        lines.append("")
    return "\n".join(lines)


def write_summary(s: Summary, path: Path, title: str = "", notes: Sequence[str] = ()) -> Path:
    text = format_summary(s, title)
    if notes:
        text += "\n" + "\n".join(notes) + "\n"
    Path(path).write_text(text, encoding="utf-8")
    return Path(path)
