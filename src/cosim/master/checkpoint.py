"""Checkpoints of a running simulation, so a run killed at any moment can be continued and
give the recording (and metrics) of an uninterrupted run, bit for bit.

A checkpoint is taken at a *communication step boundary* ``k`` that is a multiple of the
engine's own chunk (python: any step; fused: :data:`~cosim.master.engines.fused.CHUNK`;
c: one call of its loop), the first at or after every ``every_s`` seconds of simulated
time, so the engine hands its sinks the same chunks whether or not it was stopped there.
It holds:

* each unit's state (in-process: state vector, inputs and time; FMUs: the serialised
  ``fmi2GetFMUstate`` / ``fmi3GetFMUState``: :meth:`~cosim.master.unit.Unit.save_state`)
  or the fused engine's state vector and held connection values;
* the master's own state: the slot values (held inputs and outputs of the connections),
  the step index, the String slots, the :class:`~cosim.master.recording.Recorder`'s
  position and the points it has not yet handed on;
* each sink's position (``sink.checkpoint()``: a writer flushes and says where it is; a
  metric sink gives its accumulators), restored by ``sink.restore(state)``;
* what the run is: the engine, units, recorded signals, times, and the caller's
  ``identity`` (scenario sha256, variant, build...), so a resume against anything else
  is refused naming what differs.

File format (version :data:`FORMAT`): one file per checkpoint,
``DIR/checkpoint-STEP.ckpt``, written whole under a temporary name, fsynced and renamed
(a kill leaves the previous file or the new one; :func:`_write_atomically`: the results
layer's helper sits above the master). The first line is
``COSIM-CHECKPOINT <format> <sha256 of the rest>``, the rest a pickle of plain data and
numpy arrays, read back by an unpickler that accepts nothing else. The ``keep`` newest
files are kept.

Engines take ``checkpointing=`` (:class:`Checkpointing`, where and how often) and
``resume_from=`` (a :class:`Checkpoint`, from :func:`latest`) and open a :class:`Session`.
"""

from __future__ import annotations

import hashlib
import io
import math
import os
import pickle
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping, Sequence

from cosim.errors import CosimError
from cosim.master.experiment import Experiment
from cosim.master.recording import Recorder
from cosim.master.schedule import Schedule
from cosim.master.unit import Unit

__all__ = ["FORMAT", "Checkpointing", "Checkpoint", "CheckpointError", "CheckpointStop", "Session",
           "open_session", "latest", "load", "run_identity"]

#: the checkpoint file format's version (a file of another version is refused)
FORMAT = 1
_MAGIC = b"COSIM-CHECKPOINT"
_SUFFIX = ".ckpt"


class CheckpointError(CosimError, ValueError):
    """A checkpoint that cannot be taken or resumed from (names the file, unit or key)."""


class CheckpointStop(Exception):
    """Raised by an engine right after writing checkpoint number ``Checkpointing.stop_after``
    of a run: the run stops there as if killed (sinks left open, units closed)."""

    def __init__(self, checkpoint: Path, step: int) -> None:
        super().__init__(f"stopped after the checkpoint at step {step} ({checkpoint})")
        self.checkpoint, self.step = checkpoint, step


@dataclass(frozen=True)
class Checkpointing:
    """Where and how often a run writes checkpoints.

    ``directory``: the checkpoint files; ``every_s``: simulated seconds between
    checkpoints (taken at the first engine chunk boundary at or after each); ``identity``:
    ``(key, value)`` pairs naming what the run is (scenario sha256, variant, build): a
    resume is refused unless they match; ``keep``: how many of the newest files stay;
    ``stop_after``: stop the run after writing this many checkpoints (raises
    :class:`CheckpointStop`), for tests and for running a long job in slices."""

    directory: Path
    every_s: float
    identity: tuple[tuple[str, str], ...] = ()
    keep: int = 2
    stop_after: int | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "directory", Path(self.directory))
        object.__setattr__(self, "identity", tuple((str(k), str(v)) for k, v in dict(self.identity).items()))
        if isinstance(self.every_s, bool) or not (isinstance(self.every_s, (int, float))
                                                  and math.isfinite(self.every_s) and self.every_s > 0):
            raise CheckpointError(f"checkpoint every {self.every_s!r} s: a number of seconds > 0")
        if isinstance(self.keep, bool) or not isinstance(self.keep, int) or self.keep < 1:
            raise CheckpointError(f"keep {self.keep!r} checkpoints: a whole number >= 1")
        if self.stop_after is not None and (isinstance(self.stop_after, bool) or not isinstance(self.stop_after, int)
                                            or self.stop_after < 1):
            raise CheckpointError(f"stop after {self.stop_after!r} checkpoints: a whole number >= 1")


@dataclass(frozen=True, eq=False)
class Checkpoint:
    """One checkpoint file read back (:func:`load`, :func:`latest`): the run's state after
    ``step`` communication steps."""

    path: Path
    step: int
    time: float
    engine: str
    identity: tuple[tuple[str, str], ...]
    every_s: float
    units: tuple[bytes, ...]
    engine_state: Mapping[str, Any]
    recorder: Mapping[str, Any]
    sinks: tuple[Any, ...]
    keep: int = 2
    given: tuple[tuple[str, str], ...] = ()  # the caller's part of identity

    @property
    def points(self) -> int:
        """The points handed to the sinks by then."""
        return int(self.recorder["count"])

    def checkpointing(self, stop_after: int | None = None) -> Checkpointing:
        """The :class:`Checkpointing` the run had, to continue writing checkpoints
        (caller's identity only; the run's own keys are checked by the engine)."""
        return Checkpointing(self.path.parent, self.every_s, self.given, self.keep, stop_after)


def run_identity(engine: str, schedule: Schedule, experiment: Experiment) -> tuple[tuple[str, str], ...]:
    """What a resume must find unchanged besides the caller's identity: the engine, the
    units, the recorded signals and the experiment's times (``repr``: every bit)."""
    e = experiment
    return (("engine", engine), ("units", ",".join(schedule.unit_names)),
            ("signals", ",".join(schedule.record_names)), ("start_time", repr(e.start_time)),
            ("step_size", repr(e.step_size)), ("n_steps", str(e.n_steps)))


# -- the file -------------------------------------------------------------------------

class _PlainUnpickler(pickle.Unpickler):
    """Plain data and numpy arrays only: a checkpoint file cannot run code."""

    _ALLOWED = {"_reconstruct", "ndarray", "dtype", "scalar", "frombuffer"}

    def find_class(self, module: str, name: str):
        if module.split(".")[0] == "numpy" and name in self._ALLOWED:
            return super().find_class(module, name)
        raise pickle.UnpicklingError(f"{module}.{name} is not allowed in a checkpoint")


def _write_atomically(path: Path, data: bytes) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        with open(tmp, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
        fd = os.open(path.parent, os.O_RDONLY)  # the rename itself survives a power cut
        try:
            os.fsync(fd)
        finally:
            os.close(fd)
    finally:
        if tmp.exists():
            tmp.unlink()


def _encode(content: Mapping[str, Any]) -> bytes:
    body = pickle.dumps(dict(content), protocol=4)
    return b"%s %d %s\n" % (_MAGIC, FORMAT, hashlib.sha256(body).hexdigest().encode()) + body


def load(path: str | Path) -> Checkpoint:
    """The checkpoint in the file ``path``; raises :class:`CheckpointError` naming it when
    it is missing, of another format version, truncated or corrupted."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise CheckpointError(f"checkpoint {path}: cannot read it: {exc.strerror or exc}") from None
    head, _, body = data.partition(b"\n")
    parts = head.split(b" ")
    if len(parts) != 3 or parts[0] != _MAGIC:
        raise CheckpointError(f"checkpoint {path}: not a cosim checkpoint file")
    if parts[1] != str(FORMAT).encode():
        raise CheckpointError(f"checkpoint {path}: format version {parts[1].decode(errors='replace')}, "
                              f"this cosim reads version {FORMAT}")
    if hashlib.sha256(body).hexdigest().encode() != parts[2]:
        raise CheckpointError(f"checkpoint {path}: truncated or corrupted (checksum differs)")
    try:
        c = _PlainUnpickler(io.BytesIO(body)).load()
        return Checkpoint(path, int(c["step"]), float(c["time"]), str(c["engine"]),
                          tuple(tuple(p) for p in c["identity"]), float(c["every_s"]), tuple(c["units"]),
                          c["engine_state"], c["recorder"], tuple(c["sinks"]), int(c["keep"]),
                          tuple(tuple(p) for p in c["given"]))
    except (pickle.UnpicklingError, KeyError, TypeError, ValueError, EOFError) as exc:
        raise CheckpointError(f"checkpoint {path}: unreadable content: {exc}") from None


def _files(directory: Path) -> list[Path]:
    """The checkpoint files in ``directory``, oldest (fewest steps) first."""
    def step(p: Path) -> int:
        try:
            return int(p.stem.rpartition("-")[2])
        except ValueError:
            return -1
    return sorted((p for p in directory.glob(f"checkpoint-*{_SUFFIX}") if step(p) >= 0), key=step)


def latest(directory: str | Path) -> Checkpoint:
    """The newest readable checkpoint in ``directory`` (one that does not read back, say
    a disk that lost its last write, is passed over for the one before); raises
    :class:`CheckpointError` when there is none."""
    directory = Path(directory)
    if not directory.is_dir():
        raise CheckpointError(f"no checkpoint folder {directory}")
    files = _files(directory)
    problems = []
    for p in reversed(files):
        try:
            return load(p)
        except CheckpointError as exc:
            problems.append(str(exc))
    why = f" ({problems[0]})" if problems else ""
    raise CheckpointError(f"no checkpoint in {directory}{why}; a run with checkpoints writes them there")


# -- a run's checkpoints ----------------------------------------------------------------

def _sink_name(sink) -> str:
    path = getattr(sink, "path", None)
    return f"{type(sink).__name__}" + (f" ({path})" if path is not None else "")


@dataclass
class Session:
    """The checkpoints of one run on one engine: opened by the engine
    (:func:`open_session`), asked :attr:`next` (the step of the next checkpoint), told
    :meth:`save` there, and :meth:`restore` on a resume."""

    checkpointing: Checkpointing
    resume_from: Checkpoint | None
    engine: str
    schedule: Schedule
    experiment: Experiment
    recorder: Recorder
    every: int  # steps between checkpoints, a multiple of the engine's stride
    identity: tuple[tuple[str, str], ...]
    next: int = 0
    saved: int = 0
    written: list[Path] = field(default_factory=list)

    @property
    def resuming(self) -> bool:
        return self.resume_from is not None

    def _advance(self, k: int) -> None:
        n = self.experiment.n_steps
        self.next = (k // self.every + 1) * self.every
        if self.next >= n:
            self.next = n + 1  # no checkpoint at the end: the run is complete there

    def restore(self, units: Sequence[Unit]) -> tuple[int, Mapping[str, Any]]:
        """Put the units, the recorder and the sinks back in the checkpoint's state; the
        step to continue from and the engine's own state."""
        c = self.resume_from
        assert c is not None
        for unit, state in zip(units, c.units):
            unit.restore_state(state)
        self.recorder.restore(c.recorder)
        for sink, state in zip(self.recorder.sinks, c.sinks):
            sink.restore(state)
        self._advance(c.step)
        return c.step, c.engine_state

    def save(self, k: int, units: Sequence[Unit], engine_state: Mapping[str, Any]) -> None:
        """Write the checkpoint after ``k`` steps (units' states, the engine's, the
        recorder's, every sink's); raises :class:`CheckpointStop` after the
        ``stop_after``-th of this run."""
        cp = self.checkpointing
        content = dict(
            step=int(k), time=float(self.experiment.time(k)), engine=self.engine, identity=self.identity,
            given=cp.identity,
            every_s=cp.every_s, keep=cp.keep, units=[u.save_state() for u in units],
            engine_state=dict(engine_state), recorder=self.recorder.state(),
            sinks=[s.checkpoint() for s in self.recorder.sinks])
        cp.directory.mkdir(parents=True, exist_ok=True)
        path = cp.directory / f"checkpoint-{k:012d}{_SUFFIX}"
        _write_atomically(path, _encode(content))
        for old in _files(cp.directory)[:-cp.keep]:
            old.unlink(missing_ok=True)
        self.saved += 1
        self.written.append(path)
        self._advance(k)
        if cp.stop_after is not None and self.saved >= cp.stop_after:
            raise CheckpointStop(path, k)


def _check_identity(c: Checkpoint, identity: tuple[tuple[str, str], ...]) -> None:
    mine, theirs = dict(identity), dict(c.identity)
    for key in dict.fromkeys([*theirs, *mine]):
        if theirs.get(key) != mine.get(key):
            was, now = theirs.get(key, "(none)"), mine.get(key, "(none)")
            raise CheckpointError(f"checkpoint {c.path}: {key} was {was}, this run has {now}; "
                                  "the run changed since, so it cannot be resumed (start it anew)")


def open_session(checkpointing: Checkpointing | None, resume_from: Checkpoint | None, engine: str,
                 schedule: Schedule, experiment: Experiment, recorder: Recorder, units: Sequence[Unit],
                 stride: int = 1) -> Session | None:
    """The :class:`Session` of a run (None when neither checkpoints nor a resume are
    asked for). Refuses, naming the unit or sink, what cannot be checkpointed: a unit
    without a state to save (an FMU not declaring ``canGetAndSetFMUstate`` and
    ``canSerializeFMUstate``), a sink that cannot resume (points kept in memory); and a
    resume from a checkpoint of another run (scenario, variant, engine, times...)."""
    if checkpointing is None and resume_from is None:
        return None
    if checkpointing is None:
        checkpointing = resume_from.checkpointing()
    for unit in units:
        why = unit.state_problem()
        if why:
            raise CheckpointError(f"cannot checkpoint this run: {why}")
    for sink in recorder.sinks:
        if not (callable(getattr(sink, "checkpoint", None)) and callable(getattr(sink, "restore", None))):
            raise CheckpointError(f"cannot checkpoint this run: its sink {_sink_name(sink)} cannot resume "
                                  "(points kept in memory); write the recording to files")
    identity = tuple(checkpointing.identity) + run_identity(engine, schedule, experiment)
    if resume_from is not None:
        _check_identity(resume_from, identity)
        if len(resume_from.sinks) != len(recorder.sinks):
            raise CheckpointError(f"checkpoint {resume_from.path}: it has {len(resume_from.sinks)} sinks, "
                                  f"this run {len(recorder.sinks)}; resume with the same outputs")
        if len(resume_from.units) != len(units):  # the identity names the units: a damaged file
            raise CheckpointError(f"checkpoint {resume_from.path}: it holds {len(resume_from.units)} unit "
                                  f"states, this run has {len(units)} units")
    h = experiment.step_size
    steps = max(1, math.ceil(checkpointing.every_s / h - 1e-9))
    every = math.ceil(steps / stride) * stride
    s = Session(checkpointing, resume_from, engine, schedule, experiment, recorder, every, identity)
    s._advance(0)
    return s
