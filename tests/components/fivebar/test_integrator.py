"""The discrete step (RK4, internal substeps) against a tight-tolerance solution at h = 1 ms."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from cosim.components import fivebar as fb
from cosim.components.fivebar import dynamics as dyn
from cosim.components.fivebar.integrator import rk4_function

MODEL = fb.model()
H = 1e-3


def _case(lm):
    """Constant torque near gravity compensation plus an initial velocity kick (the stiff transient)."""
    if lm == 1.0:
        params = fb.FiveBarParameters(dq1_0=2.0, dq2_0=-1.5)
        bias, duration = np.array([0.03, -0.02]), 2.0
    else:  # light damping: a free swing, kept short so it stays far from singularities
        params = fb.FiveBarParameters(Lm1=lm, Lm2=lm, dq1_0=0.3, dq2_0=-0.2)
        bias, duration = np.array([0.0, 0.0]), 0.2
    pv = params.vector()
    x0 = np.array([params.q1_0, params.q2_0, params.dq1_0, params.dq2_0])
    g0 = np.array(MODEL.gravity(x0[:2], pv)).ravel()
    u = [g0[0] + bias[0], g0[1] + bias[1], 0.01, 0.0]  # the 0.01 is a disturbance torque at A
    n = int(round(duration / H))
    t_eval = np.linspace(0, duration, n + 1)
    ref = solve_ivp(lambda t, x: np.array(MODEL.ode(x, u, pv)).ravel(), (0, duration), x0,
                    method="DOP853", rtol=1e-12, atol=1e-13, t_eval=t_eval)
    assert ref.success
    return pv, x0, u, n, ref.y


def _run(step, pv, x0, u, n):
    return np.hstack([x0[:, None], np.array(step.mapaccum(n)(x0, u, pv, H))])


@pytest.mark.parametrize("lm", [1.0, 0.005])
def test_step_error_at_1ms_against_tight_solution(lm):
    pv, x0, u, n, ref = _case(lm)
    states = _run(MODEL.step, pv, x0, u, n)
    err_q = np.abs(states[:2] - ref[:2]).max()
    err_dq = np.abs(states[2:] - ref[2:]).max()
    print(f"step error at h = 1 ms, {MODEL.substeps} substeps, Lm = {lm}: "
          f"|q| {err_q:.2e} rad, |dq| {err_dq:.2e} rad/s over {n * H:g} s")
    assert np.all(np.array(MODEL.status.map(n + 1)(states, pv)) == 0)
    assert err_q < 1e-7 and err_dq < 1e-4


def test_step_converges_at_fourth_order_in_the_substep():
    pv, x0, u, n, ref = _case(1.0)
    errors = []
    for substeps in (2, 4, 8):
        step = rk4_function(dyn.ode, 4, 4, fb.NP, substeps, "fivebar_step_test")
        errors.append(np.abs(_run(step, pv, x0, u, n)[:2] - ref[:2]).max())
    ratios = [errors[0] / errors[1], errors[1] / errors[2]]
    assert all(12 < r < 24 for r in ratios), ratios  # 2^4 = 16


def test_one_substep_is_too_coarse_for_the_stiff_transient():
    """Why the default has substeps: at 1 substep the fast mode (~-1.6e3 1/s) is badly resolved."""
    pv, x0, u, n, ref = _case(1.0)
    coarse = rk4_function(dyn.ode, 4, 4, fb.NP, 1, "fivebar_step_coarse")
    err_one = np.abs(_run(coarse, pv, x0, u, n)[2:] - ref[2:]).max()
    err_default = np.abs(_run(MODEL.step, pv, x0, u, n)[2:] - ref[2:]).max()
    assert err_one > 100 * err_default


def test_component_step_is_four_rk4_substeps_of_the_ode():
    """The component's step against RK4 written out here in numpy over MODEL.ode (an
    independent loop: the same formula, other code), and the derivative against the ODE."""
    comp = fb.component()
    pv = comp.default_parameters()
    x = np.array([1.7, 1.4, 0.4, -0.3])
    u = [0.05, -0.02, 0.001, 0.0]
    got = np.array(comp.step(0.0, x, u, pv, H)).ravel()

    def f(xi):
        return np.array(MODEL.ode(xi, u, pv)).ravel()

    xi, hs = x.copy(), H / 4
    for _ in range(4):
        k1 = f(xi)
        k2 = f(xi + 0.5 * hs * k1)
        k3 = f(xi + 0.5 * hs * k2)
        k4 = f(xi + hs * k3)
        xi = xi + (hs / 6) * (k1 + 2 * k2 + 2 * k3 + k4)
    assert np.allclose(got, xi, rtol=1e-14, atol=1e-15)
    assert not np.allclose(got, x)  # it moved
    assert np.array_equal(np.array(comp.derivative(0.0, x, u, pv)).ravel(), f(x))
