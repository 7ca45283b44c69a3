"""Which variant is best, sample by sample: paired differences, win rates, rank frequencies.

Every variant of a sweep runs on the same draws (common random numbers), so the runs of
one ``sample`` are a matched set: the difference of two variants on one sample holds the
plant fixed, and its spread is far smaller than the spread of either variant alone.

* :func:`paired_differences`: ``metric(variant) - metric(baseline)`` per sample where both
  ran ok;
* :func:`rankings`: per metric, on the samples where every variant ran ok, each
  variant's place (1 = best) and how often it took each place; the *win rate* is the
  share of first places; the *modal order* the most frequent full order and its share.

Better is closer to zero (the smaller ``|value|``): the metrics here are errors, efforts
and chatter (>= 0, less is better) or signed mean errors (best at 0). Equal values share
the better place (so win rates may sum above 100 %). The baseline is ``sweep.baseline``,
by default the sweep's first variant (in the project's scenarios the paper's controller,
the one the question is about).
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np
from scipy.stats import rankdata

__all__ = ["Paired", "Ranking", "matched", "paired_differences", "rankings", "baseline_of"]


def baseline_of(variants: Sequence[str], baseline: str | None) -> str:
    """``baseline`` or, when None, the first variant."""
    return baseline if baseline is not None else variants[0]


def matched(rows: Sequence[dict], variants: Sequence[str], metric: str) -> tuple[list[int], np.ndarray]:
    """The samples where every one of ``variants`` ran ok with a finite ``metric``, and
    the values (samples x variants)."""
    by: dict[int, dict[str, float]] = {}
    for r in rows:
        if r["status"] == "ok" and r["variant"] in variants and math.isfinite(r[metric]):
            by.setdefault(r["sample"], {})[r["variant"]] = float(r[metric])
    samples = sorted(s for s, got in by.items() if len(got) == len(variants))
    values = np.array([[by[s][v] for v in variants] for s in samples], dtype=float)
    return samples, values.reshape(len(samples), len(variants))


@dataclass(frozen=True)
class Paired:
    """``differences``: ``variant - baseline`` on each sample both ran ok (sample order);
    ``relative``: the median of ``(|variant| - |baseline|) / |baseline|`` (negative: the
    variant is better); ``better``: the share of
    those samples where the variant was better (``|variant| < |baseline|``)."""

    metric: str
    variant: str
    baseline: str
    differences: np.ndarray
    relative: float
    better: float


def paired_differences(rows: Sequence[dict], variants: Sequence[str], metrics: Sequence[str],
                       baseline: str) -> dict[str, dict[str, Paired]]:
    """``out[metric][variant]`` for every variant but the baseline."""
    out: dict[str, dict[str, Paired]] = {}
    for m in metrics:
        out[m] = {}
        for v in variants:
            if v == baseline:
                continue
            _, pairs = matched(rows, (v, baseline), m)
            d = pairs[:, 0] - pairs[:, 1]
            with np.errstate(divide="ignore", invalid="ignore"):  # of |value|: signed means too
                rel = (np.abs(pairs[:, 0]) - np.abs(pairs[:, 1])) / np.abs(pairs[:, 1])
            rel = rel[np.isfinite(rel)]
            out[m][v] = Paired(m, v, baseline, d, float(np.median(rel)) if len(rel) else math.nan,
                               float(np.mean(np.abs(pairs[:, 0]) < np.abs(pairs[:, 1]))) if len(d) else math.nan)
    return out


@dataclass(frozen=True)
class Ranking:
    """One metric's places: ``counts[i, j]`` samples where ``variants[i]`` was (j+1)-th."""

    metric: str
    variants: tuple[str, ...]
    counts: np.ndarray
    samples: int
    orders: Mapping[tuple[str, ...], int]  # each full order (best first): its number of samples

    @property
    def modal_order(self) -> tuple[str, ...]:
        return max(self.orders, key=lambda o: self.orders[o]) if self.orders else ()

    @property
    def modal_count(self) -> int:
        return self.orders.get(self.modal_order, 0)

    def order_share(self, order: Sequence[str]) -> float:
        """The share of samples whose full order is ``order``."""
        return self.orders.get(tuple(order), 0) / self.samples if self.samples else math.nan

    def shares(self) -> np.ndarray:
        return self.counts / self.samples if self.samples else np.full(self.counts.shape, np.nan)

    @property
    def win_rates(self) -> dict[str, float]:
        return dict(zip(self.variants, self.shares()[:, 0].tolist()))

    @property
    def mean_ranks(self) -> dict[str, float]:
        places = np.arange(1, len(self.variants) + 1)
        if not self.samples:
            return {v: math.nan for v in self.variants}
        return dict(zip(self.variants, (self.counts @ places / self.samples).tolist()))

    def order(self) -> tuple[str, ...]:
        """The variants by mean place (ties: by win rate, then the sweep's order)."""
        mean, win = self.mean_ranks, self.win_rates
        return tuple(sorted(self.variants, key=lambda v: (mean[v], -win[v])))


def rankings(rows: Sequence[dict], variants: Sequence[str], metrics: Sequence[str]) -> dict[str, Ranking]:
    out = {}
    k = len(variants)
    for m in metrics:
        _, values = matched(rows, variants, m)
        counts = np.zeros((k, k), dtype=int)
        orders: Counter = Counter()
        if len(values):
            places = rankdata(np.abs(values), method="min", axis=1).astype(int)  # 1 = best
            for i in range(k):
                counts[i] = np.bincount(places[:, i] - 1, minlength=k)
            for row in places:  # ties keep the sweep's order inside the full order
                orders[tuple(variants[i] for i in np.lexsort((np.arange(k), row)))] += 1
        out[m] = Ranking(m, tuple(variants), counts, len(values), dict(sorted(orders.items())))
    return out
