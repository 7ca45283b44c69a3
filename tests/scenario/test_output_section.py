"""The ``output:`` section: parsed into a frozen OutputSpec, unknown keys and bad values
refused with file, line and key; the plan of a run (command line over the file)."""

import dataclasses

import pytest

from cosim.report.writers import FORMATS
from cosim.scenario import load_scenario
from cosim.scenario.located import ScenarioError
from cosim.scenario.output_section import (OUTPUT_FORMATS, OutputOptionError, OutputPlan, OutputSpec,
                                           output_plan)
from scenario_yaml import short_loop, write_scenario


def _load(tmp_path, output: str):
    return load_scenario(write_scenario(tmp_path, short_loop(0.2, 0.05, output)))


def _refused(tmp_path, output: str) -> str:
    with pytest.raises(ScenarioError) as e:
        _load(tmp_path, output)
    assert "\n" not in str(e.value)
    return str(e.value)


def test_the_formats_are_the_writers():
    # the scenario layer cannot import the report's tuple: the two must agree
    assert OUTPUT_FORMATS == FORMATS


def test_a_section_is_read_into_a_frozen_spec(tmp_path):
    sc = _load(tmp_path, "output: {format: parquet, interval: 0.01}\n")
    assert (sc.output.format, sc.output.interval, sc.output.every) == ("parquet", 0.01, None)
    with pytest.raises(dataclasses.FrozenInstanceError):
        sc.output.format = "csv"
    assert _load(tmp_path, "output: {every: 5}\n").output == OutputSpec(None, None, 5)
    assert _load(tmp_path, "").output is None


def test_bad_values_name_file_line_and_key(tmp_path):
    path = tmp_path / "s.yaml"
    line = _refused(tmp_path, "output: {format: xlsx}\n")
    assert line.startswith(f"{path}:") and "output.format: 'xlsx' is not one of csv, parquet, mat" in line
    assert "output.bogus: unknown key 'bogus'; allowed: format, interval, every" in _refused(
        tmp_path, "output: {bogus: 1}\n")
    assert "output.every: expected a whole number >= 1, got float 2.5" in _refused(tmp_path, "output: {every: 2.5}\n")
    assert "output.every: expected a whole number >= 1, got int 0" in _refused(tmp_path, "output: {every: 0}\n")
    assert "output.interval: must be positive, got -0.01" in _refused(tmp_path, "output: {interval: -0.01}\n")
    assert "output.every: give interval or every, not both" in _refused(
        tmp_path, "output: {interval: 0.01, every: 10}\n")


def test_an_interval_off_the_step_is_refused_at_its_line(tmp_path):
    line = _refused(tmp_path, "output:\n  format: csv\n  interval: 0.0015\n")
    n = short_loop(0.2, 0.05, "").count("\n") + 3  # the interval's line
    assert line == f"{tmp_path / 's.yaml'}:{n}: output.interval: 0.0015 s is not a whole number of steps of 0.001 s"


def test_an_interval_is_a_whole_number_of_steps_to_rounding():
    # 0.003 / 0.001 is 2.9999999999999996 in doubles: still 3 steps (Experiment.between's rule)
    assert output_plan(OutputSpec(interval=0.003), 0.001) == OutputPlan("csv", 3, 0.003)
    assert output_plan(OutputSpec(interval=0.001), 0.001).every == 1
    with pytest.raises(ScenarioError, match="0.0035 s is not a whole number of steps of 0.001 s"):
        output_plan(OutputSpec(interval=0.0035), 0.001)


def test_the_command_line_overrides_the_file():
    spec = OutputSpec("parquet", 0.01, None)
    assert output_plan(spec, 0.001) == OutputPlan("parquet", 10, 0.01)
    assert output_plan(spec, 0.001, fmt="mat") == OutputPlan("mat", 10, 0.01)
    assert output_plan(spec, 0.001, every=4) == OutputPlan("parquet", 4, None)  # replaces the interval
    assert output_plan(OutputSpec(every=4), 0.001, interval=0.002) == OutputPlan("csv", 2, 0.002)
    assert output_plan(None, 0.001) == OutputPlan("csv", 1, None)
    # the file's interval is checked against the step of this run (--step-size may change it)
    with pytest.raises(ScenarioError, match="0.01 s is not a whole number of steps of 0.003 s"):
        output_plan(spec, 0.003)


@pytest.mark.parametrize("kwargs, message", [
    ({"interval": 0.01, "every": 2}, "--output-interval and --record-every: give one, not both"),
    ({"interval": 0.0015}, "--output-interval 0.0015: not a whole number of steps of 0.001 s"),
    ({"interval": -1.0}, "--output-interval -1.0: must be a positive number of seconds"),
    ({"every": 0}, "--record-every 0: a whole number >= 1"),
    ({"fmt": "xlsx"}, "--format 'xlsx': use one of csv, parquet, mat"),
])
def test_bad_options_name_the_option(kwargs, message):
    with pytest.raises(OutputOptionError) as e:
        output_plan(None, 0.001, **kwargs)
    assert str(e.value) == message and isinstance(e.value, ValueError)
