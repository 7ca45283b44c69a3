"""The five-bar plant's linearisation: finite differences, physics, nlsys, step response."""

import casadi as ca
import control
import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import expm

from cosim.linear import Linearizer, as_nlsys, linearize, operating_point, properties

from cosim.components import fivebar

POSES = [(1.8, 1.35), (1.9, 1.2), (1.6, 0.9), (1.5, 1.6)]


@pytest.fixture(scope="module")
def plant():
    return fivebar.component()


@pytest.fixture(scope="module")
def functions():
    return fivebar.model()


@pytest.fixture(scope="module")
def linearizer(plant):
    return Linearizer(plant)


def central_differences(fun, z0, h=1e-5):
    z0 = np.asarray(z0, float)
    cols = []
    for i in range(z0.size):
        dz = np.zeros_like(z0)
        dz[i] = h * max(1.0, abs(z0[i]))
        cols.append((fun(z0 + dz) - fun(z0 - dz)) / (2 * dz[i]))
    return np.column_stack(cols)


@pytest.mark.parametrize(
    "x, u",
    [
        (None, None),
        ({"q1": 1.9, "q2": 1.2}, None),
        ({"q1": 1.6, "q2": 0.9, "dq1": 1.5, "dq2": -2.0}, None),
        ({"q1": 1.2, "q2": 1.9, "dq1": -0.7, "dq2": 0.4}, [0.05, -0.02, 0.01, 0.03]),
    ],
)
def test_exact_jacobians_match_central_differences(plant, linearizer, x, u):
    point = operating_point(plant, x=x, u=u)
    m = linearizer.matrices(point)
    t, x0, u0, p = point.t, np.array(point.x), np.array(point.u), point.p

    def f(xx, uu):
        return np.asarray(plant.derivative(t, xx, uu, p)).ravel()

    def y(xx, uu):
        return np.asarray(plant.output(t, xx, uu, p)).ravel()

    approx = {
        "A": central_differences(lambda z: f(z, u0), x0),
        "B": central_differences(lambda z: f(x0, z), u0),
        "C": central_differences(lambda z: y(z, u0), x0),
        "D": central_differences(lambda z: y(x0, z), u0),
    }
    for name, exact in zip("ABCD", (m.A, m.B, m.C, m.D)):
        scale = max(np.max(np.abs(exact)), 1e-300)
        assert np.max(np.abs(exact - approx[name])) / scale < 1e-6, name


@pytest.mark.parametrize("q", POSES)
def test_structure_matches_the_mass_matrix_damping_and_potential(plant, functions, q):
    """At rest, M ddq + Lm dq + dV/dq = tau linearises to A = [0 I; -M^-1 K, -M^-1 Lm],
    B = M^-1 [I I], with M from the model's mass_matrix and K the Hessian of the
    potential from the model's energy function: two independent formulations."""
    point = operating_point(plant, x={"q1": q[0], "q2": q[1]})
    sys = linearize(plant, point)
    p = point.p
    M = np.array(functions.mass_matrix(q, p))
    qs = ca.SX.sym("q", 2)
    V = functions.energy(ca.vertcat(qs, 0, 0), p)[1]
    K = np.array(ca.Function("K", [qs], [ca.hessian(V, qs)[0]])(q))
    Lm = np.diag([p[fivebar.PARAMETER_NAMES.index("Lm1")], p[fivebar.PARAMETER_NAMES.index("Lm2")]])
    Minv = np.linalg.inv(M)
    A, B = np.asarray(sys.A), np.asarray(sys.B)
    np.testing.assert_allclose(A[:2], np.hstack([np.zeros((2, 2)), np.eye(2)]), atol=0)
    np.testing.assert_allclose(A[2:, :2], -Minv @ K, rtol=1e-9, atol=1e-9 * np.abs(Minv @ K).max())
    np.testing.assert_allclose(A[2:, 2:], -Minv @ Lm, rtol=1e-9)
    np.testing.assert_allclose(B[2:], np.hstack([Minv, Minv]), rtol=1e-9)
    # the holding torques are the gravity torques of the model
    np.testing.assert_allclose(point.u[:2], np.array(functions.gravity(q, p)).ravel(), rtol=1e-10)
    # M, Lm > 0 and K symmetric: as many unstable poles as negative stiffness directions
    unstable = sum(pole.real > 0 for pole in properties(sys).poles)
    assert unstable == int(np.sum(np.linalg.eigvalsh((K + K.T) / 2) < 0))


def test_python_control_linearize_of_an_nlsys_wrapper_agrees(plant):
    point = operating_point(plant, x={"q1": 1.9, "q2": 1.2, "dq1": 0.3, "dq2": -0.2})
    exact = linearize(plant, point)
    numeric = control.linearize(as_nlsys(plant, point.p), point.x, point.u)
    for name in "ABCD":
        e, n = np.asarray(getattr(exact, name)), np.asarray(getattr(numeric, name))
        # forward differences with eps = 1e-6 (absolute): O(eps * curvature) error
        assert np.max(np.abs(e - n)) <= 1e-4 * max(np.max(np.abs(e)), 1.0), name


def test_small_torque_step_agrees_with_the_nonlinear_plant_to_second_order(plant):
    point = operating_point(plant)  # default pose held at rest
    sys = linearize(plant, point)
    A, B, C = (np.asarray(m) for m in (sys.A, sys.B, sys.C))
    T = 0.3  # s: the gravity modes are unstable (poles ~ +0.1, +0.2 1/s), keep short
    times = np.linspace(0.0, T, 61)
    direction = np.array([1.0, -0.5, 0.0, 0.0])  # N m on tau1, tau2
    aug = np.zeros((5, 5))
    aug[:4, :4], aug[:4, 4] = A, B @ direction
    unit = np.array([C @ expm(aug * tk)[:4, 4] for tk in times])
    y0 = np.asarray(plant.output(0.0, point.x, point.u, point.p)).ravel()

    def nonlinear(step):
        u = np.array(point.u) + step * direction
        sol = solve_ivp(
            lambda t, x: np.asarray(plant.derivative(t, x, u, point.p)).ravel(),
            (0.0, T), point.x, t_eval=times, method="DOP853", rtol=1e-12, atol=1e-15,
        )
        assert sol.success
        ys = np.array([np.asarray(plant.output(0.0, xk, u, point.p)).ravel() for xk in sol.y.T])
        return ys - y0

    steps = [1e-2, 1e-3, 1e-4]  # N m, against holding torques of about 0.07 N m
    errors = [np.max(np.abs(nonlinear(a) - a * unit)) for a in steps]
    responses = [np.max(np.abs(a * unit)) for a in steps]
    slopes = np.diff(np.log(errors)) / np.diff(np.log(steps))
    assert np.all(np.abs(slopes - 2.0) < 0.05), (slopes, errors)
    assert errors[-1] / responses[-1] < 1e-3
