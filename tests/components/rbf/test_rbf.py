"""rbf: output and step against numpy, weight-law sign, learning on a toy plant."""

import numpy as np
import pytest

from cosim.components import rbf
from toy_joint_plant import toy_tracking_loop

C = rbf.component()
NAMES = C.names("parameters")
N_H = 11


def params(**kw):
    p = dict(zip(NAMES, C.default_parameters()))
    assert not set(kw) - set(p)
    p.update(kw)
    return np.array([p[n] for n in NAMES])


def np_controller(x, u, p):
    P = dict(zip(NAMES, p))
    e, de = u[4:6] - u[0:2], u[6:8] - u[2:4]
    z = np.concatenate([e, de])
    s = de + P["lambda"] * e
    c = np.linspace(P["c_min"], P["c_max"], N_H)
    hid = np.array([np.exp(-np.sum((z - ck) ** 2) / (2 * P["width"] ** 2)) for ck in c])
    W = x.reshape(N_H, 2)
    tau = np.clip(W.T @ hid + P["Kv"] * s, -P["tau_max"], P["tau_max"])
    return tau, s, np.outer(hid, s) * P["gamma"]


def test_interface():
    assert C.names("outputs") == ("tau1", "tau2", "s1", "s2")
    assert C.names("states")[:3] == ("W_1_1", "W_1_2", "W_2_1") and C.nx == 2 * N_H


@pytest.mark.parametrize("seed", range(5))
def test_output_and_step_match_numpy(seed):
    rng = np.random.default_rng(seed)
    x = rng.normal(0, 0.5, 2 * N_H)
    u = rng.normal(0, 1, 10) * np.array([0.5, 0.5, 2, 2, 0.5, 0.5, 2, 2, 5, 5])
    p = params(tau_max=500.0, w_max=1e3)
    tau, s, dW = np_controller(x, u, p)
    np.testing.assert_allclose(np.array(C.output(0.0, x, u, p)).ravel(), np.concatenate([tau, s]), rtol=1e-13)
    xn = np.array(C.step(0.0, x, u, p, 1e-3)).ravel()
    np.testing.assert_allclose(xn, x + 1e-3 * dW.ravel(), rtol=1e-13, atol=1e-16)


def test_weight_law_moves_torque_along_s_and_is_bounded():
    rng = np.random.default_rng(3)
    for _ in range(20):
        x = rng.normal(0, 0.5, 2 * N_H)
        u = rng.normal(0, 0.3, 10)
        p = params(tau_max=1e3, w_max=1e3)
        y0 = np.array(C.output(0.0, x, u, p)).ravel()
        y1 = np.array(C.output(0.0, C.step(0.0, x, u, p, 1e-3), u, p)).ravel()
        assert y0[2:] @ (y1[:2] - y0[:2]) > 0
    p = params(gamma=1e9)
    xn = np.array(C.step(0.0, x, u, p, 1e-3)).ravel()
    assert np.abs(xn).max() == pytest.approx(dict(zip(NAMES, p))["w_max"])


# -- toy plant q'' = -a q' - c sin q + g0 tau + load (g0 > 0) ------------------------------
A, STIFF, G0, LOAD = 5.0, 5.0, 2.0, (-3.0, 2.0)
H, N = 1e-3, 20000


def toy_loop():
    return toy_tracking_loop(C, a=A, stiffness=STIFF, g0=G0, load=LOAD, w=0.5, h=H, n_steps=N)


def test_learning_on_toy_plant_reduces_error():
    F = toy_loop()
    last = slice(N - 2000, N)

    def rms(**kw):
        p = params(tau_max=100.0, w_max=100.0, Kv=0.02, **kw)
        e = np.array(F(np.concatenate([[0.0, 0.2, -0.1, 0.0, 0.0], np.zeros(C.nx)]), p)[1])[0:2]
        return np.sqrt((e[:, last] ** 2).mean(axis=1))

    # gamma small enough for this toy: the network acts as an integral gain gamma sum(h^2) lambda.
    off, on, bad = rms(gamma=0.0), rms(gamma=0.01), rms(gamma=-0.01)
    assert np.all(on < 0.5 * off), (on, off)
    assert np.all(bad > off), (bad, off)
