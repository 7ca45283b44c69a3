"""Reducers on short sequences, computed by hand."""

import numpy as np
import pytest

from cosim.signals import REDUCERS, reduce, reduced_unit

T = np.array([0.0, 1.0, 2.0, 4.0])
Y = np.array([1.0, -3.0, 2.0, 2.0])


BY_HAND = [
    ("mean", 0.5), ("mean_abs", 2.0), ("mean_square", 4.5), ("rms", 4.5 ** 0.5),
    ("std", (np.mean((Y - 0.5) ** 2)) ** 0.5), ("max", 2.0), ("min", -3.0), ("max_abs", 3.0),
    ("integral", 0.5 * (1 - 3) * 1 + 0.5 * (-3 + 2) * 1 + 2.0 * 2), ("total_variation", 4 + 5 + 0),
    ("total_variation_rate", 9 / 4), ("final", 2.0),
]


@pytest.mark.parametrize("name, value", BY_HAND)
def test_by_hand(name, value):
    assert reduce(name, T, Y) == pytest.approx(value, rel=1e-15)


def test_every_reducer_is_covered_and_one_sample_works():
    assert {"mean", "mean_abs", "mean_square", "rms", "std", "max", "min", "max_abs", "integral",
            "total_variation", "total_variation_rate", "final"} <= set(REDUCERS)
    assert sorted(name for name, _ in BY_HAND) == sorted(REDUCERS)  # a new reducer: add its case
    for name in REDUCERS:
        assert np.isfinite(reduce(name, np.array([0.0]), np.array([2.0])))
    with pytest.raises(ValueError, match="unknown reducer 'median'"):
        reduce("median", T, Y)


def test_units():
    assert [reduced_unit(n, "rad") for n in ("mean", "mean_square", "integral", "total_variation_rate")] == [
        "rad", "rad^2", "rad.s", "rad/s"]
    assert reduced_unit("integral", "") == "s"
