"""``cosim.assignments``: the one ``NAME=VALUE`` parser (``--set``, ``--param``, ``--x``)."""

import pytest

from cosim.assignments import (
    AssignmentError, option_assignments, option_value, parse_assignments, parse_number, parse_value,
    split_assignment,
)
from cosim.errors import CosimError


def test_split_cuts_at_the_first_equals_and_strips_blanks():
    assert split_assignment(" plant.L1 = 0.5 ") == ("plant.L1", "0.5")
    assert split_assignment("a=b=c") == ("a", "b=c")
    assert split_assignment("name=") == ("name", "")


@pytest.mark.parametrize("text", ["L1", "=1", "  =1", ""])
def test_split_refuses_a_missing_name_or_equals_in_one_line(text):
    with pytest.raises(AssignmentError) as info:
        split_assignment(text, "--param")
    assert str(info.value) == f"--param must be NAME=VALUE, got {text!r}"
    assert isinstance(info.value, CosimError) and isinstance(info.value, ValueError)


def test_split_names_the_expected_form():
    with pytest.raises(AssignmentError, match="--option must be KEY=VALUE, got 'x'"):
        split_assignment("x", "--option", form="KEY=VALUE")


@pytest.mark.parametrize("text, value", [
    ("1.5", 1.5), (" -2e-3 ", -2e-3), ("7", 7.0),
    ("true", 1.0), ("FALSE", 0.0), ("True", 1.0),
    ("'1.5'", "1.5"), ('"true"', "true"), ("''", ""),
    ("fast", "fast"), ("", ""), ("'unbalanced", "'unbalanced"), ("a b", "a b"),
])
def test_parse_value_types_by_the_set_rules(text, value):
    got = parse_value(text)
    assert got == value and type(got) is type(value)


@pytest.mark.parametrize("text", ["nan", "inf", "-Infinity", "1e999"])
def test_parse_value_refuses_a_number_that_is_not_finite(text):
    with pytest.raises(AssignmentError) as info:
        parse_value(text)
    assert str(info.value) == f"the value {text!r} is not finite"
    assert parse_value(f"'{text}'") == text  # quoted: a text


def test_parse_number():
    assert parse_number(" 2.5 ", "--t") == 2.5
    with pytest.raises(AssignmentError, match=r"^--t must be a number, got 'x'$"):
        parse_number("x", "--t")
    with pytest.raises(AssignmentError, match=r"^--t must be finite, got 'nan'$"):
        parse_number("nan", "--t")


def test_parse_assignments_later_wins_and_names_the_item():
    assert parse_assignments(["a=1", " b = 2", "a=3"], "--param") == {"a": 3.0, "b": 2.0}
    assert parse_assignments(None, "--param") == {}
    assert parse_assignments(["m=fast", "k='2'"], "--set", parse_value) == {"m": "fast", "k": "2"}
    with pytest.raises(AssignmentError, match=r"^--param L1 must be a number, got 'abc'$"):
        parse_assignments(["L1=abc"], "--param")
    with pytest.raises(AssignmentError, match=r"^--param must be NAME=VALUE, got 'L1'$"):
        parse_assignments(["L1"], "--param")


@pytest.mark.parametrize("text", [
    "1", " 2.5 ", "-0", "1e3", "true", "False", "'3'", '"false"', "''", "x", "", " a b ",
    "'q", "nan", "inf", "-inf", "0x10", "1_000",
])
def test_parse_value_is_what_set_does(text):
    """``--set u.v=TEXT`` types TEXT as :func:`parse_value` does (the same rule, one place)."""
    from cosim.scenario.located import ScenarioError
    from cosim.scenario.overrides import parse_override

    try:
        expected = parse_value(text)
    except AssignmentError as exc:
        with pytest.raises(ScenarioError, match=str(exc).replace("'", ".")):
            parse_override(f"u.v={text}")
        return
    got = parse_override(f"u.v={text}").value
    assert got == expected and type(got) is type(expected)


def test_options_are_yaml_values_and_broken_yaml_is_one_message():
    """``--option`` of build and linearize: YAML types, a later key wins; text YAML cannot
    read stays text (``*/``: an alias to YAML, the product block's ops), but a broken list
    is refused naming the key (one function, one message for both commands)."""
    got = option_assignments(["n=3", "levels=[1, -0.5]", "ops=*/", "unit=V", "n=4"])
    assert got == {"n": 4, "levels": [1, -0.5], "ops": "*/", "unit": "V"} and type(got["n"]) is int
    assert option_value("*x") == "*x"
    for text in ("[1,", "{a: 1", "'open"):
        with pytest.raises(AssignmentError, match=r"^--option levels: .* is no YAML value \("):
            option_assignments([f"levels={text}"])
    with pytest.raises(AssignmentError, match=r"^--option must be KEY=VALUE, got 'x'$"):
        option_assignments(["x"])


def test_linearize_and_build_refuse_broken_option_yaml_alike(capsys):
    from cosim.cli import main

    for argv in (["build", "excitation"], ["linearize", "excitation"]):
        assert main(argv + ["--option", "levels=[1,"]) == 1
        assert "--option levels: '[1,' is no YAML value" in capsys.readouterr().err
