"""The in-process backend's finiteness checks (as the generic FMI wrapper makes them)."""

import casadi as ca
import numpy as np
import pytest

from cosim.component import Component, Variable
from cosim.master import InProcessUnit, UnitError


def _scale() -> Component:
    """x_next = g x per substep from x0 = (x1_0, x2_0); outputs the state."""
    t, h = ca.SX.sym("t"), ca.SX.sym("h")
    x, u, p = ca.SX.sym("x", 2), ca.SX.sym("u", 0), ca.SX.sym("p", 3)
    n = ["t", "x", "u", "p"]
    return Component(
        name="scale",
        description="geometric growth",
        inputs=(),
        outputs=(Variable("x1"), Variable("x2")),
        parameters=(Variable("x1_0", 1.0), Variable("x2_0", 1.0), Variable("g", 1.0)),
        states=(Variable("x1"), Variable("x2")),
        initial_state=ca.Function("initial_state", [p], [p[0:2]]),
        step=ca.Function("step", [t, x, u, p, h], [p[2] * x], n + ["h"], ["x_next"]),
        output=ca.Function("output", [t, x, u, p], [x], n, ["y"]),
        status=ca.Function("status", [t, x, u, p], [ca.SX(0)], n, ["code"]),
        status_messages=(),
        max_step=0.05,  # two substeps per step of 0.1 s
    )


def _unit(**start) -> InProcessUnit:
    unit = InProcessUnit(_scale())
    unit.instantiate(0.0, 1.0)
    unit.set_start(start)
    return unit


def test_large_finite_state_is_finite():
    # |x1| + |x2| overflows to inf; each entry is finite, so the step succeeds.
    unit = _unit(x1_0=1e308, x2_0=1e308)
    unit.initialize()
    port = unit.bind([], ["x1", "x2"], 0.1)
    assert port.step(0.0, 0.1) == 0
    port.pull()
    assert port.outputs.tolist() == [1e308, 1e308]


def test_state_overflowing_fails_the_step():
    unit = _unit(x1_0=1.0, x2_0=1e300, g=1e5)
    unit.initialize()
    port = unit.bind([], ["x1", "x2"], 0.1)
    assert port.step(0.0, 0.1) == 3  # fmi2Error
    # 1e300 * 1e5 is finite, * 1e5 again is not: the second substep, ending at 0.1 s.
    assert unit.last_message() == "state is not finite (at t = 0.1 s)"


@pytest.mark.parametrize("bad", [np.inf, -np.inf, np.nan])
def test_non_finite_initial_state_is_refused(bad):
    unit = _unit(x2_0=bad)
    with pytest.raises(UnitError, match=r"^scale: initialisation failed at t = 0 s: initial "
                                        r"state x2 is not finite with the parameters set$"):
        unit.initialize()
