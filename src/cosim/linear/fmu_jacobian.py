"""A, B, C, D read from a Model Exchange FMU's directional derivatives through fmpy.

An independent path to the linearisation: the FMU's compiled ``fmi2GetDirectionalDerivative``
is seeded with one unit vector per state and per input, at the operating point's state
(``fmi2SetContinuousStates``), inputs and parameters. Variables are matched to the
component by name; the state order is the component's, whatever the FMU's order.
"""

from __future__ import annotations

from ctypes import POINTER, c_double
from pathlib import Path

import numpy as np

from cosim.component import Component
from cosim.linear.operating_point import LinearizationError, OperatingPoint
from cosim.linear.statespace import LinearMatrices

__all__ = ["FmuJacobianError", "fmu_matrices"]


class FmuJacobianError(LinearizationError):
    """The FMU cannot give the directional derivatives of this component."""


def _by_name(md, names, what, path):
    variables = {v.name: v for v in md.modelVariables}
    missing = [n for n in names if n not in variables]
    if missing:
        raise FmuJacobianError(f"{path}: FMU has no {what} {', '.join(missing)}")
    return [variables[n] for n in names]


def fmu_matrices(fmu_path: str | Path, component: Component, point: OperatingPoint) -> LinearMatrices:
    """A, B, C, D of the Model Exchange FMU at ``point`` (``component`` names the variables)."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Model

    path = Path(fmu_path)
    if not path.exists():
        raise FmuJacobianError(f"{path}: no such FMU")
    md = read_model_description(str(path))
    if md.modelExchange is None:
        raise FmuJacobianError(f"{path}: FMU has no Model Exchange interface")
    if not md.modelExchange.providesDirectionalDerivative:
        raise FmuJacobianError(f"{path}: FMU does not provide directional derivatives")
    state_vars = {d.variable.derivative.name: d.variable for d in md.derivatives}
    missing = [n for n in component.names("states") if n not in state_vars]
    if missing or len(state_vars) != component.nx:
        raise FmuJacobianError(
            f"{path}: FMU states {', '.join(state_vars)} do not match the component's "
            f"{', '.join(component.names('states'))}"
        )
    fmu_order = [d.variable.derivative.name for d in md.derivatives]
    der_vr = [state_vars[n].valueReference for n in component.names("states")]
    x_vr = [_by_name(md, [n], "state", path)[0].valueReference for n in component.names("states")]
    u_vr = [v.valueReference for v in _by_name(md, component.names("inputs"), "input", path)]
    y_vr = [v.valueReference for v in _by_name(md, component.names("outputs"), "output", path)]
    params = _by_name(md, component.names("parameters"), "parameter", path)

    unzipped = extract(str(path))
    fmu = FMU2Model(
        guid=md.guid,
        unzipDirectory=unzipped,
        modelIdentifier=md.modelExchange.modelIdentifier,
        instanceName="linearize",
    )
    fmu.instantiate()
    try:
        fmu.setupExperiment(startTime=point.t)
        for var, value in zip(params, point.p):
            if var.type == "Integer":
                fmu.setInteger([var.valueReference], [int(round(value))])
            else:
                fmu.setReal([var.valueReference], [value])
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        while True:  # event iteration; the project's FMUs have no events
            info = fmu.newDiscreteStates()
            if not info[0]:
                break
        fmu.enterContinuousTimeMode()
        fmu.setTime(point.t)
        x_fmu = np.ascontiguousarray(
            [point.x[component.names("states").index(n)] for n in fmu_order], dtype=float
        )
        fmu.setContinuousStates(x_fmu.ctypes.data_as(POINTER(c_double)), x_fmu.size)
        if u_vr:
            fmu.setReal(u_vr, list(point.u))

        def columns(unknowns, knowns):
            out = np.zeros((len(unknowns), len(knowns)))
            for j, vr in enumerate(knowns):
                out[:, j] = fmu.getDirectionalDerivative(unknowns, [vr], [1.0])
            return out

        A, B = columns(der_vr, x_vr), columns(der_vr, u_vr)
        C, D = columns(y_vr, x_vr), columns(y_vr, u_vr)
        y0 = np.array(fmu.getReal(y_vr))
    finally:
        fmu.terminate()
        fmu.freeInstance()
    return LinearMatrices(A=A, B=B, C=C, D=D, y0=y0)
