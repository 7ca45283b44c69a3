"""FMI 3.0 Co-Simulation FMUs, ours or anyone's, given by path: :class:`Fmu3Unit`.

The FMI 3.0 layer over :class:`~cosim.master.units.fmi.instance.FmiUnit` (which holds
what both versions share: the archive and its checks, start values checked by the same
rules as FMI 2.0, reading, the stepping exchange): fmpy's ``FMU3Slave``,
``fmi3InstantiateCoSimulation`` with a logger per instance (FMI 3.0 loggers are not
variadic, so a callback per instance works), initialisation with the start and stop
time, and ``fmi3DoStep`` with its flags; a doStep asking to terminate the simulation
reports the time reached through :meth:`Fmu3Unit.ended`.

Types (:data:`~.versions.FMI3`). ``Float64``, ``Int32``, ``Boolean`` and ``Enumeration``
(``fmi3Get/SetInt64``) variables are exchanged, as ``Real``, ``Integer``, ``Boolean``,
``Enumeration`` in :class:`~cosim.master.unit.UnitVariable`, so the connection rules of
:func:`~cosim.master.unit.connection_problem` apply unchanged; a variable of another
type keeps its FMI 3.0 type name and cannot be connected or set. Arrays are flattened
by the archive (``NAME[i,j]``); a port reads and writes whole arrays (an input array's
unconnected elements keep their start values).
"""

from __future__ import annotations

import ctypes
from pathlib import Path
from typing import Sequence

from cosim.master.unit import Port, UnitError
from cosim.master.units.fmi.archive import FmuArchive, FmuLoadError
from cosim.master.units.fmi.instance import FmiPort, FmiUnit
from cosim.master.units.fmi.versions import FMI3, FMI3_STATUS

__all__ = ["Fmu3Unit", "fmi_version_of", "FMI3_STATUS"]


def fmi_version_of(path: str | Path) -> str | None:
    """The ``fmiVersion`` of the FMU at ``path`` ("2.0", "3.0"), or None when the archive
    cannot be opened (the loaders then say why); read through :class:`FmuArchive`."""
    try:
        return FmuArchive.open(path).fmi_version
    except FmuLoadError:
        return None


class _Fmu3Port(FmiPort):
    def __init__(self, unit: "Fmu3Unit", inputs: Sequence[str], outputs: Sequence[str]):
        super().__init__(unit, inputs, outputs)
        self._inst = unit._slave.component
        self._do = unit._slave.dll.fmi3DoStep
        # eventHandlingNeeded, terminateSimulation, earlyReturn, lastSuccessfulTime
        self._flags = [ctypes.c_bool() for _ in range(3)]
        self._last = ctypes.c_double()
        self._refs = [ctypes.byref(f) for f in self._flags] + [ctypes.byref(self._last)]
        unit._stepped = self

    def step(self, t: float, h: float) -> int:
        return self._do(self._inst, ctypes.c_double(t), ctypes.c_double(h), True, *self._refs)

    def terminated(self) -> float | None:
        """The time reached if the last doStep asked to terminate the simulation."""
        return float(self._last.value) if self._flags[1].value else None


class Fmu3Unit(FmiUnit):
    """An FMI 3.0 co-simulation FMU at ``path``, instantiated as ``name``."""

    VERSION = FMI3

    def __init__(self, path: str | Path, name: str) -> None:
        self._times: tuple[float, float | None] = (0.0, None)
        self._stepped: _Fmu3Port | None = None  # the port that steps this unit
        super().__init__(path, name)

    def _slave_class(self):
        from fmpy.fmi3 import FMU3Slave

        return FMU3Slave

    def _on_message(self, env, status, category, message) -> None:
        text = message.decode("utf-8", "replace").strip() if message else ""
        if text:
            self._log.messages.append(text)

    def instantiate(self, start_time: float, stop_time: float) -> None:
        try:
            self._slave.instantiate(logMessage=self._on_message)
        except Exception as exc:
            detail = self.last_message()
            raise UnitError(f"{self.name}: fmi3InstantiateCoSimulation of {self.path} failed: "
                            f"{exc}" + (f": {detail}" if detail else "")) from None
        self._instantiated = True
        self._times = (start_time, stop_time)

    def initialize(self) -> None:
        start, stop = self._times
        self._fmpy("fmi3EnterInitializationMode",
                   lambda: self._slave.enterInitializationMode(startTime=start, stopTime=stop))
        self._fmpy("fmi3ExitInitializationMode", self._slave.exitInitializationMode)

    def ended(self) -> float | None:
        return None if self._stepped is None else self._stepped.terminated()

    def bind(self, inputs: Sequence[str], outputs: Sequence[str], step_size: float) -> Port:
        return _Fmu3Port(self, inputs, outputs)
