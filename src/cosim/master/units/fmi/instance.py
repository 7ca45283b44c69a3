"""One running FMU instance as a :class:`~cosim.master.unit.Unit`: what FMI 2.0 and 3.0 share.

:class:`FmiUnit` is built on an :class:`~cosim.master.units.fmi.archive.FmuArchive`
(checked, parsed and extracted once per content) and loads the library from a folder
of its own (:meth:`~cosim.master.units.fmi.archive.FmuArchive.instance_folder`), so two
units of one FMU do not share the library's global state. Here, for both versions:
variables and dependencies (the archive's), the FMU's log (:mod:`.log`), start values
(:meth:`FmiUnit.set_start`: :func:`~cosim.master.unit.start_problem` and
:func:`~cosim.master.unit.typed_value`, so type, 32-bit range, min/max and Enumeration
items are checked the same way), reading values, recording any variable, the native
handle for engines (:meth:`FmiUnit.native_fmi`), closing; and the stepping exchange
(:class:`FmiPort`): raw ctypes Get/Set calls on value-reference arrays and numpy buffers
prepared once, one call per Get/Set function present (about 2-3 us a call, against 5-7
us through fmpy's wrapper methods).

A version (:mod:`.fmi2`, :mod:`.fmi3`) gives its data (:attr:`FmiUnit.VERSION`, see
:mod:`.versions`: status names, type table, function names), its fmpy slave class, and
the calls whose signatures differ: instantiate, initialise, doStep (its port's
:meth:`~cosim.master.unit.Port.step`).
"""

from __future__ import annotations

import ctypes
import os
import shutil
from pathlib import Path
from typing import ClassVar, Mapping, Sequence

import numpy as np

from cosim.master.unit import (
    FmiElement, NativeFmi, Port, Unit, UnitError, UnitVariable, start_problem, typed_value,
    value_family,
)
from cosim.master.units.fmi.archive import FmuArchive, FmuLoadError
from cosim.master.units.fmi.log import MessageLog
from cosim.master.units.fmi.versions import FmiVersion

__all__ = ["FmiUnit", "FmiPort", "Exchange", "exchanges"]


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split()) or type(exc).__name__


class Exchange:
    """The variables of one Get/Set function in a port: the value references of the
    (FMI 3.0: whole) variables involved, a C buffer of all their values, and where each
    port entry sits in it. ``args`` are the call's arguments after the instance."""

    def __init__(self, unit: "FmiUnit", function: str, direction: str, names: Sequence[str],
                 positions: Sequence[int], full: np.ndarray | None = None):
        version = unit.VERSION
        elements = [unit._elements[names[i]] for i in positions]
        kind = version.types[elements[0].fmi_type]
        vrs: list[int] = []
        base: dict[int, int] = {}  # value reference -> where its values start in the buffer
        n_values = 0
        for e in elements:
            if e.value_reference not in base:
                base[e.value_reference] = n_values
                n_values += e.size
                vrs.append(e.value_reference)
        self.name = f"{version.prefix}{direction}{function}"
        self.call = getattr(unit._slave.dll, self.name)
        self.names = tuple(names[i] for i in positions)
        self.positions = np.asarray(positions, dtype=np.intp)
        self.slots = np.asarray([base[e.value_reference] + e.offset for e in elements], dtype=np.intp)
        self.n_values = n_values
        self.whole = self.slots.tolist() == list(range(self.n_values))  # every value, in order
        self.partial = self.n_values > len(self.slots)  # array elements outside the port
        self.boolean = kind.unit_type == "Boolean"
        # A float64 function covering the whole port buffer in order works on it in place.
        self.in_place = (full is not None and kind.dtype is np.float64 and self.whole
                         and len(full) == self.n_values and list(positions) == list(range(len(full))))
        self.buffer = full if self.in_place else np.zeros(self.n_values, dtype=kind.dtype)
        self.ptr = self.buffer.ctypes.data_as(ctypes.POINTER(kind.ctype))
        self.vr = (ctypes.c_uint32 * len(vrs))(*vrs)
        nvr = len(vrs)
        self.args = (unit._slave.component, self.vr, nvr, self.ptr) + ((self.n_values,) if version.counted else ())
        if direction == "Set" and self.partial:
            # Unconnected elements of an input array keep what the FMU holds (a start
            # value set on them included): ports are bound after initialisation, so read
            # the arrays once; the declared starts only if the FMU refuses that read.
            getter = getattr(unit._slave.dll, f"{version.prefix}Get{function}")
            if getter(*self.args) > 1:
                for name, e in unit._elements.items():
                    if e.value_reference in base and unit.VERSION.types.get(e.fmi_type) is kind:
                        start = unit.variables[name].start
                        self.buffer[base[e.value_reference] + e.offset] = 0 if start is None else start

    def put(self, values: np.ndarray) -> None:
        """Copy the port entries ``values`` (float64, integral where the type is) into the buffer."""
        if self.whole:
            self.buffer[:] = values[self.positions]
        else:
            self.buffer[self.slots] = values[self.positions]

    def take(self, values: np.ndarray) -> None:
        """Copy the buffer into the port entries ``values`` (Booleans as 0.0/1.0)."""
        got = self.buffer if self.whole else self.buffer[self.slots]
        values[self.positions] = (got != 0) if self.boolean else got


def exchanges(unit: "FmiUnit", direction: str, names: Sequence[str],
              full: np.ndarray | None = None) -> tuple[Exchange, ...]:
    """One :class:`Exchange` per Get/Set function the variables ``names`` need, in the
    order of the version's type table."""
    types = unit.VERSION.types
    out = []
    for function in dict.fromkeys(t.function for t in types.values()):
        pos = [i for i, n in enumerate(names) if types[unit._elements[n].fmi_type].function == function]
        if pos:
            out.append(Exchange(unit, function, direction, names, pos, full))
    return tuple(out)


class FmiPort(Port):
    """The numeric exchange of an :class:`FmiUnit` in the stepping loop; a version's port
    adds :meth:`step` (doStep's signature differs)."""

    def __init__(self, unit: "FmiUnit", inputs: Sequence[str], outputs: Sequence[str]):
        for n in (*inputs, *outputs):
            unit._exchangeable(n)
        self._unit = unit
        self.inputs = np.zeros(len(inputs))
        self.outputs = np.zeros(len(outputs))
        self._set = exchanges(unit, "Set", inputs, self.inputs)
        self._get = exchanges(unit, "Get", outputs, self.outputs)

    def push(self) -> int:
        for x in self._set:
            if not x.in_place:
                x.put(self.inputs)  # integral by the connection rule
            code = x.call(*x.args)
            if code > 1:
                self._unit._refused(x.name, x.names, code)
                return code
        return 0

    def pull(self) -> int:
        for x in self._get:
            code = x.call(*x.args)
            if code > 1:
                self._unit._refused(x.name, x.names, code)
                return code
            if not x.in_place:
                x.take(self.outputs)
        return 0


class FmiUnit(Unit):
    """An FMU of :attr:`VERSION` at ``path``, instantiated as ``name``; load failures are
    one :class:`~cosim.master.units.fmi.archive.FmuLoadError` line ``NAME: PATH: what``."""

    backend = "fmu"
    #: the FMI version's data (set by each version's class)
    VERSION: ClassVar[FmiVersion]

    def __init__(self, path: str | Path, name: str) -> None:
        self.path = Path(path)
        self.name = name
        self._slave = None
        self._folder: Path | None = None
        self._instantiated = False
        self._port_message = ""  # why a set or get in the loop failed (see _refused)
        try:
            archive = FmuArchive.open(self.path)
        except FmuLoadError as exc:
            raise FmuLoadError(f"{name}: {exc}") from None
        if archive.fmi_version != self.VERSION.version:
            raise FmuLoadError(f"{name}: {self.path} is an FMI {archive.fmi_version} FMU; "
                               f"{type(self).__name__} runs FMI {self.VERSION.version} "
                               "(open_fmu picks the class by version)")
        problem = archive.run_problem()
        if problem:
            raise FmuLoadError(f"{name}: {self.path}: {problem}")
        self.archive = archive
        self.model_description = archive.model_description
        self._variables = archive.variables
        self._elements: Mapping[str, FmiElement] = archive.elements
        self._log = MessageLog()
        try:
            self._folder = archive.instance_folder()
        except FmuLoadError as exc:
            raise FmuLoadError(f"{name}: {exc}") from None
        self._slave = self._load()

    # -- what each version gives ------------------------------------------------------
    def _slave_class(self):
        """fmpy's slave class of this version (FMU2Slave, FMU3Slave)."""
        raise NotImplementedError

    def _set_text(self, name: str, value: str) -> None:
        """Set the String variable ``name`` before initialisation."""
        raise UnitError(f"{self.name}: {name!r} is String; an FMI {self.VERSION.version} unit "
                        "exchanges no String variables")

    # -- shared -----------------------------------------------------------------------
    def _load(self):
        """The fmpy slave with its library loaded from this instance's folder."""
        cwd = os.getcwd()
        archive = self.archive
        try:
            return self._slave_class()(guid=archive.token, unzipDirectory=str(self._folder),
                                       modelIdentifier=archive.model_identifier, instanceName=self.name)
        except Exception as exc:  # dlopen failed, or a missing FMI function
            os.chdir(cwd)  # fmpy changes into the library folder; after a failed dlopen it stays there
            detail = _one_line(exc).replace(str(self._folder), "")
            self.close()  # removes the instance folder
            raise FmuLoadError(f"{self.name}: {self.path}: cannot load {archive.library}: {detail}") from None

    @property
    def variables(self) -> Mapping[str, UnitVariable]:
        """The archive's variables (FMI 3.0 arrays as elements)."""
        return self.archive.variables

    @property
    def output_dependencies(self) -> Mapping[str, tuple[str, ...]]:
        """The archive's output dependencies."""
        return self.archive.output_dependencies

    def status_text(self, code: int) -> str:
        return self.VERSION.status(code)

    def _refused(self, call: str, names: Sequence[str], code: int) -> None:
        """File why ``call`` on ``names`` failed as this unit's last message."""
        detail = self._log.last()
        self._port_message = (f"{call} of {', '.join(names)} returned {self.VERSION.status(code)}"
                              + (f": {detail}" if detail else ""))

    def _failure(self, what: str, code: int) -> str:
        detail = self.last_message()
        return f"{self.name}: {what} returned {self.VERSION.status(code)}" + (f": {detail}" if detail else "")

    def _check(self, what: str, code: int) -> None:
        """Raise :class:`UnitError` if the C call ``what`` returned ``code`` > Warning."""
        if code > 1:
            raise UnitError(self._failure(what, code))

    def _fmpy(self, what: str, call) -> None:
        """Run an fmpy slave method; a refused call becomes a :class:`UnitError`."""
        try:
            call()
        except Exception as exc:  # fmpy's FMICallException carries the status
            raise UnitError(self._failure(what, getattr(exc, "status", 3))) from None

    def _variable(self, name: str) -> UnitVariable:
        var = self._variables.get(name)
        if var is None:
            raise UnitError(f"{self.name}: no variable called {name!r}")
        return var

    def _exchangeable(self, name: str) -> None:
        """Raise unless ``name`` travels through the float64 slots."""
        self._variable(name)
        if self._elements[name].fmi_type not in self.VERSION.types:
            raise UnitError(f"{self.name}: {self._elements[name].fmi_type} variable {name!r} cannot be "
                            f"exchanged (FMI {self.VERSION.version}: {', '.join(self.VERSION.types)})")

    def _transfer(self, direction: str, names: Sequence[str], values: np.ndarray | None = None) -> np.ndarray:
        """Get or set ``names`` (any order) outside the loop; returns the values. Setting
        some elements of an array keeps the others (they are read first)."""
        out = np.zeros(len(names))
        for x in exchanges(self, direction, names):
            quoted = ", ".join(repr(n) for n in x.names)
            if direction == "Set":
                if x.partial:
                    (current,) = exchanges(self, "Get", x.names)
                    self._check(f"{current.name} of {quoted}", current.call(*current.args))
                    x.buffer[:] = current.buffer
                x.put(values)
            self._check(f"{x.name} of {quoted}", x.call(*x.args))
            x.take(out)
        return out

    def set_start(self, values: Mapping[str, float | str]) -> None:
        """Set start values before :meth:`initialize`: inputs and variables with initial
        exact or approx (:func:`~cosim.master.unit.start_problem`), each checked against
        the model description (:func:`~cosim.master.unit.typed_value`), one at a time."""
        for name, value in values.items():
            var = self._variable(name)
            why = start_problem(var)
            if why:
                raise UnitError(f"{self.name}: {name!r} {why}")
            try:
                v = typed_value(var, value)
            except ValueError as exc:
                raise UnitError(f"{self.name}: {name!r} {exc}") from None
            if var.type == "String":
                self._set_text(name, v)
            else:
                self._exchangeable(name)
                self._transfer("Set", [name], np.array([v], dtype=float))

    def read(self, names: Sequence[str]) -> np.ndarray:
        for n in names:
            var = self._variable(n)
            if value_family(var.type) is None or self._elements[n].fmi_type not in self.VERSION.types:
                raise UnitError(f"{self.name}: cannot read {var.type} variable {n!r} as a number")
        return self._transfer("Get", list(names))

    def record_problem(self, name: str) -> str | None:
        """Any variable of an FMU can be read after initialisation (Get functions)."""
        if name not in self._variables:
            return f"{self.name!r} has no variable {name!r}"
        return None

    def native_fmi(self) -> NativeFmi | None:
        slave = self._slave
        if slave is None or not self._instantiated:
            return None
        dll = slave.dll

        def address(fn: str) -> int:
            return ctypes.cast(getattr(dll, fn), ctypes.c_void_p).value

        return NativeFmi(self.VERSION.version, slave.component, address, self._elements.__getitem__,
                         self._refused)

    def last_message(self) -> str:
        return self._port_message or self._log.last()

    # -- state for checkpoints: the FMU's own serialised FMU state -----------------------
    def state_problem(self) -> str | None:
        cs = self.model_description.coSimulation
        suffix = "State" if self.VERSION.version != "2.0" else "state"
        missing = [f"can{what}FMU{suffix}" for what, ok in
                   (("GetAndSet", cs.canGetAndSetFMUstate), ("Serialize", cs.canSerializeFMUstate)) if not ok]
        if missing:
            return (f"{self.name}: its FMU {self.path.name} does not declare {' and '.join(missing)} "
                    "in modelDescription.xml, so its state cannot be saved")
        return None

    def _state_call(self, what: str, call):
        try:
            return call()
        except Exception as exc:  # fmpy raises on a refused call; the FMU's words are in the log
            detail = self.last_message()
            status = self.VERSION.status(getattr(exc, "status", 3))
            raise UnitError(f"{self.name}: {self.VERSION.prefix}{what} returned {status}"
                            + (f": {detail}" if detail else "")) from None

    def save_state(self) -> bytes:
        why = self.state_problem()
        if why:
            raise UnitError(why)
        slave, fmu = self._slave, "FMUstate" if self.VERSION.version == "2.0" else "FMUState"
        state = self._state_call(f"Get{fmu}", slave.getFMUState)
        try:
            return bytes(self._state_call(f"Serialize{fmu}", lambda: slave.serializeFMUState(state)))
        finally:
            self._state_call(f"Free{fmu}", lambda: slave.freeFMUState(state))

    def restore_state(self, state: bytes) -> None:
        slave = self._slave
        v2 = self.VERSION.version == "2.0"
        fmu = "FMUstate" if v2 else "FMUState"
        st = self._state_call("DeSerializeFMUstate" if v2 else "DeserializeFMUState",
                              lambda: slave.deserializeFMUState(bytes(state)))
        try:
            self._state_call(f"Set{fmu}", lambda: slave.setFMUState(st))
        finally:
            self._state_call(f"Free{fmu}", lambda: slave.freeFMUState(st))

    def messages(self) -> tuple[str, ...]:
        """The last messages this unit's FMU logged, oldest first."""
        return tuple(self._log.messages)

    def close(self) -> None:
        """Terminate and free the instance (a failed FMU may refuse to terminate: it is
        freed anyway) and remove its folder; safe to call twice."""
        slave, self._slave = self._slave, None
        if slave is not None:
            calls = (slave.terminate, slave.freeInstance) if self._instantiated else (slave.freeLibrary,)
            for call in calls:  # freeInstance also unloads the library
                try:
                    call()
                except Exception:
                    pass
        self._instantiated = False
        folder, self._folder = self._folder, None
        if folder is not None:
            shutil.rmtree(folder, ignore_errors=True)

    def __del__(self) -> None:
        try:
            self.close()
        except Exception:
            pass
