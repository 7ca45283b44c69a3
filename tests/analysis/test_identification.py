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


@pytest.fixture(scope="module", autouse=True)
def logs():
    """The logs the scenarios read are generated, not committed (the README's test command
    makes them first); made here where they are missing."""
    if any(not (LOGS / f"{name}.parquet").is_file() for name in ide.LOGS):
        ide.write_logs(LOGS)


@pytest.mark.parametrize("name", list(ide.LOGS))
def test_the_logs_regenerate_equal(name):
    written = read_log(LOGS / f"{name}.parquet")
    fresh = ide.make_log(name)
    assert list(written.columns) == list(fresh.columns)
    assert np.array_equal(written.time, fresh.time)
    for c in fresh.columns:
        assert np.array_equal(written.columns[c], fresh.columns[c]), c
        assert written.units[c] == fresh.units[c], c
    # another seed changes the noisy angles and currents, not the applied voltages
    other = ide.make_log(name, seed=ide.SEEDS[name] + 1)
    for c in ("i1", "q1"):
        assert not np.array_equal(other.columns[c], fresh.columns[c]), c
    assert np.array_equal(other.columns["v1"], fresh.columns["v1"])


def test_without_angle_noise_the_log_holds_the_encoder_components_output():
    rec, _ = ide.simulate_truth("id_prbs")
    log = ide.make_log("id_prbs", recording=rec, angle_noise=0.0)
    for c in ("q1", "q2"):
        assert np.array_equal(log.columns[c], np.asarray(rec.column(f"encoder.{c}_m"), dtype=float)), c
    # the currents' noise does not depend on whether the angles carry noise
    assert np.array_equal(log.columns["i1"], ide.make_log("id_prbs", recording=rec).columns["i1"])


def test_logs_carry_quantised_noisy_angles_and_current_noise_of_the_stated_std():
    rec, values = ide.simulate_truth("id_prbs")
    log = ide.make_log("id_prbs", recording=rec)
    counts = (log.columns["q1"] - values["plant.q1_0"]) / ide.ANGLE_RESOLUTION
    assert np.allclose(counts, np.round(counts), atol=1e-6)          # whole counts from the start
    err = log.columns["q1"] - rec.column("plant.q1")
    # 10001 draws: the std's standard error is 0.7 %
    assert abs(np.std(err) / ide.angle_noise_level() - 1) < 0.03
    assert ide.angle_noise_level(0.0) == pytest.approx(ide.ANGLE_RESOLUTION / np.sqrt(12), rel=1e-15)
    noise = log.columns["i1"] - rec.column("srv02.i1")
    assert abs(np.std(noise) / ide.CURRENT_NOISE - 1) < 0.03
    # the true rig starts at ITS hanging equilibrium, not the defaults' (scenario) start
    assert abs(values["plant.q2_0"] - (-1.7023142637480242)) > 1e-3
    assert np.max(np.abs(rec.column("plant.dq1")[:1])) == 0.0


@pytest.mark.parametrize("name", ["id_prbs", "id_chirp"])
def test_read_out_noise_decorrelates_the_quantisation_error_at_low_speed(name):
    """Where the arm is slow (|dq| < 0.1 rad/s = 2 dq_c, friction's regime) the angle stays
    in one count for many samples: without read-out noise consecutive errors are nearly
    equal (lag-1 correlation measured 0.91 prbs, 0.84-0.86 chirp); with one count of noise
    they are uncorrelated, as the fit's covariance assumes (measured |r| <= 0.05 over
    500-1300 pairs: std error <= 0.045)."""
    rec, _ = ide.simulate_truth(name)

    def lag1_slow(angle_noise):
        log = ide.make_log(name, recording=rec, angle_noise=angle_noise)
        out = []
        for c in ("q1", "q2"):
            e = log.columns[c] - np.asarray(rec.column(f"plant.{c}"), dtype=float)
            slow = np.abs(np.asarray(rec.column(f"plant.d{c}"))) < 0.1
            pair = slow[:-1] & slow[1:]
            assert pair.sum() > 400, (c, pair.sum())
            out.append(np.corrcoef(e[:-1][pair], e[1:][pair])[0, 1])
        return np.array(out)

    assert np.all(lag1_slow(0.0) > 0.8)
    assert np.all(np.abs(lag1_slow(ide.ANGLE_NOISE)) < 0.15)


def test_the_scenarios_angle_noise_is_the_logs():
    from cosim.scenario.loader import load_scenario

    spec = load_scenario(SCENARIO).fit
    noises = {m.column: m.noise for e in spec.fitted + spec.held_out for m in e.compare}
    assert noises, "no compared signals"
    for c in ("q1", "q2"):
        assert noises[c] == pytest.approx(ide.angle_noise_level(), rel=1e-4), c
    assert noises["i1"] == ide.CURRENT_NOISE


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
def test_angles_only_identify_every_parameter_less_precisely_than_with_the_currents(fitted):
    """The information the currents add: from the angles' rows of the Jacobian alone every
    standard error is larger, yet no parameter is unidentifiable (the fixed masses and
    inertias of links 1, 2, 4 break the J, 1/Rm, Beq, tau_c, m scaling; see
    docs/identification.md)."""
    from cosim.fit.solve import covariance, identifiability

    problem, result, _ = fitted
    rows, off = [], 0
    for _, m in problem.blocks():
        if m.signal.startswith("encoder."):
            rows.append(np.arange(off, off + m.index.size))
        off += m.index.size
    rows = np.concatenate(rows)
    assert 0 < rows.size < result.residuals.size
    J, r = result.jacobian[rows], result.residuals[rows]
    cov, s2, rank = covariance(J, r, len(problem.free))
    assert rank == len(problem.free)
    assert abs(s2 - 1) < 0.05                 # the angles' stated noise level is their scale
    d = np.array([p if f.log else 1.0 for f, p in zip(problem.free, result.estimates)])
    std_angles = d * np.sqrt(np.diag(cov))
    worse = std_angles / result.std_errors
    assert np.all(worse > 1.0), dict(zip(problem.names, worse.round(3)))
    corr = cov / np.outer(std_angles / d, std_angles / d)
    spec = problem.spec
    assert not identifiability(problem.names, result.estimates, std_angles, corr, J,
                               spec.max_relative_std_error, spec.max_correlation)


@pytest.mark.parametrize("angle_noise", [ide.ANGLE_NOISE, 0.0])
def test_coverage_refits_a_fresh_log_at_its_noise_level(angle_noise, tmp_path):
    """Coverage's log k is a problem whose fitted experiments compare with a fresh log
    (seed, phase, angle noise) at the matching noise levels; the held-out one is unchanged."""
    from cosim.fit.problem import fit_problem
    from cosim.scenario.loader import load_scenario

    base = load_scenario(SCENARIO)
    recs = {n: ide.simulate_truth(n)[0] for n in ("id_prbs", "id_chirp")}
    seed = 4242
    problem = fit_problem(ide.fresh_scenario(base, recs, seed, tmp_path, angle_noise))
    committed = fit_problem(base)
    phases = np.random.default_rng(seed)
    for j, (e, e0) in enumerate(zip(problem.experiments, committed.experiments)):
        name = f"id_{e.name}"
        fresh = ide.make_log(name, seed=seed + 1000 * j, recording=recs[name],
                             phase=1.0 - float(phases.random()), angle_noise=angle_noise)
        for m, m0 in zip(e.measured, e0.measured):
            assert np.array_equal(m.values, fresh.at(m.column, e.times[m.index])), (e.name, m.column)
            assert not np.array_equal(m.values, m0.values), (e.name, m.column)
            expected = ide.angle_noise_level(angle_noise) if m.column in ("q1", "q2") else ide.CURRENT_NOISE
            assert m.noise == pytest.approx(expected, rel=1e-12), (e.name, m.column)
    assert [e.spec for e in problem.held_out] == [e.spec for e in committed.held_out]
