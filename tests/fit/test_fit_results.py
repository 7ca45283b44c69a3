"""Fit percentages against a direct computation, the simulated signals against a run at
the estimates, and the JSON's shape."""

import json

import numpy as np
import pytest

from cosim.fit.results import fit_percent, result_document, signal_fits, validation_fits, write_results
from cosim.fit.solve import fit


@pytest.fixture(scope="module")
def fitted(toy_problem):
    return toy_problem, fit(toy_problem, starts=1)


def test_fit_percent_is_the_nrmse_fit():
    rng = np.random.default_rng(3)
    y = np.sin(np.linspace(0, 6, 500)) + 2.0
    y_hat = y + 0.1 * rng.standard_normal(500)
    direct = 100 * (1 - np.sqrt(np.sum((y - y_hat) ** 2)) / np.sqrt(np.sum((y - y.mean()) ** 2)))
    assert fit_percent(y, y_hat) == pytest.approx(direct, rel=1e-14)
    assert fit_percent(y, y) == 100.0
    assert fit_percent(y, np.full_like(y, y.mean())) == pytest.approx(0.0, abs=1e-12)
    assert np.isnan(fit_percent(np.ones(3), np.zeros(3)))  # no spread: undefined


def test_simulated_signals_are_a_run_at_the_estimates(fitted):
    problem, result = fitted
    fits = signal_fits(problem, result.residuals)
    e = problem.experiments[0]
    values = dict(zip(["plant.c", "plant.k", "plant.x0"], result.estimates))
    rec = e.fv.run_batch([values])[0]
    for f in fits:
        np.testing.assert_allclose(f["simulated"], rec.column(f["signal"])[e.times.searchsorted(f["time"])],
                                   rtol=0, atol=1e-12)
        assert f["fit_percent"] == pytest.approx(fit_percent(f["measured"], f["simulated"]), rel=1e-14)
        assert f["fit_percent"] > 90  # noise 1e-3 on signals of amplitude ~0.05 and ~0.4


def test_validation_runs_the_held_out_experiment_at_the_estimates(fitted):
    problem, result = fitted
    (held,), ok = validation_fits(problem, result)
    assert ok and held["experiment"] == "check" and held["signal"] == "plant.x"
    (e,) = problem.held_out
    rec = e.fv.run_batch([dict(zip(["plant.c", "plant.k"], result.estimates[:2]))])[0]
    np.testing.assert_allclose(held["simulated"], rec.column("plant.x"), rtol=0, atol=1e-12)
    assert e.fv.P[e.fv.system.index("forcing.w1")] == 7.0  # its own scenario file


def test_document_and_files(fitted, tmp_path):
    problem, result = fitted
    fits = signal_fits(problem, result.residuals)
    held, ok = validation_fits(problem, result)
    doc = json.loads(json.dumps(result_document(problem, result, fits, held, ok)))  # JSON-clean
    assert set(doc["estimates"]) == {"plant.c", "plant.k", "sines:plant.x0"}
    assert doc["fit_percent"]["sines"].keys() == {"plant.x", "plant.v"}
    assert doc["validation"]["fit_percent"]["check"]["plant.x"] == pytest.approx(held[0]["fit_percent"])
    assert doc["correlation"][0][0] == 1.0 and len(doc["correlation"]) == 3
    written = write_results(tmp_path, problem, result, doc, fits, held)
    names = sorted(p.relative_to(tmp_path).as_posix() for p in written)
    assert names == ["figures/check.png", "figures/sines.png", "fit.json", "parameters.yaml", "report.html"]
    assert (tmp_path / "figures" / "sines.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    text = (tmp_path / "parameters.yaml").read_text()
    assert "plant.c: " in text and "plant.k: " in text and "x0" not in text  # shared parameters only
