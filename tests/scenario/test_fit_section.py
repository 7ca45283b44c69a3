"""The fit: section: what it reads, and every refusal as one line naming file, line and key."""

from pathlib import Path

import pytest

from cosim.scenario import ScenarioError, load_scenario
from toy_fit_system import FIT_SECTION, TOY_SCENARIO


@pytest.fixture
def good(tmp_path) -> Path:
    path = tmp_path / "fit.yaml"
    path.write_text(TOY_SCENARIO.format(stop=1.0, step=0.001) + FIT_SECTION)
    return path


def test_section_is_read(good):
    spec = load_scenario(good).fit
    assert [p.name for p in spec.parameters] == ["plant.c", "plant.k"]
    assert spec.parameters[0].log and spec.parameters[0].lower == 0.1 and spec.parameters[1].relative == 3
    sines, check = spec.experiments
    assert sines.log == good.parent / "sines.csv" and sines.scenario is None and sines.time == "time"
    assert [(s.signal, s.column, s.noise) for s in sines.compare] == [("plant.x", "x", 1e-3), ("plant.v", "v", 1e-3)]
    assert [(p.name, p.lower, p.upper) for p in sines.initial] == [("plant.x0", -0.2, 0.2)]
    assert check.validation and check.scenario == good.parent / "check.yaml"
    assert spec.fitted == (sines,) and spec.held_out == (check,)
    assert (spec.loss, spec.starts, spec.seed, spec.max_evaluations) == ("linear", 2, 0, 100)
    assert (spec.max_relative_std_error, spec.max_correlation) == (0.5, 0.99)


def test_short_forms(tmp_path):
    text = FIT_SECTION.replace("plant.v: {column: v, noise: 1.0e-3}", "plant.v: {column: v, weight: 250}")
    text = text.replace("{plant.x0: {bounds: [-0.2, 0.2]}}", "[plant.x0, plant.v0]")
    text = text.replace("compare: {plant.x: {column: x, noise: 1.0e-3}}", "compare: {plant.x: x}")
    path = tmp_path / "short.yaml"
    path.write_text(TOY_SCENARIO.format(stop=1.0, step=0.001) + text)
    sines, check = load_scenario(path).fit.experiments
    assert sines.compare[1].noise == pytest.approx(1 / 250)
    assert [(p.name, p.lower, p.upper, p.log) for p in sines.initial] == [
        ("plant.x0", -float("inf"), float("inf"), False), ("plant.v0", -float("inf"), float("inf"), False)]
    assert check.compare[0].column == "x" and check.compare[0].noise == 1.0


@pytest.mark.parametrize("old, new, key, message", [
    ("  starts: 2", "  stars: 2", "fit.stars", "unknown key 'stars'"),
    ("  starts: 2", "  starts: 0", "fit.starts", "expected a whole number >= 1"),
    ("  starts: 2", "  loss: l2", "fit.loss", "'l2' is not one of linear, soft_l1, huber, cauchy, arctan"),
    ("      log: sines.csv\n", "      log: sines.csv\n      windw: 1\n", "fit.experiments.sines.windw",
     "unknown key 'windw'"),
    ("{column: x, noise: 1.0e-3}\n        plant.v", "{column: x, noise: -1}\n        plant.v",
     "fit.experiments.sines.compare.plant.x.noise", "must be positive"),
    ("{column: v, noise: 1.0e-3}", "{column: v, noise: 1.0e-3, weight: 3}",
     "fit.experiments.sines.compare.plant.v", "not both"),
    ("        plant.x: {column: x, noise: 1.0e-3}\n        plant.v", "        plantx: {column: x}\n        plant.v",
     "fit.experiments.sines.compare.plantx", "expected unit.signal"),
    ("      log: sines.csv\n", "      log: sines.csv\n      from: 2.0\n      to: 1.0\n",
     "fit.experiments.sines.to", "must end after it starts"),
    ("{relative: 3, log: true}", "{relative: 0.5, log: true}", "fit.parameters.plant.k.relative", "must exceed 1"),
    ("      validation: true", "      validation: true\n      estimate_initial: [plant.x0]",
     "fit.experiments.check.estimate_initial", "a validation experiment is not fitted"),
    ("      log: sines.csv\n", "", "fit.experiments.sines.log", "missing required key"),
    ("  seed: 0", "  seed: 0\n  identifiability: {max_correlation: 1.5}", "fit.identifiability.max_correlation",
     "must be below 1"),
])
def test_errors_are_one_line_with_file_line_key(good, tmp_path, old, new, key, message):
    assert old in good.read_text()
    path = tmp_path / "bad.yaml"
    path.write_text(good.read_text().replace(old, new, 1))
    with pytest.raises(ScenarioError) as exc:
        load_scenario(path)
    text = str(exc.value)
    assert "\n" not in text and "bad.yaml:" in text and f": {key}: " in text and message in text, text
    line = int(text.split("bad.yaml:")[1].split(":")[0])
    assert line > TOY_SCENARIO.count("\n")  # the line of the section, not of the file's top


def test_only_validation_experiments_are_refused(tmp_path):
    text = FIT_SECTION.replace("      estimate_initial: {plant.x0: {bounds: [-0.2, 0.2]}}\n",
                               "      validation: true\n")
    path = tmp_path / "bad.yaml"
    path.write_text(TOY_SCENARIO.format(stop=1.0, step=0.001) + text)
    with pytest.raises(ScenarioError, match=r"bad.yaml:\d+: fit.experiments: give at least one experiment that is fitted"):
        load_scenario(path)
