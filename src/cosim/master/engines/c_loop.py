"""The c engine: the stepping loop in C over FMI 2.0 and FMI 3.0 Co-Simulation FMUs
(ours or anyone's).

Python does what happens once: loading the FMUs, instantiation, start values, initial
links, initialisation and the propagation of the outputs at ``t0``
(:func:`cosim.master.engines.start.start`, shared with the Python loop). Then each unit
is asked for its FMU instance (:meth:`~cosim.master.unit.Unit.native_fmi`: the FMI
version, the instance handle, the function addresses, where each variable lives), and
``c_loop.c`` (compiled once and cached by content, :func:`cached_library`) receives
them with the schedule's arrays split by value family, and runs the communication steps
with the schedule's Gauss-Seidel or Jacobi semantics, returning to Python only at about a
hundred progress points (at most ``CHUNK_POINTS`` steps apart, so a call's points stay
a few MB however long the run). Any unit that answers ``native_fmi`` can be stepped here; one
that does not (in-process, isolated in a child process) is refused by name.

FMI 3.0 arrays are set and got whole, as the unit's own port does; the elements of an
input array that no connection feeds keep the values the FMU holds after the start
(read once before the first step). The FMUs' log messages still reach each unit's log
through the callbacks registered at instantiation, so a failure is reported with the
same unit, time, status name (fmi2Error, fmi3Error) and words as the Python loop's. A
doStep returning Discard returns to Python, which asks the unit whether it ended the
simulation (:meth:`~cosim.master.unit.Unit.ended`) and then records the last point as
the Python loop does (:func:`~cosim.master.engines.start.record_end`). The loop moves
numbers only: a schedule with String exchanges is refused
(:meth:`CEngine.schedule_problem`), and ``auto`` then picks the Python loop.

Checkpoints (:mod:`cosim.master.checkpoint`) fall between calls of the loop, where
Python holds the FMU instances: their states are saved and restored through the units
(``fmi2GetFMUstate``/``fmi3GetFMUState`` and serialisation), so the C loop itself
holds no state but the slot values, which the checkpoint carries.
"""

from __future__ import annotations

import ctypes
from importlib import resources
from typing import Sequence

import numpy as np

from cosim.master.checkpoint import open_session
from cosim.master.engines.compiled import cached_library
from cosim.master.engines.registry import Engine, UnitKind
from cosim.master.engines.start import Ended, call_failure, record_end, start
from cosim.master.recording import CHUNK_POINTS, Recorder, Recording
from cosim.master.unit import NativeFmi, StepError, Unit, UnitError, value_family

__all__ = ["CEngine", "c_loop_library"]

_FAMILIES = ("Real", "Integer", "Boolean")
#: per FMI version: the function of each family and direction, then doStep (c_loop.c's
#: enum order), and the FMI 3.0 type each family exchanges
_FNS = {
    "2.0": ("fmi2SetReal", "fmi2SetInteger", "fmi2SetBoolean",
            "fmi2GetReal", "fmi2GetInteger", "fmi2GetBoolean", "fmi2DoStep"),
    "3.0": ("fmi3SetFloat64", "fmi3SetInt32", "fmi3SetBoolean",
            "fmi3GetFloat64", "fmi3GetInt32", "fmi3GetBoolean", "fmi3DoStep"),
}
_FMI3_TYPES = ("Float64", "Int32", "Boolean")
_N_FNS = 7
_PHASES = ("inputs", "step", "outputs")

_p = ctypes.c_void_p


class _Exchange(ctypes.Structure):
    _fields_ = [("vr_off", _p), ("vr", _p), ("buf_off", _p), ("ent_off", _p),
                ("ent_buf", _p), ("ent_slot", _p), ("real", _p), ("int32", _p), ("boolean", _p)]


class _Loop(ctypes.Structure):
    _fields_ = [
        ("n_units", ctypes.c_longlong), ("order", _p), ("jacobi", ctypes.c_int),
        ("version", _p), ("instances", _p), ("fns", _p),
        ("inp", _Exchange), ("out", _Exchange),
        ("values", _p), ("n_record", ctypes.c_longlong), ("record_slots", _p), ("data", _p),
        ("data_first", ctypes.c_longlong),
    ]


_LIBRARY: ctypes.CDLL | None = None


def c_loop_library() -> ctypes.CDLL | None:
    """The compiled loop (None without a C compiler), loaded once per process."""
    global _LIBRARY  # a loaded library, not configuration: one per process is the point
    if _LIBRARY is None:
        source = resources.files("cosim.master.engines").joinpath("c_loop.c").read_text()
        path = cached_library("c_loop", source)
        if path is None:
            return None
        lib = ctypes.CDLL(str(path))
        lib.cosim_loop_run.restype = ctypes.c_longlong
        lib.cosim_loop_run.argtypes = [ctypes.POINTER(_Loop), ctypes.c_double, ctypes.c_double,
                                       ctypes.c_longlong, ctypes.c_longlong,
                                       ctypes.POINTER(ctypes.c_int)]
        _LIBRARY = lib
    return _LIBRARY


def _ptr(a: np.ndarray):
    return a.ctypes.data_as(ctypes.c_void_p)


class _Side:
    """One direction (inputs or outputs) of every unit, as c_loop.c's ``cosim_exchange``:
    CSR arrays by (unit, family) and the buffers, with the variable names of each
    (unit, family) for messages."""

    def __init__(self, units: Sequence[Unit], natives: Sequence[NativeFmi],
                 names: Sequence[Sequence[str]], slots_of) -> None:
        vr_off, vrs, buf_off, ent_off, ent_buf, ent_slot = [0], [], [0], [0], [], []
        self.labels: list[tuple[str, ...]] = []
        for u, (unit, native) in enumerate(zip(units, natives)):
            slots_u = slots_of(u)
            for f, family in enumerate(_FAMILIES):
                picked = [(n, int(s)) for n, s in zip(names[u], slots_u)
                          if value_family(unit.variables[n].type) == family]
                self.labels.append(tuple(n for n, _ in picked))
                if native.version == "3.0":
                    # whole arrays: each value reference once, its elements in a row
                    base: dict[int, int] = {}
                    size = 0
                    for n, s in picked:
                        e = native.element(n)
                        if e.fmi_type != _FMI3_TYPES[f]:
                            raise UnitError(f"{unit.name}: {e.fmi_type} variable {n!r} cannot be "
                                            "exchanged (FMI 3.0: Float64, Int32, Boolean)")
                        if e.value_reference not in base:
                            base[e.value_reference] = size
                            size += e.size
                            vrs.append(e.value_reference)
                        ent_buf.append(base[e.value_reference] + e.offset)
                        ent_slot.append(s)
                else:
                    for i, (n, s) in enumerate(picked):
                        vrs.append(native.element(n).value_reference)
                        ent_buf.append(i)
                        ent_slot.append(s)
                    size = len(picked)
                vr_off.append(len(vrs))
                buf_off.append(buf_off[-1] + size)
                ent_off.append(len(ent_slot))
        i64 = np.int64
        self.vr_off, self.buf_off, self.ent_off = (np.array(a, dtype=i64) for a in (vr_off, buf_off, ent_off))
        self.vr = np.array(vrs, dtype=np.uint32)
        self.ent_buf, self.ent_slot = np.array(ent_buf, dtype=i64), np.array(ent_slot, dtype=i64)
        n = max(int(self.buf_off[-1]), 1)
        self.real, self.int32, self.boolean = np.zeros(n), np.zeros(n, np.int32), np.zeros(n, np.bool_)

    def segment(self, u: int, f: int) -> tuple[np.ndarray, np.ndarray]:
        """The value references and the buffer segment of unit ``u``, family ``f``."""
        x = 3 * u + f
        buffer = (self.real, self.int32, self.boolean)[f]
        return (self.vr[self.vr_off[x]:self.vr_off[x + 1]],
                buffer[self.buf_off[x]:self.buf_off[x + 1]])

    def struct(self) -> _Exchange:
        return _Exchange(*(_ptr(a) for a in (self.vr_off, self.vr, self.buf_off, self.ent_off,
                                             self.ent_buf, self.ent_slot, self.real, self.int32,
                                             self.boolean)))


_GET3 = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_size_t,
                         ctypes.c_void_p, ctypes.c_size_t)


def _read_held_inputs(units, natives, side: _Side) -> None:
    """Fill the FMI 3.0 input segments that hold elements no connection feeds (of an input
    array fed in part) with the values the FMU holds now, so they keep them when the loop
    sets the whole array."""
    for u, (unit, native) in enumerate(zip(units, natives)):
        if native.version != "3.0":
            continue
        for f in range(3):
            vr, buf = side.segment(u, f)
            x = 3 * u + f
            if len(buf) == side.ent_off[x + 1] - side.ent_off[x]:
                continue  # every element is set from a slot each step: nothing to keep
            call = _FNS["3.0"][3 + f]
            code = _GET3(native.address(call))(native.instance, _ptr(vr), len(vr), _ptr(buf), len(buf))
            if code > 1:
                native.refused(call, side.labels[3 * u + f], code)
                raise UnitError(f"{unit.name}: {unit.last_message()}")


class CEngine(Engine):
    """The C loop over FMUs (see the module docstring)."""

    name = "c"
    unit_backend = "fmu"
    moves_text = False

    @classmethod
    def problem(cls, units: Sequence[UnitKind]) -> str | None:
        from cosim.toolchain import have_c_compiler

        if not have_c_compiler():
            return "no C compiler found (the c engine compiles its loop and the project FMUs)"
        for name, is_component, backend, isolated in units:
            if isolated:
                return f"unit {name!r} runs isolated in a child process; the c engine calls FMUs in this one"
            if backend == "inprocess":
                return f"unit {name!r} asks for backend 'inprocess'; the c engine steps FMUs"
        return None

    def simulate(self, units, schedule, experiment, start_values=None, initial_links=(),
                 progress=None, sinks=None, checkpointing=None, resume_from=None) -> Recording:
        h, n = experiment.step_size, experiment.n_steps
        rec = schedule.record_slots
        recorder = Recorder(schedule, experiment, sinks)
        # a hundred calls (progress points), of at most CHUNK_POINTS steps: the buffer the
        # loop writes the points of one call into (row 0: point k + 1), handed to the
        # recorder after the call, stays a few MB however long the run
        every = min(max(1, n // 100), CHUNK_POINTS)
        data = np.zeros((min(every, max(n, 1)), len(rec)))
        k_done, failure, ended = -1, None, None
        try:
            lib = c_loop_library()
            if lib is None:
                raise UnitError("the c engine needs a C compiler; none found")
            why = self.schedule_problem(schedule)
            if why:
                raise UnitError(f"the c engine cannot run this schedule: {why}")
            # the loop calls the FMUs directly; the ports serve the t0 propagation and the
            # last point of a run a unit ends
            # checkpoints fall between calls of the loop (every `every` steps from 0), where
            # Python holds the FMUs: their states are saved through the units
            session = open_session(checkpointing, resume_from, "c", schedule, experiment, recorder,
                                   units, stride=every)
            ports, values = start(units, schedule, experiment, start_values, initial_links)
            natives = [self._native(u) for u in units]
            k = 0
            if session is not None and session.resuming:
                k, saved = session.restore(units)
                values[:] = saved["values"]
            else:
                recorder.add(values[rec][None, :])
            k_done = k
            keep, loop = self._loop(units, natives, schedule, values, data)  # after a restore: held inputs read back
            fail = (ctypes.c_int * 4)()
            while k < n:
                k_end = min(n, k + every)
                loop.data_first = k + 1
                done = lib.cosim_loop_run(ctypes.byref(loop), experiment.start_time, h, k, k_end, fail)
                k_done = k + int(done)
                recorder.add(data[:int(done)])
                if k_done < k_end:
                    failure = self._failure(units, natives, keep, fail, experiment.time(k_done))
                    if isinstance(failure, Ended):
                        end, failure = failure, None
                        last = np.empty(len(rec))
                        record_end(ports, units, schedule, values, last,
                                   schedule.unit_names.index(end.unit), end.time)
                        recorder.add_end(last, end.time)
                        ended = end
                        k_done += 1
                    break
                k = k_end
                if progress is not None:
                    progress(k, n)
                if session is not None and k == session.next:
                    session.save(k, units, {"values": values.copy()})
        except StepError as exc:
            failure = exc
        finally:
            for unit in units:
                unit.close()
        return recorder.finish(failure, "c", ended)

    @staticmethod
    def _native(unit: Unit) -> NativeFmi:
        native = unit.native_fmi()
        if native is None:
            raise UnitError(f"{unit.name}: the c engine steps FMUs loaded in this process; "
                            f"this unit ({unit.backend}) is not one")
        if native.version not in _FNS:
            raise UnitError(f"{unit.name}: the c engine steps FMI 2.0 and 3.0 FMUs, "
                            f"got FMI {native.version}")
        return native

    @staticmethod
    def _loop(units, natives, schedule, values, data):
        n_units = schedule.n_units
        instances = (ctypes.c_void_p * n_units)()
        fns = (ctypes.c_void_p * (n_units * _N_FNS))()
        for u, (unit, native) in enumerate(zip(units, natives)):
            instances[u] = native.instance
            for j, fname in enumerate(_FNS[native.version]):
                try:
                    fns[u * _N_FNS + j] = native.address(fname)
                except (AttributeError, OSError):
                    raise UnitError(f"{unit.name}: its FMU does not export {fname}") from None
        version = np.array([int(nat.version[0]) for nat in natives], dtype=np.intc)
        ins = _Side(units, natives, schedule.input_names, schedule.input_slots_of)
        outs = _Side(units, natives, schedule.output_names, schedule.output_slots_of)
        _read_held_inputs(units, natives, ins)
        order = np.ascontiguousarray(schedule.order, dtype=np.int64)
        record = np.ascontiguousarray(schedule.record_slots, dtype=np.int64)
        keep = dict(instances=instances, fns=fns, version=version, ins=ins, outs=outs,
                    order=order, record=record, values=values, data=data)
        loop = _Loop(n_units, _ptr(order), int(schedule.algorithm == "jacobi"), _ptr(version),
                     ctypes.cast(instances, ctypes.c_void_p), ctypes.cast(fns, ctypes.c_void_p),
                     ins.struct(), outs.struct(), _ptr(values), len(record), _ptr(record), _ptr(data), 1)
        return keep, loop

    @staticmethod
    def _failure(units, natives, keep, fail, t: float) -> StepError | Ended:
        u, phase, status, family = (int(fail[i]) for i in range(4))
        unit, native = units[u], natives[u]
        if phase != 1:  # a refused value: name the call and the variables, as the unit's port does
            side = keep["ins"] if phase == 0 else keep["outs"]
            native.refused(_FNS[native.version][family + (0 if phase == 0 else 3)],
                           side.labels[3 * u + family], status)
        return call_failure(unit, t, status, _PHASES[phase])
