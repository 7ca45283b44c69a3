"""Poles and controllability/observability ranks of linearisations."""

import control
import numpy as np

from cosim.linear import (
    controllability_rank,
    linearize,
    observability_rank,
    operating_point,
    properties,
)


def test_hanging_pendulum_is_stable_controllable_observable(pendulum):
    point = operating_point(pendulum)
    props = properties(linearize(pendulum, point))
    m, l, b, g, _, theta_0 = point.p
    inertia = m * l**2
    expected = np.roots([1.0, b / inertia, m * g * l * np.cos(theta_0) / inertia])
    np.testing.assert_allclose(
        sorted(props.poles, key=lambda p: p.imag), sorted(expected, key=lambda p: p.imag),
        rtol=1e-12,
    )
    assert props.stable
    assert (props.controllability_rank, props.observability_rank) == (2, 2)


def test_inverted_pendulum_has_one_unstable_pole(pendulum):
    props = properties(linearize(pendulum, operating_point(pendulum, x={"theta": np.pi})))
    assert not props.stable
    assert sum(p.real > 0 for p in props.poles) == 1


def test_ranks_see_uncontrollable_and_unobservable_modes():
    A = np.diag([-1.0, -2.0, -3.0])
    B = np.array([[1.0], [0.0], [1.0]])  # mode 2 not driven
    C = np.array([[0.0, 1.0, 1.0]])  # mode 1 not seen
    assert controllability_rank(A, B) == 2
    assert observability_rank(A, C) == 2
    sys = control.ss(A, B, C, 0)
    props = properties(sys)
    assert (props.controllability_rank, props.observability_rank, props.n_states) == (2, 2, 3)


def test_rank_survives_a_stiff_chain_of_integrators():
    # poles six decades apart: the raw Krylov matrix spans 1e-18..1 in its columns
    n = 4
    A = np.diag([-1e-3, -1.0, -1e3, -1e6]) + np.diag(np.ones(n - 1), 1)
    B = np.zeros((n, 1))
    B[-1] = 1.0
    assert np.linalg.matrix_rank(control.ctrb(A, B)) < n  # the raw test is fooled
    assert controllability_rank(A, B) == n
    assert observability_rank(A, np.eye(n)[:1]) == n
