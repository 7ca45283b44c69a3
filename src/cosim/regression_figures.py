"""The figure of one signal checked against its tube (``cosim regress``, ``cosim compare``).

Two panels sharing the time axis: the baseline, the run and the tube over the whole run;
below, the run minus the baseline inside the tube's half-widths (a tube of micro-units
around a signal of radians is invisible at the signal's scale). The first time out of
tolerance is a dotted line, the largest excursion a red marker on both panels. matplotlib's
object API on the Agg canvas; PNG bytes carry no date or version (as
:mod:`cosim.report.figure_render`).
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from cosim.signals.tube import TubeResult

__all__ = ["tube_figure", "figure_name"]


def figure_name(*parts: str) -> str:
    """A file stem from ``parts`` (scenario, variant, signal): ``.``, ``/`` and other
    characters a file name should not hold made ``_``."""
    return "-".join(re.sub(r"[^A-Za-z0-9_+-]", "_", p) for p in parts if p)


def tube_figure(path: Path | str, result: TubeResult, title: str, unit: str = "", labels=("baseline", "run"),
                dpi: float = 110) -> Path:
    """Draw ``result`` (its arrays; see the module docstring) to the PNG ``path``."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    t, y, b, lo, hi = result.time, result.run, result.baseline, result.lower, result.upper
    fig = Figure(figsize=(8.0, 5.0), dpi=dpi)
    FigureCanvasAgg(fig)
    top, bottom = fig.subplots(2, 1, sharex=True, gridspec_kw={"height_ratios": [3, 2]})
    suffix = f" ({unit})" if unit else ""
    top.fill_between(t, lo, hi, color="#9ecae1", alpha=0.6, linewidth=0, label="tube")
    top.plot(t, b, color="#444444", linewidth=1.2, label=labels[0])
    top.plot(t, y, color="#d95f02", linewidth=1.0, linestyle="--", label=labels[1])
    top.set_ylabel(result.name + suffix)
    bottom.fill_between(t, lo - b, hi - b, color="#9ecae1", alpha=0.6, linewidth=0)
    bottom.plot(t, y - b, color="#d95f02", linewidth=1.0)
    bottom.axhline(0.0, color="#444444", linewidth=0.8)
    bottom.set_ylabel(f"{labels[1]} - {labels[0]}{suffix}")
    bottom.set_xlabel("time (s)")
    if result.first_failure is not None:
        for ax in (top, bottom):
            ax.axvline(result.first_failure, color="grey", linestyle=":", linewidth=1.0,
                       label=f"first out of tolerance, t = {result.first_failure:.6g} s" if ax is top else None)
        j = int(np.argmin(np.abs(t - result.at)))
        top.plot([t[j]], [y[j]], "o", color="#e41a1c", markersize=6,
                 label=f"largest excursion {result.max_excursion:.3g}{' ' + unit if unit else ''} at t = {t[j]:.6g} s")
        bottom.plot([t[j]], [y[j] - b[j]], "o", color="#e41a1c", markersize=6)
    top.set_title(title, fontsize=10)
    top.legend(loc="lower left", bbox_to_anchor=(0.0, 1.08), ncol=2, fontsize=8, frameon=False)
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, format="png", metadata={"Software": "cosim"})
    return path
