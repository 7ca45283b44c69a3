"""Signal expressions: the grammar, what is refused with one line, units."""

import numpy as np
import pytest

from cosim.signals import ExpressionError, parse_expression


def test_arithmetic_functions_and_time():
    s = {"a.x": np.array([1.0, 4.0]), "b.y": np.array([2.0, 3.0])}
    t = np.array([0.0, 0.5])
    assert parse_expression("a.x - b.y").evaluate(s).tolist() == [-1.0, 1.0]
    assert parse_expression("sqrt(a.x) * 2 ^ 2 + t").evaluate(s, t).tolist() == [4.0, 8.5]
    assert parse_expression("hypot(a.x, 0 * b.y)").evaluate(s).tolist() == [1.0, 4.0]
    assert parse_expression("max(a.x, b.y) - min(a.x, b.y)").evaluate(s).tolist() == [1.0, 1.0]
    assert parse_expression("-abs(b.y - a.x) / 2").evaluate(s).tolist() == [-0.5, -0.5]
    e = parse_expression("  a.x + a.x * b.y ")
    assert e.signals == ("a.x", "b.y") and e.text == "a.x + a.x * b.y" and not e.is_signal
    assert parse_expression("a.x").is_signal


@pytest.mark.parametrize("text, why", [
    ("__import__('os').system('x')", "unknown function"),
    ("a.b.c", "a signal is unit.variable, with one dot"),
    ("x + 1", "'x' is not a signal (write unit.variable) or 't'"),
    ("a.b if a.b else 0", "IfExp is not allowed"),
    ("a.b[0]", "an array element is unit.variable[i,j], with integer indices from 1"),
    ("1 +", "not a valid expression"),
    ("'text'", "'text' is not a number"),
    ("sqrt(a.b, a.b)", "sqrt() takes 1 argument, got 2"),
    ("a.b // 2", "operator FloorDiv is not allowed"),
    ("", "must be non-empty"),
    ("(" * 500 + "a.b" + ")" * 500, ""),
])
def test_refused_with_one_line(text, why):
    with pytest.raises(ExpressionError) as exc:
        parse_expression(text)
    assert why in str(exc.value) and "\n" not in str(exc.value)


def test_an_unrecorded_signal_is_named():
    with pytest.raises(ExpressionError, match="signal b.y is not recorded"):
        parse_expression("a.x + b.y").evaluate({"a.x": np.zeros(2)})


def test_units():
    u = {"q.a": "rad", "q.b": "rad", "c.tau": "N.m"}
    assert parse_expression("q.a - q.b").unit(u) == "rad"
    assert parse_expression("abs(q.a - q.b) * 1000").unit(u) == "rad"
    assert parse_expression("(q.a - q.b) ^ 2").unit(u) == "rad^2"
    assert parse_expression("c.tau * q.a").unit(u) == "N.m.rad"
    assert parse_expression("c.tau / q.a").unit(u) == "N.m/rad"
    assert parse_expression("q.a - c.tau").unit(u) == ""
    assert parse_expression("sin(q.a)").unit(u) == ""


def test_array_elements_are_signals():
    """FMI 3.0 arrays are recorded element by element as ``unit.var[i,j]``."""
    e = parse_expression("stack.y[1,2] - 2 * stack.y[3]")
    assert e.signals == ("stack.y[1,2]", "stack.y[3]")
    assert parse_expression(" stack.y[2,1] ").is_signal
    got = e.evaluate({"stack.y[1,2]": np.array([5.0]), "stack.y[3]": np.array([1.0])})
    assert got.tolist() == [3.0]
    assert e.unit({"stack.y[1,2]": "m", "stack.y[3]": "m"}) == "m"
    for bad in ("stack.y[i]", "stack.y[1.5]", "y[1]", "stack.y[1:2]", "stack.y[0,1]"):
        with pytest.raises(ExpressionError, match="an array element is unit.variable"):
            parse_expression(bad)
