"""The design: drawn up front from the seed, prefix-stable, ids from file and values."""

import dataclasses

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
    path = scenario_with_sweep(tmp_path, "sweep:\n  samples: 2\n  parameters: {plant.m1: {relative: 0.1}}\n"
                                         "  bands: {q3: abs(plant.q3)}\n")
    with pytest.raises(ScenarioError, match=r"sweep.bands.q3: signal plant.q3 is not recorded"):
        design(*load_sweep(path))
