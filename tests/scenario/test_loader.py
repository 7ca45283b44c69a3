"""Scenario files: structure errors are one line naming file, line and key."""

from pathlib import Path

import pytest

from cosim.scenario import ScenarioError, load_scenario, scenario_problems

ROOT = Path(__file__).resolve().parents[2]

GOOD = """\
name: small
stop_time: 0.01
step_size: 1e-3
components:
  ref:
    component: reference
  ctrl:
    component: pd
    parameters: {Kp: 10}
connections:
  - ref.q1_ref -> ctrl.q1_ref
variants:
  a: {label: A}
  b:
    components: {ctrl: {component: rbf}}
"""


def _write(tmp_path, text):
    p = tmp_path / "s.yaml"
    p.write_text(text)
    return p


def test_project_scenarios_load():
    for name in ("nominal", "uncertain"):
        s = load_scenario(ROOT / "scenarios" / f"{name}.yaml")
        assert s.variant_names() == ("cmac_sd", "cmac_smc", "rbf", "pd")
        assert (s.step_size, s.stop_time, s.algorithm) == (1e-3, 10.0, "gauss_seidel")
        assert s.metrics.names()[:4] == ("e_A", "mse_A", "e_B", "mse_B")
        assert {"joints", "errors", "torques", "path", "path_error"} <= {f.name for f in s.figures}


METRICS = """\
metrics:
  e_A: {mean: ref.q1_ref - ctrl.tau1, scale: 1e-3, from: 0.005}
figures:
  f: {panels: [{signals: [ctrl.tau1]}]}
"""


def test_metrics_and_figures_sections(tmp_path):
    s = load_scenario(_write(tmp_path, GOOD + METRICS))
    (m,) = s.metrics.metrics
    assert (m.name, m.reducer, m.expression.text, m.start, m.stop, m.scale) == (
        "e_A", "mean", "ref.q1_ref - ctrl.tau1", 0.005, None, 1e-3)
    assert [str(e) for e, _ in s.metrics.signals()] == ["ref.q1_ref", "ctrl.tau1"]
    assert s.figures[0].panels[0].signals[0].text == "ctrl.tau1"
    assert load_scenario(_write(tmp_path, GOOD)).figures is None


@pytest.mark.parametrize("old, new, key, message", [
    ("{mean: ref", "{median: ref", "metrics.e_A.median", "unknown key 'median'; allowed: mean,"),
    ("{mean: ref.q1_ref - ctrl.tau1, ", "{mean: ref.q1_ref, max: ctrl.tau1, ", "metrics.e_A",
     "give exactly one reducer"),
    ("ref.q1_ref - ctrl.tau1", "ref.q1_ref -- ", "metrics.e_A.mean", "not a valid expression"),
    ("ref.q1_ref - ctrl.tau1", "open('x')", "metrics.e_A.mean", "unknown function"),
    ("scale: 1e-3", "scale: 0", "metrics.e_A.scale", "must be positive"),
    ("from: 0.005", "from: 0.005, to: 0.001", "metrics.e_A.to", "must not be before 'from'"),
    ("{panels: [{signals: [ctrl.tau1]}]}", "{panels: [{sigs: [ctrl.tau1]}]}", "figures.f.panels[0].sigs",
     "unknown key"),
    ("{panels: [{signals: [ctrl.tau1]}]}", "{xy: {x: ctrl.tau1}}", "figures.f.xy.y", "missing required key"),
    ("{panels: [{signals: [ctrl.tau1]}]}", "{title: t}", "figures.f", "give exactly one of 'panels'"),
])
def test_metric_and_figure_errors_name_file_line_and_key(tmp_path, old, new, key, message):
    path = _write(tmp_path, GOOD + METRICS.replace(old, new, 1))
    with pytest.raises(ScenarioError) as exc:
        load_scenario(path)
    text = str(exc.value)  # one line per problem, each naming file, line and key
    assert all(line.startswith(f"{path}:") for line in text.splitlines()), text
    first = text.splitlines()[0]
    assert f": {key}: " in first and message in first, text


def test_good_file(tmp_path):
    s = load_scenario(_write(tmp_path, GOOD))
    assert s.step_size == 1e-3  # '1e-3' is a string to YAML 1.1; accepted as a number
    assert s.variant("a").label == "A" and s.variant("b").label == "b"
    units = {u.name: u for u in s.units_of(s.variant("b"))}
    assert units["ctrl"].component == "rbf" and units["ctrl"].parameters == ()
    assert dict(s.units_of(s.variant("a"))[1].parameters) == {"Kp": 10.0}
    assert str(s.connections[0].link) == "ref.q1_ref -> ctrl.q1_ref"
    assert s.connections[0].where.line == 11


@pytest.mark.parametrize(
    "old, new, line, key, message",
    [
        ("step_size: 1e-3", "step_size: 1e-3\nstep_sise: 2", 4, "step_sise", "unknown key 'step_sise'"),
        ("stop_time: 0.01", "stop_time: soon", 2, "stop_time", "expected a number, got str 'soon'"),
        ("step_size: 1e-3", "step_size: -1", 3, "step_size", "must be positive"),
        ("stop_time: 0.01", "stop_time: 0.0105", 2, "stop_time", "not a whole number of steps"),
        ("    component: pd\n", "    component: pd\n    colour: red\n", 9, "components.ctrl.colour", "unknown key"),
        ("parameters: {Kp: 10}", "parameters: {Kp: [1]}", 9, "components.ctrl.parameters.Kp",
         "expected a number, true/false or a text, got a list"),
        ("  - ref.q1_ref -> ctrl.q1_ref", "  - ref.q1_ref => ctrl.q1_ref", 11, "connections[0]", "expected 'unit.output -> unit.input'"),
        ("    component: reference", "    fmu: a.fmu\n    component: reference", 5, "components.ref", "exactly one of"),
        ("  a: {label: A}", "  a: {label: A, extra: 1}", 13, "variants.a.extra", "unknown key"),
        ("name: small\n", "", 1, "(top level)", ""),
    ],
)
def test_structure_errors_name_file_line_and_key(tmp_path, old, new, line, key, message):
    path = _write(tmp_path, GOOD.replace(old, new, 1))
    if old == "name: small\n":  # drop a required key instead
        path = _write(tmp_path, GOOD.replace("stop_time: 0.01\n", ""))
        line, key, message = 1, "stop_time", "missing required key"
    with pytest.raises(ScenarioError) as exc:
        load_scenario(path)
    text = str(exc.value)
    assert "\n" not in text
    assert text.startswith(f"{path}:{line}: {key}: "), text
    assert message in text


def test_malformed_yaml_and_missing_file(tmp_path):
    path = _write(tmp_path, GOOD + "  - [unclosed\n")
    with pytest.raises(ScenarioError, match=rf"^{path}:\d+: malformed YAML: "):
        load_scenario(path)
    with pytest.raises(ScenarioError, match="scenario file not found"):
        load_scenario(tmp_path / "missing.yaml")


def test_duplicate_key_and_all_problems_listed(tmp_path):
    path = _write(tmp_path, GOOD.replace("step_size: 1e-3", "step_size: 1e-3\nstep_size: 2\nalgorithm: newton"))
    problems = scenario_problems(path)
    assert [(p.where.line, p.where.key) for p in problems] == [(4, "step_size"), (5, "algorithm")]
    assert "duplicate key" in problems[0].message and "'newton' is not one of" in problems[1].message
    with pytest.raises(ScenarioError) as exc:  # every problem, one line each
        load_scenario(path)
    assert str(exc.value).splitlines() == [str(p) for p in problems]


@pytest.mark.parametrize("text, kind", [("- a\n- b\n", "a list"), ("just words\n", "str 'just words'")])
def test_top_level_that_is_not_a_mapping_is_named(tmp_path, text, kind):
    path = _write(tmp_path, text)
    with pytest.raises(ScenarioError) as exc:
        load_scenario(path)
    assert str(exc.value) == f"{path}:1: scenario: expected a mapping of keys, got {kind}"
