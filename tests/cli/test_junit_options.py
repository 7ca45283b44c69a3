"""`cosim regress --junit`: a test case per scenario, variant and checked item (run, metric,
signal); the failing one
carries the same message as the regress line."""

import json
from pathlib import Path

from lxml import etree

from cosim.cli import main
from scenario_yaml import tiny_pd_loop, write_scenario

SCHEMA = Path(__file__).resolve().parents[1] / "data" / "junit-10.xsd"
TINY = tiny_pd_loop("""\
  pd: {label: PD}
  pd_soft:
    label: soft PD
    components: {controller: {component: pd, parameters: {Kp: 20}}}
""")


def test_regress_junit_names_the_moved_metric(tmp_path, capsys):
    s, b = write_scenario(tmp_path, TINY, "tiny.yaml"), tmp_path / "baselines"
    assert main(["regress", str(s), "--baselines", str(b), "--update", "--quiet"]) == 0
    doc = json.loads((b / "tiny.json").read_text())
    mse = doc["metrics"]["variants"]["pd_soft"]["values"]["mse_A"]
    doc["metrics"]["variants"]["pd_soft"]["values"]["mse_A"] = mse * (1 + 1e-5)  # rel tolerance 1e-6
    (b / "tiny.json").write_text(json.dumps(doc))
    junit = tmp_path / "ci" / "junit.xml"
    assert main(["regress", "--baselines", str(b), "--quiet", "--junit", str(junit)]) == 1
    line = capsys.readouterr().err.strip()
    xml = etree.parse(str(junit))
    schema = etree.XMLSchema(etree.parse(str(SCHEMA)))
    assert schema.validate(xml), schema.error_log
    cases = {c.get("name"): c for c in xml.iter("testcase")}
    kinds = [c.get("classname").split(".")[-1] for c in cases.values()]
    # 2 runs + 2 variants x 6 metrics + the recorded signals of both variants
    assert (kinds.count("run"), kinds.count("metric")) == (2, 12) and kinds.count("signal") >= 2
    assert len(kinds) == 14 + kinds.count("signal") and cases["pd / mse_A"].find("failure") is None
    failure = cases["pd_soft / mse_A"].find("failure")
    assert failure is not None and line == f"cosim: regress: {failure.get('message')}"
    assert f"baseline: {mse * (1 + 1e-5)!r}" in failure.text
    assert [c for c, e in cases.items() if e.find("failure") is not None] == ["pd_soft / mse_A"]
    suite = xml.find("testsuite")
    assert (suite.get("name"), suite.get("tests"), suite.get("failures")) == ("tiny", str(len(kinds)), "1")
