"""The ``requirements:`` section: what it reads, and every refusal as one line naming file,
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
metrics:
  mse: {mean_square: ref.q1_ref - ctrl.q1, unit: mrad^2}
requirements:
"""
GOOD = """\
  - id: torque
    text: torque within the limit
    always: abs(ctrl.tau1) <= ctrl.tau_max
  - id: track
    text: small error
    never: abs(ref.q1_ref - ctrl.q1) > 1.5 mrad
    window: [0.002, 0.008]
  - id: settles
    text: settles after the event
    settle: "abs(min(ref.q1_ref, 2) - ctrl.q1) < 0.5e-3"
    after: ref.period
    within: 0.25
  - id: reach
    text: eventually below
    eventually: ctrl.tau1 >= -ctrl.tau_max
  - id: mse_bound
    text: mean square error at most 4 mrad^2
    metric: mse
    max: 4
    unit: mrad^2
"""


def _write(tmp_path, section):
    p = tmp_path / "s.yaml"
    p.write_text(BASE + section)
    return p


def test_section_is_read(tmp_path):
    reqs = load_scenario(_write(tmp_path, GOOD)).requirements
    assert [r.id for r in reqs] == ["torque", "track", "settles", "reach", "mse_bound"]
    torque, track, settles, reach, mse = reqs
    assert (torque.form, torque.op, torque.bound.parameter, torque.bound.negative) == \
        ("always", "<=", "ctrl.tau_max", False)
    assert (track.form, track.op, track.bound.value, track.bound.unit) == ("never", ">", 1.5, "mrad")
    assert (track.start, track.stop) == (0.002, 0.008)
    assert track.expression.signals == ("ref.q1_ref", "ctrl.q1")
    assert (settles.after, settles.within, settles.bound.value, settles.bound.unit) == \
        ("ref.period", 0.25, 0.5e-3, None)
    assert settles.expression.text == "abs(min(ref.q1_ref, 2) - ctrl.q1)"  # a comma inside a call is kept
    assert reach.bound.negative and reach.op == ">="
    assert (mse.metric, mse.high, mse.low, mse.unit) == ("mse", 4.0, None, "mrad^2")
    assert mse.where.line == BASE.count("\n") + GOOD.split("\n").index("  - id: mse_bound") + 1
    assert "within 0.25 s after ref.period" in settles.check_text()
    assert "over [0.002, 0.008] s" in track.check_text()


@pytest.mark.parametrize("section, key, words", [
    ("  - {id: a, text: x, always: ctrl.tau1 < 1, bogus: 2}\n", "requirements[0].bogus", "unknown key 'bogus'"),
    ("  - {id: a, always: ctrl.tau1 < 1}\n", "requirements[0].text", "missing required key"),
    ("  - {id: 1a, text: x, always: ctrl.tau1 < 1}\n", "requirements[0].id", "identifiers"),
    ("  - {id: a, text: x}\n", "requirements.a", "exactly one check"),
    ("  - {id: a, text: x, always: ctrl.tau1 < 1, never: ctrl.tau1 > 2}\n", "requirements.a", "exactly one check"),
    ("  - {id: a, text: x, always: ctrl.tau1}\n", "requirements.a.always", "EXPRESSION OP BOUND"),
    ("  - {id: a, text: x, always: 0 < ctrl.tau1 < 1}\n", "requirements.a.always", "EXPRESSION OP BOUND"),
    ("  - {id: a, text: x, always: ctrl.tau1 < 1 furlong}\n", "requirements.a.always", "furlong"),
    ("  - {id: a, text: x, always: ctrl.tau1 < lots}\n", "requirements.a.always", "unit.parameter"),
    ("  - {id: a, text: x, always: ctrl.tau1 + < 1}\n", "requirements.a.always", ""),
    ("  - {id: a, text: x, always: ctrl.tau1 < 1, window: [2, 1]}\n", "requirements.a.window", "end after"),
    ("  - {id: a, text: x, always: ctrl.tau1 < 1, within: 1}\n", "requirements.a.within", "does not apply"),
    ("  - {id: a, text: x, settle: ctrl.tau1 < 1, within: 1}\n", "requirements.a.after", "missing required"),
    ("  - {id: a, text: x, settle: ctrl.tau1 < 1, after: soon, within: 1}\n", "requirements.a.after",
     "unit.parameter"),
    ("  - {id: a, text: x, settle: ctrl.tau1 < 1, after: 1, within: -1}\n", "requirements.a.within", "negative"),
    ("  - {id: a, text: x, metric: nope, max: 1}\n", "requirements.a.metric", "no metric 'nope'"),
    ("  - {id: a, text: x, metric: mse}\n", "requirements.a", "min: and/or max:"),
    ("  - {id: a, text: x, metric: mse, max: 1, unit: parsec^2}\n", "requirements.a.unit", "parsec"),
    ("  - {id: a, text: x, metric: mse, max: 1, min: 2}\n", "requirements.a.max", "below min"),
    ("  - {id: a, text: x, metric: mse, max: 1, window: [0, 1]}\n", "requirements.a.window", "does not apply"),
    ("  - {id: a, text: x, metric: mse, max: 1}\n  - {id: a, text: y, metric: mse, min: 0}\n",
     "requirements.a", "duplicate id"),
    ("  {id: a}\n", "requirements", "expected a list"),
])
def test_refusals_name_file_line_and_key(tmp_path, section, key, words):
    problems = scenario_problems(_write(tmp_path, section))
    assert problems, section
    p = problems[0]
    assert p.where.key == key and words in p.message
    assert p.where.file.endswith("s.yaml") and p.where.line > BASE.count("\n") - 1
    assert "\n" not in str(p)
