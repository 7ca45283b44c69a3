"""The c engine: the stepping loop in C over FMI 2.0 Co-Simulation FMUs (ours or anyone's).

Python does what happens once: loading the FMUs (:class:`~cosim.master.units.fmi.fmi2.FmuUnit`,
fmpy), instantiation, start values, initial links, initialisation and the propagation of
the outputs at ``t0`` (:func:`cosim.master.engines.start.start`, shared with the Python loop).
Then ``c_loop.c`` (compiled once and cached by content, :func:`cached_library`) receives
each FMU's raw fmi2 function pointers and component handle and the schedule's arrays
split by value family, and runs the communication steps with the schedule's Gauss-Seidel
or Jacobi semantics, returning to Python only at about a hundred progress points. The
FMUs' log messages still reach each unit's log through the callbacks fmpy registered, so
a failure is reported with the same unit, time, status and words as the Python loop's.
A doStep returning fmi2Discard returns to Python, which asks the FMU whether it ended the
simulation (:meth:`~cosim.master.unit.Unit.ended`) and then records the last point as
the Python loop does (:func:`~cosim.master.engines.start.record_end`). The loop moves numbers
only: a schedule with String exchanges is refused (:meth:`CEngine.schedule_problem`), and
``auto`` then picks the Python loop.
"""

from __future__ import annotations

import ctypes
from importlib import resources
from typing import Sequence

import numpy as np

from cosim.master.engines.compiled import cached_library
from cosim.master.engines.registry import Engine, UnitKind
from cosim.master.units.fmi.fmi2 import FmuUnit
from cosim.master.engines.start import Ended, call_failure, record_end, start
from cosim.master.recording import Recording, finish
from cosim.master.unit import StepError, UnitError, value_family

__all__ = ["CEngine", "c_loop_library"]

_FAMILIES = ("Real", "Integer", "Boolean")
_FNS = ("fmi2SetReal", "fmi2SetInteger", "fmi2SetBoolean",
        "fmi2GetReal", "fmi2GetInteger", "fmi2GetBoolean", "fmi2DoStep")
_PHASES = ("inputs", "step", "outputs")

_p = ctypes.c_void_p


class _Loop(ctypes.Structure):
    _fields_ = [
        ("n_units", ctypes.c_longlong), ("order", _p), ("jacobi", ctypes.c_int),
        ("components", _p), ("fns", _p),
        ("in_off", _p), ("in_vr", _p), ("in_slot", _p),
        ("out_off", _p), ("out_vr", _p), ("out_slot", _p),
        ("values", _p), ("n_record", ctypes.c_longlong), ("record_slots", _p),
        ("data", _p), ("real_buf", _p), ("int_buf", _p),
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


def _split(units: Sequence[FmuUnit], names: Sequence[Sequence[str]], slots_of) -> tuple:
    """CSR arrays by (unit, family): offsets (3 n + 1), value references, slots, and the
    variable names of each (unit, family) for messages."""
    offsets, vrs, slots, labels = [0], [], [], []
    for u, unit in enumerate(units):
        slots_u = slots_of(u)
        for family in _FAMILIES:
            picked = [(n, int(s)) for n, s in zip(names[u], slots_u)
                      if value_family(unit.variables[n].type) == family]
            vrs += [unit.variables[n].value_reference for n, _ in picked]
            slots += [s for _, s in picked]
            labels.append(tuple(n for n, _ in picked))
            offsets.append(len(vrs))
    return (np.array(offsets, dtype=np.int64), np.array(vrs, dtype=np.uint32),
            np.array(slots, dtype=np.int64), labels)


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
            if backend == "fmu3":
                return f"unit {name!r} is an FMI 3.0 FMU; the c engine steps FMI 2.0 FMUs"
        return None

    def simulate(self, units, schedule, experiment, start_values=None, initial_links=(),
                 progress=None) -> Recording:
        h, n = experiment.step_size, experiment.n_steps
        rec = schedule.record_slots
        data = np.zeros((n + 1, len(rec)))
        k_done, failure, ended = -1, None, None
        try:
            for u in units:
                if not isinstance(u, FmuUnit):
                    raise UnitError(f"{u.name}: the c engine steps FMUs, got a {u.backend} unit")
            lib = c_loop_library()
            if lib is None:
                raise UnitError("the c engine needs a C compiler; none found")
            why = self.schedule_problem(schedule)
            if why:
                raise UnitError(f"the c engine cannot run this schedule: {why}")
            # the loop calls the FMUs directly; the ports serve the t0 propagation and the
            # last point of a run a unit ends
            ports, values = start(units, schedule, experiment, start_values, initial_links)
            data[0] = values[rec]
            k_done = 0
            keep, loop = self._loop(lib, units, schedule, values, data)
            fail = (ctypes.c_int * 4)()
            every = max(1, n // 100)
            k = 0
            while k < n:
                k_end = min(n, k + every)
                done = lib.cosim_loop_run(ctypes.byref(loop), experiment.start_time, h, k, k_end, fail)
                k_done = k + int(done)
                if k_done < k_end:
                    failure = self._failure(units, schedule, keep, fail, experiment.time(k_done))
                    if isinstance(failure, Ended):
                        end, failure = failure, None
                        record_end(ports, units, schedule, values, data[k_done + 1],
                                   schedule.unit_names.index(end.unit), end.time)
                        ended = end
                        k_done += 1
                    break
                k = k_end
                if progress is not None:
                    progress(k, n)
        except StepError as exc:
            failure = exc
        finally:
            for unit in units:
                unit.close()
        return finish(schedule, experiment, data, k_done, failure, "c", ended)

    @staticmethod
    def _loop(lib, units, schedule, values, data):
        n_units = schedule.n_units
        comps = (ctypes.c_void_p * n_units)()
        fns = (ctypes.c_void_p * (n_units * len(_FNS)))()
        for u, unit in enumerate(units):
            slave = unit._slave
            comps[u] = slave.component
            for j, fname in enumerate(_FNS):
                fns[u * len(_FNS) + j] = ctypes.cast(getattr(slave.dll, fname), ctypes.c_void_p).value
        ins = _split(units, schedule.input_names, schedule.input_slots_of)
        outs = _split(units, schedule.output_names, schedule.output_slots_of)
        width = max([len(x) for x in (*ins[3], *outs[3])] + [1])
        order = np.ascontiguousarray(schedule.order, dtype=np.int64)
        record = np.ascontiguousarray(schedule.record_slots, dtype=np.int64)
        real_buf = np.zeros(width)
        int_buf = np.zeros(width, dtype=np.int32)
        keep = dict(comps=comps, fns=fns, ins=ins, outs=outs, order=order, record=record,
                    real_buf=real_buf, int_buf=int_buf, values=values, data=data)

        def ptr(a):
            return a.ctypes.data_as(ctypes.c_void_p)
        loop = _Loop(n_units, ptr(order), int(schedule.algorithm == "jacobi"),
                     ctypes.cast(comps, ctypes.c_void_p), ctypes.cast(fns, ctypes.c_void_p),
                     ptr(ins[0]), ptr(ins[1]), ptr(ins[2]), ptr(outs[0]), ptr(outs[1]), ptr(outs[2]),
                     ptr(values), len(record), ptr(record), ptr(data), ptr(real_buf), ptr(int_buf))
        return keep, loop

    @staticmethod
    def _failure(units, schedule, keep, fail, t: float) -> StepError | Ended:
        u, phase, status, family = (int(fail[i]) for i in range(4))
        unit = units[u]
        if phase != 1:  # a refused value: name the call and the variables, as the Python port does
            labels = (keep["ins"] if phase == 0 else keep["outs"])[3][3 * u + family]
            call = ("fmi2Set" if phase == 0 else "fmi2Get") + _FAMILIES[family]
            unit._refused(call, labels, status)
        return call_failure(unit, t, status, _PHASES[phase])
