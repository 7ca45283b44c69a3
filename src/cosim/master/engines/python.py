"""The python engine: the fixed-step loop in Python over any :class:`~cosim.master.unit.Unit`.

Communication points are ``t_k = t0 + k h`` (:meth:`Experiment.time`). The loop touches
only the schedule's arrays and the units' :class:`~cosim.master.unit.Port` buffers, so
it runs any unit of the contract (in-process, FMI 2.0 and 3.0 FMUs, isolated ones) and
Strings beside the numbers. A call returning more than Warning stops the run: the result
keeps every communication point recorded so far and names unit, time and the status in
the unit's FMI version (:meth:`~cosim.master.unit.Unit.status_text`).
"""

from __future__ import annotations

from typing import Callable, Mapping, Sequence

import numpy as np

from cosim.master.checkpoint import Checkpoint, Checkpointing, open_session
from cosim.master.engines.registry import Engine, UnitKind
from cosim.master.engines.start import Ended, call_failure, record_end, start
from cosim.master.experiment import Experiment
from cosim.master.recording import Recorder, Recording, Sink
from cosim.master.schedule import Link, Schedule
from cosim.master.unit import StepError, Unit

__all__ = ["PythonEngine", "simulate"]


def simulate(
    units: Sequence[Unit],
    schedule: Schedule,
    experiment: Experiment,
    start_values: Sequence[Mapping[str, float]] | None = None,
    initial_links: Sequence[Link] = (),
    progress: Callable[[int, int], None] | None = None,
    sinks: Sequence[Sink] | None = None,
    checkpointing: Checkpointing | None = None,
    resume_from: Checkpoint | None = None,
) -> Recording:
    """Run ``units`` (in the schedule's declaration order) through ``experiment`` with
    the Python loop.

    ``start_values[i]`` are parameters and input values set on unit ``i`` before
    initialisation; ``initial_links`` set a parameter from another unit's output at the
    start time (that unit is initialised first). ``progress(k, n)`` is called about a
    hundred times. ``sinks``: where the points go in chunks (default: kept in memory,
    :class:`~cosim.master.recording.Recorder`). ``checkpointing``: write checkpoints
    as the run goes; ``resume_from``: continue from one (:mod:`cosim.master.checkpoint`).
    The units are closed on return.
    """
    h = experiment.step_size
    n = experiment.n_steps
    recorder = Recorder(schedule, experiment, sinks)
    rec = schedule.record_slots
    k_done = -1
    failure: StepError | None = None
    ended: Ended | None = None
    texts: list[str] = []
    text_rec = schedule.text_record_slots
    text_rows: list[tuple[str, ...]] = []
    try:
        session = open_session(checkpointing, resume_from, "python", schedule, experiment, recorder, units)
        ports, values = start(units, schedule, experiment, start_values, initial_links, texts)
        if session is not None and session.resuming:
            k_done, saved = session.restore(units)
            values[:] = saved["values"]
            texts[:] = saved["texts"]
            text_rows[:] = [tuple(r) for r in saved["text_rows"]]
        else:
            values.take(rec, out=recorder.row())
            recorder.commit()
            if text_rec:
                text_rows.append(tuple(texts[s] for s in text_rec))
            k_done = 0
        k_first = k_done
        next_checkpoint = session.next if session is not None else n + 1
        plan = [(ports[u], schedule.input_slots_of(u), schedule.output_slots_of(u), u)
                for u in (int(i) for i in schedule.order)]
        every = max(1, n // 100)
        # ndarray.take: the method costs ~0.5 us a call here, the np.take function ~1.5 us.
        take = values.take
        exchange = _EXCHANGES[schedule.algorithm]
        time_of = experiment.time
        row, commit = recorder.row, recorder.commit
        for k in range(k_first, n):
            t = time_of(k)
            exchange(plan, values, units, t, h)
            take(rec, out=row())
            commit()
            if text_rec:
                text_rows.append(tuple(texts[s] for s in text_rec))
            k_done = k + 1
            if progress is not None and (k + 1) % every == 0:
                progress(k + 1, n)
            if k_done == next_checkpoint:
                session.save(k_done, units, {"values": values.copy(), "texts": list(texts),
                                             "text_rows": list(text_rows)})
                next_checkpoint = session.next
    except Ended as exc:
        ended = exc
        try:
            last = np.empty(len(rec))
            record_end(ports, units, schedule, values, last, schedule.unit_names.index(exc.unit), exc.time)
            recorder.add_end(last, exc.time)
            if text_rec:
                text_rows.append(tuple(texts[s] for s in text_rec))
            k_done += 1
        except StepError as fail:
            failure, ended = fail, None
    except StepError as exc:
        failure = exc
    finally:
        for unit in units:
            unit.close()
    return recorder.finish(failure, "python", ended, text_rows)


# One communication step [t, t + h] of every unit: ``plan`` is (port, input slots,
# output slots, unit index) in schedule order, ``values`` the slot array.


def _gauss_seidel(plan, values: np.ndarray, units: Sequence[Unit], t: float, h: float) -> None:
    """Each unit in turn: inputs from the latest values, step, outputs stored at once
    (a unit sees the outputs at t + h of the units before it)."""
    take = values.take
    for p, si, so, u in plan:
        take(si, out=p.inputs)
        code = p.push()
        if code > 1:
            raise call_failure(units[u], t, code, "inputs")
        code = p.step(t, h)
        if code > 1:
            raise call_failure(units[u], t, code)
        code = p.pull()
        if code > 1:
            raise call_failure(units[u], t, code, "outputs")
        values[so] = p.outputs


def _jacobi(plan, values: np.ndarray, units: Sequence[Unit], t: float, h: float) -> None:
    """Every unit's inputs from the values at t, then every step, then every output."""
    take = values.take
    for p, si, so, u in plan:
        take(si, out=p.inputs)
        code = p.push()
        if code > 1:
            raise call_failure(units[u], t, code, "inputs")
    for p, si, so, u in plan:
        code = p.step(t, h)
        if code > 1:
            raise call_failure(units[u], t, code)
    for p, si, so, u in plan:
        code = p.pull()
        if code > 1:
            raise call_failure(units[u], t, code, "outputs")
        values[so] = p.outputs


_EXCHANGES = {"gauss_seidel": _gauss_seidel, "jacobi": _jacobi}


class PythonEngine(Engine):
    """The Python loop of :func:`simulate`: any units."""

    name = "python"

    @classmethod
    def problem(cls, units: Sequence[UnitKind]) -> str | None:
        return None

    def simulate(self, units, schedule, experiment, start_values=None, initial_links=(),
                 progress=None, sinks=None, checkpointing=None, resume_from=None) -> Recording:
        return simulate(units, schedule, experiment, start_values, initial_links, progress, sinks,
                        checkpointing, resume_from)
