"""FMU backend for FMI 3.0: any FMI 3.0 Co-Simulation FMU, given by path, as a :class:`Unit`.

The FMI 3.0 twin of :class:`~cosim.master.units.fmi.fmi2.FmuUnit` (same :class:`Unit` and
:class:`Port` interface, same load errors as :class:`~cosim.master.units.fmi.fmi2.FmuLoadError`),
loaded with fmpy (``read_model_description``, ``extract``, ``FMU3Slave``).

Types. ``Float64``, ``Int32`` and ``Boolean`` variables are exchanged (as ``Real``,
``Integer``, ``Boolean`` in :class:`UnitVariable`, so the connection rules of
:func:`~cosim.master.unit.connection_problem` apply unchanged); a variable of another
type keeps its FMI 3.0 type name and cannot be connected or recorded. Arrays are
flattened: one :class:`UnitVariable` per element, named ``NAME[i,j]`` (1-based,
row-major), all with the array's value reference; a port reads and writes whole arrays
(an input array's unconnected elements keep their start values).

In the stepping loop the port calls the raw ctypes functions (``fmi3GetFloat64``...) on
value-reference arrays and numpy buffers prepared once, one call per type present. The
FMU's messages are kept per unit (FMI 3.0 loggers are not variadic: a callback per
instance works), so a failed step is reported with the FMU's own words.

Output dependencies come from ``<ModelStructure><Output>`` (an output without a
``dependencies`` attribute depends on every input).
"""

from __future__ import annotations

import ctypes
import os
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from cosim.build.binaries import FMI3_PLATFORM, binary_path
from cosim.master.units.fmi.fmi2 import FmuLoadError, parse_start, release_slave
from cosim.master.units.fmi.log import MessageLog
from cosim.master.unit import (
    FmiElement, NativeFmi, Port, Unit, UnitError, UnitVariable, value_family, value_problem,
)

__all__ = ["Fmu3Unit", "fmi_version_of", "FMI3_STATUS"]

FMI3_STATUS = ("fmi3OK", "fmi3Warning", "fmi3Discard", "fmi3Error", "fmi3Fatal")
# FMI 3.0 type -> (UnitVariable type, ctypes type, numpy dtype) of the exchanged types
_EXCHANGED = {
    "Float64": ("Real", ctypes.c_double, np.float64),
    "Int32": ("Integer", ctypes.c_int32, np.int32),
    "Boolean": ("Boolean", ctypes.c_bool, np.bool_),
}


def _status(code: int) -> str:
    return FMI3_STATUS[code] if 0 <= code < len(FMI3_STATUS) else f"status {code}"


def fmi_version_of(path: str | Path) -> str | None:
    """The ``fmiVersion`` of the FMU at ``path`` ("2.0", "3.0"...), or None when it
    cannot be read (the loaders then say why)."""
    import re

    try:
        with zipfile.ZipFile(path) as zf:
            head = zf.read("modelDescription.xml")[:4096].decode("utf-8", "replace")
    except (OSError, KeyError, zipfile.BadZipFile):
        return None
    match = re.search(r'\bfmiVersion="([^"]*)"', head)
    return match.group(1) if match else None


@dataclass(frozen=True)
class _Element:
    """Where a unit variable lives: its FMI 3.0 variable, element offset and size."""

    fmi_type: str
    value_reference: int
    offset: int
    size: int


def _element_names(name: str, shape: tuple[int, ...]) -> list[str]:
    grid = [()]
    for n in shape:
        grid = [g + (i,) for g in grid for i in range(1, n + 1)]
    return [f"{name}[{','.join(map(str, g))}]" for g in grid]


class _Exchange3:
    """The variables of one exchanged type in a port: whole arrays (value references,
    element counts), a C buffer of all their elements and where each port entry sits."""

    def __init__(self, unit: "Fmu3Unit", fmi_type: str, direction: str, names: Sequence[str],
                 positions: Sequence[int]):
        _, ctype, dtype = _EXCHANGED[fmi_type]
        elements = [unit._elements[names[i]] for i in positions]
        vrs: list[int] = []
        base: dict[int, int] = {}
        sizes: dict[int, int] = {}
        for e in elements:
            if e.value_reference not in base:
                base[e.value_reference] = sum(sizes.values())
                sizes[e.value_reference] = e.size
                vrs.append(e.value_reference)
        self.name = f"fmi3{direction}{fmi_type}"
        self.call = getattr(unit._slave.dll, self.name)
        self.names = tuple(names[i] for i in positions)
        self.positions = np.asarray(positions, dtype=np.intp)
        self.slots = np.asarray([base[e.value_reference] + e.offset for e in elements], dtype=np.intp)
        self.nvr = len(vrs)
        self.vr = (ctypes.c_uint32 * len(vrs))(*vrs)
        self.n_values = sum(sizes.values())
        self.boolean = fmi_type == "Boolean"
        self.buffer = np.zeros(self.n_values, dtype=dtype)
        if direction == "Set":  # unconnected elements of an input array: their starts
            for vr in vrs:
                for name, e in unit._elements.items():
                    if e.value_reference == vr and e.fmi_type == fmi_type:
                        start = unit.variables[name].start
                        self.buffer[base[vr] + e.offset] = 0 if start is None else start
        self.ptr = self.buffer.ctypes.data_as(ctypes.POINTER(ctype))


def _exchanges3(unit: "Fmu3Unit", direction: str, names: Sequence[str]) -> tuple[_Exchange3, ...]:
    out = []
    for fmi_type in _EXCHANGED:
        pos = [i for i, n in enumerate(names) if unit._elements[n].fmi_type == fmi_type]
        if pos:
            out.append(_Exchange3(unit, fmi_type, direction, names, pos))
    return tuple(out)


class _Fmu3Port(Port):
    def __init__(self, unit: "Fmu3Unit", inputs: Sequence[str], outputs: Sequence[str]):
        for n in (*inputs, *outputs):
            if unit._elements[n].fmi_type not in _EXCHANGED:
                raise UnitError(f"{unit.name}: {unit._elements[n].fmi_type} variable {n!r} "
                                "cannot be exchanged (FMI 3.0: Float64, Int32, Boolean)")
        self._unit = unit
        self._inst = unit._slave.component
        self._do = unit._slave.dll.fmi3DoStep
        self._flags = [ctypes.c_bool() for _ in range(3)]
        self._last = ctypes.c_double()
        self._refs = [ctypes.byref(f) for f in self._flags] + [ctypes.byref(self._last)]
        self.inputs = np.zeros(len(inputs))
        self.outputs = np.zeros(len(outputs))
        self._set = _exchanges3(unit, "Set", inputs)
        self._get = _exchanges3(unit, "Get", outputs)

    def push(self) -> int:
        for x in self._set:
            x.buffer[x.slots] = self.inputs[x.positions]  # integral by the connection rule
            code = x.call(self._inst, x.vr, x.nvr, x.ptr, x.n_values)
            if code > 1:
                self._unit._refused(x.name, x.names, code)
                return code
        return 0

    def step(self, t: float, h: float) -> int:
        return self._do(self._inst, ctypes.c_double(t), ctypes.c_double(h), True, *self._refs)

    def pull(self) -> int:
        for x in self._get:
            code = x.call(self._inst, x.vr, x.nvr, x.ptr, x.n_values)
            if code > 1:
                self._unit._refused(x.name, x.names, code)
                return code
            self.outputs[x.positions] = x.buffer[x.slots]
        return 0


def _binary_problem3(path: Path, model_identifier: str) -> str | None:
    from fmpy import platform

    with zipfile.ZipFile(path) as z:
        names = [n for n in z.namelist() if not n.endswith("/")]
    lib = binary_path(model_identifier, fmi_version="3.0")
    if lib in names:
        return None
    folders = sorted({n.split("/")[1] for n in names if n.startswith("binaries/") and n.count("/") >= 2})
    has = f"it has: {', '.join(folders)}" if folders else "it has no binaries"
    return f"no {lib} for {FMI3_PLATFORM.get(platform, platform)}; {has}"


class Fmu3Unit(Unit):
    """An FMI 3.0 co-simulation FMU at ``path``, instantiated as ``name``."""

    backend = "fmu"

    def __init__(self, path: str | Path, name: str) -> None:
        from fmpy import extract, read_model_description

        self.path = Path(path)
        self.name = name
        self._slave = None
        self._unzipped = None
        self._instantiated = False
        if not self.path.is_file():
            raise FmuLoadError(f"{name}: FMU not found: {self.path}")
        try:
            md = read_model_description(str(self.path))
        except Exception as exc:  # fmpy raises plain exceptions for broken descriptions
            text = " ".join(str(exc).split()) or type(exc).__name__
            raise FmuLoadError(f"{name}: {self.path}: cannot read modelDescription.xml: {text}") from None
        if md.fmiVersion != "3.0":
            raise FmuLoadError(f"{name}: {self.path} is an FMI {md.fmiVersion} FMU, not FMI 3.0")
        if md.coSimulation is None:
            raise FmuLoadError(f"{name}: {self.path} has no Co-Simulation interface; the master "
                               "runs Co-Simulation FMUs")
        problem = _binary_problem3(self.path, md.coSimulation.modelIdentifier)
        if problem:
            raise FmuLoadError(f"{name}: {self.path}: {problem}")
        self.model_description = md
        self._variables: dict[str, UnitVariable] = {}
        self._elements: dict[str, _Element] = {}
        self._names_of: dict[str, list[str]] = {}  # FMI variable name -> element names
        for sv in md.modelVariables:
            self._add(sv)
        inputs = tuple(n for n, v in self._variables.items() if v.causality == "input")
        deps: dict[str, tuple[str, ...]] = {}
        listed = {u.variable.name: u for u in md.outputs}
        for sv in md.modelVariables:
            if sv.causality != "output":
                continue
            u = listed.get(sv.name)
            if u is None or u.dependencies is None:
                d = inputs
            else:
                d = tuple(e for dv in u.dependencies if dv.causality == "input"
                          for e in self._names_of[dv.name])
            for element in self._names_of[sv.name]:
                deps[element] = d
        self._deps = deps
        self._log = MessageLog()
        self._port_message = ""
        self._times = (0.0, None)
        self._unzipped = extract(str(self.path))
        self._slave = self._load()

    def _add(self, sv) -> None:
        shape = tuple(sv.shape or ())
        size = int(np.prod(shape)) if shape else 1
        names = _element_names(sv.name, shape) if shape else [sv.name]
        texts = str(sv.start).split() if (sv.start is not None and shape) else [sv.start] * size
        exchanged = _EXCHANGED.get(sv.type)
        kind = exchanged[0] if exchanged else ("Int64 Enumeration" if sv.type == "Enumeration" else sv.type)
        for k, element in enumerate(names):
            try:
                text = texts[k] if len(texts) == size else texts[0]
                start = parse_start(kind, text) if exchanged else None
            except (ValueError, IndexError) as exc:
                raise FmuLoadError(f"{self.name}: {self.path}: variable {sv.name!r}: start {exc}") from None
            self._variables[element] = UnitVariable(
                element, int(sv.valueReference), sv.causality, kind, start,
                getattr(sv, "unit", None) or "", sv.description or "")
            self._elements[element] = _Element(sv.type, int(sv.valueReference), k, size)
        self._names_of[sv.name] = names

    def _load(self):
        from fmpy.fmi3 import FMU3Slave

        md = self.model_description
        cwd = os.getcwd()
        try:
            return FMU3Slave(guid=md.instantiationToken, unzipDirectory=self._unzipped,
                             modelIdentifier=md.coSimulation.modelIdentifier,
                             instanceName=self.name)
        except Exception as exc:  # dlopen failed, or a missing FMI function
            os.chdir(cwd)
            detail = " ".join(str(exc).split()).replace(str(self._unzipped), "")
            self.close()
            raise FmuLoadError(f"{self.name}: {self.path}: cannot load "
                               f"{binary_path(md.coSimulation.modelIdentifier, fmi_version='3.0')}: "
                               f"{detail}") from None

    @property
    def variables(self) -> Mapping[str, UnitVariable]:
        return self._variables

    @property
    def output_dependencies(self) -> Mapping[str, tuple[str, ...]]:
        return self._deps

    def _refused(self, call: str, names: Sequence[str], code: int) -> None:
        """File why ``call`` on ``names`` failed as this unit's last message."""
        detail = self._log.last()
        self._port_message = (f"{call} of {', '.join(names)} returned {_status(code)}"
                              + (f": {detail}" if detail else ""))

    def _check(self, what: str, code: int) -> None:
        if code > 1:
            detail = self.last_message()
            raise UnitError(f"{self.name}: {what} returned {_status(code)}"
                            + (f": {detail}" if detail else ""))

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

    def _transfer(self, direction: str, names: Sequence[str], values: np.ndarray | None = None):
        """Get or set ``names`` (any order) with whole-array calls; returns the values."""
        out = np.zeros(len(names))
        for x in _exchanges3(self, direction, names):
            if direction == "Set":
                current = _exchanges3(self, "Get", x.names)[0]  # keep the other elements
                self._check(f"fmi3GetValues of {', '.join(x.names)}", current.call(
                    self._slave.component, current.vr, current.nvr, current.ptr, current.n_values))
                x.buffer[:] = current.buffer
                x.buffer[x.slots] = values[x.positions]
            code = x.call(self._slave.component, x.vr, x.nvr, x.ptr, x.n_values)
            self._check(f"{x.name} of {', '.join(repr(n) for n in x.names)}", code)
            out[x.positions] = x.buffer[x.slots]
        return out

    def set_start(self, values: Mapping[str, float]) -> None:
        names, numbers = [], []
        for name, value in values.items():
            var = self._variables.get(name)
            if var is None or var.causality not in ("parameter", "input"):
                raise UnitError(f"{self.name}: no parameter or input called {name!r}")
            why = value_problem(var.type, float(value))
            if why:
                raise UnitError(f"{self.name}: {name!r} {why}")
            if self._elements[name].fmi_type not in _EXCHANGED:
                raise UnitError(f"{self.name}: {name!r} is {var.type}; it cannot be set")
            names.append(name)
            numbers.append(float(value))
        if names:
            self._transfer("Set", names, np.asarray(numbers))

    def initialize(self) -> None:
        start, stop = self._times
        try:
            self._slave.enterInitializationMode(startTime=start, stopTime=stop)
            self._slave.exitInitializationMode()
        except Exception as exc:
            status = getattr(exc, "status", 3)
            raise UnitError(f"{self.name}: initialization returned {_status(status)}"
                            + (f": {self.last_message()}" if self.last_message() else "")) from None

    def read(self, names: Sequence[str]) -> np.ndarray:
        for n in names:
            var = self._variables.get(n)
            if var is None:
                raise UnitError(f"{self.name}: no variable called {n!r}")
            if value_family(var.type) is None or self._elements[n].fmi_type not in _EXCHANGED:
                raise UnitError(f"{self.name}: cannot read {var.type} variable {n!r} as a number")
        return self._transfer("Get", list(names))

    def bind(self, inputs: Sequence[str], outputs: Sequence[str], step_size: float) -> Port:
        return _Fmu3Port(self, inputs, outputs)

    def last_message(self) -> str:
        return self._port_message or self._log.last()

    def native_fmi(self) -> NativeFmi | None:
        slave = self._slave
        if slave is None or not self._instantiated:
            return None
        dll = slave.dll

        def address(fn: str) -> int:
            return ctypes.cast(getattr(dll, fn), ctypes.c_void_p).value

        def element(name: str) -> FmiElement:
            e = self._elements[name]
            return FmiElement(e.fmi_type, e.value_reference, e.offset, e.size)
        return NativeFmi("3.0", slave.component, address, element, self._refused)

    def status_text(self, code: int) -> str:
        return _status(code)

    def messages(self) -> tuple[str, ...]:
        return tuple(self._log.messages)

    def close(self) -> None:
        slave, self._slave = self._slave, None
        release_slave(slave, self._instantiated, self._unzipped)
        self._instantiated = False
        self._unzipped = None

    def __del__(self) -> None:
        try:
            self.close()
        except Exception:
            pass
