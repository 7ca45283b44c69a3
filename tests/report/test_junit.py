"""JUnit XML of checked items: read back by junitparser and valid against the Jenkins schema."""

from pathlib import Path

import pytest
from lxml import etree

from cosim.report.junit import JunitCase, junit_xml, write_junit

SCHEMA = Path(__file__).resolve().parents[1] / "data" / "junit-10.xsd"

ITEMS = [
    JunitCase("uncertain", "cmac_sd / mse_A", "uncertain.metric", True, seconds=0.25),
    JunitCase("uncertain", "pd / track_A", "uncertain.requirement", False,
                "fails by margin -1.328 mrad: violated at t = 1 s",
                "always abs(e) < 1.534 mrad over [1, 4] s\nmargin -1.328 mrad at t = 1 s", 1.5),
    JunitCase("nominal", "rbf / run", "nominal.run", False, "run failed: plant: fmi2Error at t = 2 s\x07"),
]


def _schema():
    return etree.XMLSchema(etree.parse(str(SCHEMA)))


def test_valid_against_the_jenkins_schema():
    doc = etree.fromstring(junit_xml(ITEMS).encode())
    schema = _schema()
    assert schema.validate(doc), schema.error_log
    # the check can fail: a time in exponent form is refused by the schema's SUREFIRE_TIME
    doc.find("testsuite").set("time", "1e-05")
    assert not schema.validate(doc)


def test_read_back_by_junitparser(tmp_path):
    junitparser = pytest.importorskip("junitparser")
    path = write_junit(tmp_path / "out" / "junit.xml", ITEMS)
    xml = junitparser.JUnitXml.fromfile(str(path))
    suites = {s.name: s for s in xml}
    assert set(suites) == {"uncertain", "nominal"}
    unc = suites["uncertain"]
    assert (unc.tests, unc.failures, unc.errors) == (2, 1, 0)
    assert unc.time == pytest.approx(1.75)
    cases = {c.name: c for c in unc}
    assert cases["cmac_sd / mse_A"].is_passed and cases["cmac_sd / mse_A"].classname == "uncertain.metric"
    (failure,) = cases["pd / track_A"].result
    assert isinstance(failure, junitparser.Failure)
    assert failure.message == "fails by margin -1.328 mrad: violated at t = 1 s"
    assert "margin -1.328 mrad at t = 1 s" in failure.text
    (nominal_failure,) = next(iter(suites["nominal"])).result
    assert nominal_failure.message.endswith("\\x07")  # a control character is shown escaped, never dropped
    assert (xml.tests, xml.failures) == (3, 2)


def test_deterministic_and_empty():
    assert junit_xml(ITEMS) == junit_xml(list(ITEMS))
    empty = etree.fromstring(junit_xml([]).encode())
    assert _schema().validate(empty) and empty.get("tests") == "0"
