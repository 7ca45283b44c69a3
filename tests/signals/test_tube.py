"""The tolerance tube: its bounds against a brute-force envelope, time shifts, excursions."""

import numpy as np
import pytest

from cosim.errors import CosimError
from cosim.signals.tube import Tolerance, TubeError, UNIT_TOLERANCES, check_tube, default_tolerance, tube_bounds


def _brute_bounds(bt, bv, t, tol):
    """The definition: the piecewise-linear baseline sampled densely over [t-dt, t+dt]."""
    lo, hi = [], []
    for ti in t:
        s = np.concatenate([np.linspace(ti - tol.time, ti + tol.time, 2001), bt[(bt >= ti - tol.time) & (bt <= ti + tol.time)]])
        b = np.interp(s, bt, bv)
        lo.append(np.min(b - tol.abs - tol.rel * np.abs(b)))
        hi.append(np.max(b + tol.abs + tol.rel * np.abs(b)))
    return np.array(lo), np.array(hi)


@pytest.mark.parametrize("dt", [0.0, 0.003, 0.05, 0.4])
def test_bounds_equal_the_envelope_of_the_piecewise_linear_baseline(dt):
    rng = np.random.default_rng(7)
    bt = np.cumsum(rng.uniform(0.001, 0.02, 300))
    bv = np.cumsum(rng.normal(0, 0.1, 300))  # crosses zero: the |b| kink of the relative part
    t = np.sort(rng.uniform(bt[0], bt[-1], 150))
    tol = Tolerance(abs=1e-3, rel=0.05, time=dt)
    lo, hi = tube_bounds(bt, bv, t, tol)
    blo, bhi = _brute_bounds(bt, bv, t, tol)
    np.testing.assert_allclose(lo, blo, rtol=0, atol=1e-12)
    np.testing.assert_allclose(hi, bhi, rtol=0, atol=1e-12)


def test_a_time_shift_fails_without_time_tolerance_and_passes_with_it():
    t = np.arange(0, 2.0005, 0.001)
    base = np.sin(2 * np.pi * t)
    shifted = np.sin(2 * np.pi * (t - 0.005))  # lags 5 ms
    tight = Tolerance(abs=1e-3, rel=0.0, time=0.0)
    t, shifted = t[10:], shifted[10:]  # from 10 ms: a lead/lag window never leaves the baseline
    r = check_tube("x", t, shifted, np.arange(0, 2.0005, 0.001), base, tight)
    assert not r.passed
    # |d| = 2 sin(pi f dt) |cos(...)| ~ 0.0314 |cos|: beyond 1e-3 from the first point (cos ~ 1)
    assert r.first_failure == 0.01
    assert r.max_excursion == pytest.approx(2 * np.sin(np.pi * 0.005) - 1e-3, rel=1e-3)
    assert abs(np.cos(2 * np.pi * (r.at - 0.0025))) == pytest.approx(1.0, abs=1e-4)  # steepest slope
    bt = np.arange(0, 2.0005, 0.001)
    assert check_tube("x", t, shifted, bt, base, tight.replace(time=0.0051)).passed
    assert not check_tube("x", t, shifted, bt, base, tight.replace(time=0.0045)).passed


def test_a_local_oscillation_is_named_with_its_start_and_peak():
    t = np.arange(0, 5.0005, 0.001)
    base = 0.1 * t
    wobble = np.where((t >= 2.0) & (t < 2.2), 0.01 * np.sin(2 * np.pi * 50 * (t - 2.0)), 0.0)  # mean 0
    r = check_tube("plant.q1", t, base + wobble, t, base, Tolerance(abs=1e-3, rel=1e-3, time=0.002))
    assert not r.passed and 2.0 <= r.first_failure < 2.01 and 2.0 < r.at < 2.2
    assert abs(np.mean(wobble)) < 1e-12  # averages out
    assert "plant.q1: out of tolerance from t=2.00" in r.message("s / v")


def test_run_compared_at_times_between_baseline_samples_is_linear():
    bt = np.array([0.0, 1.0, 2.0])
    bv = np.array([0.0, 1.0, 0.0])
    r = check_tube("y", [0.5, 1.5], [0.5, 0.5], bt, bv, Tolerance(abs=1e-12))
    assert r.passed and r.max_error == 0.0
    r = check_tube("y", [0.5, 1.5], [0.5, 0.6], bt, bv, Tolerance(abs=0.05))
    assert not r.passed and r.first_failure == 1.5 and r.max_excursion == pytest.approx(0.05)


def test_nan_in_the_run_fails():
    t = np.arange(5.0)
    y = t.copy()
    y[3] = np.nan
    r = check_tube("y", t, y, t, t, Tolerance(abs=1.0))
    assert not r.passed and r.first_failure == 3.0 and r.max_excursion == np.inf


@pytest.mark.parametrize("kwargs, message", [
    ({"abs": -1.0}, "tolerance abs: expected a finite number >= 0, got -1.0"),
    ({"rel": 1.0}, "tolerance rel: expected a fraction below 1, got 1.0"),
    ({"time": float("nan")}, "tolerance time: expected a finite number >= 0, got nan"),
])
def test_bad_tolerances_are_one_line(kwargs, message):
    with pytest.raises(TubeError, match=message) as err:
        Tolerance(**kwargs)
    assert isinstance(err.value, (CosimError, ValueError))


def test_unit_defaults_differ_by_unit_and_fall_back():
    assert default_tolerance("rad") != default_tolerance("N.m")
    assert default_tolerance("furlong") == UNIT_TOLERANCES[""]
