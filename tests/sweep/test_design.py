"""The design: drawn up front from the seed, prefix-stable, ids from file and values."""

import dataclasses

import numpy as np
import pytest

from cosim.scenario.located import ScenarioError
from cosim.sweep import design, load_sweep, run_id
from sweep_files import scenario_with_sweep


def test_grids_times_samples_with_common_draws_across_variants_and_grid_points(tmp_path):
    scenario, spec = load_sweep(scenario_with_sweep(tmp_path))
    runs = design(scenario, spec)
    assert len(runs) == 2 * 2 * 3  # variants x grid x samples
    assert [r.variant for r in runs] == ["pd"] * 6 + ["cmac_smc"] * 6
    assert [r.sample for r in runs[:6]] == list(range(6))
    by = {(r.variant, r.sample): r.settings() for r in runs}
    for s in range(3):
        a, b = by[("pd", s)], by[("pd", 3 + s)]
        assert (a["plant.Lm1"], b["plant.Lm1"]) == (0.9, 1.1)
        assert a["plant.m1"] == b["plant.m1"] == by[("cmac_smc", s)]["plant.m1"]
    m1 = [v["plant.m1"] for v in by.values()]
    assert all(0.065 * 0.9 < m < 0.065 * 1.1 for m in m1)  # nominal: the plant's default
    assert len({r.run_id for r in runs}) == len(runs)


def test_same_seed_same_design_and_more_samples_keep_the_first(tmp_path):
    scenario, spec = load_sweep(scenario_with_sweep(tmp_path))
    first = design(scenario, spec)
    assert design(scenario, spec) == first
    more = design(scenario, dataclasses.replace(spec, samples=5))
    assert {r.run_id for r in first} <= {r.run_id for r in more}
    other = design(scenario, dataclasses.replace(spec, seed=8))
    assert not {r.run_id for r in first} & {r.run_id for r in other}


def test_run_id_is_the_file_the_variant_and_the_values(tmp_path):
    scenario, spec = load_sweep(scenario_with_sweep(tmp_path))
    r = design(scenario, spec)[0]
    assert r.run_id == run_id(spec.fingerprint, r.variant, r.values)
    assert run_id(spec.fingerprint, "cmac_smc", r.values) != r.run_id
    changed = ((r.values[0][0], r.values[0][1] * (1 + 1e-15)),) + r.values[1:]
    assert run_id(spec.fingerprint, r.variant, changed) != r.run_id
    path = scenario_with_sweep(tmp_path, stop_time=0.6, name="other.yaml")
    assert load_sweep(path)[1].fingerprint != spec.fingerprint


@pytest.mark.parametrize("parameters, message", [
    ("{pd.Kp: {relative: 0.1}}", "no component called 'pd'"),
    ("{plant.mass: {relative: 0.1}}", "plant has no parameter 'mass'"),
    ("{plant.q1_0: {relative: 0.1}}", "set at the start by an initial link"),
    ("{controller.Kp: {relative: 0.1}}", "controller has no parameter 'Kp' (variant 'cmac_sd')"),
])
def test_parameters_are_checked_against_each_variant(tmp_path, parameters, message):
    path = scenario_with_sweep(tmp_path, f"sweep:\n  samples: 2\n  parameters: {parameters}\n")
    with pytest.raises(ScenarioError) as info:
        design(*load_sweep(path))
    assert f"tiny.yaml:{path.read_text().count(chr(10))}: sweep.parameters." in str(info.value)
    assert message in str(info.value)


def test_unknown_variant_and_unrecorded_band_signal(tmp_path):
    path = scenario_with_sweep(tmp_path, "sweep:\n  samples: 2\n  variants: [lqr]\n"
                                         "  parameters: {plant.m1: {relative: 0.1}}\n")
    with pytest.raises(ScenarioError, match=r"sweep.variants: no variant 'lqr'; variants: cmac_sd"):
        design(*load_sweep(path))
    path = scenario_with_sweep(tmp_path, "record: [plant.q1, plant.q2]\n"  # a record list leaves plant.q3 out
                                         "sweep:\n  samples: 2\n  parameters: {plant.m1: {relative: 0.1}}\n"
                                         "  bands: {q3: abs(plant.q3)}\n")
    with pytest.raises(ScenarioError, match=r"sweep.bands.q3: signal plant.q3 is not recorded"):
        design(*load_sweep(path))


def _refusal(tmp_path, parameters: str) -> str:
    path = scenario_with_sweep(tmp_path, f"sweep:\n  variants: [pd]\n  samples: 2\n  seed: 3\n"
                                         f"  parameters:\n    {parameters}\n")
    line = path.read_text().count("\n")
    with pytest.raises(ScenarioError) as info:
        design(*load_sweep(path))
    prefix = f"{path}:{line}: sweep.parameters."
    assert str(info.value).startswith(prefix), str(info.value)
    return str(info.value)[len(prefix):]


@pytest.mark.parametrize("parameters, message", [
    # two draws from these may well fall inside: the whole support is what is refused
    ("plant.m1: {uniform: [-0.01, 0.07]}",
     "plant.m1: uniform draws within -0.01..0.07 reach below the declared minimum: plant.m1 must be >= 0"),

    ("reference.w2: {uniform: [0.5, 1.5]}",
     "reference.w2: uniform draws within 0.5..1.5 reach above the declared maximum: reference.w2 must be "
     "within -1..1"),
    ("reference.w2: {uniform: [-2, 2]}",
     "reference.w2: uniform draws within -2..2 reach outside the declared range: reference.w2 must be within "
     "-1..1"),
    ("plant.J1: {normal: {mean: 8.7e-5, sd: 4.35e-5, bounds: [-1e-5, 1e-4]}}",
     "plant.J1: normal draws within -1e-05..0.0001 reach below the declared minimum: plant.J1 must be >= 0"),
    # untruncated: refused, with the mass outside: 1 - Phi(2) = 2.28 %
    ("plant.J1: {normal: {mean: 8.7e-5, sd: 4.35e-5}}",
     "plant.J1: normal draws (mean 8.7e-05, sd 4.35e-05, not truncated) reach below the declared minimum: "
     "plant.J1 must be >= 0 (2.28 % of them would); give it bounds: [low, high] within the range"),
])
def test_a_distribution_reaching_outside_a_declared_range_is_refused_naming_both(tmp_path, parameters, message):
    assert _refusal(tmp_path, parameters) == f"{message} (variant 'pd')"


def test_a_grid_value_outside_is_refused_by_the_value_rule(tmp_path):
    assert _refusal(tmp_path, "plant.L1: {grid: [0.1, 0.0]}") == (
        "plant.L1: plant.L1: must be > 0, got 0.0 (run 2 of variant 'pd')")


def test_distributions_within_their_ranges_and_touching_the_bound_pass(tmp_path):
    path = scenario_with_sweep(tmp_path, "sweep:\n  variants: [pd]\n  samples: 4\n  parameters:\n"
                                         "    plant.m1: {uniform: [0.0, 0.07]}\n"
                                         "    plant.J1: {normal: {mean: 8.7e-5, sd: 4.35e-5, bounds: [0.0, 2e-4]}}\n"
                                         "    plant.L1: {relative_normal: {sd: 0.3, bounds: 0.9}}\n")
    runs = design(*load_sweep(path))
    assert len(runs) == 4 and all(r.settings()["plant.J1"] >= 0 and r.settings()["plant.L1"] > 0 for r in runs)


EVERY_KIND = """
sweep:
  variants: [pd]
  samples: 8
  seed: 11
  parameters:
    plant.m1: {uniform: [0.06, 0.07]}
    plant.Lm1: {grid: [0.9, 1.1]}
    plant.J1: {normal: {mean: 8.7e-5, sd: 5e-6, bounds: [8.0e-5, 1.0e-4]}}
    controller.lambda: {log_uniform: [1, 100]}
    plant.L1: {relative: 0.01}
    plant.m2: {relative_normal: {sd: 0.05, bounds: 0.1}}
"""


def test_each_draw_is_its_own_uniform_column_through_its_inverse_cdf(tmp_path):
    """The draws recomputed here from the documented recipe (numpy's Generator from the
    seed, one column per random parameter in declaration order, grids excluded) with
    independent inverse CDFs (scipy.stats for the truncated normals). Drawing every
    parameter from one column, shifting the columns, or a wrong inverse fails this."""
    from scipy import stats

    scenario, spec = load_sweep(scenario_with_sweep(tmp_path, EVERY_KIND))
    runs = design(scenario, spec)
    assert len(runs) == 2 * 8
    U = np.random.default_rng(11).random((8, 5))  # m1, J1, lambda, L1, m2
    trunc = lambda u, mean, sd, lo, hi: stats.truncnorm.ppf(u, (lo - mean) / sd, (hi - mean) / sd,
                                                             loc=mean, scale=sd)
    m2 = 0.065  # the plant's default masses and lengths are the relative ones' nominal values
    want = {
        "plant.m1": 0.06 + 0.01 * U[:, 0],
        "plant.J1": trunc(U[:, 1], 8.7e-5, 5e-6, 8.0e-5, 1.0e-4),
        "controller.lambda": 1.0 * 100.0 ** U[:, 2],
        "plant.L1": 0.127 * (0.99 + 0.02 * U[:, 3]),
        "plant.m2": trunc(U[:, 4], m2, 0.05 * m2, 0.9 * m2, 1.1 * m2),
    }
    for g, lm1 in enumerate((0.9, 1.1)):  # the same draws at both grid points
        rows = [r.settings() for r in runs if g * 8 <= r.sample < (g + 1) * 8]
        assert [r["plant.Lm1"] for r in rows] == [lm1] * 8
        for name, values in want.items():
            np.testing.assert_allclose([r[name] for r in rows], values, rtol=1e-12, atol=0, err_msg=name)
    # the columns are independent draws, not one column through five maps
    got = np.array([[r.settings()[n] for n in want] for r in runs[:8]])
    ranks = np.argsort(np.argsort(got, axis=0), axis=0)
    assert len({tuple(c) for c in ranks.T}) == 5
