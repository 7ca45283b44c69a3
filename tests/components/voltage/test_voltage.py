"""voltage stage: the inverse of the SRV02's static torque constant, saturated at v_max."""

import math

import casadi as ca
import numpy as np
import pytest

from cosim.components import srv02, voltage


def test_parameters_are_the_srv02_table():
    by_name = {v.name: v for v in srv02.PARAMETERS}
    assert voltage.PARAMETERS and all(by_name[v.name] == v for v in voltage.PARAMETERS)


def test_motor_at_stall_delivers_the_commanded_torque_up_to_the_board_range():
    stage, motor = voltage.component(), srv02.component()
    pv, pm = voltage.component().default_parameters(), motor.default_parameters()
    tau_limit = 10.0 * srv02.static_torque_constant()  # 1.284 N.m at 10 V
    for tau_cmd in np.linspace(-2.0, 2.0, 81):
        v = np.array(stage.output(0.0, ca.DM(0, 1), [tau_cmd, -tau_cmd], pv)).ravel()
        tau = np.array(motor.output(0.0, ca.DM(0, 1), [*v, 0.0, 0.0], pm)).ravel()[0:2]
        if abs(tau_cmd) <= tau_limit:
            assert tau == pytest.approx([tau_cmd, -tau_cmd], abs=1e-15)
        else:
            assert np.array_equal(np.abs(v), [10.0, 10.0])
            assert np.abs(tau) == pytest.approx([tau_limit] * 2, rel=1e-15)


def test_bad_input_and_options():
    stage = voltage.component()
    p = stage.default_parameters()
    assert int(stage.status(0.0, ca.DM(0, 1), [math.inf, 0.0], p)) == 1
    p_bad = [0.0 if n == "kt" else v for n, v in zip(stage.names("parameters"), p)]
    assert int(stage.status(0.0, ca.DM(0, 1), [0.1, 0.0], p_bad)) == 2
    with pytest.raises(voltage.VoltageOptionsError, match="voltage.*unknown option"):
        voltage.component(compensate=True)
