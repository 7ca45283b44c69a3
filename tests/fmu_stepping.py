"""Stepping one Component two ways on the same input sequence, for FMU-vs-in-process tests.

``in_process``: the Component's CasADi functions stepped in Python with the substep rule;
``through_fmu``: its FMU through fmpy's FMU2Slave. Both read the outputs at each
communication point before the step. ``parameters`` (name -> value) are set on both.
Importable from any test below tests/ (pytest puts this folder on sys.path).
"""

import shutil

import fmpy
import numpy as np
from fmpy.fmi2 import FMU2Slave

from cosim.component import substep_times

__all__ = ["in_process", "through_fmu"]


def in_process(comp, u_seq, h, parameters=None):
    values = dict(zip(comp.names("parameters"), comp.default_parameters()), **(parameters or {}))
    p = [values[n] for n in comp.names("parameters")]
    x = comp.initial_state(p)
    ys = []
    for k, u in enumerate(u_seq):
        t = k * h
        ys.append(np.array(comp.output(t, x, u, p)).ravel())
        for ts, hs in substep_times(t, h, comp.max_step):
            x = comp.step(ts, x, u, p, hs)
    return np.array(ys), np.array(x).ravel()


def through_fmu(path, comp, u_seq, h, parameters=None):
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
        for name, value in (parameters or {}).items():
            fmu.setReal([vr[name]], [float(value)])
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
