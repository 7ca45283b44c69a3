"""Rank correlations of the sampled parameters: a metric that depends on one parameter only."""

import math

import numpy as np
import pytest
from scipy.stats import spearmanr

from cosim.sweep.sensitivity import prcc, ranked, sensitivities, spearman


def _rows(n=200, seed=3, metric=lambda a, b, c: a ** 3):
    rng = np.random.default_rng(seed)
    a, b, c = rng.uniform(0, 1, (3, n))
    y = metric(a, b, c)
    return [{"variant": "v", "sample": i, "status": "ok", "p.a": a[i], "p.b": b[i], "p.c": c[i], "y": y[i]}
            for i in range(n)]


def test_a_metric_of_one_parameter_ranks_it_first_and_the_others_near_zero_and_not_significant():
    items = {s.parameter: s for s in sensitivities(_rows(), ["v"], ["p.a", "p.b", "p.c"], ["y"])}
    assert items["p.a"].spearman == pytest.approx(1.0) and items["p.a"].significant
    assert items["p.a"].prcc == pytest.approx(1.0, abs=1e-9)
    for p in ("p.b", "p.c"):  # independent draws: |rho| ~ 1/sqrt(200) = 0.07
        assert abs(items[p].spearman) < 0.25 and not items[p].significant
    assert items["p.a"].threshold == pytest.approx(0.05 / 3)
    assert ranked(list(items.values()), "y")[0] == "p.a"


def test_a_failed_run_and_another_variant_do_not_enter():
    rows = _rows(50)
    rows[0] = {**rows[0], "status": "failed", "y": math.nan}
    rows += [{**r, "variant": "w", "y": -r["p.b"]} for r in _rows(50)]
    items = sensitivities(rows, ["v", "w"], ["p.a", "p.b", "p.c"], ["y"])
    got = {(s.variant, s.parameter): s for s in items}
    assert got[("v", "p.a")].n == 49 and got[("w", "p.b")].n == 50
    assert got[("w", "p.b")].spearman == pytest.approx(-1.0) and got[("w", "p.a")].spearman != pytest.approx(1.0)


def test_spearman_and_its_p_value_match_scipy_with_ties():
    rng = np.random.default_rng(0)
    x = np.round(rng.normal(size=(40, 2)), 1)  # rounded: ties
    y = x[:, 0] + rng.normal(size=40)
    rho, p = spearman(x, y)
    for j in range(2):
        ref = spearmanr(x[:, j], y)
        assert rho[j] == pytest.approx(ref.statistic, abs=1e-12) and p[j] == pytest.approx(ref.pvalue, rel=1e-9)


def test_prcc_separates_a_parameter_that_matters_only_through_a_correlated_one():
    rng = np.random.default_rng(1)
    a = rng.uniform(size=300)
    b = a + 0.3 * rng.uniform(size=300)  # b follows a, the metric depends on a alone
    y = a + 0.05 * rng.normal(size=300)
    rho, _ = spearman(np.column_stack([a, b]), y)
    partial, p = prcc(np.column_stack([a, b]), y)
    assert rho[1] > 0.8  # Spearman sees b too
    assert partial[0] > 0.7 and abs(partial[1]) < 0.2 and p[0] < 1e-10


def test_a_parameter_that_does_not_vary_gets_nan_not_a_rank():
    rows = [{**r, "p.c": 0.5} for r in _rows(30)]
    got = {s.parameter: s for s in sensitivities(rows, ["v"], ["p.a", "p.b", "p.c"], ["y"])}
    assert math.isnan(got["p.c"].spearman) and math.isnan(got["p.c"].prcc) and not got["p.c"].significant
    assert got["p.a"].prcc == pytest.approx(1.0, abs=1e-9)
