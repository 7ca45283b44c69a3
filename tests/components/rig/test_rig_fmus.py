"""Each rig component's FMU, stepped by fmpy, reproduces the in-process component."""

import math

import numpy as np
import pytest
from fmpy.validation import validate_fmu
from fmu_stepping import in_process, through_fmu

from cosim.components import encoder, srv02, voltage

H = 1e-3
RNG = np.random.default_rng(2024)
T = np.arange(1500) * H


def _srv02_inputs():  # voltages past the board range, rates through zero
    return np.column_stack([12 * np.sin(2 * math.pi * T), RNG.uniform(-4, 4, T.size),
                            20 * np.cos(3 * math.pi * T), RNG.uniform(-0.2, 0.2, T.size)])


def _voltage_inputs():
    return np.column_stack([1.6 * np.sin(2 * math.pi * T), RNG.uniform(-1, 1, T.size)])


def _encoder_inputs():  # a slow swing plus sub-count noise: many count changes
    return np.column_stack([1.9 + 0.3 * np.sin(2 * math.pi * T) + RNG.normal(0, 2e-4, T.size),
                            1.2 - 0.2 * np.sin(5 * T)])


CASES = {
    "srv02": (srv02, _srv02_inputs, {}),
    "voltage": (voltage, _voltage_inputs, {}),
    "encoder": (encoder, _encoder_inputs, {"q1_0": 1.9, "q2_0": 1.2}),
}


@pytest.mark.needs_cc
@pytest.mark.parametrize("name", list(CASES))
def test_fmu_reproduces_in_process_component(name, catalog_fmu):
    module, inputs, parameters = CASES[name]
    comp = module.component()
    path = catalog_fmu(name)  # the catalog's FMU, built once per session (conftest.py)
    assert validate_fmu(str(path)) == []
    u_seq = inputs()
    y_ref, x_ref = in_process(comp, u_seq, H, parameters)
    y_fmu, x_fmu = through_fmu(path, comp, u_seq, H, parameters)
    assert np.max(np.abs(y_fmu - y_ref) / np.maximum(1.0, np.abs(y_ref))) <= 1e-12
    assert np.max(np.abs(x_fmu - x_ref) / np.maximum(1.0, np.abs(x_ref)), initial=0.0) <= 1e-12
    assert np.ptp(y_ref, axis=0).min() > 0  # every output moved
