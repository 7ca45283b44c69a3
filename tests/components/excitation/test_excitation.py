"""excitation: chirp frequency laws, PRBS m-sequence properties, multisine spectrum and
crest factor, step timing, option errors and parameter status."""

import math

import casadi as ca
import numpy as np
import pytest

from cosim.components import load
from cosim.components.excitation import ExcitationOptionsError, SLACK
from cosim.components.excitation.sequences import PRBS_TAPS, prbs_bits, schroeder_phases

H = 1e-3


def outputs(comp, times, **params):
    """(len(times), channels) outputs at the clock times, parameters by name."""
    values = dict(zip(comp.names("parameters"), comp.default_parameters()), **params)
    p = np.array([values[n] for n in comp.names("parameters")], dtype=float)
    f = comp.output.map(len(times))
    n = len(times)
    y = f(np.asarray(times, dtype=float)[None, :], np.zeros((0, n)), np.zeros((0, n)), np.tile(p[:, None], (1, n)))
    return np.array(y).T


def status(comp, **params):
    values = dict(zip(comp.names("parameters"), comp.default_parameters()), **params)
    return int(comp.status(0.0, [], [], [values[n] for n in comp.names("parameters")]))


# -- chirp ---------------------------------------------------------------------------------

@pytest.mark.parametrize("sweep", ["linear", "logarithmic"])
def test_chirp_instantaneous_frequency_follows_the_sweep_law(sweep):
    comp = load("excitation", signal="chirp", sweep=sweep)
    f0, f1, T = 0.5, 20.0, 8.0
    P = dict(f0=f0, f1=f1, duration=T)
    # the frequency from successive zero crossings: half a period apart
    t = np.arange(0, T, 1e-5)
    s = outputs(comp, t, **P)[:, 0]
    i = np.nonzero(np.signbit(s[1:]) != np.signbit(s[:-1]))[0]
    zc = t[i] - s[i] * (t[i + 1] - t[i]) / (s[i + 1] - s[i])   # linear interpolation
    zc = zc[zc > 1e-4]
    mid, f_meas = (zc[1:] + zc[:-1]) / 2, 0.5 / np.diff(zc)  # half a period between crossings
    law = f0 + (f1 - f0) * mid / T if sweep == "linear" else f0 * (f1 / f0) ** (mid / T)
    assert len(mid) > 50
    # a crossing pair gives the mean frequency over it, off the midpoint value by
    # (d ln f/dt)^2 dt^2 / 24 <= 3.2e-3 for the log sweep's first half periods
    assert np.max(np.abs(f_meas / law - 1)) < 4e-3
    # and the other law is far off: the test tells the two apart
    other = f0 * (f1 / f0) ** (mid / T) if sweep == "linear" else f0 + (f1 - f0) * mid / T
    assert np.max(np.abs(f_meas / other - 1)) > 0.3


@pytest.mark.parametrize("sweep", ["linear", "logarithmic"])
def test_chirp_phase_derivative_is_the_instantaneous_frequency(sweep):
    comp = load("excitation", signal="chirp", sweep=sweep, channels=2)
    t = ca.SX.sym("t")
    p = comp.default_parameters()
    y = comp.output(t, ca.SX(0, 1), ca.SX(0, 1), p)[0]
    f0, f1, T = p[3], p[4], p[5]
    # y = a sin(phase): phase' from y' and y'' is not unique, but at the crests (y = +-a)
    # y'' = -a phase'^2 exactly; check phase' at those instants from y''
    ddy = ca.Function("ddy", [t], [ca.jacobian(ca.jacobian(y, t), t)])
    ts = np.arange(0.0, T, 1e-4)
    vals = outputs(comp, ts)[:, 0]
    crests = ts[1:-1][(np.abs(vals[1:-1]) > np.abs(vals[:-2])) & (np.abs(vals[1:-1]) > np.abs(vals[2:]))]
    crests = crests[crests > 0.5]
    for tc in crests[::7]:
        w = math.sqrt(abs(float(ddy(tc))))  # |phase'| at a crest (phase'' term vanishes)
        f = f0 + (f1 - f0) * tc / T if sweep == "linear" else f0 * (f1 / f0) ** (tc / T)
        assert abs(w / (2 * math.pi * f) - 1) < 0.05, tc


def test_chirp_is_the_offset_outside_its_window_and_scaled_by_amplitude():
    comp = load("excitation", signal="chirp")
    t = np.arange(0, 12, H)
    y = outputs(comp, t, amplitude=2.5, offset=0.3, start=1.0, duration=10.0)[:, 0]
    assert np.all(y[t < 1.0 - 1e-12] == 0.3) and np.all(y[t >= 11.0 - 1e-12] == 0.3)
    inside = (t > 1.0) & (t < 11.0)
    assert abs(np.max(y[inside]) - 2.8) < 1e-3 and abs(np.min(y[inside]) + 2.2) < 1e-3


# -- prbs ----------------------------------------------------------------------------------

@pytest.mark.parametrize("order", sorted(PRBS_TAPS))
def test_prbs_tables_are_maximum_length_balanced_with_two_valued_autocorrelation(order):
    n = 2**order - 1
    b = np.array(prbs_bits(order, 1))
    s = 2.0 * b - 1.0
    assert len(s) == n and s.sum() == 1.0               # one more +1 than -1
    # the register visits every nonzero state: all n windows of `order` bits differ
    windows = {tuple(np.roll(b, -k)[:order]) for k in range(n)}
    assert len(windows) == n
    if order <= 12:
        r = np.array([np.dot(s, np.roll(s, k)) for k in range(n)])
        assert r[0] == n and np.all(r[1:] == -1.0)     # two-valued: n at lag 0, -1 elsewhere


def test_prbs_component_has_period_2n_minus_1_bits_and_plays_the_table():
    order, bit = 7, 0.004
    n = 2**order - 1
    comp = load("excitation", signal="prbs", order=order, seed=5)
    t = np.arange(0, 2 * n * bit, H)
    y = outputs(comp, t, amplitude=1.5, offset=0.25, bit_period=bit)[:, 0]
    assert set(np.unique(y)) == {0.25 - 1.5, 0.25 + 1.5}
    per_bit = int(round(bit / H))
    bits = y[::per_bit]
    assert np.array_equal(np.repeat(bits, per_bit)[: len(y)], y)           # held over each bit
    assert np.array_equal(bits[:n], bits[n: 2 * n])                          # period n bits
    assert not any(np.array_equal(bits[:n], np.roll(bits[:n], k)) for k in range(1, n))
    assert np.array_equal(bits[:n] > 0.25, np.array(prbs_bits(order, 5), dtype=bool))


def test_prbs_seeds_shift_the_sequence_and_channels_are_uncorrelated():
    order = 9
    n = 2**order - 1
    a, b = (2.0 * np.array(prbs_bits(order, seed)) - 1 for seed in (1, 300))
    lags = [k for k in range(n) if np.array_equal(np.roll(a, -k), b)]
    assert len(lags) == 1 and lags[0] != 0                                   # a pure shift
    comp = load("excitation", signal="prbs", order=order, channels=3, seed=1)
    y = outputs(comp, (np.arange(n) + 0.5) * 0.01, bit_period=0.01)          # one sample a bit
    assert np.array_equal(y[:, 0], a)
    c = y.T @ y / n
    assert np.allclose(np.diag(c), 1.0)
    assert np.max(np.abs(c - np.diag(np.diag(c)))) <= 1.0 / n + 1e-15        # -1/n: uncorrelated


def test_prbs_switches_on_the_bit_boundaries_of_the_master_clock():
    comp = load("excitation", signal="prbs", order=5, seed=3)
    bit, steps = 0.003, 4 * 31 * 3  # four periods of 31 bits, 3 steps a bit
    k = np.arange(steps)
    y = outputs(comp, k * H, bit_period=bit)[:, 0]  # the master's clock: t = k h
    expect = np.tile(np.repeat(2.0 * np.array(prbs_bits(5, 3)) - 1, 3), 4)
    assert np.array_equal(y, expect)
    # without the 1 ns slack some switches would come a step late (the rounding is real)
    assert any(math.floor(k * H / bit) != k // 3 for k in range(steps))  # k = 147: 0.147 / 0.003 < 49
    assert SLACK < H * 1e-3


# -- multisine -----------------------------------------------------------------------------

@pytest.mark.parametrize("channels", [1, 2])
def test_multisine_spectrum_has_equal_power_at_its_harmonics_only(channels):
    comp = load("excitation", signal="multisine", harmonics=[3, 30], channels=channels)
    f_base = 0.5
    n = int(round(1 / (f_base * H)))  # one period
    y = outputs(comp, np.arange(n) * H, f_base=f_base, amplitude=2.0)
    seen = set()
    for c in range(channels):
        spec = np.abs(np.fft.rfft(y[:, c])) * 2 / n
        ks = list(range(3 + c, 31, channels))
        assert not seen & set(ks)
        seen |= set(ks)
        others = np.delete(spec, ks)
        assert np.allclose(spec[ks], 2.0 / math.sqrt(len(ks)), rtol=1e-9)  # rms = 2 / sqrt 2
        assert np.max(others) < 1e-9
        assert abs(np.sqrt(np.mean(y[:, c] ** 2)) - 2.0 / math.sqrt(2)) < 1e-9
    assert seen == set(range(3, 31))


def test_schroeder_phases_give_a_lower_crest_factor_than_zero_phases():
    comp = load("excitation", signal="multisine", harmonics=[1, 40])
    n = 20000
    t = np.arange(n) / n  # one period at f_base = 1 Hz
    y = outputs(comp, t, f_base=1.0)[:, 0]
    crest = np.max(np.abs(y)) / np.sqrt(np.mean(y**2))
    zero = np.sum([np.cos(2 * np.pi * k * t) for k in range(1, 41)], axis=0)
    crest_zero = np.max(np.abs(zero)) / np.sqrt(np.mean(zero**2))
    assert abs(crest_zero - math.sqrt(80)) < 1e-6                       # sqrt(2 N)
    assert crest < 2.0 < crest_zero                                     # Schroeder: near sqrt 2
    assert schroeder_phases(3) == [0.0, -2 * math.pi / 3, -2 * math.pi]


# -- steps ---------------------------------------------------------------------------------

def test_steps_hit_their_levels_at_the_given_times():
    comp = load("excitation", signal="steps", channels=2, levels=[1.0, [2.0, -2.0], 0.5],
                durations=[0.1, 0.2, 0.3])
    k = np.arange(1000)
    y = outputs(comp, k * H, offset=0.25, start=0.2)
    # start 0.2: switches at 0.2, 0.3, 0.5 (0.1 + 0.2 rounds above 0.3 in binary), 0.8
    edges = {200: (1.25, 1.25), 300: (2.25, -1.75), 500: (0.75, 0.75), 800: (0.25, 0.25)}
    prev = (0.25, 0.25)
    for j, level in sorted(edges.items()):
        assert tuple(y[j]) == level and tuple(y[j - 1]) == prev, j
        prev = level
    assert np.all(y[:200] == 0.25) and np.all(y[800:] == 0.25)
    assert len({tuple(r) for r in y}) == 4


# -- options and status --------------------------------------------------------------------

@pytest.mark.parametrize("options, words", [
    ({"signal": "noise"}, "option 'signal' must be one of chirp, prbs, multisine, steps"),
    ({"signal": "chirp", "order": 7}, "option 'order' applies to signal prbs only"),
    ({"signal": "chirp", "sweep": "cubic"}, "option 'sweep' must be one of linear, logarithmic"),
    ({"signal": "prbs", "order": 17}, "option 'order' must be an integer in 2..16"),
    ({"signal": "prbs", "order": 4, "seed": 16}, "option 'seed' must be an integer in 1..15"),
    ({"signal": "prbs", "seed": 0}, "option 'seed' must be an integer in 1..1023"),
    ({"signal": "multisine", "harmonics": [5, 2]}, "option 'harmonics' must be"),
    ({"signal": "multisine", "harmonics": [1, 2], "channels": 3}, "fewer harmonics than the 3 channels"),
    ({"signal": "steps"}, "signal steps needs option 'levels'"),
    ({"signal": "steps", "levels": [1, 2], "durations": [1]}, "differ in length"),
    ({"signal": "steps", "levels": [1, [2]], "durations": [1, 1], "channels": 2}, "option 'levels' entry 1"),
    ({"signal": "steps", "levels": [1], "durations": [0]}, "option 'durations' entry 0"),
    ({"channels": 0}, "option 'channels' must be a positive integer"),
    ({"amplitude": 1}, "unknown option(s) amplitude"),
])
def test_bad_options_give_one_line_naming_the_option(options, words):
    with pytest.raises(ExcitationOptionsError) as info:
        load("excitation", **options)
    message = str(info.value)
    assert words in message and "\n" not in message and "excitation" in message


def test_parameters_are_the_signal_kinds_own_and_carry_the_unit():
    comp = load("excitation", signal="chirp", unit="V", channels=2)
    assert comp.names("parameters") == ("amplitude", "offset", "start", "f0", "f1", "duration")
    assert comp.names("outputs") == ("u1", "u2") and comp.inputs == () and comp.states == ()
    assert {v.unit for v in comp.outputs} == {"V"} and comp.parameters[0].unit == "V"
    assert load("excitation").names("parameters") == ("amplitude", "offset", "start", "bit_period")


@pytest.mark.parametrize("options, bad", [
    ({"signal": "prbs"}, {"bit_period": 0.0}),
    ({"signal": "multisine"}, {"f_base": -1.0}),
    ({"signal": "chirp"}, {"duration": 0.0}),
    ({"signal": "chirp", "sweep": "logarithmic"}, {"f0": 0.0}),
])
def test_status_flags_parameters_outside_their_domain(options, bad):
    comp = load("excitation", **options)
    assert status(comp) == 0
    assert status(comp, **bad) == 2 and "must be > 0" in comp.status_messages[1]
    assert status(comp, amplitude=math.nan) == 1


def test_log_chirp_with_equal_frequencies_is_a_sine():
    comp = load("excitation", signal="chirp", sweep="logarithmic")
    t = np.arange(0, 2, H)
    y = outputs(comp, t, f0=3.0, f1=3.0, duration=5.0)[:, 0]
    assert np.max(np.abs(y - np.sin(2 * np.pi * 3.0 * t))) < 1e-12
