"""Each controller's FMU, stepped by fmpy, reproduces the in-process controller.

The input sequence is recorded from the in-process closed loop on the five-bar (so s and
d_s hover around zero and the sign term of cmac_smc switches), then fed to both: the
Component's functions stepped in Python with the substep rule, and the FMU through fmpy.
"""

import shutil

import fmpy
import numpy as np
import pytest
from fmpy.fmi2 import FMU2Slave
from fmpy.validation import validate_fmu

from cosim.component import substep_times
from cosim.components import cmac_sd, cmac_smc, pd, rbf
from cosim.fmu import build_fmu

N_RECORD = 1500  # 1.5 s at 1 ms
CONTROLLERS = {"cmac_sd": cmac_sd, "cmac_smc": cmac_smc, "rbf": rbf, "pd": pd}


def in_process(comp, u_seq, h):
    p = comp.default_parameters()
    x = comp.initial_state(p)
    ys = []
    for k, u in enumerate(u_seq):
        t = k * h
        ys.append(np.array(comp.output(t, x, u, p)).ravel())
        for ts, hs in substep_times(t, h, comp.max_step):
            x = comp.step(ts, x, u, p, hs)
    return np.array(ys), np.array(x).ravel()


def through_fmu(path, comp, u_seq, h):
    md = fmpy.read_model_description(str(path))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    vin = [vr[n] for n in comp.names("inputs")]
    vout = [vr[n] for n in comp.names("outputs")]
    vstate = [vr[n] for n in comp.names("states")]
    unzipped = fmpy.extract(str(path))
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipped,
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName=comp.name)
    try:
        fmu.instantiate()
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        ys = []
        for k, u in enumerate(u_seq):
            fmu.setReal(vin, list(map(float, u)))
            ys.append(fmu.getReal(vout))
            fmu.doStep(currentCommunicationPoint=k * h, communicationStepSize=h)
        x = fmu.getReal(vstate) if vstate else []
        fmu.terminate()
    finally:
        fmu.freeInstance()
        shutil.rmtree(unzipped, ignore_errors=True)
    return np.array(ys), np.array(x)


@pytest.mark.needs_cc
@pytest.mark.parametrize("name", list(CONTROLLERS))
def test_fmu_reproduces_in_process_controller(name, tmp_path, five_bar_loop):
    comp = CONTROLLERS[name].component()
    u_1ms = five_bar_loop(comp, N_RECORD).run(uncertainty=False).u.T
    path = build_fmu(comp, tmp_path)
    assert validate_fmu(str(path)) == []
    # h = 1 ms: one substep; h = 2.5 ms: three substeps of max_step-bounded length.
    for h, u_seq in ((1e-3, u_1ms), (2.5e-3, u_1ms[::5][:300])):
        y_ref, x_ref = in_process(comp, u_seq, h)
        y_fmu, x_fmu = through_fmu(path, comp, u_seq, h)
        scale = np.maximum(1.0, np.abs(y_ref))
        assert np.max(np.abs(y_fmu - y_ref) / scale) <= 1e-12, h
        if comp.nx:
            assert np.max(np.abs(x_fmu - x_ref) / np.maximum(1.0, np.abs(x_ref))) <= 1e-12, h
            assert np.max(np.abs(x_ref - np.array(comp.initial_state(comp.default_parameters())).ravel())) > 0
    if name == "cmac_smc":  # the sequence exercises the switching term
        assert np.count_nonzero(np.diff(np.sign(y_ref[:, 2])) != 0) > 10
