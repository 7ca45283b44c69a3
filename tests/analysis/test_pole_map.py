"""Pole map on a coarse grid: the damped plant's poles and the gravity-stiffness count."""

import numpy as np
import pytest

from cosim.components import fivebar
from cosim.analysis.pole_map import main, pole_map  # noqa: E402


@pytest.fixture(scope="module")
def pm():
    return pole_map(n=21)


def test_poles_are_damped_except_the_negative_stiffness_directions(pm):
    assert len(pm.index) > 100 and pm.skipped == 0
    assert np.all(np.isfinite(pm.poles))
    # trace A = -tr(M^-1 Lm): the poles sum to the damping over the inertia (model's M)
    fns, par = fivebar.model(), fivebar.FiveBarParameters()
    Lm = np.diag([par.Lm1, par.Lm2])
    for q, poles in zip(pm.q, pm.poles):
        M = np.array(fns.mass_matrix(q, par.vector()))
        assert poles.sum().real == pytest.approx(-np.trace(np.linalg.solve(M, Lm)), rel=1e-9)
        assert abs(poles.sum().imag) < 1e-9 * abs(poles.sum().real)
    # two fast damping poles at nearly every point (near the singular loci K grows large)
    assert np.mean(np.all(pm.poles[:, :2].real < -50, axis=1)) > 0.9
    # unstable poles = negative eigenvalues of the Hessian of the potential (inertia theorem)
    assert np.array_equal(pm.unstable, pm.negative_stiffness)
    assert set(pm.unstable) <= {0, 1, 2}
    assert {0, 2} <= set(pm.unstable)  # hanging-like and inverted-like poses both occur


def test_default_pose_has_two_slow_unstable_gravity_poles(pm):
    re = np.sort(pm.default_poles.real)
    assert np.all(re[:2] < -100) and np.all((re[2:] > 0) & (re[2:] < 1))


def test_command_writes_figures_and_tables(tmp_path):
    assert main(["--out", str(tmp_path), "--n", "9"]) == 0
    assert sorted(f.name for f in tmp_path.iterdir()) == [
        "pole_map.csv", "pole_map.md", "pole_map_joint.png", "pole_map_poles.png"]
    assert "unstable count = negative-stiffness count | 100.0%" in (tmp_path / "pole_map.md").read_text()
