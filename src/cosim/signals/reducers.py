"""Reducers: one number from a signal sampled at the communication points.

Every reducer is one :class:`Reducer` in ``_BUILTIN`` below, holding in one place what
the rest of the toolkit needs of it:

* ``numeric(t, y) -> float``: the value of the samples ``y`` (at least one) at times
  ``t`` (s) inside a metric's time window (:func:`reduce`; the metrics of a run);
* ``symbolic(t, y)``: the same on a CasADi row ``y`` (1 x n), ``t`` numeric
  (:func:`reduce_symbolic`; gradients for tuning and batches);
* ``unit(u) -> str``: the unit of the result for a signal in unit ``u``, ``""`` for a
  dimensionless one (:func:`reduced_unit`; ``metrics.json`` and the table);
* ``tolerance``: ``(rel, abs)`` for ``cosim regress`` when this reducer moves more
  between machines than the default (maxima, total variations of switching signals), or
  None for the default (:data:`cosim.regression.DEFAULT_TOLERANCES` is built from it);
* ``formula``: the definition, for the table below and the docs.

Numeric values are computed by the entry's accumulator (:mod:`cosim.signals.accumulate`):
the same bits whether the samples come in one array or chunk by chunk from a streamed
run. Adding a reducer is one entry in ``_BUILTIN``: the scenario loader (``REDUCERS``), the
metrics (:mod:`cosim.report.metrics`), the symbolic metrics and ``cosim regress`` read it
from here. With ``n`` samples and ``T = t[-1] - t[0]``:

{table}

``total_variation_rate`` of a torque is the paper's chattering measure (N.m/s: large for
a switching control, small for a smooth one).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any, Callable, Mapping

import numpy as np

from cosim.signals.accumulate import Accumulator, Extremum, Final, Kept, Std, SumOf

__all__ = ["Reducer", "REGISTRY", "REDUCERS", "reducer", "reduce", "reduce_symbolic",
           "reduced_unit", "reducer_table"]


@dataclass(frozen=True)
class Reducer:
    """One reducer: its numeric and symbolic forms, unit rule and regression tolerance."""

    name: str
    formula: str
    numeric: Callable[[np.ndarray, np.ndarray], float]
    symbolic: Callable[[np.ndarray, Any], Any]
    unit: Callable[[str], str]
    tolerance: tuple[float, float] | None = None  # (rel, abs) for cosim regress; None: the default
    # a fresh chunk-by-chunk state (cosim.signals.accumulate); None: the samples are kept
    # and ``numeric`` called once at the end
    accumulator: Callable[[], Accumulator] | None = None

    def start(self) -> Accumulator:
        """A fresh :class:`~cosim.signals.accumulate.Accumulator` of this reducer."""
        return self.accumulator() if self.accumulator is not None else Kept(self.numeric)


# -- unit rules (u: the signal's unit, "" when dimensionless) -----------------------------

def _same(u: str) -> str:
    return u


def _squared(u: str) -> str:
    return f"{u}^2" if u else ""


def _times_second(u: str) -> str:
    return f"{u}.s" if u else "s"


def _per_second(u: str) -> str:
    return f"{u}/s" if u else "1/s"


# -- forms that need more than one line ----------------------------------------------------

def _duration(t: np.ndarray) -> float:
    return float(t[-1] - t[0]) if len(t) > 1 else 0.0


def _integral_symbolic(t, y):
    import casadi as ca

    return ca.sum2(0.5 * (y[:, 1:] + y[:, :-1]) * ca.DM(np.diff(t)).T) if y.numel() > 1 else ca.MX(0)


def _tv_symbolic(t, y):
    import casadi as ca

    return ca.sum2(ca.fabs(y[:, 1:] - y[:, :-1])) if y.numel() > 1 else ca.MX(0)


def _tv_rate_symbolic(t, y):
    import casadi as ca

    duration = _duration(t) if y.numel() > 1 else 0.0
    return _tv_symbolic(t, y) / duration if duration > 0 else ca.MX(0)


def _ca():
    import casadi

    return casadi


_WIDE = (1e-4, 1e-12)       # extrema: one sample decides, libm differences show
_SWITCHING = (1e-3, 1e-9)   # total variation: every switch of a sign() adds up

def _acc(make: Callable[[], Accumulator]) -> Callable[[np.ndarray, np.ndarray], float]:
    """The numeric form of an accumulator: every sample in one chunk (the same bits as
    any chunking of them, :mod:`cosim.signals.accumulate`)."""
    def numeric(t, y) -> float:
        a = make()
        a.add(np.asarray(t, dtype=float), np.asarray(y, dtype=float))
        return a.value()
    return numeric


def _mean_of(terms):
    return lambda: SumOf(terms, lambda s, a: s / a.n)


def _pair_sum(terms, per_second: bool = False):
    if per_second:
        return lambda: SumOf(terms, lambda s, a: s / a.duration if a.duration > 0 else 0.0, pairs=True)
    return lambda: SumOf(terms, lambda s, a: s, pairs=True)


_MEAN = _mean_of(lambda t, y: y)
_MEAN_ABS = _mean_of(lambda t, y: np.abs(y))
_MEAN_SQUARE = _mean_of(lambda t, y: y ** 2)
_RMS = lambda: SumOf(lambda t, y: y ** 2, lambda s, a: math.sqrt(s / a.n))  # noqa: E731
_TRAPEZOIDS = _pair_sum(lambda t, y: 0.5 * (y[1:] + y[:-1]) * np.diff(t))
_TV = _pair_sum(lambda t, y: np.abs(np.diff(y)))
_TV_RATE = _pair_sum(lambda t, y: np.abs(np.diff(y)), per_second=True)
_MAX = lambda: Extremum(np.maximum)  # noqa: E731
_MIN = lambda: Extremum(np.minimum)  # noqa: E731
_MAX_ABS = lambda: Extremum(np.maximum, np.abs)  # noqa: E731

_BUILTIN = (
    Reducer("mean", "sum(y) / n", _acc(_MEAN),
            lambda t, y: _ca().sum2(y) / y.numel(), _same, None, _MEAN),
    Reducer("mean_abs", "sum(|y|) / n", _acc(_MEAN_ABS),
            lambda t, y: _ca().sum2(_ca().fabs(y)) / y.numel(), _same, None, _MEAN_ABS),
    Reducer("mean_square", "sum(y^2) / n", _acc(_MEAN_SQUARE),
            lambda t, y: _ca().sumsqr(y) / y.numel(), _squared, None, _MEAN_SQUARE),
    Reducer("rms", "sqrt(sum(y^2) / n)", _acc(_RMS),
            lambda t, y: _ca().sqrt(_ca().sumsqr(y) / y.numel()), _same, None, _RMS),
    Reducer("std", "sqrt(mean((y - mean y)^2))", _acc(Std),
            lambda t, y: _ca().sqrt(_ca().sumsqr(y - _ca().sum2(y) / y.numel()) / y.numel()), _same,
            None, Std),
    Reducer("max", "largest sample", _acc(_MAX),
            lambda t, y: _ca().mmax(y), _same, _WIDE, _MAX),
    Reducer("min", "smallest sample", _acc(_MIN),
            lambda t, y: _ca().mmin(y), _same, _WIDE, _MIN),
    Reducer("max_abs", "max |y|", _acc(_MAX_ABS),
            lambda t, y: _ca().mmax(_ca().fabs(y)), _same, _WIDE, _MAX_ABS),
    Reducer("integral", "trapezoidal integral over t", _acc(_TRAPEZOIDS), _integral_symbolic,
            _times_second, None, _TRAPEZOIDS),
    Reducer("total_variation", "sum |y[k+1] - y[k]|", _acc(_TV),
            _tv_symbolic, _same, _SWITCHING, _TV),
    Reducer("total_variation_rate", "total_variation / T (0 for T = 0)", _acc(_TV_RATE), _tv_rate_symbolic,
            _per_second, _SWITCHING, _TV_RATE),
    Reducer("final", "y[-1]", _acc(Final), lambda t, y: y[:, y.numel() - 1], _same, None, Final),
)

_BY_NAME: dict[str, Reducer] = {r.name: r for r in _BUILTIN}
#: every reducer by name, read-only
REGISTRY: Mapping[str, Reducer] = MappingProxyType(_BY_NAME)
#: the reducers' names, in table order (the keys a metric in a scenario file may use)
REDUCERS: tuple[str, ...] = tuple(REGISTRY)


def reducer(name: str) -> Reducer:
    """The reducer called ``name``; ``ValueError`` naming the known ones otherwise."""
    try:
        return REGISTRY[name]
    except (KeyError, TypeError):
        raise ValueError(f"unknown reducer {name!r}; reducers are {', '.join(REGISTRY)}") from None


def reduce(name: str, t: np.ndarray, y: np.ndarray) -> float:
    """Reducer ``name`` of the samples ``y`` at times ``t``."""
    r = reducer(name)
    with np.errstate(all="ignore"):
        return r.numeric(t, np.asarray(y, dtype=float))


def reduce_symbolic(name: str, t: np.ndarray, y):
    """The same on a CasADi row ``y`` (1 x n); ``t`` numeric."""
    return reducer(name).symbolic(t, y)


def reduced_unit(name: str, unit: str) -> str:
    """The unit of reducer ``name`` applied to a signal in ``unit``."""
    return reducer(name).unit(unit)


def reducer_table() -> str:
    """The reStructuredText table of every reducer (name, value, unit of a signal in u)."""
    rows = [(f"``{r.name}``", r.formula, r.unit("u")) for r in REGISTRY.values()]
    widths = [max(len(h), *(len(row[i]) for row in rows)) for i, h in enumerate(("reducer", "value", "unit"))]
    rule = "  ".join("=" * w for w in widths)
    lines = [rule, "  ".join(h.ljust(w) for h, w in zip(("reducer", "value", "unit"), widths)), rule]
    lines += ["  ".join(c.ljust(w) for c, w in zip(row, widths)).rstrip() for row in rows]
    return "\n".join([*lines, rule])


if __doc__:  # the table is drawn from the registry, so it cannot fall behind
    __doc__ = __doc__.replace("{table}", reducer_table())
