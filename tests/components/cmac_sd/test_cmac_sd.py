"""cmac_sd: output and step against numpy, signs of the laws, learning on a toy plant."""

import numpy as np
import pytest

from cosim.components import cmac_sd
from cosim.components.tracking import ControllerOptionsError
from toy_joint_plant import toy_tracking_loop

C = cmac_sd.component()
NAMES = C.names("parameters")
N_K = 11


def params(**kw):
    p = dict(zip(NAMES, C.default_parameters()))
    unknown = set(kw) - set(p)
    assert not unknown, unknown
    p.update(kw)
    return np.array([p[n] for n in NAMES])


def unpack(x):
    W = x[: 2 * N_K].reshape(N_K, 2)
    m = x[2 * N_K : 4 * N_K].reshape(2, N_K)
    s = x[4 * N_K :].reshape(2, N_K)
    return W, m, s


def np_controller(x, u, p):
    """Independent numpy cmac_sd: returns tau, d_s, and the Euler rates of W, m, sigma."""
    P = dict(zip(NAMES, p))
    lam = P["lambda"]
    Y = 1.0 / np.sqrt(1.0 + lam**2)
    e, de = u[4:6] - u[0:2], u[6:8] - u[2:4]
    ds = Y * (de + lam * e)
    W, m, s = unpack(x)
    b = np.array([np.exp(-sum((ds[i] - m[i, k]) ** 2 / s[i, k] ** 2 for i in range(2))) for k in range(N_K)])
    zeta = np.array([P["zeta1"], P["zeta2"]])
    rc = (b @ b / 2 + 0.5 + 1 / (2 * zeta**2)) * ds
    tau = np.clip(W.T @ b + rc, -P["tau_max"], P["tau_max"])
    Wr = W @ ds
    dW = P["beta_w"] * Y * np.outer(b, ds)
    dm = np.zeros((2, N_K))
    dsig = np.zeros((2, N_K))
    for i in range(2):
        for k in range(N_K):
            dm[i, k] = P["beta_m"] * Y * Wr[k] * b[k] * 2 * (ds[i] - m[i, k]) / s[i, k] ** 2
            dsig[i, k] = P["beta_sigma"] * Y * Wr[k] * b[k] * 2 * (ds[i] - m[i, k]) ** 2 / s[i, k] ** 3
    return tau, ds, (dW, dm, dsig)


def random_case(rng, scale=1.0):
    x = np.concatenate([
        rng.normal(0, 0.5, 2 * N_K),
        rng.uniform(-1, 1, 2 * N_K),
        rng.uniform(0.5, 1.5, 2 * N_K),
    ])
    u = rng.normal(0, scale, 10) * np.array([1, 1, 5, 5, 1, 1, 5, 5, 20, 20])
    return x, u


def test_table_ii_defaults_and_state_names():
    P = dict(zip(NAMES, C.default_parameters()))
    assert (P["lambda"], P["beta_w"], P["beta_m"], P["beta_sigma"], P["sigma0"]) == (200, 0.25, 0.25, 0.25, 1.2)
    assert (P["m0_min"], P["m0_max"]) == (-1, 1)
    assert C.nx == 2 * N_K + 4 * N_K
    assert C.names("outputs") == ("tau1", "tau2", "ds1", "ds2")
    assert C.names("inputs") == ("q1", "q2", "dq1", "dq2", "q1_ref", "q2_ref", "dq1_ref", "dq2_ref", "ddq1_ref", "ddq2_ref")
    assert {"W_3_1", "m_1_4", "sigma_2_7"} <= set(C.names("states"))


@pytest.mark.parametrize("seed", range(5))
def test_output_and_step_match_numpy(seed):
    rng = np.random.default_rng(seed)
    x, u = random_case(rng, scale=0.02)
    p = params(tau_max=5.0, w_max=1e3, m_max=1e3, sigma_min=1e-3, sigma_max=1e3)
    tau, ds, (dW, dm, dsig) = np_controller(x, u, p)
    y = np.array(C.output(0.0, x, u, p)).ravel()
    np.testing.assert_allclose(y[:2], tau, rtol=1e-13, atol=1e-15)
    np.testing.assert_allclose(y[2:], ds, rtol=1e-13, atol=1e-16)
    h = 1e-3
    xn = np.array(C.step(0.0, x, u, p, h)).ravel()
    expect = np.concatenate([(a + h * d).ravel() for a, d in zip(unpack(x), (dW, dm, dsig))])
    np.testing.assert_allclose(xn, expect, rtol=1e-13, atol=1e-15)


def test_torque_limit_and_projection_bounds():
    rng = np.random.default_rng(9)
    x, u = random_case(rng, scale=1.0)
    p = params(tau_max=0.3, beta_w=1e6, beta_m=1e6, beta_sigma=1e6)
    y = np.array(C.output(0.0, x, u, p)).ravel()
    assert np.abs(y[:2]).max() == pytest.approx(0.3)
    W, m, s = unpack(np.array(C.step(0.0, x, u, p, 1e-3)).ravel())
    P = dict(zip(NAMES, p))
    assert np.abs(W).max() <= P["w_max"] and np.abs(m).max() <= P["m_max"]
    assert s.min() >= P["sigma_min"] and s.max() <= P["sigma_max"]


@pytest.mark.parametrize("law", ["beta_w", "beta_m", "beta_sigma"])
def test_each_law_moves_torque_along_signed_distance(law):
    """With u held, one law's step changes tau by delta; for a plant with positive input
    gain G0, d/dt(1/2 d_s^2) changes by -Y G0 d_s . delta, so d_s . delta must be > 0."""
    rng = np.random.default_rng(11)
    off = {k: 0.0 for k in ("beta_w", "beta_m", "beta_sigma")}
    for _ in range(20):
        x, u = random_case(rng, scale=0.3)
        p = params(tau_max=1e3, w_max=1e3, m_max=1e3, sigma_min=1e-3, sigma_max=1e3, **{**off, law: 10.0})
        ds = np.array(C.output(0.0, x, u, p)).ravel()[2:]
        tau0 = np.array(C.output(0.0, x, u, p)).ravel()[:2]
        tau1 = np.array(C.output(0.0, C.step(0.0, x, u, p, 1e-4), u, p)).ravel()[:2]
        assert ds @ (tau1 - tau0) > 0


# -- toy plant: q'' = -a q' - c sin q + g0 tau + load, decoupled joints, g0 > 0 -----------
A, STIFF, G0, LOAD = 5.0, 5.0, 2.0, (-3.0, 2.0)
H, N = 1e-3, 20000


TOY = toy_tracking_loop(C, a=A, stiffness=STIFF, g0=G0, load=LOAD, w=0.5, h=H, n_steps=N)


def run_toy(**kw):
    p = params(zeta1=1.0, zeta2=1.0, tau_max=100.0, w_max=100.0, **kw)
    X0 = np.concatenate([[0.0, 0.2, -0.1, 0.0, 0.0], np.array(C.initial_state(p)).ravel()])
    _, Ys = TOY(X0, p)
    Ys = np.array(Ys)
    return Ys[0:2], Ys[4:6]


def test_learning_on_toy_plant_reduces_error_and_lyapunov_function():
    """Toy-plant rates: beta_w = 100 (Table II's 0.25 times Y^2 ~ 6e-6 learns nothing in
    20 s; that is a finding reported in the readme, not hidden here)."""
    last = slice(N - 2000, N)
    e_off, _ = run_toy(beta_w=0.0, beta_m=0.0, beta_sigma=0.0)
    e_on, ds_on = run_toy(beta_w=100.0)
    e_bad, _ = run_toy(beta_w=-100.0, beta_m=0.0, beta_sigma=0.0)
    rms = lambda e: np.sqrt((e[:, last] ** 2).mean(axis=1))
    V = 0.5 * (ds_on**2).sum(axis=0)
    assert np.all(rms(e_on) < 0.5 * rms(e_off)), (rms(e_on), rms(e_off))
    assert V[last].mean() < 0.2 * V[:2000].mean()
    assert np.all(rms(e_bad) > rms(e_off))  # the opposite sign (as printed in eq. 25) is worse


def test_status_flags_non_finite_state_and_input():
    p = params()
    x0 = np.array(C.initial_state(p)).ravel()
    u = np.zeros(10)
    assert int(C.status(0.0, x0, u, p)) == 0
    xb = x0.copy()
    xb[5] = np.nan
    assert C.status_messages[int(C.status(0.0, xb, u, p)) - 1].startswith("non-finite adaptive state")
    ub = u.copy()
    ub[3] = np.inf
    assert C.status_messages[int(C.status(0.0, x0, ub, p)) - 1].startswith("non-finite input")


def test_options_are_validated():
    assert cmac_sd.component(n_k=5).nx == 5 * 2 + 4 * 5
    with pytest.raises(ControllerOptionsError, match="unknown option.*nk"):
        cmac_sd.component(nk=5)
    with pytest.raises(ValueError, match="n_k must be a positive integer"):
        cmac_sd.component(n_k=0)


def test_functions_are_named_after_the_component():
    c = cmac_sd.component()
    for slot in ("initial_state", "step", "output", "status"):
        assert getattr(c, slot).name() == f"cmac_sd_{slot}"
