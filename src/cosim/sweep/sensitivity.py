"""Which sampled parameters a metric depends on: rank correlations from the sweep's own draws.

Per metric and variant, over that variant's ok runs:

* Spearman's rho: the Pearson correlation of the ranks (ties share their mean rank),
  monotone dependence on one parameter whatever the others do;
* PRCC, the partial rank correlation: the same after the linear effect of the other
  parameters' ranks is taken out of both (least-squares residuals), which separates parameters that move together with the metric only through
  another one.

Both get a two-sided p-value from Student's t with n - 2 (Spearman) or n - 1 - k (PRCC,
k parameters) degrees of freedom. A coefficient is *significant* when p < alpha / k
(Bonferroni over the k parameters of one metric and variant, alpha 0.05): with 14
parameters a ranking must not pick up noise from one of them in 1 in 20 cases. A
parameter that does not vary in a variant's runs (a one-value grid) gets NaN, never a
rank.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np
from scipy.stats import rankdata
from scipy.stats import t as student_t

__all__ = ["ALPHA", "Sensitivity", "spearman", "prcc", "sensitivities", "ranked"]

ALPHA = 0.05


@dataclass(frozen=True)
class Sensitivity:
    """One parameter's rank correlations with one metric of one variant over ``n`` runs."""

    metric: str
    variant: str
    parameter: str
    spearman: float
    p_spearman: float
    prcc: float
    p_prcc: float
    n: int
    threshold: float  # alpha / k: p below it is significant

    @property
    def significant(self) -> bool:
        return bool(self.p_spearman < self.threshold)


def _p_value(r: np.ndarray, dof: int) -> np.ndarray:
    r = np.asarray(r, dtype=float)
    if dof < 1:
        return np.full(r.shape, np.nan)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = r * np.sqrt(dof / np.maximum(1.0 - r * r, 1e-300))
    return np.where(np.isfinite(r), 2.0 * student_t.sf(np.abs(t), dof), np.nan)


def _ranks(x: np.ndarray) -> np.ndarray:
    return rankdata(x, axis=0).astype(float)


def _varies(x: np.ndarray) -> np.ndarray:
    return np.ptp(x, axis=0) > 0 if len(x) else np.zeros(x.shape[1:], dtype=bool)


def spearman(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Spearman's rho of each column of ``x`` (n x k) with ``y`` (n), and its p-values;
    NaN for a column (or a ``y``) that does not vary or for n < 3."""
    x, y = np.asarray(x, dtype=float).reshape(len(y), -1), np.asarray(y, dtype=float)
    n, k = x.shape
    rho = np.full(k, np.nan)
    ok = _varies(x) & bool(n >= 3 and np.ptp(y) > 0)
    if ok.any():
        rx, ry = _ranks(x[:, ok]), _ranks(y)
        rx, ry = rx - rx.mean(axis=0), ry - ry.mean()
        rho[ok] = np.clip(rx.T @ ry / np.sqrt((rx * rx).sum(axis=0) * (ry @ ry)), -1.0, 1.0)
    return rho, _p_value(rho, n - 2)


def prcc(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The partial rank correlation of each column of ``x`` with ``y`` given the other
    columns, and its p-values; NaN where a column does not vary or n <= k + 1."""
    x, y = np.asarray(x, dtype=float).reshape(len(y), -1), np.asarray(y, dtype=float)
    n, k = x.shape
    out = np.full(k, np.nan)
    ok = _varies(x)
    used = int(ok.sum())
    if not used or n <= used + 1 or not np.ptp(y) > 0:
        return out, np.full(k, np.nan)
    rx, ry = _ranks(x[:, ok]), _ranks(y)
    cols = np.flatnonzero(ok)
    for j in range(used):  # residuals of both after a least-squares fit on the other ranks
        others = np.column_stack([np.ones(n), np.delete(rx, j, axis=1)])
        ex = rx[:, j] - others @ np.linalg.lstsq(others, rx[:, j], rcond=None)[0]
        ey = ry - others @ np.linalg.lstsq(others, ry, rcond=None)[0]
        denom = math.sqrt(float(ex @ ex) * float(ey @ ey))
        out[cols[j]] = float(np.clip(ex @ ey / denom, -1.0, 1.0)) if denom > 1e-12 * n ** 3 else math.nan
    return out, _p_value(out, n - 1 - used)


def sensitivities(rows: Sequence[dict], variants: Sequence[str], parameters: Sequence[str],
                  metrics: Sequence[str], alpha: float = ALPHA) -> list[Sensitivity]:
    """Every (metric, variant, parameter) over the variant's ok runs whose metric is
    finite, in the order metrics, variants, parameters."""
    out = []
    threshold = alpha / max(1, len(parameters))
    for v in variants:
        good = [r for r in rows if r["variant"] == v and r["status"] == "ok"]
        for m in metrics:
            use = [r for r in good if math.isfinite(r[m])]
            x = np.array([[r[p] for p in parameters] for r in use], dtype=float).reshape(len(use), len(parameters))
            y = np.array([r[m] for r in use], dtype=float)
            rho, p_rho = spearman(x, y)
            pr, p_pr = prcc(x, y)
            out += [Sensitivity(m, v, p, float(rho[j]), float(p_rho[j]), float(pr[j]), float(p_pr[j]),
                                len(use), threshold) for j, p in enumerate(parameters)]
    order = {(m, v): i for i, (m, v) in enumerate((m, v) for m in metrics for v in variants)}
    return sorted(out, key=lambda s: order[(s.metric, s.variant)])


def ranked(items: Sequence[Sensitivity], metric: str, variant: str | None = None) -> list[str]:
    """The parameters of ``metric`` by decreasing |rho| (of ``variant``, or the largest
    over the variants); NaN last, ties in the sweep's order."""
    best: dict[str, float] = {}
    for s in items:
        if s.metric == metric and (variant is None or s.variant == variant):
            a = abs(s.spearman) if math.isfinite(s.spearman) else -1.0
            best[s.parameter] = max(best.get(s.parameter, -1.0), a)
    return sorted(best, key=lambda p: -best[p])
