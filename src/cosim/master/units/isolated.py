"""An FMU in a process of its own: a crash or a hang becomes a failure, not the end.

:class:`IsolatedUnit` is a :class:`~cosim.master.unit.Unit` whose FMU is loaded and run
by :class:`~cosim.master.units.fmi.fmi2.FmuUnit` in a child process (``spawn``: a clean interpreter
that loads nothing but that FMU). Every call is a message over a pipe; one communication
step is one round trip (the inputs set, ``fmi2DoStep`` and the outputs read in the child).
Each answer is awaited at most ``timeout`` seconds. When the child dies (a segmentation
fault, an abort) or does not answer in time (it is then killed), the call fails with
``fmi2Fatal`` and a message saying which, so the run stops there with what it recorded,
naming unit and time like any failed step; the master goes on (other variants, sweeps).

The cost is one pipe round trip a step (see ``bench/bench_isolation.py``).
"""

from __future__ import annotations

import multiprocessing
import signal
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from cosim.master.unit import Port, Unit, UnitError, UnitVariable

__all__ = ["IsolatedUnit", "DEFAULT_TIMEOUT"]

DEFAULT_TIMEOUT = 60.0  # s an isolated FMU may take to answer one call
_FATAL = 4


def _serve(conn, path: str, name: str) -> None:
    """The child: load the FMU, then answer (method, args) messages until "close"."""
    from cosim.master.units.fmi.fmi2 import FmuUnit

    try:
        unit = FmuUnit(path, name)
    except Exception as exc:  # noqa: BLE001  (sent back as the parent's error)
        conn.send(("error", f"{type(exc).__name__}: {exc}"))
        return
    conn.send(("ok", (dict(unit.variables), dict(unit.output_dependencies))))
    ports: list = []
    while True:
        method, args = conn.recv()
        try:
            if method == "close":
                unit.close()
                conn.send(("ok", None))
                return
            if method == "bind":
                ports.append(unit.bind(*args))
                result = len(ports) - 1
            elif method == "exchange":  # push, step, pull: one communication step
                k, inputs, t, h = args
                p = ports[k]
                p.inputs[:] = inputs
                code = p.push()
                if code > 1:
                    result = (code, "inputs", None, unit.last_message())
                else:
                    code = p.step(t, h)
                    if code > 1:
                        result = (code, "step", None, unit.last_message())
                    else:
                        pulled = p.pull()
                        result = (pulled, "outputs" if pulled > 1 else "", p.outputs.copy(), unit.last_message())
            elif method == "sync":  # push and pull without a step (outputs at t0)
                k, inputs = args
                p = ports[k]
                p.inputs[:] = inputs
                code = p.push()
                result = (code, "inputs", None, unit.last_message()) if code > 1 else \
                    (p.pull(), "outputs", p.outputs.copy(), unit.last_message())
            else:
                result = getattr(unit, method)(*args)
            conn.send(("ok", result))
        except Exception as exc:  # noqa: BLE001
            conn.send(("error", str(exc)))


def _signal_name(code: int | None) -> str:
    if code is None:
        return "still running"
    if code < 0:
        try:
            return signal.Signals(-code).name
        except ValueError:
            return f"signal {-code}"
    return f"exit status {code}"


class _IsolatedPort(Port):
    def __init__(self, unit: "IsolatedUnit", k: int, n_in: int, n_out: int) -> None:
        self._unit, self._k = unit, k
        self.inputs = np.zeros(n_in)
        self.outputs = np.zeros(n_out)
        self._stepped = False

    def push(self) -> int:
        self._stepped = False  # sent with the step (one round trip), or with pull
        return 0

    def step(self, t: float, h: float) -> int:
        got = self._unit._call("exchange", (self._k, self.inputs.copy(), t, h), failing=True)
        if got is None:
            return _FATAL
        code, phase, outputs, message = got
        self._unit._message = message
        if code > 1:
            if phase != "step":
                self._unit._message = f"{phase}: {message}"
            return code
        self.outputs[:] = outputs
        self._stepped = True
        return 0

    def pull(self) -> int:
        if self._stepped:
            return 0
        got = self._unit._call("sync", (self._k, self.inputs.copy()), failing=True)
        if got is None:
            return _FATAL
        code, phase, outputs, message = got
        self._unit._message = message
        if code > 1:
            return code
        self.outputs[:] = outputs
        return 0


class IsolatedUnit(Unit):
    """The FMU at ``path`` run in a child process; see the module docstring."""

    backend = "fmu"

    def __init__(self, path: str | Path, name: str, timeout: float = DEFAULT_TIMEOUT) -> None:
        self.name = name
        self.path = Path(path)
        self.timeout = float(timeout)
        self._message = ""
        ctx = multiprocessing.get_context("spawn")
        self._conn, child = ctx.Pipe()
        self._proc = ctx.Process(target=_serve, args=(child, str(path), name), daemon=True)
        self._proc.start()
        child.close()
        got = self._call("__init__", None, startup=True)
        self._variables, self._deps = got

    # -- the pipe ----------------------------------------------------------------------
    def _call(self, method: str, args, failing: bool = False, startup: bool = False):
        """Send one call and wait for its answer. A dead or silent child: with
        ``failing`` the message is kept and None returned (the step fails with
        fmi2Fatal); otherwise :class:`UnitError`."""
        if self._proc is None:
            if failing:
                return None
            raise UnitError(f"{self.name}: its process has ended ({self._message})")
        try:
            if not startup:
                self._conn.send((method, args))
            ready = self._conn.poll(self.timeout)
            if ready:
                status, value = self._conn.recv()
            else:
                status, value = "silent", None
        except (EOFError, OSError, BrokenPipeError):
            status, value = "dead", None
        if status == "ok":
            return value
        if status == "error":
            if startup:
                self._stop()
            raise UnitError(f"{self.name}: {value}")
        if status == "silent":
            self._message = (f"no answer within the {self.timeout:g} s timeout "
                             f"({'fmi2DoStep' if method == 'exchange' else method}); its process was killed")
        else:
            self._proc.join(5)
            self._message = f"the FMU's process died ({_signal_name(self._proc.exitcode)}) during {method}"
        self._stop()
        if failing:
            return None
        raise UnitError(f"{self.name}: {self._message}")

    def _stop(self) -> None:
        proc, self._proc = self._proc, None
        if proc is not None:
            if proc.is_alive():
                proc.kill()
            proc.join(5)
        try:
            self._conn.close()
        except OSError:
            pass

    # -- the Unit interface ----------------------------------------------------------------
    @property
    def variables(self) -> Mapping[str, UnitVariable]:
        return self._variables

    @property
    def output_dependencies(self) -> Mapping[str, tuple[str, ...]]:
        return self._deps

    def instantiate(self, start_time: float, stop_time: float) -> None:
        self._call("instantiate", (start_time, stop_time))

    def set_start(self, values: Mapping[str, float]) -> None:
        self._call("set_start", (dict(values),))

    def initialize(self) -> None:
        self._call("initialize", ())

    def read(self, names: Sequence[str]) -> np.ndarray:
        return np.asarray(self._call("read", (list(names),)))

    def bind(self, inputs: Sequence[str], outputs: Sequence[str], step_size: float) -> Port:
        k = self._call("bind", (list(inputs), list(outputs), step_size))
        return _IsolatedPort(self, k, len(inputs), len(outputs))

    def last_message(self) -> str:
        return self._message

    def close(self) -> None:
        if self._proc is not None:
            try:
                self._conn.send(("close", ()))
                if self._conn.poll(min(self.timeout, 10.0)):
                    self._conn.recv()
            except (EOFError, OSError, BrokenPipeError):
                pass
        self._stop()

    def __del__(self) -> None:
        try:
            self._stop()
        except Exception:
            pass
