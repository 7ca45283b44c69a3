"""FMU backend: any FMI 2.0 Co-Simulation FMU, given by path, as a :class:`Unit`.

Ours or anyone's. Read with fmpy (``read_model_description``, ``FMU2Slave``) after the
archive is checked and extracted here (:func:`extract_fmu`): what makes an FMU unusable
(not a zip, an entry escaping the extraction folder by ``..``, an absolute path or a
symbolic link, more than :data:`MAX_EXTRACTED_BYTES` unpacked, no or a malformed
modelDescription.xml, another FMI version, Model Exchange only, no binary for this
platform, a library that does not load) is one :class:`FmuLoadError` line naming the file
and what is wrong; nothing is written but the one temporary folder, removed on failure.

Types. Value references are unique per type only (FMI 2.0, section 2.2.7), so each
variable is read and written with the function of its type: ``fmi2Get/SetReal``,
``...Integer`` (also Enumeration) and ``...Boolean``. The master exchanges every value
as float64 (Integer as the number, Boolean as 0.0/1.0; see
:func:`~cosim.master.unit.connection_problem` for which connections are allowed).
Boolean starts (``start="false"``) are read as 0.0/1.0. String variables travel as text
(:meth:`FmuUnit.bind_text`, ``fmi2Get/SetString``) beside the numbers.

Before initialisation, inputs and every variable with ``initial`` exact or approx can be
given a start value (:func:`~cosim.master.unit.start_problem`), checked against the model
description (:func:`~cosim.master.unit.typed_value`). Any variable can be recorded.
An FMU that ends the simulation itself (a doStep returning fmi2Discard with
``fmi2Terminated`` true) reports the time it reached through :meth:`FmuUnit.ended`.

In the stepping loop the port calls the raw ctypes functions on value-reference arrays
and numpy buffers prepared once, one call per type present (about 2-3 us a call,
against 5-7 us through fmpy's wrapper methods). The FMU's log messages are kept per
unit (:mod:`cosim.master.units.fmi.log`), so a failed step is reported with the FMU's own words.

Output dependencies come from ``<ModelStructure><Outputs>``; an output without a
``dependencies`` attribute depends on every input (FMI 2.0, section 2.2.8).
"""

from __future__ import annotations

import ctypes
import os
import re
import shutil
import stat
import tempfile
import zipfile
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from cosim.errors import CosimError
from cosim.build.binaries import binary_path
from cosim.master.units.fmi.log import MessageLog, callbacks_for
from cosim.master.unit import (
    FmiElement, NativeFmi, Port, TextPort, Unit, UnitError, UnitVariable, start_problem,
    status_name, typed_value, value_family,
)

__all__ = ["FmuUnit", "FmuLoadError", "parse_start", "extract_fmu", "archive_problem",
           "default_experiment", "release_slave", "MAX_EXTRACTED_BYTES"]

#: the most an FMU archive may unpack to (bytes); a larger one is refused unextracted
MAX_EXTRACTED_BYTES = 1 << 30


class FmuLoadError(CosimError, FileNotFoundError):
    """An FMU that does not exist or cannot be run here; names the file and the reason."""


def parse_start(type_: str, text) -> float | str | None:
    """The start value of a ``type_`` variable as a number (Boolean: 0.0/1.0), the text
    for String, None for no start. Raises ValueError for text that is not a value of that
    type."""
    if text is None:
        return None
    if type_ == "String":
        return str(text)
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


def _entry_problem(info: zipfile.ZipInfo) -> str | None:
    """Why one archive entry may not be extracted, or None."""
    name = info.filename
    if name.startswith(("/", "\\")) or re.match(r"^[A-Za-z]:", name):
        return "has an absolute path"
    if ".." in re.split(r"[/\\]", name):
        return "escapes the extraction folder (..)"
    if stat.S_ISLNK(info.external_attr >> 16):
        return "is a symbolic link"
    return None


def archive_problem(path: Path, limit: int | None = None) -> str | None:
    """What makes ``path`` unusable as an FMU archive before anything is extracted, or
    None: not a zip, an entry that would land outside the extraction folder, more than
    ``limit`` bytes (default :data:`MAX_EXTRACTED_BYTES`) unpacked, no modelDescription.xml."""
    limit = MAX_EXTRACTED_BYTES if limit is None else limit
    if not zipfile.is_zipfile(path):
        return "not an FMU (not a zip archive)"
    try:
        with zipfile.ZipFile(path) as z:
            infos = z.infolist()
    except (zipfile.BadZipFile, OSError) as exc:
        return f"not a readable zip archive: {_one_line(exc)}"
    for info in infos:
        why = _entry_problem(info)
        if why:
            return f"archive entry {info.filename!r} {why}; refused"
    total = sum(i.file_size for i in infos)
    if total > limit:
        return f"the archive unpacks to {total} bytes, more than the limit of {limit} bytes; refused"
    if "modelDescription.xml" not in {i.filename for i in infos}:
        return "no modelDescription.xml in the archive"
    return None


def extract_fmu(path: Path, limit: int | None = None) -> str:
    """Extract the archive ``path`` (checked by :func:`archive_problem`) into a new
    temporary folder and return it. Each entry is written inside that folder only and
    counted as it is unpacked (an entry declaring fewer bytes than it holds is refused);
    on any problem the folder is removed and :class:`FmuLoadError` raised (the message
    without the file, which the caller adds)."""
    limit = MAX_EXTRACTED_BYTES if limit is None else limit
    root = Path(tempfile.mkdtemp(prefix="cosim-fmu-")).resolve()
    written = 0
    try:
        with zipfile.ZipFile(path) as z:
            for info in z.infolist():
                target = (root / info.filename).resolve()
                if root not in target.parents and target != root:
                    raise FmuLoadError(f"archive entry {info.filename!r} escapes the extraction folder; refused")
                if info.is_dir():
                    target.mkdir(parents=True, exist_ok=True)
                    continue
                target.parent.mkdir(parents=True, exist_ok=True)
                with z.open(info) as src, open(target, "wb") as dst:
                    while chunk := src.read(1 << 20):
                        written += len(chunk)
                        if written > limit:
                            raise FmuLoadError(f"the archive unpacks to more than the limit of {limit} bytes; refused")
                        dst.write(chunk)
    except FmuLoadError:
        shutil.rmtree(root, ignore_errors=True)
        raise
    except (zipfile.BadZipFile, OSError, EOFError) as exc:
        shutil.rmtree(root, ignore_errors=True)
        raise FmuLoadError(f"cannot extract the archive: {_one_line(exc)}") from None
    return str(root)


def default_experiment(path: str | Path) -> dict[str, float]:
    """The ``<DefaultExperiment>`` of the FMU at ``path``: a dict with the keys it gives
    of ``start_time``, ``stop_time``, ``step_size`` (s); empty when it gives none. Raises
    :class:`FmuLoadError` (one line) for an archive that cannot be read."""
    from fmpy import read_model_description

    path = Path(path)
    if not path.is_file():
        raise FmuLoadError(f"FMU not found: {path}")
    problem = archive_problem(path)
    if problem:
        raise FmuLoadError(f"{path}: {problem}")
    try:
        de = read_model_description(str(path)).defaultExperiment
    except Exception as exc:  # fmpy raises plain exceptions for broken descriptions
        raise FmuLoadError(f"{path}: cannot read modelDescription.xml: {_one_line(exc)}") from None
    if de is None:
        return {}
    out = {}
    for key, attr in (("start_time", "startTime"), ("stop_time", "stopTime"), ("step_size", "stepSize")):
        text = getattr(de, attr, None)
        if text is not None:
            try:
                out[key] = float(text)
            except ValueError:
                raise FmuLoadError(f"{path}: DefaultExperiment {attr}={text!r} is not a number") from None
    return out


def _number(text) -> float | None:
    return None if text is None else float(text)


def _unit_variable(sv) -> UnitVariable:
    """The :class:`UnitVariable` of one fmpy ScalarVariable (declared type filled in)."""
    declared = sv.declaredType
    items = ()
    if sv.type == "Enumeration" and declared is not None:
        items = tuple((i.name, int(i.value)) for i in declared.items)
    return UnitVariable(
        sv.name, int(sv.valueReference), sv.causality, sv.type, parse_start(sv.type, sv.start),
        sv.unit or getattr(declared, "unit", None) or "", sv.description or "",
        sv.variability or "", sv.initial or "",
        _number(sv.min if sv.min is not None else getattr(declared, "min", None)),
        _number(sv.max if sv.max is not None else getattr(declared, "max", None)),
        declared.name if declared is not None else "", items,
    )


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


def release_slave(slave, instantiated: bool, unzipped) -> None:
    """Terminate and free an fmpy slave (FMI 2.0 or 3.0; None: nothing) and remove its
    extracted folder. A failed FMU may refuse to terminate: it is freed anyway."""
    if slave is not None:
        calls = (slave.terminate, slave.freeInstance) if instantiated else (slave.freeLibrary,)
        for call in calls:  # freeInstance also unloads the library
            try:
                call()
            except Exception:
                pass
    if unzipped is not None:
        shutil.rmtree(unzipped, ignore_errors=True)


def _one_line(exc: BaseException) -> str:
    text = " ".join(str(exc).split())
    return text or type(exc).__name__


class FmuUnit(Unit):
    """An FMI 2.0 co-simulation FMU at ``path``, instantiated as ``name``."""

    backend = "fmu"

    def __init__(self, path: str | Path, name: str) -> None:
        from fmpy import read_model_description

        self.path = Path(path)
        self.name = name
        self._slave = None
        self._unzipped = None
        self._instantiated = False
        if not self.path.is_file():
            raise FmuLoadError(f"{name}: FMU not found: {self.path}")
        problem = archive_problem(self.path)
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
                variables[sv.name] = _unit_variable(sv)
            except ValueError as exc:
                raise FmuLoadError(f"{name}: {self.path}: variable {sv.name!r}: start {exc}") from None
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
        try:
            self._unzipped = extract_fmu(self.path)
        except FmuLoadError as exc:
            raise FmuLoadError(f"{name}: {self.path}: {exc}") from None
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

    def set_start(self, values: Mapping[str, float | str]) -> None:
        """Set start values before :meth:`initialize`: inputs and variables with initial
        exact or approx (:func:`~cosim.master.unit.start_problem`), each checked against
        the model description (:func:`~cosim.master.unit.typed_value`)."""
        for name, value in values.items():
            var = self._variables.get(name)
            if var is None:
                raise UnitError(f"{self.name}: no variable called {name!r}")
            why = start_problem(var)
            if why:
                raise UnitError(f"{self.name}: {name!r} {why}")
            try:
                v = typed_value(var, value)
            except ValueError as exc:
                raise UnitError(f"{self.name}: {name!r} {exc}") from None
            family = value_family(var.type) or "String"
            v = {"Integer": int, "Boolean": bool, "Real": float, "String": str}[family](v)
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

    def read_text(self, names: Sequence[str]) -> list[str]:
        port = _FmuTextPort(self, (), names)
        if port.pull() > 1:
            raise UnitError(f"{self.name}: {self._port_message}")
        return list(port.outputs)

    def record_problem(self, name: str) -> str | None:
        """Any variable of an FMU can be read after initialisation (fmi2GetXXX)."""
        if name not in self._variables:
            return f"{self.name!r} has no variable {name!r}"
        return None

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

    def native_fmi(self) -> NativeFmi | None:
        slave = self._slave
        if slave is None or not self._instantiated:
            return None
        dll = slave.dll

        def address(fn: str) -> int:
            return ctypes.cast(getattr(dll, fn), ctypes.c_void_p).value

        def element(name: str) -> FmiElement:
            v = self._variables[name]
            return FmiElement(v.type, v.value_reference)
        return NativeFmi("2.0", slave.component, address, element, self._refused)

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
        release_slave(slave, self._instantiated, self._unzipped)
        self._instantiated = False
        self._unzipped = None

    def __del__(self) -> None:
        try:
            self.close()
        except Exception:
            pass
