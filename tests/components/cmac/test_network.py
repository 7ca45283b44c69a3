"""CMAC core against a separately written numpy implementation.

The adaptation rates are checked against gain * (dO/dtheta)^T r with the Jacobian taken by
central finite differences of the numpy output, so the analytic gradients in
cosim.components.cmac.network are tested against the definition, not against themselves.
"""

import casadi as ca
import numpy as np
import pytest

from cosim.components.cmac import (
    CmacLayout,
    ProjectionBounds,
    adaptation_rates,
    euler_projected,
    network_output,
    receptive_fields,
)

N_I, N_K, N_J = 2, 11, 2


def np_fields(x, m, sigma):
    """b_k = prod_i exp(-(x_i - m_ik)^2 / sigma_ik^2), written as a product of mu's."""
    b = np.ones(m.shape[1])
    for k in range(m.shape[1]):
        for i in range(m.shape[0]):
            b[k] *= np.exp(-((x[i] - m[i, k]) ** 2) / sigma[i, k] ** 2)
    return b


def np_output(x, m, sigma, W):
    b = np_fields(x, m, sigma)
    return np.array([sum(W[k, j] * b[k] for k in range(W.shape[0])) for j in range(W.shape[1])])


def fd_jacobian(fun, theta, eps=1e-6):
    """d fun / d theta (n_out x theta.size) by central differences over theta's entries."""
    cols = []
    for idx in np.ndindex(theta.shape):
        tp, tm = theta.copy(), theta.copy()
        tp[idx] += eps
        tm[idx] -= eps
        cols.append((fun(tp) - fun(tm)) / (2 * eps))
    return np.array(cols).T


@pytest.fixture
def sample():
    rng = np.random.default_rng(4)
    x = rng.uniform(-1, 1, N_I)
    m = rng.uniform(-1, 1, (N_I, N_K))
    sigma = rng.uniform(0.5, 1.5, (N_I, N_K))
    W = rng.normal(0, 1, (N_K, N_J))
    r = rng.normal(0, 1, N_J)
    return x, m, sigma, W, r


def _f(args_sx, exprs):
    return ca.Function("f", args_sx, exprs)


def test_receptive_fields_and_output_match_numpy(sample):
    x, m, sigma, W, _ = sample
    xs, ms, ss, Ws = ca.SX.sym("x", N_I), ca.SX.sym("m", N_I, N_K), ca.SX.sym("s", N_I, N_K), ca.SX.sym("W", N_K, N_J)
    delta = receptive_fields(xs, ms, ss)
    f = _f([xs, ms, ss, Ws], [delta, network_output(Ws, delta)])
    d, o = (np.array(v).ravel() for v in f(x, m, sigma, W))
    np.testing.assert_allclose(d, np_fields(x, m, sigma), rtol=1e-14, atol=1e-300)
    np.testing.assert_allclose(o, np_output(x, m, sigma, W), rtol=1e-13)


def test_adaptation_rates_are_gain_times_output_gradient(sample):
    x, m, sigma, W, r = sample
    xs, ms, ss, Ws, rs = (
        ca.SX.sym("x", N_I), ca.SX.sym("m", N_I, N_K), ca.SX.sym("s", N_I, N_K),
        ca.SX.sym("W", N_K, N_J), ca.SX.sym("r", N_J),
    )
    gw, gm, gs = 0.7, 1.3, 0.4
    rates = adaptation_rates(xs, ms, ss, Ws, rs, gw, gm, gs)
    f = _f([xs, ms, ss, Ws, rs], [rates.W, rates.m, rates.sigma])
    dW, dm, dsig = (np.array(v) for v in f(x, m, sigma, W, r))

    J_W = fd_jacobian(lambda th: np_output(x, m, sigma, th), W)
    J_m = fd_jacobian(lambda th: np_output(x, th, sigma, W), m)
    J_s = fd_jacobian(lambda th: np_output(x, m, th, W), sigma)
    np.testing.assert_allclose(dW.ravel(), gw * J_W.T @ r, atol=1e-8)
    np.testing.assert_allclose(dm.ravel(), gm * J_m.T @ r, atol=1e-8)
    np.testing.assert_allclose(dsig.ravel(), gs * J_s.T @ r, atol=1e-8)
    # Non-trivial: every law moves something.
    assert min(np.abs(dW).max(), np.abs(dm).max(), np.abs(dsig).max()) > 1e-3


def test_layout_names_split_and_join_round_trip(sample):
    _, m, sigma, W, _ = sample
    lay = CmacLayout(N_I, N_K, N_J)
    names = [v.name for v in lay.state_variables()]
    assert len(names) == lay.size == N_K * N_J + 2 * N_I * N_K
    assert names[:3] == ["W_1_1", "W_1_2", "W_2_1"]
    assert names[N_K * N_J] == "m_1_1" and names[N_K * N_J + N_K] == "m_2_1"
    assert names[-1] == f"sigma_{N_I}_{N_K}"
    xs = ca.SX.sym("x", lay.size)
    f = ca.Function("f", [xs], list(lay.split(xs)))
    flat = np.concatenate([W.ravel(), m.ravel(), sigma.ravel()])  # row-major = name order
    Wb, mb, sb = (np.array(v) for v in f(flat))
    np.testing.assert_array_equal(Wb, W)
    np.testing.assert_array_equal(mb, m)
    np.testing.assert_array_equal(sb, sigma)
    Ws, ms, ss = ca.SX.sym("W", N_K, N_J), ca.SX.sym("m", N_I, N_K), ca.SX.sym("s", N_I, N_K)
    g = ca.Function("g", [Ws, ms, ss], [lay.join(Ws, ms, ss)])
    np.testing.assert_array_equal(np.array(g(W, m, sigma)).ravel(), flat)


def test_initial_layout_spreads_centres_evenly():
    lay = CmacLayout(N_I, N_K, N_J)
    x0 = np.array(ca.evalf(lay.initial(0.5, -1.0, 1.0, 1.2))).ravel()
    xs = ca.SX.sym("x", lay.size)
    W, m, sigma = (np.array(v) for v in ca.Function("f", [xs], list(lay.split(xs)))(x0))
    assert np.all(W == 0.5) and np.all(sigma == 1.2)
    for i in range(N_I):
        np.testing.assert_allclose(m[i], np.linspace(-1, 1, N_K), atol=1e-15)


def test_projection_keeps_widths_positive_and_weights_bounded(sample):
    x, m, sigma, W, r = sample
    Ws, ms, ss = ca.SX.sym("W", N_K, N_J), ca.SX.sym("m", N_I, N_K), ca.SX.sym("s", N_I, N_K)
    # Huge gains and step: an unprojected Euler step would leave the box.
    rates = adaptation_rates(ca.DM(x), ms, ss, Ws, ca.DM(r), 1e3, 1e3, 1e3)
    out = euler_projected(Ws, ms, ss, rates, 1.0, ProjectionBounds(2.0, 3.0, 0.05, 10.0))
    Wn, mn, sn = (np.array(v) for v in ca.Function("f", [Ws, ms, ss], list(out))(W, m, sigma))
    raw = np.array(ca.Function("g", [Ws, ms, ss], [ss + rates.sigma])(W, m, sigma))
    assert raw.min() < 0.05 or raw.max() > 10.0  # the box is actually active
    assert np.abs(Wn).max() <= 2.0 and np.abs(mn).max() <= 3.0
    assert sn.min() >= 0.05 and sn.max() <= 10.0
