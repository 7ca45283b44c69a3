"""`cosim regress`: pass, fail naming scenario/variant/metric, --update, missing baseline."""

import contextlib
import dataclasses
import io
import json
from pathlib import Path

import numpy as np
import pytest

from cosim.cli import main
from cosim.sweep import is_sweep_file
from cosim.regression import DEFAULT_TOLERANCES
from cosim.scenario import load_scenario
from scenario_yaml import tiny_pd_loop, write_scenario

ROOT = Path(__file__).resolve().parents[2]

TINY = tiny_pd_loop("""\
  pd: {label: PD}
  pd_soft:
    label: soft PD
    components: {controller: {component: pd, parameters: {Kp: 20}}}
""")


def _setup(tmp_path):
    return write_scenario(tmp_path, TINY, "tiny.yaml"), tmp_path / "baselines"


def test_update_then_pass(tmp_path, capsys):
    s, b = _setup(tmp_path)
    assert main(["regress", str(s), "--baselines", str(b), "--update"]) == 0
    doc = json.loads((b / "tiny.json").read_text())
    assert doc["scenario"] == "../tiny.yaml" and set(doc["metrics"]["variants"]) == {"pd", "pd_soft"}
    assert main(["regress", "--baselines", str(b)]) == 0  # every baseline in the folder
    assert "ok   tiny: 2 variants, 12 metrics" in capsys.readouterr().out


def test_moved_metric_fails_naming_scenario_variant_metric(tmp_path, capsys):
    s, b = _setup(tmp_path)
    main(["regress", str(s), "--baselines", str(b), "--update", "--quiet"])
    doc = json.loads((b / "tiny.json").read_text())
    mse = doc["metrics"]["variants"]["pd_soft"]["values"]["mse_A"]
    doc["metrics"]["variants"]["pd_soft"]["values"]["mse_A"] = mse * (1 + 1e-5)  # rel tolerance 1e-6
    doc["tolerances"]["chattering"] = {"rel": 0.0, "abs": 0.0}
    (b / "tiny.json").write_text(json.dumps(doc))
    assert main(["regress", "--baselines", str(b), "--quiet"]) == 1
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and "Traceback" not in err[0]
    assert err[0].startswith("cosim: regress: tiny / pd_soft / mse_A: ")
    # --update keeps the edited tolerances and makes it pass again
    assert main(["regress", str(s), "--baselines", str(b), "--update", "--quiet"]) == 0
    assert json.loads((b / "tiny.json").read_text())["tolerances"]["chattering"] == {"rel": 0.0, "abs": 0.0}
    assert main(["regress", "--baselines", str(b), "--quiet"]) == 0


def test_tolerance_lets_small_moves_pass(tmp_path):
    s, b = _setup(tmp_path)
    main(["regress", str(s), "--baselines", str(b), "--update", "--quiet"])
    doc = json.loads((b / "tiny.json").read_text())
    doc["metrics"]["variants"]["pd"]["values"]["mse_A"] *= 1 + 1e-7
    (b / "tiny.json").write_text(json.dumps(doc))
    assert main(["regress", "--baselines", str(b), "--quiet"]) == 0


def test_missing_baseline_and_missing_variant(tmp_path, capsys):
    s, b = _setup(tmp_path)
    assert main(["regress", str(s), "--baselines", str(b)]) == 1
    err = capsys.readouterr().err.strip()
    assert err == f"cosim: error: {b / 'tiny.json'}: baseline not found (create it with cosim regress --update)"
    main(["regress", str(s), "--baselines", str(b), "--update", "--quiet"])
    doc = json.loads((b / "tiny.json").read_text())
    doc["metrics"]["variants"]["rbf"] = doc["metrics"]["variants"]["pd"]
    (b / "tiny.json").write_text(json.dumps(doc))
    assert main(["regress", "--baselines", str(b), "--quiet"]) == 1
    assert "cosim: regress: tiny / rbf: variant missing from the run" in capsys.readouterr().err


def test_project_baselines_hold(capsys):
    # The regression CI runs: every baseline in scenarios/baselines, 10 s at h = 1 ms each.
    assert main(["regress", "--quiet"]) == 0, capsys.readouterr().err
    folder = ROOT / "scenarios"
    scenarios = {load_scenario(p).name: p.resolve() for p in folder.glob("*.yaml") if not is_sweep_file(p)}
    baselines = {p.stem: p for p in (folder / "baselines").glob("*.json")}
    assert scenarios and set(scenarios) == set(baselines)  # each scenario has one, and vice versa
    for name, path in baselines.items():
        assert (path.parent / json.loads(path.read_text())["scenario"]).resolve() == scenarios[name]


def test_update_outside_the_project_writes_beside_the_scenario(tmp_path, capsys):
    """Without --baselines a scenario's baseline is <its folder>/baselines/NAME.json, never
    the project's scenarios/baselines/."""
    project = sorted(p.name for p in (ROOT / "scenarios" / "baselines").iterdir())
    (tmp_path / "elsewhere").mkdir()
    s = write_scenario(tmp_path / "elsewhere", TINY, "tiny.yaml")
    assert main(["regress", str(s), "--update", "--quiet"]) == 0
    written = tmp_path / "elsewhere" / "baselines" / "tiny.json"
    assert json.loads(written.read_text())["scenario"] == "../tiny.yaml"
    assert sorted(p.name for p in (ROOT / "scenarios" / "baselines").iterdir()) == project
    assert main(["regress", str(s), "--quiet"]) == 0  # found there again
    assert main(["regress", "--baselines", str(written.parent)]) == 0
    assert "ok   tiny: 2 variants" in capsys.readouterr().out
    help_text = _help()
    assert "DIR/baselines/NAME.json" in help_text and "--baselines DIR" in help_text


def _help() -> str:
    out = io.StringIO()
    with contextlib.redirect_stdout(out), pytest.raises(SystemExit):
        main(["regress", "--help"])
    return " ".join(out.getvalue().split())


def test_default_tolerances_are_read_only():
    with pytest.raises(TypeError):
        DEFAULT_TOLERANCES["default"] = {"rel": 1.0}
    with pytest.raises(TypeError):
        DEFAULT_TOLERANCES["total_variation_rate"]["rel"] = 1.0
    assert DEFAULT_TOLERANCES["default"]["rel"] == 1e-6


def test_a_changed_gain_fails_naming_the_metrics_that_moved(tmp_path, capsys):
    """The simulation itself changes (PD's Kd in the file, not the baseline's numbers)."""
    s, b = _setup(tmp_path)
    assert main(["regress", str(s), "--baselines", str(b), "--update", "--quiet"]) == 0
    s.write_text(s.read_text().replace("{component: pd, parameters: {Kp: 20}}",
                                       "{component: pd, parameters: {Kp: 20, Kd: 0.6}}"))
    assert main(["regress", str(s), "--baselines", str(b)]) == 1
    captured = capsys.readouterr()
    err = captured.err.strip().splitlines()
    assert err and all(line.startswith("cosim: regress: tiny / pd_soft / ") for line in err)
    assert any(" / mse_A: " in line and "tolerance rel 1e-06" in line for line in err)
    assert "FAIL tiny: 2 variants" in captured.out  # pd itself did not move


@pytest.mark.parametrize("text, message", [
    ('{"scenario": "../tiny.yaml", "metrics": ', "tiny.json:1: malformed baseline JSON"),
    ('{"scenario": "../tiny.yaml"}', "tiny.json: baseline has no 'metrics' key"),
    ('[1, 2]', "tiny.json: a baseline is a JSON object"),
    ('{"scenario": "../tiny.yaml", "metrics": {"variants": {"pd": {"values": {"mse_A": "x"}}}}}',
     "tiny.json: metrics.variants.pd.values.mse_A: expected a number or null, got 'x'"),
])
def test_malformed_or_incomplete_baselines_are_one_line(tmp_path, capsys, text, message):
    s, b = _setup(tmp_path)
    b.mkdir()
    (b / "tiny.json").write_text(text)
    assert main(["regress", str(s), "--baselines", str(b)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("cosim: error: ") and message in err[0], err


def test_ctrl_c_while_a_baseline_is_written_keeps_it_whole(tmp_path):
    """SIGINT just before a file operation on the baselines folder (the test hook of
    cosim.report.atomic): before the write (the folder's mkdir) nothing is written; inside
    it (the temporary file's open) the write completes. Exit 130 and one true line either
    way; the baselines written (metrics and signals) equal an uninterrupted update's."""
    import os
    import subprocess
    import sys

    s, b = _setup(tmp_path)
    cmd = [sys.executable, "-c", "import sys; from cosim.cli import main; sys.exit(main(sys.argv[1:]))",
           "regress", str(s), "--update", "--quiet", "--out", str(tmp_path / "report")]
    ref = tmp_path / "ref"
    subprocess.run([*cmd, "--baselines", str(ref)], check=True, capture_output=True, timeout=300)
    for n, line in ((1, "1 scenario(s) not checked; no baseline updated"),
                    (2, f"0 scenario(s) not checked; updated {b / 'tiny.json'}")):
        env = {**os.environ, "COSIM_TEST_WRITE_SIGNAL": f"{n} SIGINT {b}"}
        proc = subprocess.run([*cmd, "--baselines", str(b)], env=env, capture_output=True, text=True, timeout=300)
        assert proc.returncode == 130, proc.stderr
        assert proc.stderr.strip().splitlines() == [f"cosim: interrupted: {line}"]
        if n == 1:
            assert not (b / "tiny.json").exists()
    assert json.loads((b / "tiny.json").read_text()) == json.loads((ref / "tiny.json").read_text())
    assert (b / "tiny.signals.parquet").read_bytes() == (ref / "tiny.signals.parquet").read_bytes()
    # no temporary file left beside the pair
    assert sorted(p.name for p in b.iterdir()) == ["tiny.json", "tiny.signals.parquet"]


def test_a_moved_signal_fails_naming_it_with_a_figure_in_the_report(tmp_path, capsys):
    """The stored controller.tau1 of pd_soft raised by 10 mN.m from 30 ms: every metric
    still holds, the signal check fails naming it and the time; its figure is in the
    report; --update says what it changes back."""
    from cosim.regression_signals import load_signal_baseline, write_signal_baseline

    s, b = _setup(tmp_path)
    assert main(["regress", str(s), "--baselines", str(b), "--update", "--quiet"]) == 0
    path = b / "tiny.signals.parquet"
    stored = load_signal_baseline(path)
    assert json.loads((b / "tiny.json").read_text())["signals"] == "tiny.signals.parquet"
    tau = stored.values["pd_soft"]["controller.tau1"] + np.where(stored.time >= 0.03 - 1e-12, 1e-2, 0.0)
    write_signal_baseline(path, dataclasses.replace(stored, values={**stored.values, "pd_soft": {
        **stored.values["pd_soft"], "controller.tau1": tau}}))
    out = tmp_path / "out"
    assert main(["regress", "--baselines", str(b), "--out", str(out)]) == 1
    captured = capsys.readouterr()
    assert "FAIL tiny: 2 variants, 12 metrics, " in captured.out
    (err,) = captured.err.splitlines()
    assert err.startswith("cosim: regress: tiny / pd_soft / controller.tau1: out of tolerance from t=0.03 s; "
                          "largest excursion 0.0099")  # 1e-2 less the N.m tolerance, 1e-5, and the slope
    figure = out / "figures" / "tiny-pd_soft-controller_tau1.png"
    assert [p.name for p in (out / "figures").iterdir()] == [figure.name]
    html = (out / "report.html").read_text()
    assert "Signals out of tolerance" in html and "tiny-pd_soft-controller_tau1" in html
    assert main(["regress", str(s), "--baselines", str(b), "--update"]) == 0
    assert "  tiny: pd_soft / controller.tau1: changed by up to 0.01 N.m (t=0.03 s)" in capsys.readouterr().out.splitlines()
