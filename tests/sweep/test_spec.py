"""The sweep section: every distribution read, every mistake one located line."""

import math

import numpy as np
import pytest

from cosim.scenario.located import ScenarioError
from cosim.sweep.spec import Grid, LogUniform, Normal, Relative, RelativeNormal, Uniform, is_sweep_file, load_sweep
from sweep_files import ROOT, scenario_with_sweep


def _sweep(tmp_path, body: str):
    return load_sweep(scenario_with_sweep(tmp_path, "sweep:\n" + body))


def test_every_distribution_is_read(tmp_path):
    _, spec = _sweep(tmp_path, """
  samples: 4
  seed: 3
  variants: [pd]
  parameters:
    controller.Kp: {grid: [100, 110]}
    plant.m1: {uniform: [0.06, 0.07]}
    plant.J1: {normal: {mean: 8.7e-5, sd: 5e-6, bounds: [7e-5, 1e-4]}}
    plant.J2: {normal: {mean: 8.7e-5, sd: 5e-6}}
    controller.lambda: {log_uniform: [1, 100]}
    plant.L1: {relative: 0.01}
    plant.m2: {relative_normal: {sd: 0.05, bounds: 0.1}}
  bands:
    e_A: reference.q1_ref - plant.q1
""")
    d = {p.name: p.distribution for p in spec.parameters}
    assert d == {
        "controller.Kp": Grid((100.0, 110.0)), "plant.m1": Uniform(0.06, 0.07),
        "plant.J1": Normal(8.7e-5, 5e-6, 7e-5, 1e-4), "plant.J2": Normal(8.7e-5, 5e-6, -math.inf, math.inf),
        "controller.lambda": LogUniform(1.0, 100.0), "plant.L1": Relative(0.01),
        "plant.m2": RelativeNormal(0.05, 0.1),
    }
    assert (spec.samples, spec.seed, spec.variants) == (4, 3, ("pd",))
    assert [b.name for b in spec.bands] == ["e_A"] and spec.bands[0].expression.signals == ("reference.q1_ref", "plant.q1")


def test_inverse_cdfs_stay_in_their_ranges_and_match_their_moments():
    u = (np.arange(20000) + 0.5) / 20000  # evenly spread uniforms: quantiles of the law
    tn = Normal(1.0, 0.5, 0.5, 2.0).draw(u, 0.0)
    assert tn.min() >= 0.5 and tn.max() <= 2.0
    assert abs(np.median(Normal(1.0, 0.5).draw(u, 0.0)) - 1.0) < 1e-3
    assert abs(np.std(Normal(1.0, 0.5).draw(u, 0.0)) - 0.5) < 5e-3
    lu = LogUniform(1.0, 100.0).draw(u, 0.0)
    assert abs(np.median(lu) - 10.0) < 0.01  # the geometric mid-point
    r = Relative(0.1).draw(u, 2.0)
    assert r.min() > 1.8 and r.max() < 2.2 and abs(r.mean() - 2.0) < 1e-9
    rn = RelativeNormal(0.05, 0.1).draw(u, -2.0)  # a negative nominal: widths use |nominal|
    assert rn.min() >= -2.2 and rn.max() <= -1.8


@pytest.mark.parametrize("body, where, message", [
    ("  samples: 2\n  parameters: {plant.m1: {relative: 0.1}}\n  sample: 3\n",
     ":4: sweep.sample", "unknown key 'sample'"),
    ("  samples: 2\n  parameters: {plant.m1: {triangular: [0, 1]}}\n",
     ":3: sweep.parameters.plant.m1.triangular", "unknown key 'triangular'"),
    ("  samples: 2\n  parameters: {plant.m1: {uniform: [0.07, 0.06]}}\n",
     ":3: sweep.parameters.plant.m1.uniform", "expected low < high"),
    ("  parameters: {plant.m1: {uniform: [0.06, 0.07]}}\n",
     ":1: sweep.samples", "distributions need a sample count"),
    ("  samples: 2\n  parameters: {m1: {relative: 0.1}}\n",
     ":3: sweep.parameters.m1", "expected unit.parameter"),
    ("  samples: 2\n  parameters: {plant.m1: {relative: 1.5}}\n",
     ":3: sweep.parameters.plant.m1.relative", "a fraction of the nominal below 1"),
    ("  samples: 0\n  parameters: {plant.m1: {relative: 0.1}}\n",
     ":2: sweep.samples", "expected a whole number >= 1"),
    ("  samples: 2\n  parameters: {plant.m1: {normal: {mean: 1, sd: 0.1, bounds: [2, 3]}}}\n",
     ":3: sweep.parameters.plant.m1.normal.bounds", "the mean 1.0 is outside the bounds"),
    ("  samples: 2\n  parameters: {plant.m1: {relative: 0.1}}\n  bands: {e: plant.q1 +}\n",
     ":4: sweep.bands.e", ""),
])
def test_mistakes_are_one_line_naming_file_line_and_key(tmp_path, body, where, message):
    path = scenario_with_sweep(tmp_path, "sweep:\n" + body)
    offset = path.read_text().count("\n") - body.count("\n") - 1  # the line of "sweep:"
    with pytest.raises(ScenarioError) as info:
        load_sweep(path)
    lines = str(info.value).splitlines()  # one line per problem, each naming the file
    assert all(line.startswith(str(path)) for line in lines)
    text = lines[0]
    line = int(where.split(":")[1]) + offset
    assert f":{line}: {where.split(': ', 1)[1]}" in text and message in text, text


def test_a_sweep_file_names_its_scenario_and_the_samples_option_wins(tmp_path):
    (tmp_path / "s.yaml").write_text(
        f"scenario: {ROOT / 'scenarios' / 'uncertain.yaml'}\nsweep:\n  parameters: {{plant.m1: {{relative: 0.1}}}}\n")
    scenario, spec = load_sweep(tmp_path / "s.yaml", samples=5)
    assert scenario.name == "uncertain" and spec.samples == 5
    assert spec.scenario_path == ROOT / "scenarios" / "uncertain.yaml"
    assert is_sweep_file(tmp_path / "s.yaml") and not is_sweep_file(spec.scenario_path)
    assert is_sweep_file(ROOT / "scenarios" / "montecarlo.yaml")


def test_a_sweep_file_with_a_missing_scenario_or_key(tmp_path):
    (tmp_path / "s.yaml").write_text("scenario: nowhere.yaml\nsweep: {parameters: {plant.m1: {relative: 0.1}}}\n")
    with pytest.raises(ScenarioError, match=r"s.yaml:1: scenario: scenario file not found"):
        load_sweep(tmp_path / "s.yaml")
    (tmp_path / "t.yaml").write_text("scenario: nowhere.yaml\nsweeps: {}\n")
    with pytest.raises(ScenarioError, match=r"t.yaml:2: sweeps: unknown key 'sweeps'"):
        load_sweep(tmp_path / "t.yaml")
    with pytest.raises(ScenarioError, match=r"uncertain.yaml:\d+: sweep: missing required key"):
        load_sweep(ROOT / "scenarios" / "uncertain.yaml")


def test_the_command_line_default_workers_is_the_engine_default():
    from cosim.cli import sweep as cli_sweep
    from cosim.sweep.execute import DEFAULT_WORKERS

    assert cli_sweep.DEFAULT_WORKERS == DEFAULT_WORKERS
