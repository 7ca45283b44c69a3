"""cmac_smc: output and step against numpy, law signs, learning and chattering on a toy plant."""

import numpy as np
import pytest

from cosim.components import cmac_sd, cmac_smc
from toy_joint_plant import toy_tracking_loop

C = cmac_smc.component()
NAMES = C.names("parameters")
N_K = 11


def params(comp=C, **kw):
    p = dict(zip(comp.names("parameters"), comp.default_parameters()))
    assert not set(kw) - set(p)
    p.update(kw)
    return np.array([p[n] for n in comp.names("parameters")])


def np_controller(x, u, p):
    """Independent numpy cmac_smc: tau, s and the Euler rates of W, m, sigma."""
    P = dict(zip(NAMES, p))
    e, de = u[4:6] - u[0:2], u[6:8] - u[2:4]
    s = de + P["lambda"] * e
    W = x[: 2 * N_K].reshape(N_K, 2)
    m = x[2 * N_K : 4 * N_K].reshape(2, N_K)
    sg = x[4 * N_K :].reshape(2, N_K)
    b = np.exp(-(((s[:, None] - m) / sg) ** 2).sum(axis=0))
    tau = np.clip(W.T @ b + P["K"] * np.sign(s), -P["tau_max"], P["tau_max"])
    q = b * (W @ s)
    dW = P["beta_w"] * np.outer(b, s)
    dm = P["beta_m"] * 2 * (s[:, None] - m) / sg**2 * q
    dsg = P["beta_sigma"] * 2 * (s[:, None] - m) ** 2 / sg**3 * q
    return tau, s, np.concatenate([dW.ravel(), dm.ravel(), dsg.ravel()])


def random_case(rng):
    x = np.concatenate([rng.normal(0, 0.5, 2 * N_K), rng.uniform(-1, 1, 2 * N_K), rng.uniform(0.5, 1.5, 2 * N_K)])
    u = rng.normal(0, 1, 10) * np.array([0.005, 0.005, 0.5, 0.5, 0.005, 0.005, 0.5, 0.5, 1, 1])
    return x, u


def test_interface():
    assert C.names("outputs") == ("tau1", "tau2", "s1", "s2")
    assert C.names("inputs") == cmac_sd.component().names("inputs")
    assert "K" in NAMES and "zeta1" not in NAMES


@pytest.mark.parametrize("seed", range(5))
def test_output_and_step_match_numpy(seed):
    rng = np.random.default_rng(seed)
    x, u = random_case(rng)
    p = params(tau_max=5.0, w_max=1e3, m_max=1e3, sigma_min=1e-3, sigma_max=1e3)
    tau, s, rate = np_controller(x, u, p)
    y = np.array(C.output(0.0, x, u, p)).ravel()
    np.testing.assert_allclose(y, np.concatenate([tau, s]), rtol=1e-13, atol=1e-15)
    h = 1e-3
    np.testing.assert_allclose(np.array(C.step(0.0, x, u, p, h)).ravel(), x + h * rate, rtol=1e-13, atol=1e-15)


@pytest.mark.parametrize("law", ["beta_w", "beta_m", "beta_sigma"])
def test_each_law_moves_torque_along_s(law):
    rng = np.random.default_rng(12)
    off = {k: 0.0 for k in ("beta_w", "beta_m", "beta_sigma")}
    for _ in range(20):
        x, u = random_case(rng)
        p = params(tau_max=1e3, w_max=1e3, m_max=1e3, sigma_min=1e-3, sigma_max=1e3, **{**off, law: 1.0})
        y0 = np.array(C.output(0.0, x, u, p)).ravel()
        y1 = np.array(C.output(0.0, C.step(0.0, x, u, p, 1e-5), u, p)).ravel()
        assert y0[2:] @ (y1[:2] - y0[:2]) > 0


# -- toy plant q'' = -a q' - c sin q + g0 tau + load (g0 > 0), tau held over H -------------
# Joint 1 needs more than G0 K = 1 to follow (stiffness + load), so switching alone leaves
# an error there; on joint 2 switching alone holds s near 0. The loads are kept small:
# with |s| >> 1 (|e| >> 0.005 rad) every receptive field is ~0 and the CMAC cannot learn.
A, STIFF, G0, LOAD = 5.0, 5.0, 2.0, (-0.3, 0.2)
H, N = 1e-3, 10000


def toy_loop(comp):
    return toy_tracking_loop(comp, a=A, stiffness=STIFF, g0=G0, load=LOAD, w=1.0, h=H, n_steps=N)


def run(comp, p):
    X0 = np.concatenate([[0.0, 0.1, 0.0, 0.0, 0.0], np.array(comp.initial_state(p)).ravel()])
    Ys = np.array(toy_loop(comp)(X0, p)[1])
    return Ys[0:2], Ys[2:4]


def total_variation_per_second(tau):
    return np.abs(np.diff(tau, axis=1)).sum(axis=1) / (tau.shape[1] * H)


def test_learning_helps_and_switching_chatters_on_toy_plant():
    last = slice(N - 2000, N)
    rms = lambda e: np.sqrt((e[:, last] ** 2).mean(axis=1))
    common = dict(tau_max=100.0, w_max=100.0, K=0.5)
    e_off, tau_off = run(C, params(beta_w=0.0, beta_m=0.0, beta_sigma=0.0, **common))
    e_on, tau_on = run(C, params(**common))
    assert rms(e_on)[0] < 0.2 * rms(e_off)[0], (rms(e_on), rms(e_off))
    # joint 2 barely moves on this toy (4e-6 rad): learning must not make it worse (by 1 %)
    assert rms(e_on)[1] <= 1.01 * rms(e_off)[1], (rms(e_on), rms(e_off))
    # Same toy loop with cmac_sd (smooth robust term): far less torque variation.
    sd = cmac_sd.component()
    _, tau_sd = run(sd, params(sd, tau_max=100.0, w_max=100.0, zeta1=0.1, zeta2=0.1))
    tv_smc, tv_sd = total_variation_per_second(tau_on), total_variation_per_second(tau_sd)
    assert np.all(tv_smc > 10 * tv_sd), (tv_smc, tv_sd)
