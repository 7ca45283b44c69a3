"""encoder: exact quantisation, the filtered rate against its transfer functions, T_s check."""

import math

import casadi as ca
import numpy as np
import pytest
from fmu_stepping import in_process

from cosim.components.encoder import PARAMETERS, EncoderOptionsError, component, filter_coefficients

T_S = 1e-3
Q0 = (1.9, 1.2)


def params(**over):
    P = dict({v.name: v.start for v in PARAMETERS}, q1_0=Q0[0], q2_0=Q0[1], **over)
    return P, [P[v.name] for v in PARAMETERS]


def run(q_seq, **over):
    """Outputs (n, 4) of the encoder fed q_seq (n, 2) at T_s, stepped in one CasADi map."""
    comp = component()
    _, p = params(**over)
    x, u = ca.SX.sym("x", comp.nx), ca.SX.sym("u", 2)
    y = comp.output(0.0, x, u, p)
    f = ca.Function("f", [x, u], [comp.step(0.0, x, u, p, T_S), y]).mapaccum(len(q_seq))
    _, ys = f(comp.initial_state(p), ca.DM(np.asarray(q_seq).T))
    return np.array(ys).T


@pytest.mark.parametrize("phase", [0.0, 0.5, 0.9])
def test_measured_angle_is_a_whole_number_of_counts_from_the_initial_pose(phase):
    res = 2 * math.pi / 4096
    rng = np.random.default_rng(4096)
    d = np.concatenate([rng.uniform(-0.4, 0.4, (3000, 2)),              # anywhere
                        np.arange(-50, 50)[:, None] * res * np.ones(2)])  # near count edges
    q = np.array(Q0) + d
    y = run(q, phase=phase)
    counts = (y[:, 0:2] - np.array(Q0)) / res
    n = np.round(counts)
    assert np.max(np.abs(counts - n)) < 1e-9          # an integer number of counts ...
    assert np.array_equal(n, np.floor((q - np.array(Q0)) / res + phase))  # ... and the right one
    err = q - y[:, 0:2]
    assert np.min(err) >= -phase * res - 1e-15 and np.max(err) < (1 - phase) * res + 1e-15
    assert len(np.unique(n)) > 100


def test_quantisation_off_passes_the_angle_through_exactly():
    q = np.array(Q0) + np.random.default_rng(1).uniform(-0.3, 0.3, (500, 2))
    assert np.array_equal(run(q, quantised=0.0)[:, 0:2], q)


def _complex_gain(y, w, k0):
    """Least-squares amplitude and phase of y_k = Re(G e^{j w k T}) over samples k >= k0."""
    k = np.arange(len(y))[k0:]
    A = np.column_stack([np.cos(w * k * T_S), -np.sin(w * k * T_S)])
    (re, im), *_ = np.linalg.lstsq(A, y[k0:], rcond=None)
    return re + 1j * im


def test_filtered_rate_follows_the_discrete_filter_and_the_continuous_one_below_cut_off():
    P, _ = params()
    wc = 2 * math.pi * P["f_c"]
    a, b = filter_coefficients(P["f_c"], T_S)
    amp, n = 0.05, 2000
    for f in (0.5, 2.0, 5.0, 10.0, 20.0, 80.0):
        w = 2 * math.pi * f
        k = np.arange(n)
        q = np.array(Q0) + amp * np.sin(w * k * T_S)[:, None] * np.ones(2)
        y = run(q, quantised=0.0)
        # input amp sin(w k T) = Re(amp e^{j w k T} / j): gain relative to that phasor
        G = _complex_gain(y[:, 2], w, 400) / (amp / 1j)
        z = np.exp(1j * w * T_S)
        H_discrete = b * (1 - 1 / z) / (1 - a / z)
        H_continuous = wc * 1j * w / (1j * w + wc)
        assert abs(G / H_discrete - 1) < 1e-9, f
        if f <= 20.0:  # below the cut-off the Tustin filter is the continuous one
            assert abs(G / H_continuous - 1) < 2e-3, f
    # and the difference is real above it (warping grows): at 80 Hz it exceeds 1 %
    assert abs(G / H_continuous - 1) > 1e-2


def test_rate_is_a_derivative_at_low_frequency():
    # a slow ramp: the filtered rate settles on the slope
    k = np.arange(300)
    q = np.array(Q0) + 0.7 * k[:, None] * T_S * np.ones(2)
    y = run(q, quantised=0.0)
    assert y[0, 2] == 0.0  # starts at rest
    assert y[-1, 2] == pytest.approx(0.7, rel=1e-9)


def test_a_step_other_than_T_s_is_refused_with_a_message():
    comp = component()
    _, p = params()
    x0 = comp.initial_state(p)
    u = ca.DM(Q0)
    assert int(comp.status(0.0, x0, u, p)) == 0
    x_ok = comp.step(0.0, x0, u, p, T_S)
    assert int(comp.status(T_S, x_ok, u, p)) == 0
    x_bad = comp.step(0.0, x0, u, p, 2 * T_S)
    code = int(comp.status(2 * T_S, x_bad, u, p))
    assert code == 2 and "T_s" in comp.status_messages[code - 1]
    _, p_bad = params(phase=1.0)
    assert int(comp.status(0.0, comp.initial_state(p_bad), u, p_bad)) == 3


def test_in_process_helper_agrees_with_the_mapped_run():
    q = np.array(Q0) + 0.2 * np.sin(np.arange(200) * 0.05)[:, None] * np.ones(2)
    P, _ = params()
    y_helper, _ = in_process(component(), q, T_S, {"q1_0": Q0[0], "q2_0": Q0[1]})
    assert np.array_equal(y_helper, run(q))


def test_unknown_option_is_refused():
    with pytest.raises(EncoderOptionsError, match="encoder.*unknown option"):
        component(counts=2048)
