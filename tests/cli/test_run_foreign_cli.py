"""`cosim run` on a scenario of someone's FMUs with no metrics: the table lists what was
recorded (with units from the model descriptions), metrics.json has no metric (and no
robot units), one figure per unit, Strings in the CSV."""

import json

import pytest

from cosim.cli import main
from cosim.report import read_csv
from cosim.report.figures import default_figures
from cosim.report.csv import read_text_columns

pytestmark = pytest.mark.needs_cc


def test_reports_for_a_scenario_without_metrics(foreign_fmus, tmp_path, capsys):
    path = tmp_path / "mixed.yaml"
    path.write_text(f"stop_time: 0.5\nstep_size: 0.1\ncomponents:\n"
                    f"  g: {{fmu: {foreign_fmus['gear']}, inputs: {{gear: drive, throttle: 50}}}}\n"
                    f"  a: {{fmu: {foreign_fmus['label']}, inputs: {{text: 'x,\"y\"'}}}}\n")
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    table = (out / "table.txt").read_text()
    assert table in printed
    rows = table.splitlines()
    assert rows[2].split() == ["Recorded", "(value", "at", "the", "end)", "mixed"]
    assert "g.v (m/s)" in table and "a.message" in table and 'n=x,"y"#5' in table
    doc = json.loads((out / "metrics.json").read_text())
    assert doc["metrics"] == {} and doc["recorded"] == {
        "g.gear_out": "", "g.v": "m/s", "a.steps": "", "a.length": "", "a.message": ""}
    assert doc["variants"]["mixed"]["final"]["a.message"] == 'n=x,"y"#5'
    assert "rad" not in (out / "metrics.json").read_text() and "N.m" not in table
    assert sorted(p.name for p in (out / "figures").iterdir()) == ["a.png", "g.png"]
    names, data = read_csv(out / "mixed.csv")
    assert names == ("time", "g.gear_out", "g.v", "a.steps", "a.length") and data.shape == (6, 5)
    assert read_text_columns(out / "mixed.csv") == {"a.message": [f'n=x,"y"#{k}' for k in range(6)]}
    assert data[:, 4].tolist() == [len(f'n=x,"y"#{k}') for k in range(6)]
    (panel,) = [p for f in default_figures(names[1:], doc["recorded"]) for p in f.panels if "v" in p.ylabel]
    assert panel.ylabel == "v (m/s)"
