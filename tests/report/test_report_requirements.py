"""Requirements checked on real runs: metrics.json, the table, units, parameters, refusals."""

import json

import numpy as np
import pytest

from cosim.cli import main
from cosim.report.requirements import check_requirements, requirements_document
from cosim.report.metrics import metrics_document
from cosim.scenario import load_scenario, run_scenario
from cosim.scenario.located import ScenarioError
from cosim.signals.requirements import RequirementSink
from cosim.report.requirements import variant_checks
from scenario_yaml import tiny_pd_loop, write_scenario

REQS = """\
requirements:
  - id: torque
    text: torque below the motor limit
    always: abs(controller.tau1) < controller.tau_max
  - id: mse
    text: mean square error of joint A at most 0.5 mrad^2
    metric: mse_A
    max: 0.5
    unit: mrad^2
  - id: settle
    text: error below 0.2 mrad 0.01 s after 0.02 s
    settle: abs(reference.q1_ref - plant.q1) < 200 urad
    after: 0.02
    within: 0.01
"""
TINY = tiny_pd_loop("""\
  pd: {label: PD}
  weak:
    label: weak motor
    components: {controller: {component: pd, parameters: {tau_max: 0.02}}}
""") + REQS


def _runs(tmp_path, text=TINY):
    scenario = load_scenario(write_scenario(tmp_path, text, "tiny.yaml"))
    runs = run_scenario(scenario)
    doc = metrics_document(scenario.name, runs, scenario.metrics)
    return scenario, runs, doc, requirements_document(scenario, runs, doc)


def test_verdicts_follow_the_recorded_signals(tmp_path):
    scenario, runs, doc, reqs = _runs(tmp_path)
    torque, mse, settle = reqs
    by = {r.name: r for r in runs}
    for name, tau_max in (("pd", 1.0), ("weak", 0.02)):
        rec = by[name].recording
        peak = np.max(np.abs(rec.column("controller.tau1")))
        v = torque["variants"][name]
        assert v["margin"] == pytest.approx(tau_max - peak, abs=1e-15)  # N.m, the parameter's unit
        assert rec.time[np.argmax(np.abs(rec.column("controller.tau1")))] == v["at"]
    assert torque["variants"]["pd"]["passed"] and torque["unit"] == "N.m"
    # the weak motor saturates: its torque reaches the limit, margin 0, which fails '<'
    assert not torque["variants"]["weak"]["passed"] and torque["variants"]["weak"]["margin"] == 0.0
    for name in ("pd", "weak"):  # the metric bound in mrad^2, the metric kept in rad^2
        value = doc["variants"][name]["values"]["mse_A"]
        assert mse["variants"][name]["margin"] == pytest.approx(0.5 - value * 1e6, rel=1e-12)
        assert mse["variants"][name]["passed"] == (value * 1e6 <= 0.5)
    e = np.abs(by["pd"].recording.column("reference.q1_ref") - by["pd"].recording.column("plant.q1"))
    t = by["pd"].recording.time
    region = (t >= 0.03 - 1e-12)
    assert settle["variants"]["pd"]["margin"] == pytest.approx((200e-6 - e[region].max()) * 1e6, rel=1e-9)
    assert settle["unit"] == "urad"


def test_streamed_verdicts_give_the_same_document(tmp_path):
    scenario, runs, doc, reqs = _runs(tmp_path)
    streamed = {}
    for run in runs:
        checks = variant_checks(scenario, run.name, run.signal_units)
        rec = run.recording
        sink = RequirementSink(checks.signal, rec.names)  # fed as an engine hands its chunks over
        for a in range(0, len(rec.time), 7):
            sink.append(rec.time[a:a + 7], rec.values[a:a + 7])
        streamed[run.name] = sink.verdicts(rec.completed)
    assert requirements_document(scenario, runs, doc, streamed) == reqs
    assert any(v["settling_time"] is not None or not v["passed"] for r in reqs for v in r["variants"].values())


@pytest.mark.parametrize("line, words", [
    ("    always: abs(controller.tau1) < 1 rad\n", "another dimension"),
    ("    always: abs(controller.tau1) < controller.nope\n", "no parameter 'controller.nope'"),
    ("    always: abs(controller.nothing) < 1\n", "controller.nothing not recorded"),
    ("    always: abs(plant.q3) < 1\n", "plant.q3 not recorded"),  # record: below leaves it out
])
def test_a_requirement_that_cannot_be_checked_is_refused_before_running(tmp_path, line, words, capsys):
    text = tiny_pd_loop() + "record: [plant.q1, reference.q1_ref, controller.tau1]\n" \
        + "requirements:\n  - id: bad\n    text: x\n" + line
    path = write_scenario(tmp_path, text, "tiny.yaml")
    with pytest.raises(ScenarioError) as exc:
        check_requirements(load_scenario(path))
    assert words in str(exc.value) and f"{path}:" in str(exc.value) and "requirements.bad" in str(exc.value)
    assert main(["run", str(path), "--out", str(tmp_path / "out"), "--quiet"]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and words in err[0] and not (tmp_path / "out").exists()


def test_cli_prints_writes_and_fails_on_requirements(tmp_path, capsys):
    from lxml import etree
    from pathlib import Path

    path = write_scenario(tmp_path, TINY, "tiny.yaml")
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out), "--no-figures"]) == 0  # failing requirements: reported
    printed = capsys.readouterr().out
    assert "torque (N.m)" in printed and "FAIL 0" in printed and "requirement torque / weak: fails" in printed
    doc = json.loads((out / "metrics.json").read_text())
    assert [r["id"] for r in doc["requirements"]] == ["torque", "mse", "settle"]
    assert "torque / weak" in (out / "report.html").read_text()
    junit = tmp_path / "junit.xml"
    assert main(["run", str(path), "--out", str(out), "--no-figures", "--quiet", "--fail-on-requirements",
                 "--junit", str(junit)]) == 1
    assert "requirement check(s) fail" in capsys.readouterr().err
    schema = etree.XMLSchema(etree.parse(str(Path(__file__).resolve().parents[1] / "data" / "junit-10.xsd")))
    xml = etree.parse(str(junit))
    assert schema.validate(xml), schema.error_log
    failed = [c.get("name") for c in xml.iter("testcase") if c.find("failure") is not None]
    assert "weak / torque" in failed and "pd / torque" not in failed
    assert len(list(xml.iter("testcase"))) == 2 * (1 + 3)  # per variant: its run and three requirements


def test_checked_items_carry_run_failures_and_requirement_values():
    from cosim.report.requirements import checked_items

    doc = {"scenario": "s", "variants": {
        "a": {"label": "A", "completed": True, "end_time": 1.0},
        "b": {"label": "B", "completed": False, "end_time": 0.42, "failure": "plant: fmi2Error at t = 0.42 s"}},
        "requirements": [{"id": "r", "text": "stays low", "check": "always u.y < 1", "unit": "V", "variants": {
            "a": {"passed": True, "margin": 0.5, "at": 0.3, "settling_time": None, "message": "worst at t = 0.3 s"},
            "b": {"passed": False, "margin": None, "at": None, "settling_time": None,
                  "message": "recorded only to t = 0.42 s"}}}]}
    items = {i.name: i for i in checked_items(doc, {"a": 1.25})}
    assert list(items) == ["a / run", "b / run", "a / r", "b / r"]
    assert items["a / run"].passed and items["a / run"].seconds == 1.25
    assert not items["b / run"].passed and "fmi2Error" in items["b / run"].message and "0.42" in items["b / run"].message
    assert items["a / r"].passed and "margin +0.5 V at t = 0.3 s" in items["a / r"].details
    assert not items["b / r"].passed and items["b / r"].message == "r: margin nan: recorded only to t = 0.42 s"
    assert {i.classname for i in items.values()} == {"s.run", "s.requirement"}
