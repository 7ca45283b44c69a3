"""FMU backend: any FMI 2.0 Co-Simulation FMU, given by path, as a :class:`Unit`.

Loaded with fmpy (``read_model_description``, ``extract``, ``FMU2Slave``). In the
stepping loop the port calls the raw ctypes functions ``fmi2SetReal``, ``fmi2DoStep``
and ``fmi2GetReal`` on value-reference arrays and numpy buffers prepared once (about
2-3 us a call, against 5-7 us through fmpy's wrapper methods). The FMU's log messages
are kept, so a failed step can be reported with the FMU's own words.

Output dependencies come from ``<ModelStructure><Outputs>``; an output without a
``dependencies`` attribute depends on every input (FMI 2.0, section 2.2.8).
"""

from __future__ import annotations

import ctypes
import shutil
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from cosim.errors import CosimError
from cosim.master.unit import Port, Unit, UnitError, UnitVariable, status_name

__all__ = ["FmuUnit", "FmuLoadError"]


class FmuLoadError(CosimError, FileNotFoundError):
    """An FMU path that does not exist or is not an FMI 2.0 co-simulation FMU."""


_SETTERS = {"Real": "setReal", "Integer": "setInteger", "Boolean": "setBoolean"}


class _FmuPort(Port):
    def __init__(self, unit: "FmuUnit", inputs: Sequence[str], outputs: Sequence[str]):
        from fmpy.fmi2 import fmi2Real, fmi2ValueReference

        v = unit.variables
        self._unit = unit
        self._comp = unit._slave.component
        dll = unit._slave.dll
        self._set = dll.fmi2SetReal
        self._get = dll.fmi2GetReal
        self._do = dll.fmi2DoStep
        self.inputs = np.zeros(len(inputs))
        self.outputs = np.zeros(len(outputs))
        self._n_in = len(inputs)
        self._n_out = len(outputs)
        self._in_vr = (fmi2ValueReference * len(inputs))(*(v[n].value_reference for n in inputs))
        self._out_vr = (fmi2ValueReference * len(outputs))(*(v[n].value_reference for n in outputs))
        self._in_ptr = self.inputs.ctypes.data_as(ctypes.POINTER(fmi2Real))
        self._out_ptr = self.outputs.ctypes.data_as(ctypes.POINTER(fmi2Real))

    def push(self) -> None:
        if self._n_in:
            code = self._set(self._comp, self._in_vr, self._n_in, self._in_ptr)
            if code > 1:
                raise UnitError(f"{self._unit.name}: fmi2SetReal returned {status_name(code)}")

    def step(self, t: float, h: float) -> int:
        return self._do(self._comp, t, h, 1)

    def pull(self) -> None:
        if self._n_out:
            code = self._get(self._comp, self._out_vr, self._n_out, self._out_ptr)
            if code > 1:
                raise UnitError(f"{self._unit.name}: fmi2GetReal returned {status_name(code)}")


class FmuUnit(Unit):
    """An FMI 2.0 co-simulation FMU at ``path``, instantiated as ``name``."""

    backend = "fmu"

    def __init__(self, path: str | Path, name: str) -> None:
        from fmpy import extract, read_model_description

        self.path = Path(path)
        self.name = name
        if not self.path.is_file():
            raise FmuLoadError(f"{name}: FMU not found: {self.path}")
        try:
            md = read_model_description(str(self.path))
        except Exception as exc:  # fmpy raises plain exceptions for broken archives
            raise FmuLoadError(f"{name}: cannot read {self.path}: {exc}") from None
        if md.fmiVersion != "2.0" or md.coSimulation is None:
            raise FmuLoadError(
                f"{name}: {self.path} is not an FMI 2.0 co-simulation FMU "
                f"(fmiVersion {md.fmiVersion})"
            )
        self.model_description = md
        self._variables = {
            sv.name: UnitVariable(
                sv.name,
                int(sv.valueReference),
                sv.causality,
                sv.type,
                None if sv.start is None or sv.type == "String" else float(sv.start),
                sv.unit or "",
                sv.description or "",
            )
            for sv in md.modelVariables
        }
        inputs = tuple(sv.name for sv in md.modelVariables if sv.causality == "input")
        deps: dict[str, tuple[str, ...]] = {}
        listed = {u.variable.name: u for u in md.outputs}
        for sv in md.modelVariables:
            if sv.causality != "output":
                continue
            u = listed.get(sv.name)
            if u is None or u.dependencies is None:
                deps[sv.name] = inputs
            else:
                deps[sv.name] = tuple(d.name for d in u.dependencies if d.causality == "input")
        self._deps = deps
        self._messages: list[str] = []
        self._slave = None
        self._unzipped = extract(str(self.path))
        self._callbacks = None
        self._instantiated = False

    @property
    def variables(self) -> Mapping[str, UnitVariable]:
        return self._variables

    @property
    def output_dependencies(self) -> Mapping[str, tuple[str, ...]]:
        return self._deps

    def _log(self, env, instance, status, category, message) -> None:
        self._messages.append(message.decode("utf-8", "replace").strip())
        del self._messages[:-20]

    def _check(self, what: str, call) -> None:
        from fmpy.fmi1 import FMICallException

        try:
            call()
        except FMICallException as exc:
            detail = self.last_message()
            tail = f": {detail}" if detail else ""
            raise UnitError(f"{self.name}: {what} returned {status_name(exc.status)}{tail}") from None

    def instantiate(self, start_time: float, stop_time: float) -> None:
        from fmpy.fmi2 import (
            FMU2Slave,
            fmi2CallbackAllocateMemoryTYPE,
            fmi2CallbackFreeMemoryTYPE,
            fmi2CallbackFunctions,
            fmi2CallbackLoggerTYPE,
        )
        from fmpy import calloc, free

        md = self.model_description
        self._slave = FMU2Slave(
            guid=md.guid,
            unzipDirectory=self._unzipped,
            modelIdentifier=md.coSimulation.modelIdentifier,
            instanceName=self.name,
        )
        cb = fmi2CallbackFunctions()
        cb.logger = fmi2CallbackLoggerTYPE(self._log)
        cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        try:
            from fmpy.logging import addLoggerProxy

            addLoggerProxy(ctypes.byref(cb))  # formats the variadic message in C
        except Exception:
            pass
        self._callbacks = cb  # the FMU keeps a pointer: keep the structure alive
        try:
            self._slave.instantiate(callbacks=cb, loggingOn=False)
        except Exception as exc:
            raise UnitError(f"{self.name}: fmi2Instantiate failed: {exc}") from None
        self._instantiated = True
        self._check(
            "fmi2SetupExperiment",
            lambda: self._slave.setupExperiment(startTime=start_time, stopTime=stop_time),
        )

    def set_start(self, values: Mapping[str, float]) -> None:
        for name, value in values.items():
            var = self._variables.get(name)
            if var is None or var.causality not in ("parameter", "input"):
                raise UnitError(f"{self.name}: no parameter or input called {name!r}")
            setter = _SETTERS.get(var.type)
            if setter is None:
                raise UnitError(f"{self.name}: cannot set {var.type} variable {name!r}")
            v = float(value) if var.type == "Real" else int(value)
            self._check(
                f"fmi2Set{var.type} of {name!r}",
                lambda: getattr(self._slave, setter)([var.value_reference], [v]),
            )

    def initialize(self) -> None:
        self._check("fmi2EnterInitializationMode", self._slave.enterInitializationMode)
        self._check("fmi2ExitInitializationMode", self._slave.exitInitializationMode)

    def read(self, names: Sequence[str]) -> np.ndarray:
        try:
            vrs = [self._variables[n].value_reference for n in names]
        except KeyError as exc:
            raise UnitError(f"{self.name}: no variable called {exc.args[0]!r}") from None
        out: list[float] = []
        self._check("fmi2GetReal", lambda: out.extend(self._slave.getReal(vrs)))
        return np.array(out)

    def bind(self, inputs: Sequence[str], outputs: Sequence[str], step_size: float) -> Port:
        return _FmuPort(self, inputs, outputs)

    def last_message(self) -> str:
        return self._messages[-1] if self._messages else ""

    def close(self) -> None:
        slave, self._slave = self._slave, None
        if slave is not None and self._instantiated:
            self._instantiated = False
            try:
                slave.terminate()
            except Exception:
                pass  # a failed FMU may refuse to terminate; free it anyway
            try:
                slave.freeInstance()
            except Exception:
                pass
        if self._unzipped is not None:
            shutil.rmtree(self._unzipped, ignore_errors=True)
            self._unzipped = None

    def __del__(self) -> None:
        try:
            self.close()
        except Exception:
            pass
