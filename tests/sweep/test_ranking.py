"""Places, win rates and paired differences from constructed rows."""

import math

import numpy as np
import pytest

from cosim.sweep.ranking import baseline_of, matched, paired_differences, rankings

VALUES = {  # sample -> variant -> metric value; closer to zero is better
    0: {"a": 1.0, "b": 2.0, "c": 3.0},
    1: {"a": 2.0, "b": 1.0, "c": 3.0},
    2: {"a": 1.0, "b": 2.0, "c": 3.0},
    3: {"a": -0.5, "b": 2.0, "c": 0.7},  # a signed value: |-0.5| is best
    4: {"a": 1.0, "b": 1.0, "c": 3.0},  # a tie shares the better place
}


def _rows(values=VALUES, failed=()):
    return [{"variant": v, "sample": s, "status": "failed" if (s, v) in failed else "ok",
             "m": math.nan if (s, v) in failed else x} for s, by in values.items() for v, x in by.items()]


def test_win_rates_and_rank_frequencies():
    r = rankings(_rows(), ["a", "b", "c"], ["m"])["m"]
    assert r.samples == 5
    assert r.counts.tolist() == [[4, 1, 0], [2, 2, 1], [0, 1, 4]]
    assert r.win_rates == {"a": 0.8, "b": 0.4, "c": 0.0}
    assert r.mean_ranks == pytest.approx({"a": 1.2, "b": 1.8, "c": 2.8})
    assert r.order() == ("a", "b", "c")
    assert r.modal_order == ("a", "b", "c") and r.modal_count == 3 and r.order_share(("a", "b", "c")) == 0.6
    assert r.orders[("b", "a", "c")] == 1 and r.orders[("a", "c", "b")] == 1


def test_a_sample_with_a_failed_run_leaves_the_places_and_only_its_pairs():
    rows = _rows(failed={(1, "c")})
    r = rankings(rows, ["a", "b", "c"], ["m"])["m"]
    assert r.samples == 4 and r.counts[0].tolist() == [4, 0, 0]
    samples, values = matched(rows, ("b", "a"), "m")
    assert samples == [0, 1, 2, 3, 4] and values.shape == (5, 2)


def test_paired_differences_are_exact_per_sample():
    rows = _rows(failed={(2, "b")})
    d = paired_differences(rows, ["a", "b", "c"], ["m"], baseline_of(["a", "b", "c"], None))["m"]
    assert set(d) == {"b", "c"} and d["b"].baseline == "a"
    assert d["b"].differences.tolist() == [1.0, -1.0, 2.5, 0.0]  # samples 0, 1, 3, 4
    assert d["c"].differences.tolist() == [2.0, 1.0, 2.0, 1.2, 2.0]
    assert d["b"].better == 0.25  # sample 1 only
    assert d["c"].relative == pytest.approx(np.median([2.0, 0.5, 2.0, 0.4, 2.0]))  # of |values|
    assert paired_differences(rows, ["a", "b"], ["m"], "b")["m"]["a"].differences.tolist() == [-1.0, 1.0, -2.5, 0.0]
