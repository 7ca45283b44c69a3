"""The value rules of the unit interface (one rule for scenarios and FmuUnit.set_start)."""

import math

import pytest

from cosim.master import value_problem


@pytest.mark.parametrize("type_, value", [
    ("Real", 2.5), ("Real", math.nan), ("Integer", -3.0), ("Enumeration", 2.0),
    ("Boolean", 0.0), ("Boolean", 1.0), ("Boolean", True),
])
def test_values_that_fit(type_, value):
    assert value_problem(type_, value) is None


@pytest.mark.parametrize("type_, value, message", [
    ("Integer", 2.5, "is Integer; it takes an integer, got 2.5"),
    ("Integer", math.inf, "is Integer; it takes an integer, got inf"),
    ("Enumeration", math.nan, "is Enumeration; it takes an integer, got nan"),
    ("Boolean", 2.0, "is Boolean; it takes true or false (or 0, 1), got 2.0"),
    ("Boolean", 0.5, "is Boolean; it takes true or false (or 0, 1), got 0.5"),
    ("String", 1.0, "is String; it takes a text, got 1.0"),
])
def test_values_that_do_not_fit(type_, value, message):
    assert value_problem(type_, value) == message
