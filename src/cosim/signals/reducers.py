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

Adding a reducer is one entry in ``_BUILTIN``: the scenario loader (``REDUCERS``), the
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


def _integral(t, y) -> float:
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(t))) if len(y) > 1 else 0.0


def _integral_symbolic(t, y):
    import casadi as ca

    return ca.sum2(0.5 * (y[:, 1:] + y[:, :-1]) * ca.DM(np.diff(t)).T) if y.numel() > 1 else ca.MX(0)


def _tv_symbolic(t, y):
    import casadi as ca

    return ca.sum2(ca.fabs(y[:, 1:] - y[:, :-1])) if y.numel() > 1 else ca.MX(0)


def _tv_rate(t, y) -> float:
    duration = _duration(t) if len(y) > 1 else 0.0
    return float(np.sum(np.abs(np.diff(y)))) / duration if duration > 0 else 0.0


def _tv_rate_symbolic(t, y):
    import casadi as ca

    duration = _duration(t) if y.numel() > 1 else 0.0
    return _tv_symbolic(t, y) / duration if duration > 0 else ca.MX(0)


def _ca():
    import casadi

    return casadi


_WIDE = (1e-4, 1e-12)       # extrema: one sample decides, libm differences show
_SWITCHING = (1e-3, 1e-9)   # total variation: every switch of a sign() adds up

_BUILTIN = (
    Reducer("mean", "sum(y) / n", lambda t, y: float(np.mean(y)),
            lambda t, y: _ca().sum2(y) / y.numel(), _same),
    Reducer("mean_abs", "sum(|y|) / n", lambda t, y: float(np.mean(np.abs(y))),
            lambda t, y: _ca().sum2(_ca().fabs(y)) / y.numel(), _same),
    Reducer("mean_square", "sum(y^2) / n", lambda t, y: float(np.mean(y ** 2)),
            lambda t, y: _ca().sumsqr(y) / y.numel(), _squared),
    Reducer("rms", "sqrt(sum(y^2) / n)", lambda t, y: float(math.sqrt(np.mean(y ** 2))),
            lambda t, y: _ca().sqrt(_ca().sumsqr(y) / y.numel()), _same),
    Reducer("std", "sqrt(mean((y - mean y)^2))", lambda t, y: float(np.std(y)),
            lambda t, y: _ca().sqrt(_ca().sumsqr(y - _ca().sum2(y) / y.numel()) / y.numel()), _same),
    Reducer("max", "largest sample", lambda t, y: float(np.max(y)),
            lambda t, y: _ca().mmax(y), _same, _WIDE),
    Reducer("min", "smallest sample", lambda t, y: float(np.min(y)),
            lambda t, y: _ca().mmin(y), _same, _WIDE),
    Reducer("max_abs", "max |y|", lambda t, y: float(np.max(np.abs(y))),
            lambda t, y: _ca().mmax(_ca().fabs(y)), _same, _WIDE),
    Reducer("integral", "trapezoidal integral over t", _integral, _integral_symbolic, _times_second),
    Reducer("total_variation", "sum |y[k+1] - y[k]|", lambda t, y: float(np.sum(np.abs(np.diff(y)))),
            _tv_symbolic, _same, _SWITCHING),
    Reducer("total_variation_rate", "total_variation / T (0 for T = 0)", _tv_rate, _tv_rate_symbolic,
            _per_second, _SWITCHING),
    Reducer("final", "y[-1]", lambda t, y: float(y[-1]), lambda t, y: y[:, y.numel() - 1], _same),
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
