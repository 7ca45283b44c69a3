"""The ``figures:`` section: what it reads, and every refusal as one line naming file,
line and key."""

import pytest

from cosim.scenario import load_scenario, scenario_problems

BASE = """\
name: small
stop_time: 0.01
step_size: 1e-3
components:
  ref: {component: reference}
  ctrl: {component: pd}
connections:
  - ref.q1_ref -> ctrl.q1_ref
variants:
  a: {label: A}
  b: {label: B}
figures:
"""
GOOD = """\
  e:
    title: errors
    layout: rows
    zoom: [[0, 0.004], [0.005, 0.01]]
    events: [ref.period, 0.002]
    styles: {b: {order: -1, alpha: 0.4, width: 0.5, style: dotted}}
    panels:
      - {signals: [ref.q1_ref - ctrl.tau1], scale: 1e3, baseline: a, limits: [ctrl.tau_max, -ctrl.tau_max, 0.5]}
      - {signals: ctrl.tau1, optional: true, title: torque}
"""


def _write(tmp_path, section):
    p = tmp_path / "s.yaml"
    p.write_text(BASE + section)
    return p


def test_section_is_read(tmp_path):
    (f,) = load_scenario(_write(tmp_path, GOOD)).figures
    assert (f.layout, f.zoom, f.events) == ("rows", ((0.0, 0.004), (0.005, 0.01)), ("ref.period", 0.002))
    assert f.style_of("b").alpha == 0.4 and f.style_of("b").style == "dotted" and f.style_of("a").alpha is None
    p0, p1 = f.panels
    assert (p0.scale, p0.baseline, p0.limits) == (1e3, "a", ("ctrl.tau_max", "-ctrl.tau_max", 0.5))
    assert p1.optional and p1.limits == ("declared",) and p1.title == "torque"
    # an optional panel's signals are not required of every variant
    assert [str(e) for e, _ in f.signals()] == ["ref.q1_ref", "ctrl.tau1"]


@pytest.mark.parametrize("old, new, line, key, message", [
    ("layout: rows", "layout: grid", 15, "figures.e.layout", "'grid' is not one of overlay, rows, columns"),
    ("zoom: [[0, 0.004], [0.005, 0.01]]", "zoom: [[0.004, 0]]", 16, "figures.e.zoom[0]",
     "the window must end after it starts, got [0.004, 0]"),
    ("zoom: [[0, 0.004], [0.005, 0.01]]", "zoom: [[0, 1, 2]]", 16, "figures.e.zoom[0]",
     "expected [from, to] in s, got 3 values"),
    ("zoom: [[0, 0.004], [0.005, 0.01]]", "zoom: [[0, x]]", 16, "figures.e.zoom[0][1]",
     "expected a number, got str 'x'"),
    ("layout: rows", "layout: columns", 16, "figures.e.zoom",
     "zoom windows are extra columns; with layout: columns use layout: rows"),
    ("events: [ref.period, 0.002]", "events: [period]", 17, "figures.e.events[0]",
     "expected a number or unit.parameter, got str 'period'"),
    ("styles: {b:", "styles: {z:", 18, "figures.e.styles.z", "no variant 'z'; variants: a, b"),
    ("alpha: 0.4", "alpha: 2", 18, "figures.e.styles.b.alpha", "must be in (0, 1], got 2.0"),
    ("alpha: 0.4", "alpha: 0", 18, "figures.e.styles.b.alpha", "must be positive, got 0.0"),
    ("order: -1", "order: 1.5", 18, "figures.e.styles.b.order", "expected a whole number, got float 1.5"),
    ("style: dotted", "style: wavy", 18, "figures.e.styles.b.style", "'wavy' is not one of solid, dashed, dotted"),
    ("width: 0.5", "colour: red", 18, "figures.e.styles.b.colour", "unknown key 'colour'; allowed: order, alpha"),
    ("baseline: a", "baseline: pd", 20, "figures.e.panels[0].baseline", "no variant 'pd'; variants: a, b"),
    ("scale: 1e3,", "scale: 1e3, unit: mrad,", 20, "figures.e.panels[0].scale", "give unit or scale, not both"),
    ("baseline: a,", "baseline: a, reference: [ref.q1_ref],", 20, "figures.e.panels[0].reference",
     "a panel of differences from a baseline has no reference; drop reference or baseline"),
    ("-ctrl.tau_max", "--ctrl", 20, "figures.e.panels[0].limits[1]",
     "expected a number or unit.parameter or -unit.parameter or 'declared', got str '--ctrl'"),
    ("optional: true", "optional: maybe", 21, "figures.e.panels[1].optional", "expected true or false, got str 'maybe'"),
    ("optional: true", "colour: red", 21, "figures.e.panels[1].colour", "unknown key 'colour'; allowed: signals"),
    ("title: errors", "titel: errors", 14, "figures.e.titel", "unknown key 'titel'; allowed: title, panels"),
    ("signals: ctrl.tau1", "signals: ctrl.tau1 +", 21, "figures.e.panels[1].signals", "ctrl.tau1 +"),
])
def test_errors_name_file_line_and_key(tmp_path, old, new, line, key, message):
    assert old in GOOD
    path = _write(tmp_path, GOOD.replace(old, new, 1))
    problems = [str(p) for p in scenario_problems(path)]
    assert problems, "accepted"
    assert any(p.startswith(f"{path}:{line}: {key}: ") and message in p for p in problems), problems
    assert all("\n" not in p for p in problems)


@pytest.mark.parametrize("section, key, message", [
    ("  p: {xy: {x: ctrl.tau1, y: ctrl.tau2}, zoom: [[0, 1]]}\n", "figures.p.zoom",
     "zoom windows are times; an xy figure has none"),
    ("  p: {xy: {x: ctrl.tau1, y: ctrl.tau2}, events: [1.0]}\n", "figures.p.events",
     "events are times; an xy figure has no time axis"),
    ("  p: {xy: {x: ctrl.tau1, y: ctrl.tau2, x_ref: ref.x_ref}}\n", "figures.p.xy",
     "give both x_ref and y_ref, or neither"),
    ("  p: {xy: {x: ctrl.tau1, y: ctrl.tau2, scale: 2, unit: mm}}\n", "figures.p.xy.scale",
     "give unit or scale, not both"),
    ("  p: {title: t}\n", "figures.p", "give exactly one of 'panels' (time plots) or 'xy' (a path)"),
    ("  p: {panels: []}\n", "figures.p.panels", "no panels"),
    ("  p-q: {panels: [{signals: ctrl.tau1}]}\n", "figures.p-q", "figure names must be identifiers"),
    ("  p: {panels: [{ylabel: x}]}\n", "figures.p.panels[0].signals", "missing required key"),
])
def test_figure_level_errors(tmp_path, section, key, message):
    path = _write(tmp_path, section)
    problems = [str(p) for p in scenario_problems(path)]
    assert any(f": {key}: " in p and message in p and p.startswith(f"{path}:") for p in problems), problems


def test_variants_shown_must_be_variants(tmp_path):
    path = _write(tmp_path, GOOD.replace("    layout: rows\n", "    layout: rows\n    variants: [a, q]\n"))
    problems = [str(p) for p in scenario_problems(path)]
    assert any(": figures.e.variants[1]: no variant 'q'; variants: a, b" in p for p in problems), problems
    path = _write(tmp_path, GOOD.replace("    layout: rows\n", "    layout: rows\n    variants: [b]\n"))
    assert load_scenario(path).figures[0].variants == ("b",)
