"""Least squares on a system with a known truth: estimates within 3 standard errors, the
residual variance of the noise put in, the covariance by its formula, unidentifiable
parameters named, failing runs survived."""

import numpy as np
import pytest

from cosim.fit.problem import fit_problem
from cosim.fit.solve import FAILED_RESIDUAL, fit
from cosim.scenario import load_scenario
from toy_fit_system import FIT_SECTION, TRUTH, toy_fit_folder


@pytest.fixture(scope="module")
def result(toy_problem):
    return fit(toy_problem)


def test_estimates_fall_within_three_standard_errors_of_the_truth(toy_problem, result):
    truth = [TRUTH["plant.c"], TRUTH["plant.k"], 0.06]
    z = (result.estimates - truth) / result.std_errors
    assert np.all(np.abs(z) < 3), dict(zip(result.names, z))
    assert result.cost < 1e-3 * result.cost_initial and result.ok and not result.warnings
    # the noise was 1e-3 and so is each residual's noise: the residual variance is ~1
    assert result.s2 == pytest.approx(1.0, abs=0.06)
    assert len(result.starts) == 2 and all(s["failed_evaluations"] == 0 for s in result.starts)
    assert result.evaluations["jacobians"] <= 2 * toy_problem.spec.max_evaluations


def test_covariance_is_s2_inverse_jtj_through_the_log(toy_problem, result):
    J, r = result.jacobian, result.residuals
    n, p = J.shape
    cov_z = np.linalg.inv(J.T @ J) * (r @ r) / (n - p)
    d = np.array([result.estimates[0], result.estimates[1], 1.0])  # c, k on log scale; x0 linear
    np.testing.assert_allclose(result.std_errors, d * np.sqrt(np.diag(cov_z)), rtol=1e-8)
    sd = np.sqrt(np.diag(cov_z))
    np.testing.assert_allclose(result.correlation, cov_z / np.outer(sd, sd), rtol=1e-8, atol=1e-12)


def test_a_product_of_two_parameters_is_named_unidentifiable(tmp_path):
    section = FIT_SECTION.replace("    plant.k: {relative: 3, log: true}\n",
                                  "    forcing.a: {relative: 4, log: true}\n    forcing.b: {relative: 4, log: true}\n")
    path = toy_fit_folder(tmp_path, section=section, stop=1.0)
    result = fit(fit_problem(load_scenario(path)), starts=1, max_evaluations=20)
    text = "\n".join(result.warnings)
    assert "forcing.a and forcing.b: correlation -1.0000" in text, text  # log a + log b is what is seen
    assert "forcing.a: relative standard error" in text and "forcing.b: relative standard error" in text
    assert "plant.c" not in text and "sines:plant.x0" not in text


def test_failing_runs_get_large_residuals_and_are_said(tmp_path):
    """k drawn in [-1e6, 100]: a negative stiffness diverges past the largest double in
    1 s (status 1, non-finite state); those starts report it, the nominal start still fits."""
    section = FIT_SECTION.replace("plant.k: {relative: 3, log: true}", "plant.k: {bounds: [-1.0e6, 100]}")
    section = section.replace("  starts: 2", "  starts: 3")
    path = toy_fit_folder(tmp_path, section=section, stop=1.0)
    result = fit(fit_problem(load_scenario(path)))
    failed = [s for s in result.starts if s["failed_evaluations"]]
    assert failed, result.starts
    for s in failed:  # a start at a failing point says so; no cost from it
        assert s["cost"] == np.inf and "the start's run fails" in s["message"], s
    assert result.starts[0]["failed_evaluations"] == 0 and np.isfinite(result.starts[0]["cost"])
    assert result.ok and abs(result.estimates[1] - TRUTH["plant.k"]) < 3 * result.std_errors[1]
    assert FAILED_RESIDUAL ** 2 * 1e6 < np.finfo(float).max  # its cost cannot overflow
