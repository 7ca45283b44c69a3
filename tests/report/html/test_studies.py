"""report.html of regress, tune and fit folders: verdicts that follow the comparison,
the numbers of the JSON documents, figures inlined, warnings; a fit page with an image
loads in chromium offline without a console error."""

import json

import numpy as np
import pytest

from cosim.cli import main
from cosim.report.html.studies import write_fit_report, write_tune_report

from browser import open_report, require_browser
from scenario_yaml import tiny_pd_loop, write_scenario

TINY = tiny_pd_loop()


def test_regress_report_follows_the_verdict(tmp_path):
    s, b, out = write_scenario(tmp_path, TINY, "tiny.yaml"), tmp_path / "baselines", tmp_path / "out"
    assert main(["regress", str(s), "--baselines", str(b), "--update", "--quiet", "--out", str(out)]) == 0
    assert main(["regress", "--baselines", str(b), "--quiet", "--out", str(out)]) == 0
    page = (out / "report.html").read_text()
    assert "all 1 requirements hold" in page and "Metrics of tiny" in page and "tiny.yaml" in page
    doc = json.loads((b / "tiny.json").read_text())
    doc["metrics"]["variants"]["pd"]["values"]["mse_A"] *= 1.01
    (b / "tiny.json").write_text(json.dumps(doc))
    assert main(["regress", "--baselines", str(b), "--quiet", "--out", str(out)]) == 1
    page = (out / "report.html").read_text()
    assert "1 of 1 requirements fail" in page and "mse_A" in page.split('id="warnings"')[1]


TUNED = {"variant": "pd", "objective_initial": 2.5, "objective_final": 0.125, "evaluations": 31, "wall_s": 1.5,
         "method": "L-BFGS-B", "parameters": {"controller.Kp": 123.456789, "controller.Kd": 4.0},
         "at_bounds": {"controller.Kd": "upper"}, "feasible": True,
         "starts": [{"objective": 0.125, "evaluations": 20, "outcome": "converged"},
                    {"objective": 0.5, "evaluations": 11, "outcome": "budget"}]}


def test_tune_report(tmp_path):
    (tmp_path / "s.yaml").write_text("name: s\n")
    page = write_tune_report(tmp_path / "report.html", tmp_path / "s.yaml", [TUNED], "s: tuning").read_text()
    assert "<td>2.5</td><td>0.125</td><td>31</td>" in page and "<td>123.457</td>" in page
    assert "controller.Kd ended on its upper bound" in page and "converged" in page


def _fit_doc(tmp_path):
    (tmp_path / "fit.yaml").write_text("name: f\n")
    return {"scenario": str(tmp_path / "fit.yaml"), "parameters": ["plant.m1"], "estimates": {"plant.m1": 1.25},
            "std_errors": {"plant.m1": 0.01}, "relative_std_errors": {"plant.m1": 0.008}, "nominal": {"plant.m1": 1.0},
            "bounds": {"plant.m1": [0.5, None]}, "fit_percent": {"step": {"plant.q1": 98.5}},
            "validation": {"fit_percent": {"held": {"plant.q1": 91.0}}, "runs_succeeded": False, "cost": 1.0},
            "cost": 0.01, "cost_initial": 4.0, "n_residuals": 200, "jacobian_rank": 1, "loss": "linear",
            "wall_s": 0.5, "warnings": ["plant.m1 and plant.m2 are not separately identifiable"], "succeeded": True}


def _png(path):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(3, 2))
    FigureCanvasAgg(fig)
    fig.add_subplot(1, 1, 1).plot(np.arange(10), np.arange(10) ** 2)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)


def test_fit_report(tmp_path):
    _png(tmp_path / "figures" / "step.png")
    page = write_fit_report(tmp_path / "report.html", _fit_doc(tmp_path), tmp_path / "figures").read_text()
    assert "<td>1.25</td><td>0.01</td>" in page and "<td>0.5 to -</td>" in page and "<td>98.5</td>" in page
    assert "1 of 2 requirements fail" in page  # the validation runs failed
    assert "not separately identifiable" in page and "data:image/png;base64," in page


@pytest.mark.needs_browser
def test_fit_report_in_chromium(tmp_path):
    require_browser()
    _png(tmp_path / "figures" / "step.png")
    r = open_report(write_fit_report(tmp_path / "report.html", _fit_doc(tmp_path), tmp_path / "figures"))
    assert r.console_errors == [] and r.blocked == [] and r.static_figures == ["step"]

