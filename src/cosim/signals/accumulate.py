"""Reductions fed chunk by chunk, giving the same bits however the samples are chunked.

A metric of a long run is computed from the recording's chunks as they come
(:mod:`cosim.report.stream_metrics`), and of a recording held in memory in one call
(:func:`cosim.signals.reducers.reduce`); both go through an :class:`Accumulator` here, so
they agree to the last bit. The order of every floating-point operation is fixed by the
sample index, never by where a chunk ends:

* sums (``mean``, ``rms``, ``integral``, ``total_variation``...) add their terms in
  blocks of :data:`BLOCK` consecutive terms counted from the window's first sample, each
  block by numpy's ``add.reduce`` on a contiguous copy, and the block sums exactly
  (``math.fsum``, which does not depend on their order);
* terms that join two samples (trapezoids, differences) carry the previous sample over
  from one chunk to the next;
* ``std`` combines each block's count, mean and squared deviations in block order
  (Chan et al.'s pairwise update);
* extrema and the final value do not depend on any order.

Against numpy's single ``np.mean`` over the whole array (what metrics were before) a sum
differs by rounding only: at most about 1e-16 of ``sum |terms|`` per block.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["BLOCK", "Accumulator", "BlockSum", "SumOf", "Extremum", "Final", "Std", "Kept"]

#: terms per block of a sum (fixed: it decides the summation order)
BLOCK = 4096


class BlockSum:
    """The sum of a stream of terms, in fixed blocks of :data:`BLOCK` (module docstring)."""

    def __init__(self) -> None:
        self._buf = np.empty(BLOCK)
        self._fill = 0
        self._sums: list[float] = []

    def add(self, terms: np.ndarray) -> None:
        terms = np.asarray(terms, dtype=float).ravel()
        i = 0
        while i < len(terms):
            take = min(BLOCK - self._fill, len(terms) - i)
            self._buf[self._fill:self._fill + take] = terms[i:i + take]
            self._fill += take
            i += take
            if self._fill == BLOCK:
                self._sums.append(float(np.add.reduce(self._buf)))
                self._fill = 0

    def total(self) -> float:
        rest = [float(np.add.reduce(self._buf[:self._fill]))] if self._fill else []
        return math.fsum(self._sums + rest)

    def state(self) -> dict:
        """The block sums and the partial block (checkpoints of a run)."""
        return {"sums": list(self._sums), "partial": self._buf[:self._fill].copy()}

    def restore(self, state: dict) -> None:
        partial = np.asarray(state["partial"], dtype=float)
        self._sums = [float(x) for x in state["sums"]]
        self._fill = len(partial)
        self._buf[:self._fill] = partial


class Accumulator:
    """One reducer's state over the samples ``(t, y)`` added so far (in time order)."""

    def __init__(self) -> None:
        self.n = 0
        self.t_first = math.nan
        self.t_last = math.nan

    def add(self, t: np.ndarray, y: np.ndarray) -> None:
        if len(t):
            if self.n == 0:
                self.t_first = float(t[0])
            self.t_last = float(t[-1])
            self._add(t, y)
            self.n += len(t)

    def _add(self, t: np.ndarray, y: np.ndarray) -> None:
        raise NotImplementedError

    def value(self) -> float:
        raise NotImplementedError

    @property
    def duration(self) -> float:
        return self.t_last - self.t_first if self.n > 1 else 0.0

    def state(self) -> dict:
        """Everything the accumulator has gathered, as plain data (checkpoints of a run):
        its fields but the functions it was built with, a :class:`BlockSum` by its state."""
        out = {}
        for key, value in vars(self).items():
            if isinstance(value, BlockSum):
                out[key] = ("BlockSum", value.state())
            elif isinstance(value, np.ndarray):
                out[key] = value.copy()
            elif isinstance(value, list):
                out[key] = [v.copy() if isinstance(v, np.ndarray) else v for v in value]
            elif not callable(value):
                out[key] = value
        return out

    def restore(self, state: dict) -> None:
        """Continue from :meth:`state` (an accumulator of the same reducer)."""
        for key, value in state.items():
            if isinstance(value, tuple) and len(value) == 2 and value[0] == "BlockSum":
                getattr(self, key).restore(value[1])
            elif isinstance(value, np.ndarray) and isinstance(getattr(self, key, None), np.ndarray):
                getattr(self, key)[:len(value)] = value  # a fixed block buffer: refilled in place
            else:
                setattr(self, key, value)


class SumOf(Accumulator):
    """``finish(sum of terms, accumulator)``; ``terms(t, y)`` of one sample each, or with
    ``pairs=True`` ``terms(t_prev_and_t, y_prev_and_y)`` of each pair of neighbours."""

    def __init__(self, terms, finish, pairs: bool = False) -> None:
        super().__init__()
        self._terms, self._finish, self._pairs = terms, finish, pairs
        self._sum = BlockSum()
        self._prev: tuple[float, float] | None = None

    def _add(self, t, y) -> None:
        if self._pairs:
            if self._prev is not None:
                t = np.concatenate(([self._prev[0]], t))
                y = np.concatenate(([self._prev[1]], y))
            self._prev = (float(t[-1]), float(y[-1]))
            if len(y) < 2:
                return
        self._sum.add(self._terms(t, y))

    def value(self) -> float:
        return float(self._finish(self._sum.total(), self))


class Extremum(Accumulator):
    """The largest (``np.maximum``) or smallest (``np.minimum``) of ``of(y)``."""

    def __init__(self, pick, of=None) -> None:
        super().__init__()
        self._pick, self._of = pick, of
        self._best = None

    def _add(self, t, y) -> None:
        v = (self._of(y) if self._of else y)
        best = self._pick.reduce(v)
        self._best = best if self._best is None else self._pick(self._best, best)

    def value(self) -> float:
        return float(self._best)


class Final(Accumulator):
    """The last sample."""

    def _add(self, t, y) -> None:
        self._last = float(y[-1])

    def value(self) -> float:
        return self._last


class Std(Accumulator):
    """Population standard deviation: per block (count, mean, squared deviations),
    combined in block order (Chan, Golub and LeVeque's update)."""

    def __init__(self) -> None:
        super().__init__()
        self._buf = np.empty(BLOCK)
        self._fill = 0
        self._count, self._mean, self._m2 = 0, 0.0, 0.0

    def _add(self, t, y) -> None:
        y = np.asarray(y, dtype=float).ravel()
        i = 0
        while i < len(y):
            take = min(BLOCK - self._fill, len(y) - i)
            self._buf[self._fill:self._fill + take] = y[i:i + take]
            self._fill += take
            i += take
            if self._fill == BLOCK:
                self._merge(self._buf)
                self._fill = 0

    def _merge(self, block: np.ndarray) -> None:
        self._count, self._mean, self._m2 = _chan(self._count, self._mean, self._m2, block)

    def value(self) -> float:
        count, mean, m2 = self._count, self._mean, self._m2
        if self._fill:  # the partial block, merged without changing the state
            count, mean, m2 = _chan(count, mean, m2, self._buf[:self._fill].copy())
        return math.sqrt(m2 / count) if count else math.nan


def _chan(count: int, mean: float, m2: float, block: np.ndarray) -> tuple[int, float, float]:
    nb = len(block)
    mb = float(np.add.reduce(block)) / nb
    m2b = float(np.add.reduce((block - mb) ** 2))
    n = count + nb
    delta = mb - mean
    return n, mean + delta * nb / n, m2 + m2b + delta * delta * count * nb / n


class Kept(Accumulator):
    """Any ``numeric(t, y)`` of a reducer without an accumulator: keeps every sample
    (memory grows with the window), then calls it once."""

    def __init__(self, numeric) -> None:
        super().__init__()
        self._numeric = numeric
        self._t: list[np.ndarray] = []
        self._y: list[np.ndarray] = []

    def _add(self, t, y) -> None:
        self._t.append(np.array(t, dtype=float))
        self._y.append(np.array(y, dtype=float))

    def value(self) -> float:
        return float(self._numeric(np.concatenate(self._t), np.concatenate(self._y)))
