"""Requirement checks on signals: forms, margins, worst times, settling, chunking."""

import math

import numpy as np
import pytest

from cosim.signals.expressions import parse_expression
from cosim.signals.requirements import (Condition, MetricBound, RequirementSink, SignalCheck,
                                        check_signals)

H = 1e-3
T = np.round(np.arange(0, 10 + H / 2, H), 12)


def _cond(text, op, bound):
    return Condition(parse_expression(text), op, bound)


def _run(checks, y, completed=True, t=T):
    return check_signals(checks, t, np.asarray(y, dtype=float).reshape(len(t), -1), ["u.y"], completed)


def test_always_margin_is_the_smallest_slack_at_the_peak():
    y = np.sin(2 * np.pi * 0.25 * T)  # peaks +1 at t = 1 s, 5 s, 9 s
    v = _run({"r": SignalCheck("always", _cond("u.y", "<", 1.1))}, y)["r"]
    assert v.passed and v.margin == pytest.approx(0.1, abs=1e-12) and v.at == pytest.approx(1.0)
    v = _run({"r": SignalCheck("always", _cond("u.y", "<", 0.9))}, y)["r"]
    assert not v.passed and v.margin == pytest.approx(-0.1, abs=1e-12) and v.at == pytest.approx(1.0)
    # a window that leaves out the first peak moves the worst point to the next
    v = _run({"r": SignalCheck("always", _cond("u.y", "<", 1.1), start=2.0)}, y)["r"]
    assert v.at == pytest.approx(5.0)


def test_strict_and_non_strict_at_the_bound():
    y = np.minimum(T, 2.0)  # reaches exactly 2.0 and stays
    assert _run({"r": SignalCheck("always", _cond("u.y", "<=", 2.0))}, y)["r"].passed
    v = _run({"r": SignalCheck("always", _cond("u.y", "<", 2.0))}, y)["r"]
    assert not v.passed and v.margin == 0.0 and v.at == pytest.approx(2.0)


def test_never_and_eventually():
    y = T.copy()  # a ramp: 0..10
    never = _run({"r": SignalCheck("never", _cond("u.y", ">", 5.0), stop=4.0)}, y)["r"]
    assert never.passed and never.margin == pytest.approx(1.0) and never.at == pytest.approx(4.0)
    never = _run({"r": SignalCheck("never", _cond("u.y", ">", 5.0))}, y)["r"]
    assert not never.passed and never.margin == pytest.approx(-5.0) and never.at == pytest.approx(10.0)
    ev = _run({"r": SignalCheck("eventually", _cond("u.y", ">=", 7.5))}, y)["r"]
    assert ev.passed and ev.at == pytest.approx(10.0) and ev.margin == pytest.approx(2.5)
    ev = _run({"r": SignalCheck("eventually", _cond("u.y", ">=", 7.5), stop=6.0)}, y)["r"]
    assert not ev.passed and ev.margin == pytest.approx(-1.5)


def test_settling_time_of_a_first_order_decay_after_an_event():
    tau, event, bound = 0.2, 4.0, 0.01
    e = np.where(T < event, 0.0, np.exp(-(T - event) / tau))
    # |e| < 0.01 from event + tau ln 100 = 4.921 s on
    expected = tau * math.log(1 / bound)
    ok = SignalCheck("settle", _cond("abs(u.y)", "<", bound), event=event, within=1.0)
    v = _run({"r": ok}, e)["r"]
    assert v.passed
    assert expected <= v.settling_time <= expected + H + 1e-12
    assert v.at == pytest.approx(event + 1.0)  # the worst sample: first of the checked region
    assert v.margin == pytest.approx(bound - math.exp(-1.0 / tau), rel=1e-9)
    late = _run({"r": SignalCheck("settle", _cond("abs(u.y)", "<", bound), event=event, within=0.5)}, e)["r"]
    assert not late.passed and late.settling_time == v.settling_time
    assert late.margin == pytest.approx(bound - math.exp(-0.5 / tau), rel=1e-9)


def test_settle_that_never_settles_and_one_that_held_from_the_event():
    osc = np.where(T < 4, 0.0, 0.5 * np.sin(20 * T))
    v = _run({"r": SignalCheck("settle", _cond("abs(u.y)", "<", 0.1), event=4.0, within=1.0)}, osc)["r"]
    assert not v.passed and v.settling_time is None and "never settles" in v.message
    calm = np.zeros_like(T)
    v = _run({"r": SignalCheck("settle", _cond("abs(u.y)", "<", 0.1), event=4.0, within=1.0)}, calm)["r"]
    assert v.passed and v.settling_time == 0.0


def test_a_nan_sample_fails_and_is_named():
    y = np.zeros_like(T)
    y[3000] = np.nan
    v = _run({"r": SignalCheck("always", _cond("u.y", "<", 1.0))}, y)["r"]
    assert not v.passed and math.isnan(v.margin) and v.at == pytest.approx(3.0) and "NaN" in v.message


def test_a_run_that_stopped_early_is_not_known_to_hold():
    t = T[:5001]
    y = np.zeros_like(t)
    checks = {"a": SignalCheck("always", _cond("u.y", "<", 1.0)),
              "e": SignalCheck("eventually", _cond("u.y", "<", 1.0))}
    v = _run(checks, y, completed=False, t=t)
    assert not v["a"].passed and "recorded only to t = 5" in v["a"].message
    assert v["e"].passed  # met before the run stopped
    # a window inside what was recorded is known
    inside = _run({"a": SignalCheck("always", _cond("u.y", "<", 1.0), stop=4.0)}, y, completed=False, t=t)
    assert inside["a"].passed


def test_empty_window_fails():
    v = _run({"r": SignalCheck("always", _cond("u.y", "<", 1.0), start=20.0)}, np.zeros_like(T))["r"]
    assert not v.passed and "no sample" in v.message


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_chunked_equals_whole(seed):
    rng = np.random.default_rng(seed)
    y = np.where(T < 4, 0.0, np.exp(-(T - 4) / 0.3) * np.cos(15 * T)) + 1e-3 * rng.standard_normal(len(T))
    checks = {
        "always": SignalCheck("always", _cond("abs(u.y)", "<", 0.5), start=1.0),
        "never": SignalCheck("never", _cond("u.y", ">", 0.8)),
        "eventually": SignalCheck("eventually", _cond("u.y", "<", -0.5), stop=6.0),
        "settle": SignalCheck("settle", _cond("abs(u.y)", "<", 0.01), event=4.0, within=1.5),
    }
    values = y.reshape(-1, 1)
    whole = check_signals(checks, T, values, ["u.y"])
    sink = RequirementSink(checks, ["u.y"])
    cuts = np.sort(rng.choice(np.arange(1, len(T)), size=40, replace=False))
    for a, b in zip([0, *cuts], [*cuts, len(T)]):
        sink.append(T[a:b], values[a:b])
    assert sink.verdicts() == whole
    assert whole["settle"].settling_time is not None  # the comparison covers a settling found


def test_metric_bound():
    b = MetricBound(high=4e-6, factor=1e6)  # rad^2 checked, margin in mrad^2
    v = b.verdict(3e-6)
    assert v.passed and v.margin == pytest.approx(1.0)
    v = b.verdict(5e-6)
    assert not v.passed and v.margin == pytest.approx(-1.0)
    both = MetricBound(low=1.0, high=3.0)
    assert both.verdict(1.5).margin == pytest.approx(0.5)
    assert not both.verdict(0.5).passed
    assert not b.verdict(math.nan).passed


def test_condition_refuses_an_unknown_operator():
    with pytest.raises(ValueError, match="operator"):
        _cond("u.y", "==", 1.0)
    with pytest.raises(ValueError, match="settle needs"):
        SignalCheck("settle", _cond("u.y", "<", 1.0))
