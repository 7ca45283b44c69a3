"""An FMU in a process of its own: a crash or a hang becomes a failure, not the end.

:class:`IsolatedUnit` is a :class:`~cosim.master.unit.Unit` whose FMU (FMI 2.0 or 3.0,
opened by :func:`~cosim.master.units.fmi.open_fmu`) is loaded and run in a child process
(``spawn``: a clean interpreter that loads nothing but that FMU). It is a full proxy:
every method of the contract is forwarded (start values of every type, Strings through
:meth:`~IsolatedUnit.bind_text` and :meth:`~IsolatedUnit.read_text`, the variables it can
record, locals included, the end of a simulation the FMU asks for, its messages and
its FMI version's status names), and the child's own errors arrive as they were raised
there, so an isolated unit reports what the same unit in this process reports. It is
no native FMU to the c engine (:meth:`~cosim.master.unit.Unit.native_fmi` is None: the
instance lives in the other process).

Every call is a message over a pipe; one communication step is one round trip (the
inputs set, the doStep and the outputs read in the child; a value refused on the way
out is reported by ``pull``, a value refused on the way in by ``step``, its message
starting with ``inputs:``). Each answer is awaited at most ``timeout`` seconds. The
start-up has its own limit, ``startup_timeout`` (default :data:`STARTUP_TIMEOUT`): starting
the child (a fresh interpreter imports numpy and fmpy first, slow on a loaded machine),
loading the FMU and every call until it is initialised, so a short step timeout never
expires there; its expiry says "start-up limit". When the child dies (a
segmentation fault, an abort) or does not answer in time (it is then killed), the call
fails with the Fatal status and a message saying which, so the run stops there with
what it recorded, naming unit and time like any failed step; the master goes on (other
variants, sweeps).

The cost is one pipe round trip a step (see ``bench/bench_isolation.py``).

Test hook: ``COSIM_TEST_ISOLATED_STARTUP_DELAY=S`` in the environment makes the child
sleep S seconds before it loads the FMU (a slow start-up, for the tests).
"""

from __future__ import annotations

import multiprocessing
import os
import pickle
import shutil
import signal
import tempfile
import time
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from cosim.master.unit import Port, TextPort, Unit, UnitError, UnitVariable, status_name

__all__ = ["IsolatedUnit", "DEFAULT_TIMEOUT", "STARTUP_TIMEOUT"]

DEFAULT_TIMEOUT = 60.0  # s an isolated FMU may take to answer one call
STARTUP_TIMEOUT = 60.0  # s the child may take to start, load the FMU and initialise it
_FATAL = 4
#: the status codes whose names the child reports once (FMI 2.0 has 0..5, FMI 3.0 0..4)
_CODES = range(0, 8)


def _sendable(exc: BaseException) -> BaseException:
    """``exc`` if it survives pickling, else a :class:`UnitError` with its text."""
    try:
        pickle.loads(pickle.dumps(exc))
        return exc
    except Exception:  # noqa: BLE001  (any exception class may refuse to pickle)
        return UnitError(str(exc) or type(exc).__name__)


def _exchange(unit: Unit, port: Port, inputs, t: float, h: float):
    """One communication step in the child: (code, phase, outputs, message)."""
    port.inputs[:] = inputs
    code = port.push()
    if code > 1:
        return code, "inputs", None, unit.last_message()
    code = port.step(t, h)
    if code > 1:
        return code, "step", None, unit.last_message()
    code = port.pull()
    if code > 1:
        return code, "outputs", None, unit.last_message()
    return code, "", port.outputs.copy(), ""


def _serve(conn, path: str, name: str, scratch: str) -> None:
    """The child: open the FMU, then answer (method, args) messages until "close".
    Everything it extracts goes into ``scratch``, a folder the parent removes, so a
    child that crashes or is killed leaves nothing behind."""
    tempfile.tempdir = scratch
    time.sleep(float(os.environ.get("COSIM_TEST_ISOLATED_STARTUP_DELAY", 0)))  # the test hook
    from cosim.master.units.fmi import open_fmu

    try:
        unit = open_fmu(path, name)
    except Exception as exc:  # noqa: BLE001  (raised again in the parent)
        conn.send(("error", _sendable(exc)))
        return
    variables = dict(unit.variables)
    conn.send(("ok", dict(
        variables=variables, dependencies=dict(unit.output_dependencies), backend=unit.backend,
        statuses={c: unit.status_text(c) for c in _CODES},
        recordable={n: unit.record_problem(n) for n in variables})))
    ports: list = []
    texts: list = []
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
            elif method == "bind_text":
                texts.append(unit.bind_text(*args))
                result = len(texts) - 1
            elif method == "exchange":  # push, step, pull: one communication step
                k, inputs, t, h = args
                result = _exchange(unit, ports[k], inputs, t, h)
            elif method == "sync":  # push (if asked) and pull without a step
                k, inputs = args
                p = ports[k]
                code = 0
                if inputs is not None:
                    p.inputs[:] = inputs
                    code = p.push()
                if code > 1:
                    result = (code, "inputs", None, unit.last_message())
                else:
                    code = p.pull()
                    result = (code, "outputs", p.outputs.copy() if code <= 1 else None, unit.last_message())
            elif method == "text_push":
                k, values = args
                texts[k].inputs[:] = values
                result = (texts[k].push(), None, unit.last_message())
            elif method == "text_pull":
                code = texts[args].pull()
                result = (code, list(texts[args].outputs), unit.last_message())
            else:
                result = getattr(unit, method)(*args)
            conn.send(("ok", result))
        except Exception as exc:  # noqa: BLE001  (raised again in the parent)
            conn.send(("error", _sendable(exc)))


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
    """The numeric exchange with the child: ``push`` only marks the inputs as pending,
    ``step`` sends them with the step and brings the outputs back (one round trip);
    ``pull`` after a step hands those over, otherwise asks the child."""

    def __init__(self, unit: "IsolatedUnit", k: int, n_in: int, n_out: int) -> None:
        self._unit, self._k = unit, k
        self.inputs = np.zeros(n_in)
        self.outputs = np.zeros(n_out)
        self._pending = False   # inputs pushed since the last round trip
        self._stepped = False   # outputs of the last step are here
        self._pulled = 0        # the status the last step's outputs came with

    def push(self) -> int:
        self._pending = True
        self._stepped = False
        return 0

    def step(self, t: float, h: float) -> int:
        got = self._unit._call("exchange", (self._k, self.inputs.copy(), t, h), failing=True)
        self._pending = False
        if got is None:
            return _FATAL
        code, phase, outputs, message = got
        if phase == "outputs":  # the step went through: pull reports the refusal
            self._unit._message = message
            self._stepped, self._pulled = True, code
            return 0
        if code > 1:
            self._unit._message = message if phase == "step" else f"{phase}: {message}"
            return code
        self._unit._message = ""
        self.outputs[:] = outputs
        self._stepped, self._pulled = True, code
        return code

    def pull(self) -> int:
        if self._stepped:
            self._stepped = False
            return self._pulled
        inputs = self.inputs.copy() if self._pending else None
        self._pending = False
        got = self._unit._call("sync", (self._k, inputs), failing=True)
        if got is None:
            return _FATAL
        code, phase, outputs, message = got
        self._unit._message = message if code > 1 else ""
        if code > 1:
            return code
        self.outputs[:] = outputs
        return code


class _IsolatedTextPort(TextPort):
    """The String exchange with the child: one round trip for each of push and pull."""

    def __init__(self, unit: "IsolatedUnit", k: int, n_in: int, n_out: int) -> None:
        self._unit, self._k = unit, k
        self.inputs = [""] * n_in
        self.outputs = [""] * n_out

    def _answer(self, got) -> int:
        if got is None:
            return _FATAL
        code, outputs, message = got
        self._unit._message = message if code > 1 else ""
        if outputs is not None and code <= 1:
            self.outputs[:] = outputs
        return code

    def push(self) -> int:
        if not self.inputs:
            return 0
        return self._answer(self._unit._call("text_push", (self._k, list(self.inputs)), failing=True))

    def pull(self) -> int:
        if not self.outputs:
            return 0
        return self._answer(self._unit._call("text_pull", self._k, failing=True))


class IsolatedUnit(Unit):
    """The FMU at ``path`` run in a child process; see the module docstring."""

    backend = "fmu"

    def __init__(self, path: str | Path, name: str, timeout: float = DEFAULT_TIMEOUT,
                 startup_timeout: float = STARTUP_TIMEOUT) -> None:
        self.name = name
        self.path = Path(path)
        self.timeout = float(timeout)
        self.startup_timeout = float(startup_timeout)
        self._starting = True  # until initialised: calls wait up to startup_timeout
        self._message = ""
        ctx = multiprocessing.get_context("spawn")
        self._conn, child = ctx.Pipe()
        self._scratch = tempfile.mkdtemp(prefix="cosim-isolated-")
        self._proc = ctx.Process(target=_serve, args=(child, str(path), name, self._scratch), daemon=True)
        self._proc.start()
        child.close()
        got = self._call("__init__", None, first=True)
        self._variables: Mapping[str, UnitVariable] = got["variables"]
        self._deps: Mapping[str, tuple[str, ...]] = got["dependencies"]
        self.backend = got["backend"]
        self._statuses: Mapping[int, str] = got["statuses"]
        self._recordable: Mapping[str, str | None] = got["recordable"]

    # -- the pipe ----------------------------------------------------------------------
    def _call(self, method: str, args, failing: bool = False, first: bool = False):
        """Send one call and wait for its answer; an error raised in the child is raised
        here. A dead or silent child: with ``failing`` the message is kept and None
        returned (the step fails with the Fatal status); otherwise :class:`UnitError`."""
        if self._proc is None:
            if failing:
                return None
            raise UnitError(f"{self.name}: its process has ended ({self._message})")
        starting = self._starting
        try:
            if not first:
                self._conn.send((method, args))
            ready = self._conn.poll(self.startup_timeout if starting else self.timeout)
            if ready:
                status, value = self._conn.recv()
            else:
                status, value = "silent", None
        except (EOFError, OSError, BrokenPipeError):
            status, value = "dead", None
        if status == "ok":
            return value
        if status == "error":
            if first:
                self._stop()
            raise value
        if status == "silent":
            what = f"{self._fmi()}DoStep" if method == "exchange" else method
            limit = f"{self.startup_timeout:g} s start-up limit" if starting else f"{self.timeout:g} s timeout"
            self._message = f"no answer within the {limit} ({what}); its process was killed"
        else:
            self._proc.join(5)
            self._message = f"the FMU's process died ({_signal_name(self._proc.exitcode)}) during {method}"
        self._stop()
        if failing:
            return None
        raise UnitError(f"{self.name}: {self._message}")

    def _fmi(self) -> str:
        """The prefix of the FMU's FMI functions (``fmi2``, ``fmi3``), from its status names."""
        ok = getattr(self, "_statuses", {}).get(0, "fmi2OK")
        return ok[:-2] if ok.endswith("OK") else "fmi2"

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
        scratch = getattr(self, "_scratch", None)
        if scratch is not None and (proc is None or not proc.is_alive()):
            shutil.rmtree(scratch, ignore_errors=True)
            self._scratch = None

    # -- the Unit interface ----------------------------------------------------------------
    @property
    def variables(self) -> Mapping[str, UnitVariable]:
        return self._variables

    @property
    def output_dependencies(self) -> Mapping[str, tuple[str, ...]]:
        return self._deps

    def instantiate(self, start_time: float, stop_time: float) -> None:
        self._call("instantiate", (start_time, stop_time))

    def set_start(self, values: Mapping[str, float | str]) -> None:
        self._call("set_start", (dict(values),))

    def initialize(self) -> None:
        self._call("initialize", ())
        self._starting = False  # started: from here on each call has ``timeout``

    def read(self, names: Sequence[str]) -> np.ndarray:
        return np.asarray(self._call("read", (list(names),)))

    def read_text(self, names: Sequence[str]) -> list[str]:
        return list(self._call("read_text", (list(names),)))

    def bind(self, inputs: Sequence[str], outputs: Sequence[str], step_size: float) -> Port:
        k = self._call("bind", (list(inputs), list(outputs), step_size))
        return _IsolatedPort(self, k, len(inputs), len(outputs))

    def bind_text(self, inputs: Sequence[str], outputs: Sequence[str]) -> TextPort:
        k = self._call("bind_text", (list(inputs), list(outputs)))
        return _IsolatedTextPort(self, k, len(inputs), len(outputs))

    def record_problem(self, name: str) -> str | None:
        if name in self._recordable:
            return self._recordable[name]
        if self._proc is None:
            return f"{self.name!r} has no variable {name!r} (its process has ended)"
        return self._call("record_problem", (name,))

    def ended(self) -> float | None:
        if self._proc is None:
            return None
        return self._call("ended", ())

    # -- state for checkpoints: the child's FMU state, serialised there ------------------
    def state_problem(self) -> str | None:
        if self._proc is None:
            return f"{self.name}: its process has ended ({self._message})"
        return self._call("state_problem", ())

    def save_state(self) -> bytes:
        return self._call("save_state", ())

    def restore_state(self, state: bytes) -> None:
        self._call("restore_state", (bytes(state),))

    def last_message(self) -> str:
        if self._proc is None or self._message:
            return self._message
        return self._call("last_message", ())

    def messages(self) -> tuple[str, ...]:
        """The last messages the FMU logged, oldest first (none once its process ended)."""
        if self._proc is None:
            return ()
        return tuple(self._call("messages", ()))

    def status_text(self, code: int) -> str:
        return self._statuses.get(code) or status_name(code)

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
