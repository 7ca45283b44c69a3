"""Exact Jacobians of a toy pendulum: finite differences, closed form, nlsys, step response."""

import dataclasses
import math

import casadi as ca
import control
import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import expm

from cosim.linear import Linearizer, as_nlsys, linearize, operating_point


def central_differences(fun, z0, h):
    """d fun / d z at z0 by central differences, column by column."""
    z0 = np.asarray(z0, float)
    cols = []
    for i in range(z0.size):
        dz = np.zeros_like(z0)
        dz[i] = h * max(1.0, abs(z0[i]))
        cols.append((fun(z0 + dz) - fun(z0 - dz)) / (2 * dz[i]))
    return np.column_stack(cols)


def fd_matrices(component, point, h=1e-5):
    t, x, u, p = point.t, np.array(point.x), np.array(point.u), point.p

    def f(x_, u_):
        return np.asarray(component.derivative(t, x_, u_, p)).ravel()

    def y(x_, u_):
        return np.asarray(component.output(t, x_, u_, p)).ravel()

    return (
        central_differences(lambda z: f(z, u), x, h),
        central_differences(lambda z: f(x, z), u, h),
        central_differences(lambda z: y(z, u), x, h),
        central_differences(lambda z: y(x, z), u, h),
    )


def relative_error(exact, approx):
    return np.max(np.abs(exact - approx)) / max(np.max(np.abs(exact)), 1e-300)


@pytest.mark.parametrize(
    "x, u, params",
    [
        (None, None, None),
        ({"theta": 2.5, "omega": -1.3}, [0.4, -0.2], {"k3": 0.7}),
        ({"theta": -1.0, "omega": 3.0}, [1.1, 0.3], {"b": 0.5, "l": 0.8}),
    ],
)
def test_exact_jacobians_match_central_differences(pendulum, x, u, params):
    point = operating_point(pendulum, x=x, u=u, params=params)
    m = Linearizer(pendulum).matrices(point)
    for name, exact, approx in zip("ABCD", (m.A, m.B, m.C, m.D), fd_matrices(pendulum, point)):
        assert relative_error(exact, approx) < 1e-6, name


def test_jacobians_match_the_closed_form(pendulum):
    point = operating_point(pendulum, x={"theta": 1.1})
    mass, l, b, g, _, _ = point.p
    sys = linearize(pendulum, point)
    inertia = mass * l**2
    np.testing.assert_allclose(
        sys.A, [[0, 1], [-mass * g * l * math.cos(1.1) / inertia, -b / inertia]], rtol=1e-14
    )
    np.testing.assert_allclose(sys.B, [[0, 0], [1 / inertia, 1 / inertia]], rtol=1e-14)
    np.testing.assert_allclose(sys.D[4], [1.0, 1.0], rtol=0)


def test_statespace_keeps_the_component_names(pendulum):
    sys = linearize(pendulum, operating_point(pendulum))
    assert sys.state_labels == ["theta", "omega"]
    assert sys.input_labels == ["tau", "tau_d"]
    assert sys.output_labels == ["theta", "omega", "x_tip", "y_tip", "torque"]


def test_mx_component_gives_the_same_matrices(pendulum):
    def as_mx(fn):
        args = [ca.MX.sym(f"a{i}", fn.size_in(i)) for i in range(fn.n_in())]
        return ca.Function(fn.name(), args, fn.call(args))

    mx = dataclasses.replace(
        pendulum, derivative=as_mx(pendulum.derivative), output=as_mx(pendulum.output)
    )
    assert mx.derivative.is_a("MXFunction")
    point = operating_point(pendulum, x={"theta": 0.3, "omega": 0.2})
    a, b = linearize(pendulum, point), linearize(mx, point)
    for name in "ABCD":
        np.testing.assert_allclose(getattr(a, name), getattr(b, name), rtol=1e-15, atol=0)


def test_python_control_linearize_of_an_nlsys_wrapper_agrees(pendulum):
    point = operating_point(pendulum, x={"theta": 2.0}, params={"k3": 0.3})
    exact = linearize(pendulum, point)
    numeric = control.linearize(as_nlsys(pendulum, point.p), point.x, point.u, t=point.t)
    for name in "ABCD":
        e, n = np.asarray(getattr(exact, name)), np.asarray(getattr(numeric, name))
        # control.linearize uses forward differences with eps = 1e-6: O(eps) error
        assert np.max(np.abs(e - n)) <= 1e-5 * max(np.max(np.abs(e)), 1.0), name


def test_linear_step_response_matches_the_nonlinear_one_to_second_order(pendulum):
    point = operating_point(pendulum)  # equilibrium at theta = 0.7 rad
    sys = linearize(pendulum, point)
    A, B = np.asarray(sys.A), np.asarray(sys.B)
    times = np.linspace(0.0, 2.0, 201)
    # exact zero-order-hold response of the linear model to a unit step on tau
    aug = np.zeros((3, 3))
    aug[:2, :2], aug[:2, 2] = A, B[:, 0]
    unit = np.array([expm(aug * tk)[:2, 2] for tk in times])

    def nonlinear(step):
        u = np.array(point.u) + [step, 0.0]
        sol = solve_ivp(
            lambda t, x: np.asarray(pendulum.derivative(t, x, u, point.p)).ravel(),
            (0.0, 2.0), point.x, t_eval=times, method="DOP853", rtol=1e-12, atol=1e-14,
        )
        return sol.y.T - np.array(point.x)

    steps = [1e-2, 1e-3, 1e-4]  # N m, against a 0.95 N m holding torque
    errors = [np.max(np.abs(nonlinear(a) - a * unit)) for a in steps]
    sizes = [np.max(np.abs(a * unit)) for a in steps]
    relative = [e / s for e, s in zip(errors, sizes)]
    slopes = np.diff(np.log(errors)) / np.diff(np.log(steps))
    # the neglected terms are quadratic in the step: the error falls 100x per decade
    assert np.all(np.abs(slopes - 2.0) < 0.02), slopes
    assert relative[-1] < 1e-3 and relative[0] > relative[1] > relative[2]
