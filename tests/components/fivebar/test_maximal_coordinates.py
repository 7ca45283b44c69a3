"""The reduced plant agrees with an independent maximal-coordinate model (Lagrange
multipliers, four absolute angles, numpy + scipy) to 1e-8 rad over 2 s, under a
non-trivial state-feedback torque with gravity, damping and disturbance torques."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from fivebar_maximal_oracle import MaximalFiveBar

from cosim.components import fivebar as fb

MODEL = fb.model()
TAU_D = np.array([0.01, -0.02])  # N.m, disturbance torques (summed with the motor torques)


@pytest.mark.parametrize("lm", [1.0, 0.005], ids=["Lm=1 (paper)", "Lm=0.005 (inertia-dominated)"])
def test_reduced_model_agrees_with_maximal_coordinates_to_1e8_rad(lm):
    params = fb.FiveBarParameters(Lm1=lm, Lm2=1.3 * lm, dq1_0=0.5, dq2_0=-0.5, lc3=0.05,
                                  delta1=0.2, delta2=-0.1, delta3=-0.3, delta4=0.4)
    pv = params.vector()
    q0 = np.array([params.q1_0, params.q2_0])
    g0 = np.array(MODEL.gravity(q0, pv)).ravel()

    def motor(t, q, dq):  # PD to a moving target plus a constant feed-forward
        target = q0 + np.array([0.3 * np.sin(2 * t), -0.25 * np.sin(3 * t + 0.5)])
        return g0 + 5.0 * (target - q) - 0.05 * dq

    def reduced_rhs(t, x):
        tau = motor(t, x[:2], x[2:])
        return np.array(MODEL.ode(x, [tau[0], tau[1], TAU_D[0], TAU_D[1]], pv)).ravel()

    t_eval = np.linspace(0.0, 2.0, 101)
    x0 = np.array([params.q1_0, params.q2_0, params.dq1_0, params.dq2_0])
    red = solve_ivp(reduced_rhs, (0, 2), x0, method="DOP853", rtol=1e-12, atol=1e-13, t_eval=t_eval)
    assert red.success

    oracle = MaximalFiveBar(pv)
    # a rough guess of the absolute passive angles (upper pose); Newton does the rest
    th0, w0 = oracle.assemble(q0, x0[2:], guess34=[0.8, 2.3])
    qp0 = np.array(MODEL.closure(q0, pv)).ravel()
    assert np.allclose(th0[2:] - q0, qp0, atol=1e-12)  # same assembly
    ref = oracle.simulate(th0, w0, lambda t, th, w: motor(t, th[:2], w[:2]) + TAU_D, 2.0, t_eval)

    err_q = np.abs(red.y[:2] - ref[:2]).max()
    err_dq = np.abs(red.y[2:] - ref[4:6]).max()
    assert np.ptp(red.y[:2], axis=1).min() > 0.1  # the robot really moved (rad)
    print(f"maximal-coordinate agreement (Lm = {lm}): |q| {err_q:.2e} rad, |dq| {err_dq:.2e} rad/s")
    assert err_q < 1e-8, err_q
    assert err_dq < 1e-6, err_dq
    # passive angles too: oracle's absolute angles minus the motor angles
    qp = np.array(MODEL.closure.map(len(t_eval))(red.y[:2], pv))
    assert np.abs(np.angle(np.exp(1j * (qp - (ref[2:4] - ref[:2]))))).max() < 1e-8
