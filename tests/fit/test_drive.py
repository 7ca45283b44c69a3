"""``drive:``: a log column fed to an input through a ``table`` unit, in place of the
connection that fed it."""

import numpy as np
import pytest

from cosim.fit.problem import fit_problem
from cosim.fit.solve import fit
from cosim.scenario import ScenarioError, load_scenario
from cosim.logs import Log, write_log
from cosim.scenario.batch import fused_variant
from toy_fit_system import TOY_SCENARIO, TRUTH

# the forcing unit's own parameters are wrong on purpose: the plant must see the log's F
DRIVEN = """
fit:
  parameters:
    plant.c: {bounds: [0.1, 10], log: true}
    plant.k: {relative: 3, log: true}
  experiments:
    driven:
      log: sines.csv
      drive: {plant.F: F}
      set: {forcing.a: 0.0}
      compare:
        plant.x: {column: x, noise: 1.0e-3}
        plant.v: {column: v, noise: 1.0e-3}
  starts: 1
"""


def _folder(tmp_path, nan_rows=()):
    """The toy's log made with Jacobi steps: the plant holds F(t_k) over [t_k, t_k + h], the
    zero-order hold that a driven input gets (the table unit is stepped after the others)."""
    truth = tmp_path / "truth.yaml"
    truth.write_text(TOY_SCENARIO.format(stop=2.0, step=0.001).replace("engine: fused", "engine: fused\nalgorithm: jacobi"))
    s = load_scenario(truth)
    rec = fused_variant(s, s.variant_names()[0]).run_batch([{**TRUTH}])[0]
    rng = np.random.default_rng(7)
    x = rec.column("plant.x") + 1e-3 * rng.standard_normal(rec.time.size)
    v = rec.column("plant.v") + 1e-3 * rng.standard_normal(rec.time.size)
    F = rec.column("forcing.F").copy()
    F[list(nan_rows)] = np.nan  # a gap in the driving column
    write_log(tmp_path / "sines.csv", Log(rec.time, {"x": x, "v": v, "F": F}, {}, "toy"))
    path = tmp_path / "fit.yaml"
    path.write_text(TOY_SCENARIO.format(stop=2.0, step=0.001) + DRIVEN)
    return path


def test_a_driven_input_follows_the_log_and_the_fit_recovers_the_truth(tmp_path):
    problem = fit_problem(load_scenario(_folder(tmp_path)))
    # at the truth the residuals are the log's noise alone: the input came from the log
    r_truth = problem.residuals()(problem.z_of([TRUTH["plant.c"], TRUTH["plant.k"]]))[0]
    assert np.std(r_truth) == pytest.approx(1.0, abs=0.05)
    result = fit(problem)
    z = (result.estimates - [TRUTH["plant.c"], TRUTH["plant.k"]]) / result.std_errors
    assert np.all(np.abs(z) < 3), dict(zip(result.names, z))


def test_a_nan_in_a_driving_column_is_refused_naming_it(tmp_path):
    with pytest.raises(ScenarioError) as exc:
        fit_problem(load_scenario(_folder(tmp_path, nan_rows=[500])))
    message = str(exc.value)
    assert "\n" not in message and "sines.csv" in message and "'F'" in message and "0.5" in message, message
