"""Metrics on signals whose values are known in closed form: the paper's set as reducers
of expressions, time windows, units, the symbolic form against the numeric one."""

import math

import casadi as ca
import numpy as np
import pytest

from cosim.master import Recording
from cosim.report import metric_row, metric_symbolic, metric_units, metric_value, metrics_document
from cosim.scenario import MetricSpec, MetricsSpec, Variant, VariantRun
from cosim.signals import REDUCERS, parse_expression

E = "r.q_ref - p.q"


def _m(name, reducer, text, **kw):
    return MetricSpec(name, reducer, parse_expression(text), **kw)


def _sine(n=200001):
    # e = A sin(2 pi t) over whole periods; tau = 0.2 cos(2 pi t)
    t = np.linspace(0.0, 2.0, n)
    A = 0.003
    q_ref = 0.5 + 0 * t
    q = q_ref - A * np.sin(2 * math.pi * t)
    tau = 0.2 * np.cos(2 * math.pi * t)
    return A, Recording(("p.q", "r.q_ref", "c.tau"), t, np.column_stack([q, q_ref, tau]))


def test_the_paper_metrics_of_a_sine_error():
    A, rec = _sine()
    spec = MetricsSpec((_m("e", "mean", E), _m("mean_abs_e", "mean_abs", E), _m("mse", "mean_square", E),
                        _m("max_abs_e", "max_abs", E), _m("rms_tau", "rms", "c.tau"),
                        _m("chattering", "total_variation_rate", "c.tau")))
    m = metric_row(spec, rec)
    assert m["e"] == pytest.approx(0.0, abs=1e-12)
    # sample means over the n + 1 points differ from the integrals by O(1/n)
    assert m["mean_abs_e"] == pytest.approx(2 * A / math.pi, rel=1e-4)
    assert m["mse"] == pytest.approx(A**2 / 2, rel=1e-5)
    assert m["max_abs_e"] == pytest.approx(A, rel=1e-9)
    assert m["rms_tau"] == pytest.approx(0.2 / math.sqrt(2), rel=1e-5)
    assert m["chattering"] == pytest.approx(0.8, rel=1e-6)  # N.m/s: 4 x 0.2 per 1 s period


def test_other_reducers_in_closed_form():
    A, rec = _sine()
    assert metric_value(_m("i", "integral", "c.tau ^ 2"), rec) == pytest.approx(0.04, rel=1e-9)  # int 0.04 cos^2 over 2 s
    assert metric_value(_m("s", "std", "c.tau"), rec) == pytest.approx(0.2 / math.sqrt(2), rel=1e-5)
    assert metric_value(_m("f", "final", "c.tau"), rec) == pytest.approx(0.2)
    assert metric_value(_m("tv", "total_variation", "c.tau"), rec) == pytest.approx(1.6, rel=1e-6)
    assert metric_value(_m("mx", "max", "t"), rec) == 2.0 and metric_value(_m("mn", "min", "-c.tau"), rec) == -0.2


def test_a_time_window_keeps_only_its_samples():
    t = np.arange(11) * 0.5  # 0 .. 5 s
    rec = Recording(("a.x",), t, t[:, None].copy())
    assert metric_value(_m("after", "mean", "a.x", start=4.0), rec) == pytest.approx(4.5)  # 4.0, 4.5, 5.0
    assert metric_value(_m("w", "mean", "a.x", start=1.0, stop=2.0), rec) == pytest.approx(1.5)
    assert metric_value(_m("n", "final", "a.x", stop=0.7), rec) == 0.5
    assert math.isnan(metric_value(_m("none", "mean", "a.x", start=6.0), rec))
    # t_k = t0 + k h is rounded: a window edge on a communication point keeps it
    t = 0.0 + np.arange(5001) * 0.001
    rec = Recording(("a.x",), t, np.ones((5001, 1)))
    assert metric_value(_m("k", "total_variation_rate", "a.x + t", start=4.0), rec) == pytest.approx(1.0)
    assert np.sum(t >= 4.0) + 1 == 1001 + 1  # (4.0 itself is 4.000000000000001 or not: kept either way)


def test_sign_of_e_follows_the_expression():
    t = np.linspace(0, 1, 11)
    rec = Recording(("p.q", "r.q_ref"), t, np.column_stack([np.zeros(11), np.full(11, 0.002)]))
    assert metric_value(_m("e", "mean", E), rec) == pytest.approx(0.002)


def test_switching_signal_chatters_more_than_smooth():
    t = np.linspace(0, 1, 1001)
    rec = Recording(("c.a", "c.b"), t, np.column_stack([0.1 * np.sin(t), 0.1 * np.sign(np.sin(500 * t))]))
    smooth = metric_value(_m("s", "total_variation_rate", "c.a"), rec)
    switching = metric_value(_m("w", "total_variation_rate", "c.b"), rec)
    assert switching > 100 * smooth


def test_path_metrics():
    t = np.arange(3.0)
    rec = Recording(("p.x", "p.y", "r.x", "r.y"), t,
                    np.column_stack([[0.0, 0.003, 0.0], [0.004, 0.0, 0.0], np.zeros(3), np.zeros(3)]))
    d = "hypot(p.x - r.x, p.y - r.y)"
    assert metric_value(_m("mx", "max", d), rec) == pytest.approx(0.004)
    assert metric_value(_m("rms", "rms", d), rec) == pytest.approx(math.sqrt((0.004**2 + 0.003**2) / 3))


def test_units_follow_signals_and_reducer_and_unit_is_the_one_shown():
    spec = MetricsSpec((_m("mse", "mean_square", E), _m("ch", "total_variation_rate", "c.tau"),
                        _m("i", "integral", "c.tau"), _m("mix", "mean", "p.q * c.tau"),
                        _m("given", "mean", "p.q / c.tau", unit="mrad/N.m")))
    units = metric_units(spec, {"p.q": "rad", "r.q_ref": "rad", "c.tau": "N.m"})
    # the values' unit is the inferred one even where unit: is given (unit: is how it is shown)
    assert units == {"mse": "rad^2", "ch": "N.m/s", "i": "N.m.s", "mix": "rad.N.m", "given": "rad/N.m"}
    # signals without units: the unit written is the metric's own
    assert metric_units(spec, {})["given"] == "mrad/N.m" and metric_units(spec, {})["mse"] == ""
    A, rec = _sine(101)
    run = VariantRun(Variant("v", "V"), rec, signal_units={"p.q": "rad", "r.q_ref": "rad", "c.tau": "N.m"})
    doc = metrics_document("s", [run], spec)
    assert doc["metrics"]["mse"]["unit"] == "rad^2" and doc["metrics"]["mse"]["reducer"] == "mean_square"
    assert doc["variants"]["v"]["values"]["mse"] == metric_value(spec.metrics[0], rec)


@pytest.mark.parametrize("reducer", REDUCERS)
def test_symbolic_metric_equals_the_numeric_one(reducer):
    A, rec = _sine(1001)
    spec = _m("x", reducer, "(r.q_ref - p.q) * 100 + 0.3 * c.tau", start=0.25)
    rows = {n: ca.DM(rec.column(n)).T for n in rec.names}
    value = float(ca.evalf(metric_symbolic(spec, rows, rec.time)))
    assert value == pytest.approx(metric_value(spec, rec), rel=1e-12, abs=1e-15)
