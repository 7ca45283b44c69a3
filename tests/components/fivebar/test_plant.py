"""The plant Component and its parameters: names, orders, units, options, catalog."""

import dataclasses

import numpy as np
import pytest

from cosim.components import load
from cosim.components import fivebar as fb
from cosim.components.fivebar.parameters import ParameterSymbols

NAMES = ("L1 L2 L3 L4 L5 m1 m2 m3 m4 lc1 lc2 lc3 lc4 J1 J2 J3 J4 delta1 delta2 delta3 delta4 "
         "Lm1 Lm2 g mode q1_0 q2_0 dq1_0 dq2_0").split()


def test_parameter_names_order_defaults_and_sources():
    assert fb.PARAMETER_NAMES == tuple(NAMES) == ParameterSymbols._fields
    p = fb.FiveBarParameters()
    v = p.vector()
    assert len(v) == fb.NP == 29
    assert v[:5] == [0.127] * 5 and v[5:9] == [0.065] * 4 and v[21:23] == [1.0, 1.0]
    assert p.lc3 == pytest.approx(0.127 / 2) and p.J2 == pytest.approx(0.065 * 0.127**2 / 12)
    assert p.delta1 == 0.0 and p.g == 9.81 and p.mode == 1
    assert fb.FiveBarParameters.from_vector(v) == p
    assert fb.PARAMETER_UNITS["J1"] == "kg.m2" and fb.PARAMETER_UNITS["Lm2"] == "N.m.s/rad"
    assert "Table I" in p.source("L1") and "uniform rod" in p.source("lc1")
    paper = fb.FiveBarParameters.paper_delta()
    assert (paper.delta1, paper.delta4) == (1.0, 1.0) and paper.L1 == p.L1
    with pytest.raises(dataclasses.FrozenInstanceError):
        p.L1 = 1.0


def test_unknown_or_invalid_parameters_are_refused():
    with pytest.raises(fb.ParameterError, match="'Lm3'"):
        fb.FiveBarParameters.from_mapping({"Lm3": 1.0})
    with pytest.raises(fb.ParameterError, match="'L2'"):
        fb.FiveBarParameters(L2=-0.1)
    with pytest.raises(fb.ParameterError, match="component 'fivebar': unknown option"):
        fb.component(substep=3)
    assert fb.FiveBarParameters.from_mapping({"mode": -1.0}).mode == -1


def test_component_interface_names_and_orders():
    comp = load("fivebar")
    assert comp.names("parameters") == tuple(NAMES)
    assert comp.names("inputs") == ("tau1", "tau2", "tau_d1", "tau_d2")
    assert comp.names("outputs") == ("q1", "q2", "q3", "q4", "dq1", "dq2", "x", "y")
    assert comp.names("states") == ("q1", "q2", "dq1", "dq2")
    assert comp.is_continuous and comp.max_step == 1e-3
    assert comp.parameters[NAMES.index("mode")].type == "Integer"
    assert comp.default_parameters() == fb.FiveBarParameters().vector()


def test_component_outputs_and_initial_state_follow_the_model():
    comp = fb.component(parameters={"delta2": 0.4, "q1_0": 1.7, "dq2_0": 0.1})
    pv = comp.default_parameters()
    x0 = np.array(comp.initial_state(pv)).ravel()
    assert list(x0) == [1.7, 1.35, 0.0, 0.1]
    model = fb.model()
    y = np.array(comp.output(0.0, x0, [0.0] * 4, pv)).ravel()
    assert np.array_equal(y[[0, 1, 4, 5]], x0)
    assert np.allclose(y[2:4], np.array(model.closure(x0[:2], pv)).ravel(), rtol=0, atol=1e-15)
    assert np.allclose(y[6:], np.array(model.forward_kinematics(x0[:2], pv)).ravel(), atol=1e-15)
    # disturbance torques add to the motor torques at the same joints
    x = [1.8, 1.35, 0.2, -0.1]
    a = np.array(comp.derivative(0.0, x, [0.03, 0.01, 0.02, -0.04], pv))
    b = np.array(comp.derivative(0.0, x, [0.05, -0.03, 0.0, 0.0], pv))
    assert np.allclose(a, b, rtol=1e-15, atol=1e-15)
