"""Bode study: the three regimes of G = (M s^2 + Lm s + K)^-1 at every pose."""

import numpy as np
import pytest

from cosim.components import fivebar
from cosim.analysis.bode import DEFAULT_POSES, frequency_responses, main  # noqa: E402


def test_damping_and_inertia_regimes_match_the_model():
    fns, par = fivebar.model(), fivebar.FiveBarParameters()
    p = par.vector()
    resp = frequency_responses(DEFAULT_POSES, omega=[10.0, 1e5])
    for pose, (_, G) in resp.items():
        # mid band: |G| ~ 1/(Lm w) on the diagonal
        np.testing.assert_allclose(np.abs(np.diag(G[:, :, 0])), 1 / (np.array([par.Lm1, par.Lm2]) * 10),
                                   rtol=0.02)
        # high band: G ~ -M^-1 / w^2
        M = np.array(fns.mass_matrix(pose, p))
        np.testing.assert_allclose(G[:, :, 1], -np.linalg.inv(M) / 1e10, rtol=0.02,
                                   atol=0.02 * np.abs(np.linalg.inv(M)).max() / 1e10)


def test_command_writes_figure_and_table(tmp_path, capsys):
    assert main(["--out", str(tmp_path), "--pose", "1.8,1.35"]) == 0
    assert sorted(f.name for f in tmp_path.iterdir()) == ["bode.csv", "bode.md", "bode.png"]
    assert main(["--out", str(tmp_path), "--pose", "3.1,0.1"]) == 1  # cannot close
    assert "cannot close" in capsys.readouterr().err
