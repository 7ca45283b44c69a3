"""report.html of a run: the uncertain scenario (the full 10 s, the four controllers)
leaves a report under 5 MB that chromium draws offline without a console error, one
plot per figure of the scenario, its table cells and the scenario's sha256; writing it
changes none of the deterministic files; warnings and seeds come from run.json."""

import hashlib
from pathlib import Path

import pytest

from cosim.cli import main
from cosim.report.html.run_report import run_warnings, seeds_of
from cosim.report.table import table_cells
from cosim.ssp import load_system

from browser import open_report, pixel_std, require_browser

ROOT = Path(__file__).resolve().parents[3]
UNCERTAIN = ROOT / "scenarios" / "uncertain.yaml"
LIMIT = 5 * 2**20


@pytest.fixture(scope="module")
def uncertain(tmp_path_factory):
    out = tmp_path_factory.mktemp("uncertain")
    assert main(["run", str(UNCERTAIN), "--out", str(out), "--stop-time", "10", "--quiet"]) == 0
    return out


def test_size_and_content(uncertain):
    page = (uncertain / "report.html").read_text(encoding="utf-8")
    assert len(page.encode()) < LIMIT
    assert hashlib.sha256(UNCERTAIN.read_bytes()).hexdigest() in page
    import json

    cells = table_cells(json.loads((uncertain / "metrics.json").read_text()))
    for row in cells.rows:
        if row is not None:
            assert f"<td>{row[1]}</td>" in page  # the cells as the terminal has them
    assert "PNG" not in page and "data:image/png" not in page  # every figure drawn from plot data


@pytest.mark.needs_browser
def test_in_chromium(uncertain):
    require_browser()
    r = open_report(uncertain / "report.html")
    assert r.console_errors == [] and r.blocked == []
    scenario = load_system(UNCERTAIN)
    assert sorted(p["name"] for p in r.plots) == sorted(f.name for f in scenario.figures)
    labels = {v.name: v.label for v in scenario.comparison()}
    specs = {f.name: f for f in scenario.figures}
    for p in r.plots:  # every controller the figure shows (all, or its variants: less a baseline)
        spec = specs[p["name"]]
        shown = set(spec.variants or labels) - {panel.baseline for panel in spec.panels}
        assert p["traces"] >= len(shown)
        for v in shown:  # "PD", or "PD: controller.s1" where a panel has several signals
            assert any(e == labels[v] or e.startswith(labels[v] + ": ") for e in p["legend"]), (p["name"], v)
    assert pixel_std(r.screenshot) > 0.05
    assert r.load_s < 10


def test_report_leaves_the_deterministic_files_alone(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    args = ["run", str(ROOT / "scenarios" / "nominal.yaml"), "--stop-time", "0.2", "--quiet"]
    assert main(args + ["--out", str(a)]) == 0
    assert main(args + ["--out", str(b), "--no-figures"]) == 0
    assert (a / "report.html").exists() and (b / "report.html").exists()
    for f in sorted(a.glob("*.csv")) + [a / "metrics.json", a / "table.txt"]:
        assert f.read_bytes() == (b / f.name).read_bytes(), f.name


def test_warnings_from_run_json():
    info = {"variants": {"pd": {"completed": False, "failure": "plant: status 2 at t = 1.5"},
                         "rbf": {"completed": True, "ended_by": "stop"}},
            "not_run": ["cmac_sd"]}
    assert run_warnings(info, ["fell back to inprocess"]) == [
        "pd: failed: plant: status 2 at t = 1.5", "rbf: stop ended the simulation before the stop time",
        "cmac_sd: not run (interrupted)", "fell back to inprocess"]


def test_seeds():
    assert seeds_of({"noise": {"seed": 7, "sigma": 0.1}, "plant": {"m1": 1.0}}) == {"noise.seed": 7}
