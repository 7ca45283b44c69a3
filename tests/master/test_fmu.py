"""FMU backend: the master against hand-written fmpy loops on the project's FMUs, and the
FMU backend against the in-process backend (both to 1e-12)."""

import numpy as np
import pytest
import toys
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

from cosim import components
from cosim.master import (
    Endpoint as E,
    Experiment,
    FmuLoadError,
    FmuUnit,
    InProcessUnit,
    Link,
    UnitInterface,
    build_schedule,
    simulate,
)

pytestmark = pytest.mark.needs_cc

NAMES = ("reference", "plant", "disturbance", "controller")
KINDS = {"reference": "reference", "plant": "fivebar", "disturbance": "disturbance",
         "controller": "cmac_sd"}
LINKS = (
    [Link(E("plant", v), E("controller", v)) for v in ("q1", "q2", "dq1", "dq2")]
    + [Link(E("reference", v), E("controller", v))
       for v in ("q1_ref", "q2_ref", "dq1_ref", "dq2_ref", "ddq1_ref", "ddq2_ref")]
    + [Link(E("controller", v), E("plant", v)) for v in ("tau1", "tau2")]
    + [Link(E("plant", v), E("disturbance", v)) for v in ("q1", "q2")]
    + [Link(E("disturbance", v), E("plant", v)) for v in ("tau_d1", "tau_d2")]
)
RECORD = [E("plant", "q1"), E("plant", "q2"), E("plant", "dq1"), E("controller", "tau1"),
          E("controller", "tau2"), E("disturbance", "tau_d1"), E("reference", "q2_ref")]
START = {"plant": {"q1_0": 1.95, "q2_0": 1.19}, "disturbance": {"t_on": 0.1}}
H, N = 1e-3, 300


@pytest.fixture(scope="module")
def fmu_paths():
    from cosim.build import build_fmu

    return {n: build_fmu(components.load(KINDS[n])) for n in NAMES}


def _master(units, algorithm):
    s = build_schedule([UnitInterface.of(u) for u in units], LINKS, algorithm, RECORD)
    assert s.order_names() == NAMES  # reference, plant (no feedthrough), then the others
    return simulate(units, s, Experiment(0.0, H, N), [START.get(u.name, {}) for u in units])


def _hand_fmpy(paths, algorithm):
    """A plain fmpy loop with FMU2Slave's methods: order reference, plant, disturbance,
    controller; Gauss-Seidel or Jacobi."""
    slaves, vr = {}, {}
    for n in NAMES:
        md = read_model_description(str(paths[n]))
        s = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(paths[n])),
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName=n)
        s.instantiate()
        s.setupExperiment(startTime=0.0, stopTime=N * H)
        vr[n] = {v.name: v.valueReference for v in md.modelVariables}
        for k, v in START.get(n, {}).items():
            s.setReal([vr[n][k]], [v])
        s.enterInitializationMode()
        s.exitInitializationMode()
        slaves[n] = s
    inputs = {n: [l for l in LINKS if l.target.unit == n] for n in NAMES}
    values = {}

    def set_inputs(n):
        links = inputs[n]
        if links:
            slaves[n].setReal([vr[n][l.target.variable] for l in links],
                              [values[(l.source.unit, l.source.variable)] for l in links])

    def get_outputs(n):
        names = [v for v in vr[n] if any(l.source == E(n, v) for l in LINKS) or E(n, v) in RECORD]
        for name, val in zip(names, slaves[n].getReal([vr[n][x] for x in names])):
            values[(n, name)] = val

    for n in NAMES:  # outputs at t0, in order
        if all((l.source.unit, l.source.variable) in values for l in inputs[n]):
            set_inputs(n)
        get_outputs(n)
    rows = [[values[(e.unit, e.variable)] for e in RECORD]]
    for k in range(N):
        t = k * H
        if algorithm == "gauss_seidel":
            for n in NAMES:
                set_inputs(n)
                slaves[n].doStep(t, H)
                get_outputs(n)
        else:
            for n in NAMES:
                set_inputs(n)
            for n in NAMES:
                slaves[n].doStep(t, H)
            for n in NAMES:
                get_outputs(n)
        rows.append([values[(e.unit, e.variable)] for e in RECORD])
    for s in slaves.values():
        s.terminate()
        s.freeInstance()
    return np.array(rows)


@pytest.mark.parametrize("algorithm", ["gauss_seidel", "jacobi"])
def test_master_equals_hand_written_fmpy_loop(fmu_paths, algorithm):
    rec = _master([FmuUnit(fmu_paths[n], n) for n in NAMES], algorithm)
    hand = _hand_fmpy(fmu_paths, algorithm)
    assert rec.completed and rec.values.shape == hand.shape
    assert np.max(np.abs(rec.values - hand)) <= 1e-12
    assert np.ptp(rec.values[:, 0]) > 1e-3 and np.max(np.abs(rec.values[:, 5])) > 0.01


@pytest.mark.parametrize("algorithm", ["gauss_seidel", "jacobi"])
def test_fmu_backend_equals_inprocess_backend(fmu_paths, algorithm):
    fmu = _master([FmuUnit(fmu_paths[n], n) for n in NAMES], algorithm)
    inproc = _master([InProcessUnit(components.load(KINDS[n]), n) for n in NAMES], algorithm)
    assert np.max(np.abs(fmu.values - inproc.values)) <= 1e-12


def test_fmu_dependencies_match_the_component(fmu_paths):
    for n in NAMES:
        assert dict(FmuUnit(fmu_paths[n], n).output_dependencies) == dict(
            InProcessUnit(components.load(KINDS[n]), n).output_dependencies
        )


def test_failed_fmu_step_names_unit_time_status_and_message(tmp_path):
    from cosim.build import build_fmu

    path = build_fmu(toys.fuse(limit=0.5), tmp_path)
    for unit in (FmuUnit(path, "fuse"), InProcessUnit(toys.fuse(limit=0.5), "fuse")):
        s = build_schedule([UnitInterface.of(unit)], [], record=[E("fuse", "z")])
        rec = simulate([unit], s, Experiment(0.0, 0.01, 100))
        f = rec.failure
        assert (f.unit, f.status) == ("fuse", "fmi2Error")
        assert 0.49 <= f.time <= 0.5 and "fuse blown" in f.detail
        assert len(rec.time) == round(f.time / 0.01) + 1


def test_missing_or_foreign_fmu_is_refused(tmp_path):
    with pytest.raises(FmuLoadError, match="FMU not found"):
        FmuUnit(tmp_path / "nope.fmu", "x")
    bad = tmp_path / "bad.fmu"
    bad.write_bytes(b"not a zip")
    with pytest.raises(FmuLoadError, match="not an FMU \\(not a zip archive\\)"):
        FmuUnit(bad, "x")
