"""Kinematics of the five-bar: closure, assembly mode, IK(FK(q)) = q, rho, d(rho)/dt."""

import casadi as ca
import numpy as np
import pytest

from cosim.components import fivebar as fb
from cosim.components.fivebar import kinematics as kin

MODEL = fb.model()


def _params(mode=1, **kw):
    return fb.FiveBarParameters(mode=mode, **kw)


def _grid(pv, n=41):
    """Motor-angle pairs on a grid of [-pi, pi]^2 where the chain closes, away from singularities."""
    q1, q2 = np.meshgrid(np.linspace(-np.pi, np.pi, n), np.linspace(-np.pi, np.pi, n))
    qs = np.vstack([q1.ravel(), q2.ravel()])
    status = np.array(MODEL.status.map(qs.shape[1])(np.vstack([qs, np.zeros_like(qs)]), pv)).ravel()
    return qs[:, status == 0]


@pytest.mark.parametrize("mode", [1, -1])
def test_closure_residual_below_1e12_over_the_workspace(mode):
    pv = _params(mode).vector()
    qs = _grid(pv)
    assert qs.shape[1] > 400  # a real workspace, not a handful of points
    qp = np.array(MODEL.closure.map(qs.shape[1])(qs, pv))
    L = 0.127
    th3, th4 = qs[0] + qp[0], qs[1] + qp[1]
    # independent numpy: tip1 + L3 e(theta3) - tip2 - L4 e(theta4)
    rx = L * np.cos(qs[0]) + L * np.cos(th3) - L - L * np.cos(qs[1]) - L * np.cos(th4)
    ry = L * np.sin(qs[0]) + L * np.sin(th3) - L * np.sin(qs[1]) - L * np.sin(th4)
    assert np.max(np.hypot(rx, ry)) < 1e-12
    fk = np.array(MODEL.forward_kinematics.map(qs.shape[1])(qs, pv))
    assert np.max(np.abs(fk - np.vstack([L * np.cos(qs[0]) + L * np.cos(th3),
                                         L * np.sin(qs[0]) + L * np.sin(th3)]))) < 1e-12


@pytest.mark.parametrize("mode", [1, -1])
def test_assembly_mode_puts_end_effector_on_its_side_of_tip1_to_tip2(mode):
    pv = _params(mode).vector()
    qs = _grid(pv)
    L = 0.127
    fk = np.array(MODEL.forward_kinematics.map(qs.shape[1])(qs, pv))
    d = np.vstack([L + L * np.cos(qs[1]) - L * np.cos(qs[0]), L * np.sin(qs[1]) - L * np.sin(qs[0])])
    v = fk - L * np.vstack([np.cos(qs[0]), np.sin(qs[0])])
    side = d[0] * v[1] - d[1] * v[0]  # > 0: left of the directed line tip1 -> tip2
    assert np.all(np.sign(side) == mode)


def test_default_pose_is_upper_pose_elbows_out():
    p = fb.FiveBarParameters()
    x, y = np.array(MODEL.forward_kinematics([p.q1_0, p.q2_0], p.vector())).ravel()
    assert 0 < x < p.L5 and y > 0.15
    w = np.array(MODEL.working_mode([p.q1_0, p.q2_0], p.vector())).ravel()
    assert tuple(w) == fb.ELBOWS_OUT


@pytest.mark.parametrize("mode", [1, -1])
def test_inverse_of_forward_kinematics_is_identity_in_both_assembly_modes(mode):
    pv = _params(mode).vector()
    qs = _grid(pv)
    xy_s, p_s, w_s = ca.SX.sym("xy", 2), ca.SX.sym("p", fb.NP), ca.SX.sym("w", 2)
    ik = ca.Function("ik", [xy_s, p_s, w_s], [kin.inverse_kinematics(xy_s, p_s, (w_s[0], w_s[1]))])
    n = qs.shape[1]
    qp = np.array(MODEL.closure.map(n)(qs, pv))
    keep = (np.abs(np.sin(qp[0])) > 1e-3) & (np.abs(np.sin(qp[1])) > 1e-3)  # off serial singularities
    qs, n = qs[:, keep], int(keep.sum())
    xy = np.array(MODEL.forward_kinematics.map(n)(qs, pv))
    w = np.array(MODEL.working_mode.map(n)(qs, pv))
    back = np.array(ik.map(n)(xy, pv, w))
    err = np.angle(np.exp(1j * (back - qs)))  # compare modulo 2 pi
    assert np.max(np.abs(err)) < 1e-9
    # every working mode occurs on the grid, so all four IK branches were exercised
    assert {tuple(c) for c in w.T.astype(int)} == {(1, 1), (1, -1), (-1, 1), (-1, -1)}


def _closed_form_rho():
    q, p = ca.SX.sym("q", 2), ca.SX.sym("p", fb.NP)
    dq = ca.SX.sym("dq", 2)
    sigma = ca.vertcat(q, kin.closure_angles(q, p))
    rho_cf = ca.jacobian(sigma, q)
    rhodot_dq = ca.jtimes(ca.mtimes(rho_cf, dq), q, dq)
    return ca.Function("rho_cf", [q, dq, p], [rho_cf, rhodot_dq])


def _random_valid_states(pv, n, seed):
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        x = np.concatenate([rng.uniform(-np.pi, np.pi, 2), rng.uniform(-5, 5, 2)])
        if int(MODEL.status(x, pv)) == 0:
            out.append(x)
    return np.array(out)


@pytest.mark.parametrize("mode", [1, -1])
def test_rho_and_its_rate_match_derivatives_of_the_closed_form(mode):
    p = fb.FiveBarParameters(mode=mode, L1=0.11, L2=0.14, L3=0.13, L4=0.12, L5=0.09)
    pv = p.vector()
    rho_cf = _closed_form_rho()
    q, dq, ps = ca.SX.sym("q", 2), ca.SX.sym("dq", 2), ca.SX.sym("p", fb.NP)
    bias = ca.Function("ap", [q, dq, ps], [kin.passive_bias_acceleration(q, dq, ps)])
    for x in _random_valid_states(pv, 50, seed=3 + mode):
        r_ref, rd_ref = (np.array(v) for v in rho_cf(x[:2], x[2:], pv))
        r = np.array(MODEL.rho(x[:2], pv))
        assert np.allclose(r, r_ref, rtol=1e-11, atol=1e-11)
        assert np.allclose(np.array(bias(x[:2], x[2:], pv)).ravel(), rd_ref.ravel()[2:],
                           rtol=1e-10, atol=1e-10)
        dqp = np.array(MODEL.passive_rates(x[:2], x[2:], pv)).ravel()
        assert np.allclose(dqp, r_ref[2:] @ x[2:], rtol=1e-11, atol=1e-11)
        phi_a, phi_p = (np.array(v) for v in MODEL.closure_jacobians(x[:2], pv))
        assert np.allclose(phi_a + phi_p @ r[2:], 0, atol=1e-13)


def test_conditioning_measures_vanish_at_the_closure_singularity():
    p = fb.FiveBarParameters()
    pv = p.vector()
    # symmetric pose with |P2 - P1| = (L3 + L4)(1 - 1e-10): links 3, 4 almost collinear
    q1 = np.arccos(-0.5 + 1e-10)  # tip distance L5 - 2 L1 cos q1 = 2 L (1 - 1e-10)
    c_sing = np.array(MODEL.closure_conditioning([q1, np.pi - q1], pv)).ravel()
    c_good = np.array(MODEL.closure_conditioning([p.q1_0, p.q2_0], pv)).ravel()
    assert c_sing[0] < 1e-4 and c_sing[1] < 1e-4 and 0 < c_sing[2] < 1e-9
    assert c_good[0] > 0.9 and c_good[1] > 0.99 and c_good[2] > 0.1
