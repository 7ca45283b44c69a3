"""srv02 against its closed forms: steady state, first-order speed step response, power balance."""

import math

import casadi as ca
import numpy as np
import pytest

from cosim.components.fivebar import FiveBarParameters
from cosim.components.srv02 import (
    PARAMETERS,
    Srv02OptionsError,
    component,
    reflected_inertia,
    static_torque_constant,
)

P0 = {v.name: v.start for v in PARAMETERS}


def params(**over):
    P = dict(P0, **over)
    return P, [P[v.name] for v in PARAMETERS]


def outputs(comp, p, v, dq):
    """tau (2), i (2) at voltages v (2) and rates dq (2)."""
    y = np.array(comp.output(0.0, ca.DM(0, 1), ca.vertcat(*v, *dq), p)).ravel()
    return y[0:2], y[2:4]


def damping(P):
    """Total viscous damping at the shaft, N.m.s/rad: back-EMF plus Beq."""
    return P["eta_g"] * P["eta_m"] * P["kt"] * P["km"] * P["Kg"] ** 2 / P["Rm"] + P["Beq"]


def test_manual_values_give_the_issue_magnitudes():
    assert reflected_inertia() == pytest.approx(0.9 * 70**2 * 3.9e-7, rel=1e-15)  # ~1.7e-3 kg.m2
    assert damping(P0) - P0["Beq"] == pytest.approx(0.0690, abs=1e-4)   # back-EMF damping
    assert static_torque_constant() == pytest.approx(0.1284, abs=1e-4)  # N.m per V at stall


def test_steady_state_speed_and_current_match_closed_form():
    comp = component()
    P, p = params()
    v = np.array([6.0, -3.0])
    # With dq >> dq_c the smooth sign is +-1 to rounding: k v - D w - tau_c sign(w) = 0.
    w_ss = (static_torque_constant(P) * v - P["tau_c"] * np.sign(v)) / damping(P)
    tau, i = outputs(comp, p, v, w_ss)
    assert np.max(np.abs(tau)) < 1e-14
    assert np.allclose(i, (v - P["Kg"] * P["km"] * w_ss) / P["Rm"], rtol=1e-14, atol=0)


def _speed_step(comp, p, J, v, h, n):
    """RK4 of J dw/dt = tau(v, w) from rest, tau from the component's output function."""
    w = ca.SX.sym("w", 2)
    tau = comp.output(0.0, ca.DM(0, 1), ca.vertcat(*v, w), p)[0:2]
    f = ca.Function("f", [w], [tau / J])
    k1 = f(w)
    k2 = f(w + h / 2 * k1)
    k3 = f(w + h / 2 * k2)
    k4 = f(w + h * k3)
    step = ca.Function("rk4", [w], [w + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)])
    return np.array(step.mapaccum(n)(ca.DM.zeros(2))).T  # rows: w at h, 2h, ..., n h


def test_voltage_step_is_first_order_with_the_stated_time_constant():
    comp = component()
    P, p = params(tau_c=0.0)
    J = FiveBarParameters().J1 + reflected_inertia(P)  # a link plus the reflected rotor
    T = J * P["Rm"] / (P["eta_g"] * P["eta_m"] * P["kt"] * P["km"] * P["Kg"] ** 2 + P["Rm"] * P["Beq"])
    assert T == pytest.approx(0.0215, abs=1e-4)
    v = np.array([5.0, -2.0])
    w_ss = static_torque_constant(P) * v / damping(P)
    h, n = T / 400, 2400  # six time constants
    w = _speed_step(comp, p, J, v, h, n)
    t = h * np.arange(1, n + 1)
    closed = w_ss[None, :] * (1 - np.exp(-t / T))[:, None]
    assert np.max(np.abs(w - closed)) / np.max(np.abs(w_ss)) < 1e-10
    # and not some other first-order curve: at t = T the speed is 1 - 1/e of the final value
    k = int(round(T / h)) - 1
    assert w[k] / w_ss == pytest.approx([1 - math.exp(-1)] * 2, rel=1e-9)


def test_electrical_power_equals_mechanical_plus_losses():
    comp = component()
    P, p = params()
    rng = np.random.default_rng(11)
    for v, dq in zip(rng.uniform(-14, 14, (400, 2)), rng.uniform(-40, 40, (400, 2))):
        if rng.random() < 0.25:
            dq = dq * 1e-3  # inside the smooth sign's width too
        tau, i = outputs(comp, p, v, dq)
        v_a = np.clip(v, -P["v_max"], P["v_max"])
        electrical = v_a * i
        mechanical = tau * dq
        copper = i**2 * P["Rm"]
        friction = P["Beq"] * dq**2 + P["tau_c"] * np.tanh(dq / P["dq_c"]) * dq
        efficiency = (1 - P["eta_g"] * P["eta_m"]) * P["Kg"] * P["kt"] * i * dq  # gear and motor
        scale = np.abs(electrical) + np.abs(copper) + np.abs(mechanical) + 1e-300
        assert np.max(np.abs(electrical - (mechanical + copper + friction + efficiency)) / scale) < 1e-13


def test_board_range_saturates_the_voltage():
    comp = component()
    _, p = params()
    tau_hi, i_hi = outputs(comp, p, [25.0, -25.0], [0.0, 0.0])
    tau_10, i_10 = outputs(comp, p, [10.0, -10.0], [0.0, 0.0])
    assert np.array_equal(tau_hi, tau_10) and np.array_equal(i_hi, i_10)
    assert tau_10[0] == pytest.approx(10 * static_torque_constant(), rel=1e-14)


def test_unknown_option_and_bad_input_are_reported():
    with pytest.raises(Srv02OptionsError, match="srv02.*unknown option"):
        component(gear="low")
    comp = component()
    _, p = params()
    assert int(comp.status(0.0, ca.DM(0, 1), [math.nan, 0, 0, 0], p)) == 1
    assert comp.status_messages[0].startswith("non-finite input")
    _, p_bad = params(Rm=0.0)
    assert int(comp.status(0.0, ca.DM(0, 1), [1, 0, 0, 0], p_bad)) == 2
