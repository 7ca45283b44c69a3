"""FMI 2.0 Co-Simulation FMUs, ours or anyone's, given by path: :class:`FmuUnit`.

The FMI 2.0 layer over :class:`~cosim.master.units.fmi.instance.FmiUnit` (which holds
what both versions share: the archive, the checks, start values, reading, the stepping
exchange): fmpy's ``FMU2Slave``, ``fmi2Instantiate`` with the callbacks that file the
FMU's messages under this unit (:mod:`cosim.master.units.fmi.log`: FMI 2.0 loggers are
variadic), ``fmi2SetupExperiment``, initialisation, ``fmi2DoStep``, the String exchange
and self-termination.

Types. Value references are unique per type only (FMI 2.0, section 2.2.7), so each
variable is read and written with the function of its type: ``fmi2Get/SetReal``,
``...Integer`` (also Enumeration) and ``...Boolean`` (:data:`~.versions.FMI2`). The
master exchanges every value as float64 (Integer as the number, Boolean as 0.0/1.0; see
:func:`~cosim.master.unit.connection_problem` for which connections are allowed).
String variables travel as text (:meth:`FmuUnit.bind_text`, ``fmi2Get/SetString``)
beside the numbers. An FMU that ends the simulation itself (a doStep returning
fmi2Discard with ``fmi2Terminated`` true) reports the time it reached through
:meth:`FmuUnit.ended`.
"""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

from cosim.master.unit import Port, TextPort, UnitError
from cosim.master.units.fmi.archive import FmuArchive, FmuLoadError
from cosim.master.units.fmi.instance import FmiPort, FmiUnit
from cosim.master.units.fmi.log import callbacks_for
from cosim.master.units.fmi.versions import FMI2

# FmuLoadError lives in .archive; it is re-exported because callers import it from here.
__all__ = ["FmuUnit", "FmuLoadError", "default_experiment"]


def default_experiment(path: str | Path) -> dict[str, float]:
    """The ``<DefaultExperiment>`` of the FMU at ``path`` (FMI 2.0 or 3.0): a dict with
    the keys it gives of ``start_time``, ``stop_time``, ``step_size`` (s); empty when it
    gives none. Raises :class:`FmuLoadError` (one line) for an archive that cannot be read."""
    return dict(FmuArchive.open(path).default_experiment)


class _FmuPort(FmiPort):
    def __init__(self, unit: "FmuUnit", inputs: Sequence[str], outputs: Sequence[str]):
        super().__init__(unit, inputs, outputs)
        self._comp = unit._slave.component
        self._do = unit._slave.dll.fmi2DoStep

    def step(self, t: float, h: float) -> int:
        return self._do(self._comp, t, h, 1)


class _FmuTextPort(TextPort):
    """The String variables of a unit: ``fmi2SetString`` / ``fmi2GetString`` on fixed
    value-reference arrays (UTF-8)."""

    def __init__(self, unit: "FmuUnit", inputs: Sequence[str], outputs: Sequence[str]):
        from fmpy.fmi2 import fmi2String, fmi2ValueReference

        v = unit.variables
        for n in (*inputs, *outputs):
            if v[n].type != "String":
                raise UnitError(f"{unit.name}: {v[n].type} variable {n!r} is not a String")
        self._unit = unit
        self._comp = unit._slave.component
        self._set, self._get = unit._slave.dll.fmi2SetString, unit._slave.dll.fmi2GetString
        self._in_names, self._out_names = tuple(inputs), tuple(outputs)
        self._in_vr = (fmi2ValueReference * len(inputs))(*[v[n].value_reference for n in inputs])
        self._out_vr = (fmi2ValueReference * len(outputs))(*[v[n].value_reference for n in outputs])
        self._out_buf = (fmi2String * len(outputs))()
        self._string = fmi2String
        self.inputs = [""] * len(inputs)
        self.outputs = [""] * len(outputs)

    def push(self) -> int:
        n = len(self.inputs)
        if not n:
            return 0
        values = (self._string * n)(*[s.encode("utf-8") for s in self.inputs])
        code = self._set(self._comp, self._in_vr, n, values)
        if code > 1:
            self._unit._refused("fmi2SetString", self._in_names, code)
        return code

    def pull(self) -> int:
        n = len(self.outputs)
        if not n:
            return 0
        code = self._get(self._comp, self._out_vr, n, self._out_buf)
        if code > 1:
            self._unit._refused("fmi2GetString", self._out_names, code)
            return code
        self.outputs[:] = [(b or b"").decode("utf-8", "replace") for b in self._out_buf]
        return 0


class FmuUnit(FmiUnit):
    """An FMI 2.0 co-simulation FMU at ``path``, instantiated as ``name``."""

    VERSION = FMI2

    def __init__(self, path: str | Path, name: str) -> None:
        self._callbacks = None
        super().__init__(path, name)

    def _slave_class(self):
        from fmpy.fmi2 import FMU2Slave

        return FMU2Slave

    def instantiate(self, start_time: float, stop_time: float) -> None:
        self._callbacks = callbacks_for(self._log)  # the FMU keeps a pointer: keep it alive
        try:
            self._slave.instantiate(callbacks=self._callbacks, loggingOn=False)
        except Exception as exc:
            detail = self.last_message()
            raise UnitError(f"{self.name}: fmi2Instantiate of {self.path} failed: {exc}"
                            + (f": {detail}" if detail else "")) from None
        self._instantiated = True
        self._fmpy("fmi2SetupExperiment",
                   lambda: self._slave.setupExperiment(startTime=start_time, stopTime=stop_time))

    def _set_text(self, name: str, value: str) -> None:
        vr = self._variables[name].value_reference
        self._fmpy(f"fmi2SetString of {name!r}", lambda: self._slave.setString([vr], [value]))

    def initialize(self) -> None:
        self._fmpy("fmi2EnterInitializationMode", self._slave.enterInitializationMode)
        self._fmpy("fmi2ExitInitializationMode", self._slave.exitInitializationMode)

    def read_text(self, names: Sequence[str]) -> list[str]:
        port = _FmuTextPort(self, (), names)
        if port.pull() > 1:
            raise UnitError(f"{self.name}: {self._port_message}")
        return list(port.outputs)

    def ended(self) -> float | None:
        from fmpy.fmi2 import fmi2LastSuccessfulTime, fmi2Terminated

        try:
            if not self._slave.getBooleanStatus(fmi2Terminated):
                return None
            return float(self._slave.getRealStatus(fmi2LastSuccessfulTime))
        except Exception:  # the FMU does not answer these status questions: a failure
            return None

    def bind_text(self, inputs: Sequence[str], outputs: Sequence[str]) -> TextPort:
        return _FmuTextPort(self, inputs, outputs)

    def bind(self, inputs: Sequence[str], outputs: Sequence[str], step_size: float) -> Port:
        return _FmuPort(self, inputs, outputs)
