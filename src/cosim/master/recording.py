"""What a run returns: the recorded signals at the communication points, and how it ended."""

from __future__ import annotations

import queue
import threading
from dataclasses import dataclass
from typing import Protocol, Sequence

import numpy as np

from cosim.master.experiment import Experiment
from cosim.master.schedule import Schedule
from cosim.master.unit import StepError, UnitError

__all__ = ["Recording", "Ended", "finish", "Recorder", "Sink", "MemorySink", "Decimated", "Background", "CHUNK_POINTS"]

#: points a Recorder hands its sinks at once: large enough that the sinks' cost per call
#: (a metric's expression, a writer's encoding) is spread over many points, small enough
#: that the buffer stays a few MB (16384 x 22 signals: 2.9 MB)
CHUNK_POINTS = 16384


class Ended(Exception):
    """Raised inside the loop when the unit called ``unit`` ended the simulation at ``time``
    s (FMI 2.0: fmi2Discard with fmi2Terminated); the run ends normally there."""

    def __init__(self, unit: str, time: float) -> None:
        super().__init__(unit, time)
        self.unit = unit
        self.time = time


@dataclass(frozen=True, eq=False)
class Recording:
    """Recorded outputs: ``time`` (n,) s and ``values`` (n, len(names)).

    ``failure`` is the :class:`StepError` that stopped the run early, else None;
    ``ended_by`` the unit that ended the run itself before the stop time (the last point
    is then at the time it reached, off the grid), else "". Recorded Strings:
    ``text_names`` and ``text`` (one tuple of str per point)."""

    names: tuple[str, ...]
    time: np.ndarray
    values: np.ndarray
    failure: StepError | None = None
    engine: str = "python"  # the engine that produced it (see cosim.master.engines.registry)
    ended_by: str = ""
    text_names: tuple[str, ...] = ()
    text: tuple[tuple[str, ...], ...] = ()
    streamed: tuple[int, float] | None = None  # (points, last time) of a run kept only in its sinks

    @property
    def completed(self) -> bool:
        return self.failure is None

    @property
    def points(self) -> int:
        """The number of points recorded (in memory or streamed to the sinks)."""
        return self.streamed[0] if self.streamed is not None else len(self.time)

    @property
    def last_time(self) -> float:
        return self.streamed[1] if self.streamed is not None else float(self.time[-1])

    def column(self, name: str) -> np.ndarray:
        return self.values[:, self.names.index(name)]

    def text_column(self, name: str) -> list[str]:
        j = self.text_names.index(name)
        return [row[j] for row in self.text]


def finish(schedule: Schedule, experiment: Experiment, data: np.ndarray, k_done: int,
           failure: StepError | None, engine: str = "python", ended: "Ended | None" = None,
           text_rows: Sequence[tuple[str, ...]] = ()) -> Recording:
    """The :class:`Recording` of the points ``0..k_done`` of ``data``; a failure before
    the first point (``k_done < 0``) is raised instead. ``ended``: the last point is at
    the time a unit ended the run."""
    if k_done < 0:
        raise failure if failure is not None else UnitError("initialisation failed")
    kept = k_done + 1
    time = experiment.times(kept - 1)
    ended_by = ""
    if ended is not None:
        time[-1] = ended.time
        ended_by = ended.unit
    values = data[:kept] if kept == len(data) else data[:kept].copy()
    return Recording(schedule.record_names, time, values, failure, engine, ended_by,
                     schedule.text_record_names, tuple(text_rows[:kept]))




class Sink(Protocol):
    """Where a :class:`Recorder` puts its chunks: ``time`` (r,) and ``values`` (r, names),
    consecutive points in time order (the arrays may be reused after the call)."""

    def append(self, time: np.ndarray, values: np.ndarray) -> None: ...

    def close(self) -> None: ...


class MemorySink:
    """Every point in one preallocated ``(capacity, columns)`` array."""

    def __init__(self, capacity: int, columns: int) -> None:
        self.data = np.zeros((capacity, columns))
        self.time = np.empty(capacity)
        self.count = 0

    def append(self, time: np.ndarray, values: np.ndarray) -> None:
        r = len(time)
        self.data[self.count:self.count + r] = values
        self.time[self.count:self.count + r] = time
        self.count += r

    def close(self) -> None:
        pass


class Decimated:
    """Points ``k = 0, every, 2 every, ...`` to ``sink``, and the run's last point
    whatever its index (a run that failed or ended early keeps where it stopped)."""

    def __init__(self, sink: Sink, every: int) -> None:
        if isinstance(every, bool) or int(every) != every or every < 1:
            raise ValueError(f"record every {every!r} points: a whole number >= 1")
        self.sink, self.every = sink, int(every)
        self._k = 0  # index of the next point
        self._last: tuple[np.ndarray, np.ndarray] | None = None  # the latest point, if not passed on

    def append(self, time: np.ndarray, values: np.ndarray) -> None:
        r = len(time)
        if not r:
            return
        first = (-self._k) % self.every  # the first index of this chunk on the grid
        if first < r:
            self.sink.append(time[first::self.every], values[first::self.every])
        on_grid = (self._k + r - 1) % self.every == 0
        self._last = None if on_grid else (time[-1:].copy(), values[-1:].copy())
        self._k += r

    def close(self) -> None:
        if self._last is not None:
            self.sink.append(*self._last)
            self._last = None
        self.sink.close()

    def checkpoint(self) -> dict:
        """Its position and the point held back (checkpoints), then the inner sink's."""
        return {"k": self._k, "last": self._last, "sink": self.sink.checkpoint()}

    def restore(self, state: dict) -> None:
        self._k, self._last = int(state["k"]), state["last"]
        self.sink.restore(state["sink"])


class Background:
    """``sink`` fed from a thread of its own, so its work runs beside the stepping where
    it releases the GIL (Arrow's CSV formatting and Parquet encoding do): :meth:`append`
    copies the chunk and queues it (at most ``depth`` waiting: memory stays at that many
    chunks), the thread hands the chunks on in order, so the sink sees what it would
    have seen. An error of the sink is raised by the next :meth:`append` or by
    :meth:`close`. Other attributes (``bytes_written``, ``path``) are the sink's."""

    def __init__(self, sink: Sink, depth: int = 2) -> None:
        self.sink = sink
        self._queue: queue.Queue = queue.Queue(maxsize=depth)
        self._error: BaseException | None = None
        self._closed = False
        self._thread = threading.Thread(target=self._run, name="cosim-sink", daemon=True)
        self._thread.start()

    def _run(self) -> None:
        while True:
            item = self._queue.get()
            if item is None:
                return
            if self._error is None:  # after an error, drained so that append never blocks
                try:
                    self.sink.append(*item)
                except BaseException as exc:  # raised in the caller's thread
                    self._error = exc

    def append(self, time: np.ndarray, values: np.ndarray) -> None:
        if self._error is not None:
            raise self._error
        self._queue.put((np.array(time, dtype=float), np.array(values, dtype=float)))

    def close(self) -> None:
        if self._closed:
            return
        self._closed = True
        self._queue.put(None)
        self._thread.join()
        if self._error is not None:
            try:
                self.sink.close()
            except Exception:
                pass  # the first error is the one to report
            raise self._error
        self.sink.close()

    def __getattr__(self, name: str):
        if name == "sink":  # not set yet (a failed __init__)
            raise AttributeError(name)
        return getattr(self.sink, name)


class Recorder:
    """The points of one run, handed to ``sinks`` (default: one :class:`MemorySink`)
    in chunks of ``rows`` points (the last one shorter; the rest of a block added at once
    that is longer goes whole). Engines write a point into :meth:`row` and :meth:`commit` it, or
    :meth:`add` several rows at once (points in order), both gathered in one buffer;
    :meth:`finish` closes the sinks and gives the :class:`Recording`."""

    def __init__(self, schedule: Schedule, experiment: Experiment, sinks: Sequence[Sink] | None = None,
                 rows: int = CHUNK_POINTS) -> None:
        self.schedule, self.experiment = schedule, experiment
        m = len(schedule.record_slots)
        if sinks is None:
            self.memory: MemorySink | None = MemorySink(experiment.n_steps + 1, m)
            self.sinks: list[Sink] = [self.memory]
            rows = min(rows, 1024)  # in memory the chunking changes nothing: a small buffer
            # (a fused batch of 25 runs has 25 recorders)
        else:
            self.memory = next((s for s in sinks if isinstance(s, MemorySink)), None)
            self.sinks = list(sinks)
        self._buf = np.zeros((max(1, min(rows, experiment.n_steps + 1)), m))
        self._fill = 0
        self.count = 0  # points handed to the sinks
        self.last_time = float("nan")

    def row(self) -> np.ndarray:
        """The row the next point goes into (call :meth:`commit` once it is written)."""
        return self._buf[self._fill]

    def commit(self) -> None:
        self._fill += 1
        if self._fill == len(self._buf):
            self.flush()

    def flush(self) -> None:
        if self._fill:
            self._emit(self._buf[:self._fill])
            self._fill = 0

    def add(self, rows: np.ndarray) -> None:
        """The next ``len(rows)`` points (after any committed :meth:`row`): gathered in
        the buffer, so an engine's small chunks (the fused engine's 100 steps) reach the
        sinks as full chunks of ``rows`` points; what is left of a longer block once the
        buffer is full goes on whole."""
        r, i = len(rows), 0
        buf = self._buf
        if self._fill:
            i = min(len(buf) - self._fill, r)
            buf[self._fill:self._fill + i] = rows[:i]
            self._fill += i
            if self._fill == len(buf):
                self.flush()
        if r - i >= len(buf):
            self._emit(rows[i:])
        elif r > i:
            buf[self._fill:self._fill + r - i] = rows[i:]
            self._fill += r - i

    def _emit(self, rows: np.ndarray, time: np.ndarray | None = None) -> None:
        if time is None:  # t_k = t0 + k h element by element, the bits of Experiment.times
            exp = self.experiment
            time = exp.start_time + np.arange(self.count, self.count + len(rows)) * exp.step_size
        for sink in self.sinks:
            sink.append(time, rows)
        self.count += len(rows)
        self.last_time = float(time[-1])

    def state(self) -> dict:
        """Where the run's recording stands (checkpoints): the points handed to the sinks
        and those committed but not yet handed on."""
        return {"count": self.count, "last_time": self.last_time, "pending": self._buf[:self._fill].copy()}

    def restore(self, state: dict) -> None:
        """Continue from :meth:`state` (the sinks are restored by their owner)."""
        pending = np.asarray(state["pending"], dtype=float).reshape(-1, self._buf.shape[1])
        self.count, self.last_time = int(state["count"]), float(state["last_time"])
        self._fill = len(pending)
        self._buf[:self._fill] = pending

    def add_end(self, row: np.ndarray, time: float) -> None:
        """The last point, at the time ``time`` a unit ended the run (off the grid)."""
        self.flush()
        self._emit(np.array(row, dtype=float)[None, :], np.array([float(time)]))

    def finish(self, failure: StepError | None, engine: str = "python", ended: "Ended | None" = None,
               text_rows: Sequence[tuple[str, ...]] = ()) -> Recording:
        """Close the sinks and return the :class:`Recording`; ``failure`` is raised instead
        when not even the first point was recorded."""
        self.flush()
        for sink in self.sinks:
            sink.close()
        if self.count == 0:
            raise failure if failure is not None else UnitError("initialisation failed")
        sch = self.schedule
        ended_by = ended.unit if ended is not None else ""
        texts = tuple(text_rows[:self.count])
        mem = self.memory
        if mem is not None:
            n = mem.count
            values = mem.data if n == len(mem.data) else mem.data[:n].copy()
            time = mem.time if n == len(mem.time) else mem.time[:n].copy()
            return Recording(sch.record_names, time, values, failure, engine, ended_by,
                             sch.text_record_names, texts)
        return Recording(sch.record_names, np.empty(0), np.empty((0, len(sch.record_names))), failure,
                         engine, ended_by, sch.text_record_names, texts, streamed=(self.count, self.last_time))
