"""cosim.options.parse_options: unknown keys, positivity of int/float fields, error class."""

from __future__ import annotations

import dataclasses

import pytest

from cosim.errors import CosimError
from cosim.options import OptionsError, parse_options


@dataclasses.dataclass(frozen=True)
class Sizes:
    n: int = 3
    step: float = 0.5
    label: str = "a"


@dataclasses.dataclass(frozen=True)
class Nothing:
    pass


@dataclasses.dataclass(frozen=True)
class Checked:
    shape: str = "round"

    def __post_init__(self) -> None:
        if self.shape not in ("round", "square"):
            raise OptionsError(f"option 'shape' must be round or square, got {self.shape!r}")


class MyError(OptionsError):
    pass


def test_defaults_and_given_values():
    assert parse_options(Sizes, "toy", {}) == Sizes()
    opts = parse_options(Sizes, "toy", {"n": 7, "step": 2, "label": "b"})
    assert (opts.n, opts.step, opts.label) == (7, 2, "b")
    assert parse_options(Nothing, "toy", {}) == Nothing()


def test_error_class_is_cosim_and_value_error():
    assert issubclass(OptionsError, CosimError) and issubclass(OptionsError, ValueError)


def test_unknown_keys_name_the_component_and_the_known_keys():
    with pytest.raises(OptionsError) as info:
        parse_options(Sizes, "toy", {"size": 1, "m": 2, "n": 4})
    assert str(info.value) == "component 'toy': unknown option(s) m, size; known: label, n, step"
    with pytest.raises(OptionsError, match=r"^component 'toy': unknown option\(s\) x; it has none$"):
        parse_options(Nothing, "toy", {"x": 1})


@pytest.mark.parametrize("value", [0, -2, 1.5, True, "3"])
def test_int_fields_must_be_positive_integers(value):
    with pytest.raises(OptionsError, match=f"component 'toy': option n must be a positive integer, got {value!r}"):
        parse_options(Sizes, "toy", {"n": value})


@pytest.mark.parametrize("value", [0.0, -1e-3, float("nan"), float("inf"), "1"])
def test_float_fields_must_be_finite_and_positive(value):
    with pytest.raises(OptionsError, match="component 'toy': option step must be a positive number"):
        parse_options(Sizes, "toy", {"step": value})


def test_other_fields_are_not_checked_and_post_init_runs():
    assert parse_options(Sizes, "toy", {"label": ""}).label == ""
    assert parse_options(Checked, "toy", {"shape": "square"}).shape == "square"
    with pytest.raises(OptionsError, match="'shape' must be round or square"):
        parse_options(Checked, "toy", {"shape": "oval"})


def test_a_component_keeps_its_own_error_class():
    with pytest.raises(MyError, match="unknown option"):
        parse_options(Sizes, "toy", {"q": 1}, error=MyError)
    with pytest.raises(MyError, match="positive integer"):
        parse_options(Sizes, "toy", {"n": 0}, error=MyError)
    with pytest.raises(TypeError, match="subclass of OptionsError"):
        parse_options(Sizes, "toy", {}, error=ValueError)


def test_components_raise_their_option_errors():
    from cosim.components import load
    from cosim.components.disturbance import DisturbanceOptionsError
    from cosim.components.fivebar import ParameterError, PlantOptionsError
    from cosim.components.reference import ReferenceOptionsError
    from cosim.components.tracking import ControllerOptionsError

    cases = [("disturbance", DisturbanceOptionsError, "it has none"),
             ("reference", ReferenceOptionsError, "known: path"),
             ("fivebar", PlantOptionsError, "known: closure_tolerance, mass_tolerance, parameters, substeps"),
             ("pd", ControllerOptionsError, "known: max_step")]
    for name, error, known in cases:
        with pytest.raises(error) as info:
            load(name, bogus=1)
        assert str(info.value) == f"component {name!r}: unknown option(s) bogus; {known}"
        assert isinstance(info.value, OptionsError)
    assert issubclass(PlantOptionsError, ParameterError)
