"""The metrics: section: unit: is the unit shown (converted), refused with file:line and the
metric's name when of another dimension (before any step); notes:."""

import pytest

from cosim.errors import CosimError
from cosim.scenario import ScenarioError, load_scenario, run_scenario
from cosim.scenario.assembly import Assembly
from cosim.scenario.metrics_section import metric_units, shown_units

BASE = """\
name: small
stop_time: 0.01
step_size: 1e-3
backend: inprocess
engine: python
components:
  ref: {component: reference}
"""


def _load(tmp_path, metrics, extra=""):
    p = tmp_path / "s.yaml"
    p.write_text(BASE + extra + "metrics:\n" + metrics)
    return p, load_scenario(p)


def test_unit_is_converted_from_the_inferred_unit(tmp_path):
    _, s = _load(tmp_path, "  mse: {mean_square: ref.q1_ref, unit: mrad^2}\n"
                           "  tv: {total_variation_rate: ctrl.tau1, unit: N.m/s}\n"
                           "  deg: {mean: ref.q1_ref, unit: deg}\n")
    signals = {"ref.q1_ref": "rad", "ctrl.tau1": "N.m"}
    assert metric_units(s.metrics, signals) == {"mse": "rad^2", "tv": "N.m/s", "deg": "rad"}
    shown = shown_units(s.metrics, signals)
    assert shown["mse"] == ("mrad^2", pytest.approx(1e6)) and shown["tv"] == ("N.m/s", 1.0)
    assert shown["deg"][1] == pytest.approx(180 / 3.141592653589793)


def test_a_unit_of_another_dimension_is_refused_before_any_step(tmp_path, monkeypatch):
    path, s = _load(tmp_path, "  e: {mean: ref.q1_ref, unit: mrad}\n"
                              "  mse: {mean_square: ref.q1_ref, unit: mm}\n")

    def no_step(self, progress=None):
        raise AssertionError("stepped")
    monkeypatch.setattr(Assembly, "simulate", no_step)
    with pytest.raises(ScenarioError) as caught:
        run_scenario(s)
    message = str(caught.value)
    assert message == (f"{path}:10: metrics.mse.unit: metric 'mse' is in 'rad^2'; it cannot be shown "
                       f"in 'mm' (another dimension)")
    assert isinstance(caught.value, CosimError) and isinstance(caught.value, ValueError)


def test_without_inferred_units_unit_is_the_metrics_own(tmp_path):
    _, s = _load(tmp_path, "  c: {mean: ref.q1_ref * ctrl.tau1 / ctrl.tau1, unit: mV}\n")
    # no units known for the signals: nothing to convert from, the written unit stands
    assert metric_units(s.metrics, {}) == {"c": "mV"} and shown_units(s.metrics, {}) == {"c": ("mV", 1.0)}


@pytest.mark.parametrize("metrics, line, key, message", [
    ("  e: {mean: ref.q1_ref, unit: m/s/s}\n", 9, "metrics.e.unit", "is not NUM[/DEN]"),
    ("  e: {mean: ref.q1_ref, unit: 3}\n", 9, "metrics.e.unit", "expected a string"),
    ("  e: {mean: ref.q1_ref}\n  f: {mean: ref.q1_ref, unit: mrad, scale: 1e-3}\n", 10, "metrics.f.scale",
     "give 'unit' (the unit to show it in) or 'scale', not both"),
    ("  e: {mean: ref.q1_ref, units: mrad}\n", 9, "metrics.e", "units"),
])
def test_bad_units_are_one_line_with_file_line_and_key(tmp_path, metrics, line, key, message):
    p = tmp_path / "s.yaml"
    p.write_text(BASE + "metrics:\n" + metrics)
    with pytest.raises(ScenarioError) as caught:
        load_scenario(p)
    text = str(caught.value)
    assert "\n" not in text and text.startswith(f"{p}:{line}: {key}") and message in text


def test_notes_are_a_list_of_strings(tmp_path):
    _, s = _load(tmp_path, "  e: {mean: ref.q1_ref}\n", "notes:\n  - first line\n  - see learning.yaml\n")
    assert s.metrics.notes == ("first line", "see learning.yaml")
    _, s = _load(tmp_path, "  e: {mean: ref.q1_ref}\n", "notes: one line\n")
    assert s.metrics.notes == ("one line",)
    p = tmp_path / "bad.yaml"
    p.write_text(BASE + "notes:\n  - {a: 1}\n")
    with pytest.raises(ScenarioError, match=r":9: notes\[0\]: "):
        load_scenario(p)


def test_project_scenarios_show_their_metrics_in_engineering_units():
    from pathlib import Path

    root = Path(__file__).resolve().parents[2] / "scenarios"
    s = load_scenario(root / "uncertain.yaml")
    units = {m.name: m.unit for m in s.metrics.metrics}
    assert units["mse_A"] == "mrad^2" and units["e_A"] == "mrad" and units["rms_path_error"] == "mm"
    assert units["chattering_A"] == "N.m/s" and all(m.scale == 1.0 for m in s.metrics.metrics)
    assert any("learning.yaml" in n and "tuned.yaml" in n for n in s.metrics.notes)
