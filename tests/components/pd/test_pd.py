"""pd: the law against numpy, saturation, no state."""

import numpy as np
import pytest

from cosim.components import pd
from cosim.components.tracking import ControllerOptionsError

C = pd.component()
NAMES = C.names("parameters")


def test_law_matches_numpy_and_saturates():
    rng = np.random.default_rng(0)
    P = dict(zip(NAMES, C.default_parameters()))
    p = np.array(C.default_parameters())
    for _ in range(20):
        u = rng.normal(0, 0.02, 10)
        e, de = u[4:6] - u[0:2], u[6:8] - u[2:4]
        tau = np.clip(P["Kp"] * e + P["Kd"] * de, -P["tau_max"], P["tau_max"])
        y = np.array(C.output(0.0, np.zeros(0), u, p)).ravel()
        np.testing.assert_allclose(y, np.concatenate([tau, de + P["lambda"] * e]), rtol=1e-14, atol=1e-17)
    y = np.array(C.output(0.0, np.zeros(0), [0, 0, 0, 0, 1.0, -1.0, 0, 0, 0, 0], p)).ravel()
    assert list(y[:2]) == [P["tau_max"], -P["tau_max"]]


def test_stateless_and_status():
    assert C.nx == 0 and C.names("outputs") == ("tau1", "tau2", "s1", "s2")
    p = C.default_parameters()
    assert int(C.status(0.0, np.zeros(0), np.zeros(10), p)) == 0
    assert int(C.status(0.0, np.zeros(0), [np.nan] + [0.0] * 9, p)) == 1
    with pytest.raises(ControllerOptionsError, match="unknown option"):
        pd.component(Kp=3.0)


def test_functions_are_named_after_the_component():
    c = pd.component()
    for slot in ("initial_state", "step", "output", "status"):
        assert getattr(c, slot).name() == f"pd_{slot}"
