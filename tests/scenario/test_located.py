"""The node reader's shared readers: numbers as YAML writes them, and units."""

import yaml

from cosim.scenario.located import NodeReader


def _reader():
    return NodeReader("s.yaml")


def _node(text: str):
    return yaml.compose(text)


def test_is_number_reads_plain_exponents_but_not_quoted_text_or_booleans():
    r = _reader()
    assert r.is_number(_node("1e-3"))  # YAML 1.1 reads this as a string
    assert r.is_number(_node("4"))
    assert not r.is_number(_node("'1e-3'"))
    assert not r.is_number(_node("true"))
    assert not r.is_number(_node("disturbance.t_on"))
    assert r.problems == []


def test_unit_grammar_only_or_with_a_known_dimension():
    r = _reader()
    assert r.unit(_node("mrad"), "a.unit") == "mrad"
    assert r.unit(_node("N.m/s"), "b.unit", known_dimension=True) == "N.m/s"
    assert r.unit(_node("m^^2"), "c.unit") is None
    assert len(r.problems) == 1 and r.problems[0].where.key == "c.unit"


def test_window_is_two_numbers_that_end_after_they_start():
    r = _reader()
    assert r.window(_node("[0, 1e-3]"), "w") == (0.0, 1e-3)
    assert r.window(_node("[2, 1]"), "a") is None and r.window(_node("[1, 2, 3]"), "b") is None
    assert [(p.where.key, p.message) for p in r.problems] == [
        ("a", "the window must end after it starts, got [2, 1]"),
        ("b", "expected [from, to] in s, got 3 values")]
