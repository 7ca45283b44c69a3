"""reference: IK closes on the path, derivatives agree with J^-1 dx and finite differences."""

import math

import casadi as ca
import numpy as np
import pytest

from cosim.components import fivebar, load
from cosim.components.reference import PARAMETERS, ReferenceOptionsError

P_PLANT = fivebar.FiveBarParameters().vector()


def _fk():
    q = ca.SX.sym("q", 2)
    xy = fivebar.forward_kinematics(q, ca.DM(P_PLANT))
    return ca.Function("fk", [q], [xy, ca.jacobian(xy, q)])


def _y(c, t, p=None):
    return np.array(c.output(t, [], [], c.default_parameters() if p is None else p)).ravel()


@pytest.mark.parametrize("path", ["circle", "figure_eight"])
def test_forward_kinematics_of_q_ref_is_the_path(path):
    c = load("reference", path=path)
    fk = _fk()
    for t in np.linspace(0.0, 10.0, 41):
        y = _y(c, t)
        xy, _ = fk(y[0:2])
        assert np.allclose(np.array(xy).ravel(), y[6:8], atol=1e-12, rtol=0)


def test_rates_are_jacobian_inverse_of_path_velocity():
    c = load("reference")
    fk = _fk()
    for t in (0.3, 1.7, 4.2, 8.9):
        y = _y(c, t)
        _, J = fk(y[0:2])
        dt = 1e-6
        dxy = (_y(c, t + dt)[6:8] - _y(c, t - dt)[6:8]) / (2 * dt)
        assert np.allclose(np.linalg.solve(np.array(J), dxy), y[2:4], rtol=1e-6, atol=1e-9)


def test_derivatives_agree_with_finite_differences():
    c = load("reference")
    dt = 1e-5
    for t in (0.2, 0.9, 1.5, 3.3, 7.7):
        y, yp, ym = _y(c, t), _y(c, t + dt), _y(c, t - dt)
        assert np.allclose((yp[0:2] - ym[0:2]) / (2 * dt), y[2:4], rtol=1e-6, atol=1e-8)
        assert np.allclose((yp[2:4] - ym[2:4]) / (2 * dt), y[4:6], rtol=1e-5, atol=1e-6)


def test_starts_at_rest_then_laps_at_the_period():
    c = load("reference")
    p = {v.name: v.start for v in PARAMETERS}
    y0 = _y(c, 0.0)
    assert np.all(y0[2:6] == 0.0)
    cx, cy, r = p["centre_x"], p["centre_y"], p["radius"]
    assert np.allclose(y0[6:8], [cx + r * math.cos(p["phase0"]), cy + r * math.sin(p["phase0"])], atol=1e-15)
    # after the ramp the end effector moves at r * 2 pi / period
    t = 3.0
    speed = np.hypot(*((_y(c, t + 1e-6)[6:8] - _y(c, t - 1e-6)[6:8]) / 2e-6))
    assert speed == pytest.approx(r * 2 * math.pi / p["period"], rel=1e-6)
    assert np.allclose(_y(c, t)[6:8], _y(c, t + p["period"])[6:8], atol=1e-12)


def test_default_path_stays_away_from_the_closure_singularity():
    c = load("reference")
    q = ca.SX.sym("q", 2)
    cond = ca.Function("c", [q], [fivebar.closure_conditioning(q, ca.DM(P_PLANT))])
    worst = min(float(np.array(cond(_y(c, t)[0:2])).ravel()[1]) for t in np.linspace(0, 6, 61))
    assert worst > 0.3  # |sin(theta4 - theta3)| of the passive links


def test_outside_the_workspace_reports_status():
    c = load("reference")
    p = c.default_parameters()
    p[[v.name for v in PARAMETERS].index("centre_y")] = 0.5  # beyond L1 + L3 = 0.254 m
    assert int(c.status(1.0, [], [], p)) == 1
    assert c.status_messages[0].startswith("reference path outside the workspace")
    assert int(c.status(1.0, [], [], c.default_parameters())) == 0


def test_unknown_option():
    with pytest.raises(ReferenceOptionsError, match="unknown option"):
        load("reference", shape="square")
    with pytest.raises(ReferenceOptionsError, match="'path' must be one of"):
        load("reference", path="square")


def test_link_length_defaults_are_the_plant_defaults():
    plant = fivebar.FiveBarParameters()
    starts = {v.name: v.start for v in PARAMETERS}
    for i in range(1, 6):
        assert starts[f"L{i}"] == getattr(plant, f"L{i}")
    assert starts["centre_x"] == plant.L5 / 2


def test_functions_are_named_after_the_component():
    c = load("reference")
    for slot in ("initial_state", "step", "output", "status"):
        assert getattr(c, slot).name() == f"reference_{slot}"
