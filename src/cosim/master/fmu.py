"""FMU backend: any FMI 2.0 Co-Simulation FMU, given by path, as a :class:`Unit`.

Ours or anyone's. Loaded with fmpy (``read_model_description``, ``extract``,
``FMU2Slave``); what makes an FMU unusable (not a zip, no modelDescription.xml, another
FMI version, Model Exchange only, no binary for this platform, a library that does not
load) is one :class:`FmuLoadError` line naming the file and what is missing.

Types. Value references are unique per type only (FMI 2.0, section 2.2.7), so each
variable is read and written with the function of its type: ``fmi2Get/SetReal``,
``...Integer`` (also Enumeration) and ``...Boolean``. The master exchanges every value
as float64 (Integer as the number, Boolean as 0.0/1.0; see
:func:`~cosim.master.unit.connection_problem` for which connections are allowed).
Boolean starts (``start="false"``) are read as 0.0/1.0.

In the stepping loop the port calls the raw ctypes functions on value-reference arrays
and numpy buffers prepared once, one call per type present (about 2-3 us a call,
against 5-7 us through fmpy's wrapper methods). The FMU's log messages are kept per
unit (:mod:`cosim.master.fmu_log`), so a failed step is reported with the FMU's own words.

Output dependencies come from ``<ModelStructure><Outputs>``; an output without a
``dependencies`` attribute depends on every input (FMI 2.0, section 2.2.8).
"""

from __future__ import annotations

import ctypes
import os
import shutil
import zipfile
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from cosim.errors import CosimError
from cosim.fmu.binaries import binary_path
from cosim.master.fmu_log import MessageLog, callbacks_for
from cosim.master.unit import (
    Port, Unit, UnitError, UnitVariable, status_name, value_family, value_problem,
)

__all__ = ["FmuUnit", "FmuLoadError", "parse_start"]


class FmuLoadError(CosimError, FileNotFoundError):
    """An FMU that does not exist or cannot be run here; names the file and the reason."""


def parse_start(type_: str, text) -> float | None:
    """The start value of a ``type_`` variable as a number (Boolean: 0.0/1.0); None for
    String or no start. Raises ValueError for text that is not a value of that type."""
    if text is None or type_ == "String":
        return None
    s = str(text).strip()
    if type_ == "Boolean":
        if s in ("true", "1"):
            return 1.0
        if s in ("false", "0"):
            return 0.0
        raise ValueError(f"not an FMI Boolean: {s!r}")
    if type_ in ("Integer", "Enumeration"):
        return float(int(s))
    return float(s)


class _Exchange:
    """The variables of one type family in a port: positions in the port's float64
    buffer, value references, a C buffer of the family's type and the ctypes function."""

    def __init__(self, dll, family: str, direction: str, positions, vrs, full: np.ndarray):
        from fmpy.fmi2 import fmi2Boolean, fmi2Integer, fmi2Real, fmi2ValueReference

        ctype = {"Real": fmi2Real, "Integer": fmi2Integer, "Boolean": fmi2Boolean}[family]
        self.name = f"fmi2{direction}{family}"
        self.call = getattr(dll, self.name)
        self.n = len(positions)
        self.positions = np.asarray(positions, dtype=np.intp)
        self.names: tuple[str, ...] = ()
        self.vr = (fmi2ValueReference * self.n)(*vrs)
        self.boolean = family == "Boolean"
        # A Real family covering the whole buffer in order works on it in place.
        self.in_place = family == "Real" and self.n == len(full) and list(positions) == list(range(self.n))
        dtype = np.float64 if family == "Real" else np.int32  # fmi2Integer, fmi2Boolean: int
        self.buffer = full if self.in_place else np.zeros(self.n, dtype=dtype)
        self.ptr = self.buffer.ctypes.data_as(ctypes.POINTER(ctype))


def _exchanges(unit: "FmuUnit", direction: str, names: Sequence[str], full: np.ndarray):
    v = unit.variables
    out = []
    for family in ("Real", "Integer", "Boolean"):
        pos = [i for i, n in enumerate(names) if value_family(v[n].type) == family]
        if pos:
            x = _Exchange(unit._slave.dll, family, direction, pos,
                          [v[names[i]].value_reference for i in pos], full)
            x.names = tuple(names[i] for i in pos)
            out.append(x)
    return tuple(out)


class _FmuPort(Port):
    def __init__(self, unit: "FmuUnit", inputs: Sequence[str], outputs: Sequence[str]):
        for n in (*inputs, *outputs):
            if value_family(unit.variables[n].type) is None:
                raise UnitError(f"{unit.name}: {unit.variables[n].type} variable {n!r} cannot be exchanged")
        self._unit = unit
        self._comp = unit._slave.component
        self._do = unit._slave.dll.fmi2DoStep
        self.inputs = np.zeros(len(inputs))
        self.outputs = np.zeros(len(outputs))
        self._set = _exchanges(unit, "Set", inputs, self.inputs)
        self._get = _exchanges(unit, "Get", outputs, self.outputs)

    def push(self) -> int:
        for x in self._set:
            if not x.in_place:
                x.buffer[:] = self.inputs[x.positions]  # integral by the connection rule
            code = x.call(self._comp, x.vr, x.n, x.ptr)
            if code > 1:
                self._unit._refused(x.name, x.names, code)
                return code
        return 0

    def step(self, t: float, h: float) -> int:
        return self._do(self._comp, t, h, 1)

    def pull(self) -> int:
        for x in self._get:
            code = x.call(self._comp, x.vr, x.n, x.ptr)
            if code > 1:
                self._unit._refused(x.name, x.names, code)
                return code
            if not x.in_place:
                self.outputs[x.positions] = (x.buffer != 0) if x.boolean else x.buffer
        return 0


def _archive_problem(path: Path) -> str | None:
    """What makes ``path`` unreadable as an FMU archive, or None."""
    if not zipfile.is_zipfile(path):
        return "not an FMU (not a zip archive)"
    with zipfile.ZipFile(path) as z:
        if "modelDescription.xml" not in z.namelist():
            return "no modelDescription.xml in the archive"
    return None


def _binary_problem(path: Path, model_identifier: str) -> str | None:
    """What is missing for this platform's binary of ``model_identifier``, or None."""
    from fmpy import platform

    with zipfile.ZipFile(path) as z:
        names = [n for n in z.namelist() if not n.endswith("/")]
    lib = binary_path(model_identifier)
    if lib in names:
        return None
    platforms = sorted({n.split("/")[1] for n in names if n.startswith("binaries/") and n.count("/") >= 2})
    has_sources = any(n.startswith("sources/") for n in names)
    hint = "; it ships sources/ (compile them for this platform first)" if has_sources else ""
    if platform not in platforms:
        has = f"it has: {', '.join(platforms)}" if platforms else "it has no binaries"
        return f"no binary for {platform}; {has}{hint}"
    here = [n.rsplit("/", 1)[1] for n in names if n.startswith(f"binaries/{platform}/")]
    return f"no {lib} (the modelIdentifier's library); binaries/{platform} has: {', '.join(sorted(here))}"


def _one_line(exc: BaseException) -> str:
    text = " ".join(str(exc).split())
    return text or type(exc).__name__


class FmuUnit(Unit):
    """An FMI 2.0 co-simulation FMU at ``path``, instantiated as ``name``."""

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
        problem = _archive_problem(self.path)
        if problem:
            raise FmuLoadError(f"{name}: {self.path}: {problem}")
        try:
            md = read_model_description(str(self.path))
        except Exception as exc:  # fmpy raises plain exceptions for broken descriptions
            raise FmuLoadError(f"{name}: {self.path}: cannot read modelDescription.xml: {_one_line(exc)}") from None
        if md.fmiVersion != "2.0":
            raise FmuLoadError(f"{name}: {self.path} is an FMI {md.fmiVersion} FMU; only FMI 2.0 is supported")
        if md.coSimulation is None:
            kind = "a Model Exchange FMU without Co-Simulation" if md.modelExchange else "not a Co-Simulation FMU"
            raise FmuLoadError(f"{name}: {self.path} is {kind}; the master runs FMI 2.0 Co-Simulation FMUs")
        problem = _binary_problem(self.path, md.coSimulation.modelIdentifier)
        if problem:
            raise FmuLoadError(f"{name}: {self.path}: {problem}")
        self.model_description = md
        variables = {}
        for sv in md.modelVariables:
            try:
                start = parse_start(sv.type, sv.start)
            except ValueError as exc:
                raise FmuLoadError(f"{name}: {self.path}: variable {sv.name!r}: start {exc}") from None
            variables[sv.name] = UnitVariable(
                sv.name, int(sv.valueReference), sv.causality, sv.type, start,
                sv.unit or "", sv.description or "",
            )
        self._variables = variables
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
        self._log = MessageLog()
        self._port_message = ""  # why a set or get in the loop failed (see _refused)
        self._callbacks = None
        self._unzipped = extract(str(self.path))
        self._slave = self._load()

    def _load(self):
        """The FMU2Slave with its library loaded (every FMI 2.0 CS function bound)."""
        from fmpy.fmi2 import FMU2Slave

        md = self.model_description
        lib = binary_path(md.coSimulation.modelIdentifier)
        cwd = os.getcwd()
        try:
            return FMU2Slave(
                guid=md.guid,
                unzipDirectory=self._unzipped,
                modelIdentifier=md.coSimulation.modelIdentifier,
                instanceName=self.name,
            )
        except Exception as exc:  # dlopen failed, or a missing FMI function
            os.chdir(cwd)  # fmpy changes into the library folder; after a failed dlopen it stays there
            detail = _one_line(exc).replace(str(self._unzipped), "")
            self.close()  # removes the extracted folder
            raise FmuLoadError(f"{self.name}: {self.path}: cannot load {lib}: {detail}") from None

    @property
    def variables(self) -> Mapping[str, UnitVariable]:
        return self._variables

    @property
    def output_dependencies(self) -> Mapping[str, tuple[str, ...]]:
        return self._deps

    def _refused(self, call: str, names: Sequence[str], code: int) -> None:
        """File why ``call`` on ``names`` failed as this unit's last message."""
        detail = self._log.last()
        which = ", ".join(names)
        self._port_message = f"{call} of {which} returned {status_name(code)}" + (f": {detail}" if detail else "")

    def _failure(self, what: str, code: int) -> str:
        detail = self.last_message()
        return f"{self.name}: {what} returned {status_name(code)}" + (f": {detail}" if detail else "")

    def _check(self, what: str, call) -> None:
        from fmpy.fmi1 import FMICallException

        try:
            call()
        except FMICallException as exc:
            raise UnitError(self._failure(what, exc.status)) from None

    def instantiate(self, start_time: float, stop_time: float) -> None:
        self._callbacks = callbacks_for(self._log)  # the FMU keeps a pointer: keep it alive
        try:
            self._slave.instantiate(callbacks=self._callbacks, loggingOn=False)
        except Exception as exc:
            detail = self.last_message()
            raise UnitError(f"{self.name}: fmi2Instantiate of {self.path} failed: {exc}"
                            + (f": {detail}" if detail else "")) from None
        self._instantiated = True
        self._check(
            "fmi2SetupExperiment",
            lambda: self._slave.setupExperiment(startTime=start_time, stopTime=stop_time),
        )

    def _typed(self, name: str, value: float):
        """``value`` as the Python value ``name``'s type takes (see
        :func:`~cosim.master.unit.value_problem`), refusing what does not fit."""
        var = self._variables[name]
        why = value_problem(var.type, float(value))
        if why:
            raise UnitError(f"{self.name}: {name!r} {why}")
        family = value_family(var.type)
        if family == "Integer":
            return int(value)
        if family == "Boolean":
            return bool(value)
        return float(value)

    def set_start(self, values: Mapping[str, float]) -> None:
        for name, value in values.items():
            var = self._variables.get(name)
            if var is None or var.causality not in ("parameter", "input"):
                raise UnitError(f"{self.name}: no parameter or input called {name!r}")
            v = self._typed(name, value)
            family = value_family(var.type)
            self._check(
                f"fmi2Set{family} of {name!r}",
                lambda: getattr(self._slave, f"set{family}")([var.value_reference], [v]),
            )

    def initialize(self) -> None:
        self._check("fmi2EnterInitializationMode", self._slave.enterInitializationMode)
        self._check("fmi2ExitInitializationMode", self._slave.exitInitializationMode)

    def read(self, names: Sequence[str]) -> np.ndarray:
        out = np.zeros(len(names))
        for i, n in enumerate(names):
            var = self._variables.get(n)
            if var is None:
                raise UnitError(f"{self.name}: no variable called {n!r}")
            family = value_family(var.type)
            if family is None:
                raise UnitError(f"{self.name}: cannot read {var.type} variable {n!r} as a number")
            got: list = []
            self._check(f"fmi2Get{family} of {n!r}",
                        lambda: got.extend(getattr(self._slave, f"get{family}")([var.value_reference])))
            out[i] = float(got[0] != 0) if family == "Boolean" else float(got[0])
        return out

    def bind(self, inputs: Sequence[str], outputs: Sequence[str], step_size: float) -> Port:
        return _FmuPort(self, inputs, outputs)

    def last_message(self) -> str:
        if self._port_message:
            return self._port_message
        return self._log.last()

    def messages(self) -> tuple[str, ...]:
        """The last messages this unit's FMU logged, oldest first."""
        return tuple(self._log.messages)

    def close(self) -> None:
        slave, self._slave = self._slave, None
        if slave is not None:
            if self._instantiated:
                self._instantiated = False
                try:
                    slave.terminate()
                except Exception:
                    pass  # a failed FMU may refuse to terminate; free it anyway
                try:
                    slave.freeInstance()  # also unloads the library
                except Exception:
                    pass
            else:
                try:
                    slave.freeLibrary()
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
