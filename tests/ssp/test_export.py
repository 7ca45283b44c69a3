"""`cosim export-ssp` then `cosim run OUT.ssp`:

* a scenario whose unit is the user's own ``module:function``: found beside the scenario,
  its FMU from the user cache, and the archive runs again;
* a variant whose gains, limit, plant parameter and constant inputs all differ from the
  defaults: each value is in SystemStructure.ssd beside the resolved initial links, and
  the SSP runs bit for bit as the YAML variant (a value dropped would show in both)."""

import zipfile

import numpy as np
import pytest

from cosim.cli import main
from cosim.scenario import load_scenario, run_variant
from cosim.ssp import load_system
from user_lag import write_lag_scenario

pytestmark = pytest.mark.needs_cc


def test_export_of_a_users_component_runs_again(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("COSIM_FMU_DIR", str(tmp_path / "project_fmus"))
    monkeypatch.chdir(tmp_path)  # not the scenario's folder: lag.py is found beside the file
    path = write_lag_scenario(tmp_path / "model", backend="fmu", gain=3.0)
    out = tmp_path / "lag.ssp"
    assert main(["export-ssp", str(path), "-o", str(out)]) == 0
    assert f"wrote {out}" in capsys.readouterr().out
    assert any(n.endswith("lag.fmu") for n in zipfile.ZipFile(out).namelist())
    assert not (tmp_path / "project_fmus").exists()
    s = load_scenario(path)
    direct = run_variant(s, s.comparison()[0]).recording.column("lag.y")
    ssp = load_system(out)
    again = run_variant(ssp, ssp.comparison()[0]).recording.column("lag.y")
    np.testing.assert_array_equal(again, direct)
    assert direct[-1] == pytest.approx(3.0 * (1 - np.exp(-2.0)), rel=1e-12)


# A variant whose values all differ from the components' defaults: the exported file must
# carry the unit's own parameters and inputs, not only the initial links it resolves.
GAINS_YAML = """\
name: gains
stop_time: 0.3
step_size: 0.002
algorithm: gauss_seidel
backend: fmu
components:
  ref: {component: reference}
  arm:
    component: fivebar
    parameters: {m3: 0.08}
    inputs: {tau_d1: 0.003, tau_d2: -0.002}
  ctl: {component: pd}
initial: [ref.q1_ref -> arm.q1_0, ref.q2_ref -> arm.q2_0]
connections:
""" + "".join(f"  - {a} -> {b}\n" for a, b in [
    ("arm.q1", "ctl.q1"), ("arm.q2", "ctl.q2"), ("arm.dq1", "ctl.dq1"), ("arm.dq2", "ctl.dq2"),
    ("ref.q1_ref", "ctl.q1_ref"), ("ref.q2_ref", "ctl.q2_ref"), ("ref.dq1_ref", "ctl.dq1_ref"),
    ("ref.dq2_ref", "ctl.dq2_ref"), ("ref.ddq1_ref", "ctl.ddq1_ref"),
    ("ref.ddq2_ref", "ctl.ddq2_ref"), ("ctl.tau1", "arm.tau1"), ("ctl.tau2", "arm.tau2")]) + """\
variants:
  default: {}
  stiff: {components: {ctl: {component: pd, parameters: {Kp: 37.5, Kd: 0.91, tau_max: 0.1}}}}
"""
# not a default of pd or fivebar: a dropped value changes both the file and the run
OWN = {"ctl": {"Kp": 37.5, "Kd": 0.91, "tau_max": 0.1},
       "arm": {"m3": 0.08, "tau_d1": 0.003, "tau_d2": -0.002}}


def _bindings(ssp) -> dict[str, dict[str, str]]:
    """unit -> {parameter: value text} of the inline parameter sets in the SSD."""
    from lxml import etree

    from cosim.ssp.ssd import NS

    root = etree.fromstring(zipfile.ZipFile(ssp).read("SystemStructure.ssd"))
    out = {}
    for comp in root.iterfind("ssd:System/ssd:Elements/ssd:Component", NS):
        out[comp.get("name")] = {
            p.get("name"): p[0].get("value")
            for p in comp.iterfind(".//ssv:Parameters/ssv:Parameter", NS)}
    return out


def test_a_variants_own_values_round_trip_through_the_ssp(tmp_path, capsys):
    from cosim.components import load
    from cosim.report import read_csv

    defaults = {u: {v.name: v.start for v in load(c).parameters + load(c).inputs}
                for u, c in (("ctl", "pd"), ("arm", "fivebar"))}
    for unit, values in OWN.items():  # the case is only a test if the values are not defaults
        assert all(defaults[unit][k] != v for k, v in values.items()), unit
    path = tmp_path / "gains.yaml"
    path.write_text(GAINS_YAML)
    ssp = tmp_path / "stiff.ssp"
    assert main(["export-ssp", str(path), "--variant", "stiff", "-o", str(ssp)]) == 0
    assert "initial link resolved at export: arm.q1_0 =" in capsys.readouterr().out
    bound = _bindings(ssp)
    for unit, values in OWN.items():
        assert {k: float(bound[unit][k]) for k in values} == values, (unit, bound[unit])
    assert main(["run", str(ssp), "--out", str(tmp_path / "from_ssp"), "--no-figures", "--quiet"]) == 0
    assert main(["run", str(path), "--variant", "stiff", "--variant", "default",
                 "--out", str(tmp_path / "from_yaml"), "--no-figures", "--quiet"]) == 0
    [got] = list((tmp_path / "from_ssp").glob("*.csv"))
    names, again = read_csv(got)
    ynames, direct = read_csv(tmp_path / "from_yaml" / "stiff.csv")
    assert names == ynames and again.shape == direct.shape and len(direct) == 151
    np.testing.assert_array_equal(again, direct)
    # the initial link is still resolved beside them: the reference's first point, not q1_0's default
    assert float(bound["arm"]["q1_0"]) == direct[0, names.index("ref.q1_ref")] != defaults["arm"]["q1_0"]
    # the values matter: the torque limit of 0.1 N.m is reached, the default one of 1 N.m is not
    # (0.16 N.m at most), so a file without them would run differently
    _, other = read_csv(tmp_path / "from_yaml" / "default.csv")
    tau = names.index("ctl.tau1")
    assert np.max(np.abs(direct[:, tau])) == 0.1 < np.max(np.abs(other[:, tau]))
