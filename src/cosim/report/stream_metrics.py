"""A scenario's metrics computed from a run's chunks as they come (a streamed run).

:class:`MetricSink` is a :class:`~cosim.master.recording.Sink`: each chunk's samples
inside a metric's window go through the metric's expression and into its reducer's
accumulator (:mod:`cosim.signals.accumulate`). The values are bit-identical to
:func:`cosim.report.metrics.metric_row` on the whole recording in memory, whatever the
chunking: the expressions are element by element and the reducers' summation order is
fixed by the sample index.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from cosim.scenario.schema import MetricsSpec
from cosim.signals.reducers import reducer

__all__ = ["MetricSink"]


class MetricSink:
    """The metrics of ``spec`` over the signals ``names`` (the recording's columns)."""

    def __init__(self, spec: MetricsSpec, names: Sequence[str]) -> None:
        self.spec = spec
        self.names = tuple(names)
        self._acc = {m.name: reducer(m.reducer).start() for m in spec.metrics if not m.terms}

    def _mask(self, m, t: np.ndarray) -> np.ndarray:
        # the same bounds as cosim.report.metrics._window (1e-9 relative)
        keep = np.ones(len(t), dtype=bool)
        if m.start is not None:
            keep &= t >= m.start - 1e-9 * max(1.0, abs(m.start))
        if m.stop is not None:
            keep &= t <= m.stop + 1e-9 * max(1.0, abs(m.stop))
        return keep

    def append(self, time: np.ndarray, values: np.ndarray) -> None:
        whole = None  # the chunk's columns, shared by every metric whose window covers it
        with np.errstate(all="ignore"):
            for m in self.spec.metrics:
                if m.terms:
                    continue
                keep = self._mask(m, time)
                if not keep.any():
                    continue
                if keep.all():
                    if whole is None:
                        whole = {n: values[:, i] for i, n in enumerate(self.names)}
                    t, signals = time, whole
                else:
                    t, v = time[keep], values[keep]
                    signals = {n: v[:, i] for i, n in enumerate(self.names)}
                y = np.broadcast_to(m.expression.evaluate(signals, t), t.shape)
                self._acc[m.name].add(t, np.asarray(y, dtype=float))

    def close(self) -> None:
        pass

    def checkpoint(self) -> dict:
        """Every accumulator's state (checkpoints of a run)."""
        return {name: acc.state() for name, acc in self._acc.items()}

    def restore(self, state: dict) -> None:
        for name, acc in self._acc.items():
            acc.restore(state[name])

    def values(self) -> dict[str, float]:
        """Every metric by name (a weighted sum after its terms; nan for an empty window)."""
        out: dict[str, float] = {}
        with np.errstate(all="ignore"):
            for m in self.spec.metrics:
                if m.terms:
                    out[m.name] = float(sum(w * out[name] for name, w in m.terms))
                else:
                    acc = self._acc[m.name]
                    out[m.name] = acc.value() if acc.n else math.nan
        return out
