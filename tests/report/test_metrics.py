"""Metrics on signals whose values are known in closed form."""

import math

import numpy as np
import pytest

from cosim.report import joint_metrics, path_metrics


def test_joint_metrics_of_a_sine_error():
    # e = A sin(2 pi t) over whole periods: mean 0, mean |e| 2A/pi, mse A^2/2, max A
    t = np.linspace(0.0, 2.0, 200001)
    A = 0.003
    q_ref = 0.5 + 0 * t
    q = q_ref - A * np.sin(2 * math.pi * t)
    tau = 0.2 * np.cos(2 * math.pi * t)  # total variation 4 * 0.2 per period
    m = joint_metrics(t, q, q_ref, tau)
    assert m["e"] == pytest.approx(0.0, abs=1e-12)
    # sample means over the n + 1 points differ from the integrals by O(1/n)
    assert m["mean_abs_e"] == pytest.approx(2 * A / math.pi, rel=1e-4)
    assert m["mse"] == pytest.approx(A**2 / 2, rel=1e-5)
    assert m["max_abs_e"] == pytest.approx(A, rel=1e-9)
    assert m["rms_tau"] == pytest.approx(0.2 / math.sqrt(2), rel=1e-5)
    assert m["chattering"] == pytest.approx(0.8, rel=1e-6)  # N.m/s: 0.8 per 1 s period


def test_sign_of_e_follows_q_ref_minus_q():
    t = np.linspace(0, 1, 11)
    m = joint_metrics(t, np.zeros(11), np.full(11, 0.002), np.zeros(11))
    assert m["e"] == pytest.approx(0.002) and m["chattering"] == 0.0


def test_switching_signal_chatters_more_than_smooth():
    t = np.linspace(0, 1, 1001)
    smooth = joint_metrics(t, t, t, 0.1 * np.sin(t))["chattering"]
    switching = joint_metrics(t, t, t, 0.1 * np.sign(np.sin(500 * t)))["chattering"]
    assert switching > 100 * smooth


def test_path_metrics():
    x = np.array([0.0, 0.003, 0.0])
    y = np.array([0.004, 0.0, 0.0])
    m = path_metrics(x, y, np.zeros(3), np.zeros(3))
    assert m["max_path_error"] == pytest.approx(0.004)
    assert m["rms_path_error"] == pytest.approx(math.sqrt((0.004**2 + 0.003**2) / 3))


def test_each_document_has_its_own_units():
    from cosim.report import metrics_document
    from cosim.scenario.schema import MetricsSpec

    first = metrics_document("a", [], MetricsSpec())
    first["units"]["e"] = "deg"  # a caller editing its document
    assert metrics_document("b", [], MetricsSpec())["units"]["e"] == "rad"
