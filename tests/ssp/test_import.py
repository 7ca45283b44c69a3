"""`cosim run SYSTEM.ssp` on SSPs written by hand (not by our exporter).

The hand-written system (reference -> pd controller -> plant) uses what other tools
write: an ``.ssv`` parameter file with a prefix, inline values, an Integer parameter,
input values in a parameter set, a later binding overriding an earlier one, and only
the osp step-size annotation (so the master is Jacobi). It runs like the same system
written as a scenario YAML, bit for bit. Everything the master cannot run is refused
with one line naming the element, and the FMUs are unpacked only into the cache.
"""

from __future__ import annotations

import zipfile
from pathlib import Path

import numpy as np
import pytest

from cosim.cli import main
from cosim.components import load
from cosim.build import build_fmu
from cosim.scenario import load_scenario, run_variant
from cosim.ssp import load_system

pytestmark = pytest.mark.needs_cc

SSD = """<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription version="1.0" name="handmade"
    xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues"
    xmlns:osp="http://opensimulationplatform.com/SSP/OSPAnnotations">
  <ssd:System name="handmade">
    <ssd:Elements>
      <ssd:Component name="ref" source="resources/reference.fmu">
        <ssd:Connectors>
          <ssd:Connector name="q1_ref" kind="output"><ssc:Real/></ssd:Connector>
        </ssd:Connectors>
      </ssd:Component>
      <ssd:Component name="arm" type="application/x-fmu-sharedlibrary" source="./resources/fivebar.fmu">
        <ssd:ParameterBindings>
          <ssd:ParameterBinding source="params/arm.ssv" prefix="arm."/>
          <ssd:ParameterBinding>
            <ssd:ParameterValues>
              <ssv:ParameterSet version="1.0" name="inline">
                <ssv:Parameters>
                  <ssv:Parameter name="q2_0"><ssv:Real value="1.3"/></ssv:Parameter>
                  <ssv:Parameter name="mode"><ssv:Integer value="1"/></ssv:Parameter>
                  <ssv:Parameter name="tau_d1"><ssv:Real value="0.001"/></ssv:Parameter>
                  <ssv:Parameter name="tau_d2"><ssv:Real value="0"/></ssv:Parameter>
                </ssv:Parameters>
              </ssv:ParameterSet>
            </ssd:ParameterValues>
          </ssd:ParameterBinding>
        </ssd:ParameterBindings>
      </ssd:Component>
      <ssd:Component name="pd" source="resources/pd.fmu">
        <ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues>
          <ssv:ParameterSet version="1.0" name="gains"><ssv:Parameters>
            <ssv:Parameter name="Kp"><ssv:Real value="30"/></ssv:Parameter>
          </ssv:Parameters></ssv:ParameterSet>
        </ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>
      </ssd:Component>
    </ssd:Elements>
    <ssd:Connections>
CONNECTIONS
    </ssd:Connections>
  </ssd:System>
  <ssd:DefaultExperiment startTime="0" stopTime="0.5">
    <ssd:Annotations>
      <ssc:Annotation type="com.opensimulationplatform">
        <osp:Algorithm><osp:FixedStepAlgorithm baseStepSize="0.002"/></osp:Algorithm>
      </ssc:Annotation>
    </ssd:Annotations>
  </ssd:DefaultExperiment>
</ssd:SystemStructureDescription>
"""

SSV = """<?xml version="1.0" encoding="UTF-8"?>
<ssv:ParameterSet version="1.0" name="arm" xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues">
  <ssv:Parameters>
    <ssv:Parameter name="arm.q1_0"><ssv:Real value="1.7"/></ssv:Parameter>
    <ssv:Parameter name="arm.q2_0"><ssv:Real value="9.9"/></ssv:Parameter>
  </ssv:Parameters>
</ssv:ParameterSet>
"""

LINKS = [("arm", "q1", "pd", "q1"), ("arm", "q2", "pd", "q2"), ("arm", "dq1", "pd", "dq1"),
         ("arm", "dq2", "pd", "dq2"), ("ref", "q1_ref", "pd", "q1_ref"),
         ("ref", "q2_ref", "pd", "q2_ref"), ("ref", "dq1_ref", "pd", "dq1_ref"),
         ("ref", "dq2_ref", "pd", "dq2_ref"), ("ref", "ddq1_ref", "pd", "ddq1_ref"),
         ("ref", "ddq2_ref", "pd", "ddq2_ref"), ("pd", "tau1", "arm", "tau1"),
         ("pd", "tau2", "arm", "tau2")]

YAML = """name: handmade
start_time: 0.0
stop_time: 0.5
step_size: 0.002
algorithm: jacobi
backend: fmu
components:
  ref: {component: reference}
  arm:
    component: fivebar
    parameters: {q1_0: 1.7, q2_0: 1.3, mode: 1}
    inputs: {tau_d1: 0.001, tau_d2: 0.0}
  pd: {component: pd, parameters: {Kp: 30.0}}
connections:
""" + "".join(f"  - {a}.{b} -> {c}.{d}\n" for a, b, c, d in LINKS)


def _connection(a, b, c, d, inner=""):
    return (f'      <ssd:Connection startElement="{a}" startConnector="{b}" endElement="{c}" '
            f'endConnector="{d}">{inner}</ssd:Connection>')


@pytest.fixture(scope="module")
def fmus():
    return {n: build_fmu(load(n)) for n in ("reference", "fivebar", "pd")}


@pytest.fixture(autouse=True)
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    return tmp_path / "cache"


def write_ssp(path: Path, fmus, ssd: str | None = None, extra: dict | None = None) -> Path:
    if ssd is None:
        ssd = SSD.replace("CONNECTIONS", "\n".join(_connection(*l) for l in LINKS))
    with zipfile.ZipFile(path, "w") as z:
        z.writestr("SystemStructure.ssd", ssd)
        z.writestr("params/arm.ssv", SSV)
        for name, p in fmus.items():
            z.write(p, f"resources/{name}.fmu")
        for name, data in (extra or {}).items():
            z.writestr(name, data)
    return path


def test_a_hand_written_ssp_runs_like_the_same_system_in_yaml(tmp_path, fmus, cache):
    ssp = write_ssp(tmp_path / "handmade.ssp", fmus)
    s = load_system(ssp)
    assert (s.algorithm, s.step_size, s.stop_time) == ("jacobi", 0.002, 0.5)
    arm = next(u for u in s.units if u.name == "arm")
    # the .ssv's prefix stripped; the inline set, later, overrides its q2_0; inputs split off
    assert dict(arm.parameters) == {"q1_0": 1.7, "q2_0": 1.3, "mode": 1.0}
    assert dict(arm.inputs) == {"tau_d1": 0.001, "tau_d2": 0.0}
    got = run_variant(s, s.comparison()[0]).recording
    (tmp_path / "handmade.yaml").write_text(YAML)
    y = load_scenario(tmp_path / "handmade.yaml")
    want = run_variant(y, y.comparison()[0]).recording
    assert got.completed and want.completed and got.names == want.names
    assert np.array_equal(got.values, want.values)
    assert np.ptp(got.column("arm.q1")) > 1e-3 and got.column("arm.q1")[0] == 1.7
    # unpacked into the cache only
    unpacked = sorted(p.relative_to(cache) for p in cache.rglob("*.fmu"))
    assert [p.parts[-2:] for p in unpacked] == [("resources", f"{n}.fmu") for n in sorted(fmus)]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cache", "handmade.ssp", "handmade.yaml"]


def test_cosim_run_on_an_ssp_writes_results(tmp_path, fmus, capsys):
    ssp = write_ssp(tmp_path / "handmade.ssp", fmus)
    assert main(["run", str(ssp), "--out", str(tmp_path / "out"), "--no-figures", "--quiet"]) == 0
    header = (tmp_path / "out" / "handmade.csv").read_text().splitlines()[0]
    assert "arm.q1" in header and "pd.tau1" in header


def _replace(old: str, new: str):
    def edit(ssd: str) -> str:
        assert old in ssd
        return ssd.replace(old, new, 1)
    return edit


LINEAR = _connection("pd", "tau2", "arm", "tau2", '<ssc:LinearTransformation factor="2"/>')
REFUSED = {
    "linear transformation": (_replace(_connection("pd", "tau2", "arm", "tau2"), LINEAR),
                              "ssc:LinearTransformation"),
    "nested system": (_replace("    </ssd:Elements>", '<ssd:System name="inner"/></ssd:Elements>'),
                      "ssd:System: not supported"),
    "signal dictionary": (_replace("    </ssd:Elements>",
                                   '<ssd:SignalDictionaryReference name="d" dictionary="x"/></ssd:Elements>'),
                          "ssd:SignalDictionaryReference"),
    "system connector": (_replace('startElement="pd" startConnector="tau1"', 'startConnector="tau1"'),
                         "the system's own connectors"),
    "nested ssp": (_replace('<ssd:Component name="pd" source', '<ssd:Component name="pd" type="application/x-ssp-package" source'),
                   "only application/x-fmu-sharedlibrary"),
    "outside file": (_replace('source="resources/pd.fmu"', 'source="file:///tmp/pd.fmu"'),
                     "only files inside the archive"),
    "missing file": (_replace('source="resources/pd.fmu"', 'source="../pd.fmu"'),
                     "is not in the archive"),
    "string parameter": (_replace('<ssv:Real value="30"/>', '<ssv:String value="30"/>'),
                         "ssv:String is not supported"),
    "no step size": (_replace('<osp:FixedStepAlgorithm baseStepSize="0.002"/>', ""),
                     "no step size"),
    "parameter mapping": (_replace('<ssd:ParameterBinding source="params/arm.ssv" prefix="arm."/>',
                                   '<ssd:ParameterBinding source="params/arm.ssv" prefix="arm."><ssd:ParameterMapping/></ssd:ParameterBinding>'),
                          "ssd:ParameterMapping"),
    "unknown parameter": (_replace('name="Kp"', 'name="kp9"'), "'pd' has no parameter 'kp9'"),
}


@pytest.mark.parametrize("case", sorted(REFUSED))
def test_unsupported_elements_are_refused_in_one_line(tmp_path, fmus, capsys, case):
    edit, expected = REFUSED[case]
    ssd = edit(SSD.replace("CONNECTIONS", "\n".join(_connection(*l) for l in LINKS)))
    ssp = write_ssp(tmp_path / "bad.ssp", fmus, ssd)
    assert main(["run", str(ssp), "--out", str(tmp_path / "out"), "--quiet"]) == 1
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and expected in err, err
    assert str(ssp) in err and "Traceback" not in err


def test_fmi_1_fmus_are_refused(tmp_path, fmus, capsys):
    old = tmp_path / "pd1.fmu"
    with zipfile.ZipFile(fmus["pd"]) as src, zipfile.ZipFile(old, "w") as dst:
        for name in src.namelist():
            data = src.read(name)
            if name == "modelDescription.xml":
                data = data.replace(b'fmiVersion="2.0"', b'fmiVersion="1.0"')
            dst.writestr(name, data)
    ssp = write_ssp(tmp_path / "old.ssp", dict(fmus, pd=old))
    assert main(["run", str(ssp), "--quiet"]) == 1
    err = capsys.readouterr().err
    assert "resources/pd.fmu is FMI 1.0; only FMI 2.0 is supported" in err and "ssd:Component" in err
