"""Components with zero inputs, states, outputs or parameters (as the pd controller has no
state and the reference no inputs): each FMU validates, steps like the in-process
substep loop, round-trips its FMU state, and answers calls on the empty groups."""

import math

import numpy as np
import pytest
from fmpy.validation import validate_fmu

from cosim.component import substep_times
from cosim.build import build_fmu

from fmu_toys import EDGE_CASES, edge_case

pytestmark = pytest.mark.needs_cc


@pytest.fixture(scope="module")
def edge_fmus(tmp_path_factory):
    out = tmp_path_factory.mktemp("edge")
    return {n: build_fmu(edge_case(n, *EDGE_CASES[n]), out) for n in EDGE_CASES}


@pytest.mark.parametrize("name", sorted(EDGE_CASES))
def test_edge_case_fmu_matches_in_process(open_fmu, edge_fmus, name):
    c = edge_case(name, *EDGE_CASES[name])
    assert validate_fmu(str(edge_fmus[name])) == []
    fmu, log, vr = open_fmu(edge_fmus[name])
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    p = c.default_parameters()
    x = c.initial_state(p)
    watched = [v.name for v in c.outputs] + [v.name for v in c.states]
    h = 0.025  # three substeps of at most 10 ms
    rows = []
    for k in range(20):
        u = [math.sin(k + j) for j in range(c.nu)]
        if k == 10:
            state = fmu.getFMUstate()
            blob = fmu.serializeFMUstate(state)
        fmu.setReal([vr[v.name] for v in c.inputs], u)
        fmu.doStep(k * h, h)
        for ts, hs in substep_times(k * h, h, c.max_step):
            x = c.step(ts, x, u, p, hs)
        expected = (list(np.array(c.output((k + 1) * h, x, u, p)).ravel())
                    + list(np.array(x).ravel()))
        rows.append(fmu.getReal([vr[n] for n in watched]))
        assert np.max(np.abs(np.array(rows[-1]) - expected), initial=0.0) <= 1e-14
    # back to t = 0.25 from the serialized bytes: the next step is the same again
    restored = fmu.deSerializeFMUstate(blob)
    fmu.setFMUstate(restored)
    assert fmu.getRealStatus(2) == 10 * h  # fmi2LastSuccessfulTime
    fmu.setReal([vr[v.name] for v in c.inputs], [math.sin(10 + j) for j in range(c.nu)])
    fmu.doStep(10 * h, h)
    assert fmu.getReal([vr[n] for n in watched]) == rows[10]
    fmu.freeFMUstate(state)
    fmu.freeFMUstate(restored)
    # the empty groups: nothing to get or set, no seed
    assert fmu.getReal([]) == [] and fmu.getDirectionalDerivative([], [], []) == []
    assert not any(status == 3 for status, _ in log)
