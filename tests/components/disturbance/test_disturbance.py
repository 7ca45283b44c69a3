"""disturbance: the paper's L(x, t) as torques, zero before the onset, feedthrough declared."""

import math

import numpy as np
import pytest

from cosim.components import load
from cosim.components.disturbance import DisturbanceOptionsError
from cosim.master import InProcessUnit


def _tau(c, t, q, **changes):
    p = {v.name: v.start for v in c.parameters} | changes
    return np.array(c.output(t, [], q, [p[v.name] for v in c.parameters])).ravel()


def test_zero_before_onset_and_the_paper_formula_after():
    c = load("disturbance")
    assert np.all(_tau(c, 3.999, [0.5, 1.0]) == 0.0)
    for t, q in ((4.0, [0.5, 1.0]), (5.3, [-0.5, 1.0]), (7.1, [0.0, 2.0])):
        s = np.sign(q[0] * q[1])
        t_l = [0.05 * math.cos(t) * s, -0.01 * math.sin(t)]
        f_l = [0.01 * math.cos(t), -0.05 * math.cos(t) * s]
        assert np.allclose(_tau(c, t, q), np.add(t_l, f_l), atol=1e-15, rtol=0)


def test_parameters_scale_and_move_the_onset():
    c = load("disturbance")
    q = [0.4, 1.3]
    assert np.allclose(_tau(c, 5.0, q, gain=2.0), 2 * _tau(c, 5.0, q), atol=1e-16)
    assert np.all(_tau(c, 5.0, q, t_on=6.0) == 0.0)
    assert np.all(_tau(c, 5.0, q, gain=0.0) == 0.0)


def test_feedthrough_from_q_is_declared():
    deps = InProcessUnit(load("disturbance"), "d").output_dependencies
    assert deps == {"tau_d1": ("q1", "q2"), "tau_d2": ("q1", "q2")}


def test_no_options():
    with pytest.raises(DisturbanceOptionsError, match="unknown option"):
        load("disturbance", amplitude=1)


def test_status_flags_each_non_finite_input_and_no_large_finite_one():
    c = load("disturbance")
    p = c.default_parameters()
    assert int(c.status(5.0, [], [1e308, 1e308], p)) == 0  # |q1| + |q2| would overflow
    for bad in ([math.nan, 0.5], [0.5, math.inf], [-math.inf, 0.5]):
        assert int(c.status(5.0, [], bad, p)) == 1
    assert c.status_messages[0] == "non-finite input q1 or q2"


def test_functions_are_named_after_the_component():
    c = load("disturbance")
    for slot in ("initial_state", "step", "output", "status"):
        assert getattr(c, slot).name() == f"disturbance_{slot}"
