"""A toy continuous component for the generic linearisation tests: a damped pendulum.

theta (rad) from the downward vertical, inertia m l^2 about the pivot, viscous damping
b, torque inputs tau (motor) and tau_d (disturbance), a cubic motor term k3 tau^3 so the
holding torque needs more than one Newton step when k3 != 0, and an output with direct
feedthrough (the total torque) so D is not zero.
"""

import casadi as ca
import pytest

from cosim.component import Component, Variable


def pendulum_component() -> Component:
    t = ca.SX.sym("t")
    x = ca.SX.sym("x", 2)
    u = ca.SX.sym("u", 2)
    p = ca.SX.sym("p", 6)
    h = ca.SX.sym("h")
    m, l, b, g, k3, theta_0 = (p[i] for i in range(6))
    theta, omega = x[0], x[1]
    torque = u[0] + k3 * u[0] ** 3 + u[1]
    accel = (torque - b * omega - m * g * l * ca.sin(theta)) / (m * l**2)
    xdot = ca.vertcat(omega, accel)
    f = ca.Function("derivative", [t, x, u, p], [xdot])
    y = ca.vertcat(theta, omega, l * ca.sin(theta), -l * ca.cos(theta), torque)
    k1 = f(t, x, u, p)
    k2 = f(t + h / 2, x + h / 2 * k1, u, p)
    k3_ = f(t + h / 2, x + h / 2 * k2, u, p)
    k4 = f(t + h, x + h * k3_, u, p)
    x_next = x + h / 6 * (k1 + 2 * k2 + 2 * k3_ + k4)
    return Component(
        name="pendulum",
        description="damped pendulum (test model)",
        inputs=(Variable("tau", 0.0, "N.m"), Variable("tau_d", 0.0, "N.m")),
        outputs=(
            Variable("theta", 0.0, "rad"),
            Variable("omega", 0.0, "rad/s"),
            Variable("x_tip", 0.0, "m"),
            Variable("y_tip", 0.0, "m"),
            Variable("torque", 0.0, "N.m"),
        ),
        parameters=(
            Variable("m", 0.5, "kg"),
            Variable("l", 0.3, "m"),
            Variable("b", 0.02, "N.m.s/rad"),
            Variable("g", 9.81, "m/s2"),
            Variable("k3", 0.0, "1/(N.m)2"),
            Variable("theta_0", 0.7, "rad"),
        ),
        states=(Variable("theta", 0.0, "rad"), Variable("omega", 0.0, "rad/s")),
        initial_state=ca.Function("initial_state", [p], [ca.vertcat(theta_0, 0)]),
        step=ca.Function("step", [t, x, u, p, h], [x_next]),
        output=ca.Function("output", [t, x, u, p], [y]),
        status=ca.Function("status", [t, x, u, p], [ca.if_else(l > 0, 0, 1)]),
        status_messages=("pendulum length must be positive",),
        max_step=1e-3,
        derivative=f,
    )


@pytest.fixture(scope="session")
def pendulum() -> Component:
    return pendulum_component()
