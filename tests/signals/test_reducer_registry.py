"""The reducer registry: each reducer's numeric and symbolic forms, unit rule and
regression tolerance in one entry, read by metrics, symbolic gradients and ``cosim regress``."""

import math

import casadi as ca
import numpy as np
import pytest

from cosim.master import Recording
from cosim.regression import DEFAULT_TOLERANCES, tolerance
from cosim.report import metric_symbolic, metric_units, metric_value
from cosim.scenario import MetricSpec
from cosim.signals import parse_expression
from cosim.signals import reducers
from cosim.signals.reducers import REDUCERS, REGISTRY, Reducer, reduce, reduced_unit, reducer

N = 801
TIME = np.linspace(0.0, 2.0, N)
BASE = 0.5 + 0.003 * np.sin(2 * math.pi * TIME) + 0.1 * TIME       # a unique max, sign changes none
DIRECTION = np.cos(3.0 * TIME) + 0.2 * TIME ** 2                    # the perturbation's shape


def _recording(p: float) -> Recording:
    y = BASE - 0.52 + p * DIRECTION  # crosses zero: mean_abs and max_abs see both signs
    return Recording(("u.y",), TIME, y[:, None])


def _spec(name: str) -> MetricSpec:
    return MetricSpec("m", name, parse_expression("u.y * 2"), start=0.25, stop=1.75)


def _check_flows_through(name: str, unit: str):
    """Numeric metric = reduce; symbolic metric = numeric and its gradient = a central
    difference of the numeric one; unit and regression tolerance from the entry."""
    entry = REGISTRY[name]
    spec = _spec(name)
    rec = _recording(0.0)
    keep = (TIME >= 0.25 - 1e-12) & (TIME <= 1.75 + 1e-12)
    assert metric_value(spec, rec) == reduce(name, TIME[keep], 2 * rec.values[keep, 0])

    p = ca.MX.sym("p")
    rows = {"u.y": ca.DM(BASE - 0.52).T + p * ca.DM(DIRECTION).T}
    expr = metric_symbolic(spec, rows, TIME)
    f = ca.Function("f", [p], [expr, ca.gradient(expr, p)])
    value, grad = (float(v) for v in f(0.0))
    assert value == pytest.approx(metric_value(spec, rec), rel=1e-12, abs=1e-15)
    h = 1e-6
    fd = (metric_value(spec, _recording(h)) - metric_value(spec, _recording(-h))) / (2 * h)
    assert grad == pytest.approx(fd, rel=1e-5, abs=1e-8)

    assert metric_units(_specs(spec), {"u.y": "rad"}) == {"m": entry.unit("rad")} == {"m": unit}
    rel, abs_ = tolerance(DEFAULT_TOLERANCES, "some_metric", name)
    expected = entry.tolerance or (DEFAULT_TOLERANCES["default"]["rel"], DEFAULT_TOLERANCES["default"]["abs"])
    assert (rel, abs_) == expected


def _specs(*metrics):
    from cosim.scenario import MetricsSpec

    return MetricsSpec(tuple(metrics))


@pytest.mark.parametrize("name", REDUCERS)
def test_every_registered_reducer_flows_through_metrics_gradients_and_regress(name):
    _check_flows_through(name, reduced_unit(name, "rad"))


def test_a_reducer_registered_once_is_usable_everywhere(monkeypatch):
    """One new entry (here peak-to-peak, with its own tolerance) and nothing else edited:
    the metrics compute it, its symbolic form differentiates, its unit follows the rule,
    cosim regress gives it its tolerance, and the docs table lists it."""
    ptp = Reducer("peak_to_peak", "max - min", lambda t, y: float(np.max(y) - np.min(y)),
                  lambda t, y: ca.mmax(y) - ca.mmin(y), lambda u: u, (2e-4, 1e-11))
    assert "peak_to_peak" not in REGISTRY and "peak_to_peak" not in DEFAULT_TOLERANCES
    monkeypatch.setitem(reducers._BY_NAME, "peak_to_peak", ptp)
    _check_flows_through("peak_to_peak", "rad")
    assert DEFAULT_TOLERANCES["peak_to_peak"] == {"rel": 2e-4, "abs": 1e-11}
    assert "``peak_to_peak``" in reducers.reducer_table()


def test_unknown_reducer_names_the_known_ones():
    for call in (lambda: reduce("median", TIME, BASE), lambda: reduced_unit("median", "rad"),
                 lambda: reducer("median")):
        with pytest.raises(ValueError, match="unknown reducer 'median'; reducers are mean, mean_abs"):
            call()


def test_registry_is_read_only_and_the_docstring_table_lists_every_reducer():
    with pytest.raises(TypeError):
        REGISTRY["x"] = REGISTRY["mean"]  # type: ignore[index]
    with pytest.raises(AttributeError):
        REGISTRY["mean"].name = "other"  # type: ignore[misc]
    for name in REDUCERS:
        assert f"``{name}``" in reducers.__doc__
    assert "{table}" not in reducers.__doc__


def test_default_tolerances_are_the_registry_ones_in_the_baselines_format():
    assert dict(DEFAULT_TOLERANCES["default"]) == {"rel": 1e-6, "abs": 1e-12}
    # the table the project's baselines were written with (scenarios/baselines/*.json)
    assert {k: dict(v) for k, v in DEFAULT_TOLERANCES.items()} == {
        "default": {"rel": 1e-6, "abs": 1e-12},
        "max": {"rel": 1e-4, "abs": 1e-12}, "min": {"rel": 1e-4, "abs": 1e-12},
        "max_abs": {"rel": 1e-4, "abs": 1e-12},
        "total_variation": {"rel": 1e-3, "abs": 1e-9}, "total_variation_rate": {"rel": 1e-3, "abs": 1e-9},
    }
