"""Unit strings: grammar, dimensions, conversion factors, engineering prefixes (cosim.units)."""

import math

import pytest

from cosim.units import (
    UnitError, base_unit, conversion_factor, dimension, engineering_unit, pretty, unit_factors, unit_string,
)


def test_grammar_reads_both_exponent_forms():
    assert unit_factors("rad^2") == unit_factors("rad2") == {"rad": 2}
    assert unit_factors("N.m.s/rad") == {"N": 1, "m": 1, "s": 1, "rad": -1}
    assert unit_string(unit_factors("m/s2")) == "m/s2"
    with pytest.raises(UnitError, match="'N\\.m//s'"):
        unit_factors("N.m//s")


@pytest.mark.parametrize("unit, to, factor", [
    ("rad", "mrad", 1e3),
    ("rad^2", "mrad2", 1e6),          # the prefix is squared with its symbol
    ("m", "mm", 1e3),
    ("mm", "um", 1e3),
    ("N.m/s", "mN.m/s", 1e3),
    ("rev", "rad", 2 * math.pi),
    ("deg", "rad", math.pi / 180),
    ("rad/s", "rev/min", 60 / (2 * math.pi)),
    ("kV", "V", 1e3),
    ("", "1", 1.0),
])
def test_conversion_factor(unit, to, factor):
    assert conversion_factor(unit, to) == pytest.approx(factor, rel=1e-15)
    assert conversion_factor(to, unit) * conversion_factor(unit, to) == pytest.approx(1.0, rel=1e-15)


def test_conversion_refuses_other_dimensions_naming_both():
    with pytest.raises(UnitError, match="'rad2' in 'mm': not the same dimension"):
        conversion_factor("rad2", "mm")
    with pytest.raises(UnitError, match="unknown symbol in 'furlong'"):
        dimension("furlong/s")


def test_prefix_not_taken_where_the_symbol_is_known_or_unprefixable():
    assert dimension("min") == dimension("s")[:1] + (60.0,)   # minute, not milli-inch
    assert dimension("cd") == ((0, 0, 0, 0, 0, 0, 1, 0), 1.0)   # candela, not centi-d
    with pytest.raises(UnitError):
        dimension("mkg")     # kg takes no prefix (its own 'k' is one)


def test_base_unit_of_prefixed_symbols_carries_the_factor():
    assert base_unit("mrad") == {"rad": "1", "factor": repr(1e-3)}
    assert base_unit("rad^2") == {"rad": "2"}
    assert base_unit("furlong") is None


@pytest.mark.parametrize("unit, magnitude, shown", [
    ("rad^2", 3.4e-6, "mrad2"),   # the 0.0034 (1e-3 rad^2): 3.4 mrad^2
    ("rad", 2.848e-4, "mrad"),
    ("m", 4e-4, "mm"),
    ("N.m", 0.2, "N.m"),
    ("V", 2e4, "kV"),
    ("mm", 4e-5, "nm"),
    ("1/s", 1e-4, "1/s"),          # no symbol in the numerator to prefix
    ("kg", 1e-4, "kg"),
    ("rad", 0.0, "rad"),
    ("rad", math.nan, "rad"),
])
def test_engineering_unit_shows_between_a_tenth_and_a_hundred(unit, magnitude, shown):
    assert engineering_unit(unit, magnitude) == shown
    if shown != unit:
        value = magnitude * conversion_factor(unit, shown)
        assert 0.1 <= abs(value) < 100


def test_pretty():
    assert pretty("mrad2") == "mrad^2"
    assert pretty("m/s2") == "m/s^2"
    assert pretty("1/s") == "1/s"
    assert pretty("") == ""
