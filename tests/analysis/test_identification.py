"""Identifying the rig from honest synthetic logs (cosim.analysis.identification, issue 20)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from cosim.analysis import identification as ide
from cosim.logs import read_log

ROOT = Path(__file__).resolve().parents[2]
SCENARIO = ROOT / "scenarios" / "identify_rig.yaml"
LOGS = ROOT / "scenarios" / "logs"


@pytest.mark.parametrize("name", list(ide.LOGS))
def test_committed_logs_regenerate_equal(name):
    committed = read_log(LOGS / f"{name}.parquet")
    fresh = ide.make_log(name)
    assert list(committed.columns) == list(fresh.columns)
    assert np.array_equal(committed.time, fresh.time)
    for c in fresh.columns:
        assert np.array_equal(committed.columns[c], fresh.columns[c]), c
        assert committed.units[c] == fresh.units[c], c
    # another seed changes the noisy currents and nothing else
    other = ide.make_log(name, seed=ide.SEEDS[name] + 1)
    assert not np.array_equal(other.columns["i1"], fresh.columns["i1"])
    assert np.array_equal(other.columns["q1"], fresh.columns["q1"])


def test_logs_carry_quantised_angles_and_current_noise_of_the_stated_std():
    rec, values = ide.simulate_truth("id_prbs")
    log = ide.make_log("id_prbs", recording=rec)
    counts = (log.columns["q1"] - values["plant.q1_0"]) / ide.ANGLE_RESOLUTION
    assert np.allclose(counts, np.round(counts), atol=1e-6)          # whole counts from the start
    err = log.columns["q1"] - rec.column("plant.q1")
    assert np.max(np.abs(err)) <= ide.ANGLE_RESOLUTION / 2 + 1e-12
    noise = log.columns["i1"] - rec.column("srv02.i1")
    assert abs(np.std(noise) / ide.CURRENT_NOISE - 1) < 0.03          # 10001 draws: 0.7 % std error
    # the true rig starts at ITS hanging equilibrium, not the defaults' (scenario) start
    assert abs(values["plant.q2_0"] - (-1.7023142637480242)) > 1e-3
    assert np.max(np.abs(rec.column("plant.dq1")[:1])) == 0.0


@pytest.fixture(scope="module")
def fitted():
    from cosim.fit.problem import fit_problem
    from cosim.fit.solve import fit
    from cosim.scenario.loader import load_scenario

    problem = fit_problem(load_scenario(SCENARIO))
    truth = {}
    for name in ("id_prbs", "id_chirp"):
        _, values = ide.simulate_truth(name)
        exp = name.removeprefix("id_")
        truth.update({k: v for k, v in values.items() if k in ide.TRUE_FACTORS})
        truth.update({f"{exp}:{k}": values[k] for k in ("plant.q1_0", "plant.q2_0")})
    return problem, fit(problem), np.array([truth[n] for n in problem.names])


@pytest.mark.needs_cc
def test_fit_from_the_defaults_lands_within_3_standard_errors_of_the_truth(fitted):
    problem, result, truth = fitted
    assert result.ok and not result.warnings
    assert abs(result.s2 - 1) < 0.05          # the stated noise levels are the residuals' scale
    z = (result.estimates - truth) / result.std_errors
    far = {n: round(float(x), 2) for n, x in zip(problem.names, z) if abs(x) > 3}
    assert not far, f"estimates more than 3 standard errors from the truth: {far}"
    # and the start was far: every shared parameter moved from its default towards the truth
    for i, f in enumerate(problem.free[:problem.n_shared]):
        assert abs(result.estimates[i] - truth[i]) < 0.1 * abs(f.nominal - truth[i]), f.name


@pytest.mark.needs_cc
@pytest.mark.xfail(strict=True, reason="measured: angles alone give relative std errors within 1.4x of "
                   "angles + currents (Rm 5.2e-5 vs 3.7e-5), max |corr| 0.90: the fixed masses and "
                   "inertias of links 1, 2, 4 break the J, 1/Rm, Beq, tau_c, m scaling (docs/identification.md)")
def test_with_angles_only_the_identifiability_warning_fires(fitted):
    from cosim.fit.solve import covariance, identifiability

    problem, result, _ = fitted
    rows, off = [], 0
    for _, m in problem.blocks():
        if m.signal.startswith("encoder."):
            rows.append(np.arange(off, off + m.index.size))
        off += m.index.size
    rows = np.concatenate(rows)
    J, r = result.jacobian[rows], result.residuals[rows]
    cov, _, _ = covariance(J, r, len(problem.free))
    d = np.array([p if f.log else 1.0 for f, p in zip(problem.free, result.estimates)])
    std_z = np.sqrt(np.diag(cov))
    corr = cov / np.outer(std_z, std_z)
    spec = problem.spec
    warnings = identifiability(problem.names, result.estimates, d * std_z, corr, J,
                               spec.max_relative_std_error, spec.max_correlation)
    assert warnings, "angles alone should not determine the scale of J, 1/Rm, Beq, tau_c, m"
    named = " ".join(warnings)
    assert "srv02.Rm" in named and "plant.J1" in named
    # the whole Jacobian (currents too) identifies every parameter
    assert not identifiability(problem.names, result.estimates, result.std_errors, result.correlation,
                               result.jacobian, spec.max_relative_std_error, spec.max_correlation)
