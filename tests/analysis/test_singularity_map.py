"""Singularity map on a coarse grid: closure flags against plain geometry, singular loci."""

import csv

import numpy as np
import pytest

import cosim.components.fivebar  # noqa: F401  (fails loudly if the plant cannot be imported)
from cosim.analysis.singularity_map import main, singularity_map  # noqa: E402
from cosim.components.fivebar import FiveBarParameters  # noqa: E402


@pytest.fixture(scope="module")
def smap():
    return singularity_map(n=41)


def test_cannot_close_flags_match_the_tip_distance(smap):
    par = FiveBarParameters()
    q1, q2 = smap.q
    tip1 = par.L1 * np.vstack([np.cos(q1), np.sin(q1)])
    tip2 = np.vstack([par.L5 + par.L2 * np.cos(q2), par.L2 * np.sin(q2)])
    d = np.linalg.norm(tip2 - tip1, axis=0)
    geometric = (d <= par.L3 + par.L4) & (d >= abs(par.L3 - par.L4))
    assert np.array_equal(smap.closes, geometric)
    assert 0.3 < np.mean(smap.closes) < 0.95  # both kinds exist on the square
    assert np.all(smap.status[~smap.closes] == 3)  # the plant refuses them: cannot close
    assert np.all(np.isnan(smap.closure_condition[~smap.closes]))


def test_closure_conditioning_vanishes_where_links_3_and_4_align(smap):
    ok = smap.closes
    # phi_p = [L3 perp(u3), -L4 perp(u4)] with L3 = L4: phi_p^T phi_p = L^2 [[1, -c], [-c, 1]],
    # c = cos of the angle between the links, so sigma_min/sigma_max = sqrt((1-|c|)/(1+|c|))
    s = smap.transmission_sine[ok]
    c = np.sqrt(np.clip(1 - s**2, 0, 1))
    np.testing.assert_allclose(smap.closure_condition[ok], np.sqrt((1 - c) / (1 + c)),
                               rtol=1e-6, atol=1e-9)
    assert np.nanmin(smap.closure_condition) < 0.1  # the grid comes close to the locus


def test_kinematic_conditioning_drops_where_link_1_and_3_align(smap):
    # link 1 and link 3 collinear (q3 = 0 or pi): the end effector cannot move along
    # that leg's normal-free direction, sigma_min of d(x, y)/dq -> 0
    from cosim.components.fivebar import model

    fns, p = model(), FiveBarParameters().vector()
    ok = np.flatnonzero(smap.valid)
    q3 = np.array([float(fns.closure(smap.q[:, k], p)[0]) for k in ok])
    kin = smap.kinematic_condition[ok]
    near, far = np.abs(np.sin(q3)) < 0.1, np.abs(np.sin(q3)) > 0.7
    assert near.sum() > 10 and far.sum() > 10
    assert np.median(kin[near]) < 0.2 * np.median(kin[far])


def test_default_pose_is_well_conditioned_and_the_command_writes_files(tmp_path, smap):
    assert main(["--out", str(tmp_path), "--n", "21"]) == 0
    names = sorted(f.name for f in tmp_path.iterdir())
    assert names == ["singularity_map.csv", "singularity_map.md",
                     "singularity_map_joint.png", "singularity_map_workspace.png"]
    with open(tmp_path / "singularity_map.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 21 * 21
    assert {int(r["status"]) for r in rows} >= {0, 3}
    text = (tmp_path / "singularity_map.md").read_text()
    assert "nearest invalid configuration" in text and "default pose" in text
    k = np.argmin(np.hypot(smap.q[0] - 1.8, smap.q[1] - 1.35))
    assert smap.valid[k] and smap.closure_condition[k] > 0.5 and smap.kinematic_condition[k] > 0.5


def test_bad_parameter_is_a_one_line_error(tmp_path, capsys):
    assert main(["--out", str(tmp_path), "--n", "5", "--param", "L1"]) == 1
    assert capsys.readouterr().err.count("\n") == 1
