"""Signals as numbers: expressions over recorded signals and the reducers of metrics.

* :mod:`cosim.signals.expressions`: ``reference.q1_ref - plant.q1``, parsed once, evaluated
  on numpy samples or as CasADi expressions;
* :mod:`cosim.signals.reducers`: mean, rms, max_abs, total_variation_rate, ... of samples,
  each one :class:`~cosim.signals.reducers.Reducer` of a registry (numeric and symbolic
  form, unit rule, regression tolerance).

Kept apart from :mod:`cosim.report` and :mod:`cosim.scenario`, which both use them.
"""

from cosim.signals.expressions import (
    FUNCTIONS, Expression, ExpressionError, parse_expression, signal_expression,
)
from cosim.signals.reducers import (
    REDUCERS, REGISTRY, Reducer, reduce, reduce_symbolic, reduced_unit, reducer,
)

__all__ = ["FUNCTIONS", "Expression", "ExpressionError", "parse_expression", "signal_expression",
           "REDUCERS", "REGISTRY", "Reducer", "reducer", "reduce", "reduce_symbolic", "reduced_unit"]
