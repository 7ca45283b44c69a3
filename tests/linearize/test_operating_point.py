"""Operating points: holding inputs, overrides, and the refusals a user sees."""

import dataclasses
import math

import casadi as ca
import pytest

from cosim.component import Variable

from cosim.errors import CosimError
from cosim.linear import LinearizationError, hold_inputs, operating_point


def test_default_point_holds_the_initial_pose_against_gravity(pendulum):
    point = operating_point(pendulum)
    m, l, b, g, k3, theta_0 = point.p
    assert point.x == (theta_0, 0.0)
    assert point.held == ("tau",)  # the leading input suffices; tau_d stays at zero
    assert point.u[1] == 0.0
    assert point.u[0] == pytest.approx(m * g * l * math.sin(theta_0), rel=1e-12)
    assert point.is_equilibrium()


def test_holding_torque_through_a_nonlinear_input_map(pendulum):
    point = operating_point(pendulum, params={"k3": 2.0}, x={"theta": 1.2})
    m, l, _, g, k3, _ = point.p
    tau = point.u[0]
    assert tau + k3 * tau**3 == pytest.approx(m * g * l * math.sin(1.2), rel=1e-12)
    # the cubic has one real root; the plain linear guess would be far off
    assert abs(tau - m * g * l * math.sin(1.2)) > 0.1
    assert point.is_equilibrium()


def test_moving_state_is_held_at_constant_velocity_not_an_equilibrium(pendulum):
    point = operating_point(pendulum, x={"omega": 0.5})
    assert point.xdot[0] == 0.5  # the angle still moves
    assert abs(point.xdot[1]) < 1e-12  # the torque cancels the acceleration
    assert not point.is_equilibrium()
    m, l, b, g, _, theta_0 = point.p
    assert point.u[0] == pytest.approx(b * 0.5 + m * g * l * math.sin(theta_0), rel=1e-12)


def test_full_input_vector_is_used_as_given(pendulum):
    point = operating_point(pendulum, u=[0.1, 0.2])
    assert point.u == (0.1, 0.2) and point.held == ()
    assert not point.is_equilibrium()


def test_named_inputs_are_not_held_by_default(pendulum):
    point = operating_point(pendulum, u={"tau": 0.3})
    assert point.held == ("tau_d",)
    assert point.u[0] == 0.3
    assert point.is_equilibrium()


def test_hold_inputs_directly(pendulum):
    p = [0.5, 0.3, 0.02, 9.81, 0.0, 0.7]
    u = hold_inputs(pendulum, 0.0, [0.4, 0.0], [0.0, 0.1], p, ["tau"])
    assert u[0] + u[1] == pytest.approx(0.5 * 9.81 * 0.3 * math.sin(0.4), rel=1e-12)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"x": {"phi": 1.0}}, "no state 'phi'; its states are: theta, omega"),
        ({"x": [1.0]}, "has 2 states (theta, omega), got 1 values"),
        ({"params": {"mass": 1.0}}, "no parameter 'mass'"),
        ({"u": {"tau": float("nan")}}, "input 'tau' must be finite"),
        ({"x": {"theta": "abc"}}, "state 'theta' must be a number"),
        ({"hold": ["torque"]}, "no input 'torque' to hold"),
        ({"hold": ["tau", "tau_d"]}, "do not act independently"),
        ({"params": {"l": -0.3}}, "not valid at this operating point: pendulum length"),
    ],
)
def test_bad_requests_raise_one_line_cosim_errors(pendulum, kwargs, message):
    with pytest.raises(LinearizationError) as info:
        operating_point(pendulum, **kwargs)
    assert message in str(info.value)
    assert "\n" not in str(info.value)
    assert isinstance(info.value, CosimError) and isinstance(info.value, ValueError)


def test_holding_torque_on_the_far_branch_of_a_folding_motor_map(pendulum):
    # with k3 = -1 the map tau - tau^3 is 0.385 N m at most for tau > 0, below the
    # 0.948 N m that holds theta = 0.7 rad; the only real root is negative
    point = operating_point(pendulum, params={"k3": -1.0})
    tau = point.u[0]
    assert tau < -1.0
    assert tau - tau**3 == pytest.approx(0.5 * 9.81 * 0.3 * math.sin(0.7), rel=1e-12)


def test_input_that_cannot_cancel_is_refused(pendulum):
    # xdot = u^2 + 1 has no root in u
    t, x, u, p, h = (ca.SX.sym(n) for n in "txuph")
    rhs = ca.Function("derivative", [t, x, u, p], [u**2 + 1])
    toy = dataclasses.replace(
        pendulum,
        inputs=(Variable("u"),),
        outputs=(Variable("y"),),
        parameters=(Variable("a"),),
        states=(Variable("z"),),
        initial_state=ca.Function("initial_state", [p], [0]),
        step=ca.Function("step", [t, x, u, p, h], [x + h * (u**2 + 1)]),
        output=ca.Function("output", [t, x, u, p], [x]),
        status=ca.Function("status", [t, x, u, p], [0]),
        status_messages=(),
        derivative=rhs,
    )
    with pytest.raises(LinearizationError, match="cannot hold this state"):
        operating_point(toy, u={"u": 0.5}, hold=["u"])


def test_discrete_component_is_refused(pendulum):
    discrete = dataclasses.replace(pendulum, derivative=None)
    with pytest.raises(LinearizationError, match="has no derivative"):
        operating_point(discrete)
