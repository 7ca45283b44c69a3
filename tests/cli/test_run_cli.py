"""`cosim run`: results folder, determinism, and every error as one line with exit 1."""

import json
from pathlib import Path

import pytest

from cosim.cli import main
from scenario_yaml import short_loop, tracking_connections, tracking_metrics, write_scenario

ROOT = Path(__file__).resolve().parents[2]
TOYS = ROOT / "tests" / "master"

SHORT = short_loop(0.2, 0.05, """\
variants:
  pd: {label: PD}
  cmac_sd:
    label: CMAC-SD
    components: {controller: {component: cmac_sd}}
""") + tracking_metrics()


def _scenario(tmp_path, text=SHORT, name="s.yaml"):
    return write_scenario(tmp_path, text, name)


def test_run_writes_the_results_folder_and_prints_the_table(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["run", str(_scenario(tmp_path)), "--out", str(out)]) == 0
    captured = capsys.readouterr()
    assert "e_A (1e-3 rad)" in captured.out and "CMAC-SD" in captured.out
    assert "[##############################] 100.0%" in captured.err  # progress, one line each
    files = sorted(p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file())
    assert files == ["cmac_sd.csv", "figures/errors.png", "figures/joints.png", "figures/path.png",
                     "figures/torques.png", "metrics.json", "pd.csv", "report.html", "run.json", "table.txt"]
    header = (out / "pd.csv").read_text().splitlines()[0].split(",")
    assert header[0] == "time [s]" and "plant.q1 [rad]" in header and "controller.tau1 [N.m]" in header
    assert len((out / "pd.csv").read_text().splitlines()) == 1 + 201
    # run.json says what each unit was given (here the disturbance's onset time)
    info = json.loads((out / "run.json").read_text())
    assert info["variants"]["pd"]["settings"]["disturbance"] == {"t_on": 0.05}
    assert info["variants"]["pd"]["settings"]["plant"] == {}


def test_same_scenario_gives_bit_identical_results(tmp_path, capsys):
    s = _scenario(tmp_path)
    for out in ("a", "b"):
        assert main(["run", str(s), "--out", str(tmp_path / out), "--quiet", "--no-figures"]) == 0
    assert capsys.readouterr().out == ""
    for f in ("pd.csv", "cmac_sd.csv", "metrics.json"):
        assert (tmp_path / "a" / f).read_bytes() == (tmp_path / "b" / f).read_bytes()


def _fails(argv, capsys):
    rc = main(argv)
    err = capsys.readouterr().err
    assert rc == 1
    lines = [l for l in err.splitlines() if l.strip()]
    # one line per problem (every problem found is listed), each an error line
    assert lines and all(l.startswith("cosim: error: ") for l in lines), err
    assert "Traceback" not in err
    return lines[0]


def test_algebraic_loop(tmp_path, capsys):
    text = SHORT.replace("  - plant.q1 -> disturbance.q1\n", "  - controller.tau1 -> disturbance.q1\n")
    text = text.replace("  - plant.q1 -> controller.q1\n", "  - disturbance.tau_d1 -> controller.q1\n")
    text = text.replace("  - disturbance.tau_d1 -> plant.tau_d1\n", "")
    text = text.replace("{component: fivebar}", "{component: fivebar, inputs: {tau_d1: 0.0}}")
    line = _fails(["run", str(_scenario(tmp_path, text)), "--quiet"], capsys)
    assert line.startswith(f"cosim: error: {tmp_path / 's.yaml'}:13: connections: algebraic loop: ")
    assert line.endswith("controller.tau1 -> disturbance.q1 -> disturbance.tau_d1 -> controller.q1 -> controller.tau1")


def test_missing_fmu(tmp_path, capsys):
    text = SHORT.replace("{component: pd}", "{fmu: ../fmus/none.fmu}")
    line = _fails(["run", str(_scenario(tmp_path, text)), "--quiet"], capsys)
    assert line.startswith(f"cosim: error: {tmp_path / 's.yaml'}:9: components.controller: ")
    assert "FMU not found" in line


def test_unknown_variable(tmp_path, capsys):
    text = SHORT.replace("plant.dq1 -> controller.dq1", "plant.dq1 -> controller.dq_1")
    line = _fails(["run", str(_scenario(tmp_path, text)), "--quiet"], capsys)
    assert line.startswith(f"cosim: error: {tmp_path / 's.yaml'}:16: connections[2]: 'controller' has no input 'dq_1'")


def test_unconnected_input(tmp_path, capsys):
    text = SHORT.replace("  - disturbance.tau_d2 -> plant.tau_d2\n", "")
    line = _fails(["run", str(_scenario(tmp_path, text)), "--quiet"], capsys)
    assert line.startswith(f"cosim: error: {tmp_path / 's.yaml'}:7: components.plant: input plant.tau_d2 is not connected")


def test_malformed_yaml(tmp_path, capsys):
    line = _fails(["run", str(_scenario(tmp_path, SHORT.replace("stop_time: 0.2", "stop_time: [0.2")))], capsys)
    assert line.startswith(f"cosim: error: {tmp_path / 's.yaml'}:")
    assert "malformed YAML" in line


def test_missing_scenario_and_bad_variant(tmp_path, capsys):
    line = _fails(["run", str(tmp_path / "none.yaml")], capsys)
    assert line == f"cosim: error: {tmp_path / 'none.yaml'}: scenario file not found"
    line = _fails(["run", str(_scenario(tmp_path)), "--variant", "rbf"], capsys)
    assert "no variant 'rbf'; variants: pd, cmac_sd" in line


def test_failed_step_keeps_what_was_computed(tmp_path, capsys, monkeypatch):
    monkeypatch.syspath_prepend(str(TOYS))
    text = """\
stop_time: 1.0
step_size: 0.01
backend: inprocess
components:
  fuse: {component: "toys:fuse", options: {limit: 0.5}, inputs: {u: 1.0}}
"""
    out = tmp_path / "out"
    line = _fails(["run", str(_scenario(tmp_path, text)), "--out", str(out), "--quiet"], capsys)
    # z = t crosses the limit within the step from 0.49 s (the substep sums pass 0.5)
    assert line.startswith("cosim: error: variant s: fuse: step from t = 0.49 s failed with fmi2Error: fuse blown")
    assert "kept 50 samples to t = 0.49 s" in line
    rows = (out / "s.csv").read_text().splitlines()
    assert rows[0] == "time [s],fuse.z" and len(rows) == 1 + 50 and rows[-1].startswith("0.49,")  # shortest round-trip text of t_49
    assert '"completed": false' in (out / "metrics.json").read_text()


@pytest.mark.needs_cc
def test_failed_fmu_step_in_a_multi_fmu_scenario_gives_the_plant_reason(tmp_path, capsys):
    """The plant (instantiated second of three FMUs) fails a step: the FMU backend reports
    the plant's own message, as the in-process backend does."""
    text = """\
stop_time: 0.5
step_size: 0.001
components:
  reference: {component: reference}
  plant: {component: fivebar, inputs: {tau_d1: 5.0, tau_d2: -5.0}}
  controller: {component: pd}
connections:
""" + tracking_connections()
    s = _scenario(tmp_path, text)
    lines = {b: _fails(["run", str(s), "--backend", b, "--quiet", "--no-figures",
                        "--out", str(tmp_path / b)], capsys) for b in ("inprocess", "fmu")}
    reason = {}
    for b, line in lines.items():
        head, _, detail = line.partition(" failed with fmi2Error: ")
        assert head.startswith("cosim: error: variant s: plant: step from t = ") and detail, line
        reason[b] = head, detail
    assert reason["fmu"][0] == reason["inprocess"][0]  # same unit, same time
    own_words = reason["inprocess"][1].split(" (at t = ")[0]
    assert len(own_words) > 20 and own_words in reason["fmu"][1], lines
