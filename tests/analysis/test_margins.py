"""Margins study: gains read from the controllers, margins checked against eigenvalues."""

import numpy as np
import pytest

import cosim.components.fivebar  # noqa: F401  (fails loudly if the plant cannot be imported)
from cosim.analysis import margins as mg  # noqa: E402
from cosim.components import load  # noqa: E402

POSE = (1.8, 1.35)


def test_linear_parts_match_the_documented_laws():
    pd = load("pd")
    P = dict(zip(pd.names("parameters"), pd.default_parameters()))
    np.testing.assert_allclose(mg.controller_gain("pd", POSE),
                               np.hstack([P["Kp"] * np.eye(2), P["Kd"] * np.eye(2)]), rtol=1e-14)
    rbf = load("rbf")
    R = dict(zip(rbf.names("parameters"), rbf.default_parameters()))
    np.testing.assert_allclose(mg.controller_gain("rbf", POSE),
                               R["Kv"] * np.hstack([R["lambda"] * np.eye(2), np.eye(2)]), rtol=1e-14)
    assert not np.any(mg.controller_gain("cmac_smc", POSE))  # relay + zero weights
    K = mg.controller_gain("cmac_sd", POSE)
    assert np.allclose(K[:, :2], np.diag(np.diag(K[:, :2]))) and np.all(np.diag(K[:, :2]) > 0)
    lam = dict(zip(load("cmac_sd").names("parameters"), load("cmac_sd").default_parameters()))["lambda"]
    np.testing.assert_allclose(np.diag(K[:, :2]), lam * np.diag(K[:, 2:]), rtol=1e-12)


@pytest.mark.parametrize("model", ["sampled", "sampled+delay"])
def test_gain_margin_is_where_the_closed_loop_eigenvalues_cross_the_unit_circle(model):
    A, B, C, _ = mg.plant_matrices(POSE)
    K = mg.controller_gain("pd", POSE)
    h = 1e-3
    a, b, c, discrete = mg._loop(A, B, C, K, 0, model, h)
    lm = mg.loop_margins(a, b, c, discrete, h)
    assert np.isfinite(lm.upper_gain) and lm.upper_gain > 1

    def radius(scale):
        Ks = K.copy()
        Ks[0] *= scale
        return np.abs(mg.closed_loop_poles(A, B, C, Ks, model, h)).max()

    assert radius(0.98 * lm.upper_gain) < 1 < radius(1.02 * lm.upper_gain)
    assert radius(1.02 * lm.lower_gain) < 1 < radius(0.98 * lm.lower_gain)


def test_command_writes_table_and_figure(tmp_path):
    assert mg.main(["--out", str(tmp_path)]) == 0
    assert sorted(f.name for f in tmp_path.iterdir()) == ["margins.csv", "margins.md",
                                                          "margins_nyquist.png"]
    text = (tmp_path / "margins.md").read_text()
    assert "cmac_smc: linear part is zero" in text
