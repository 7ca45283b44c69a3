"""Running a :class:`~cosim.master.schedule.Schedule`: initialisation and the stepping loop.

Communication points are ``t_k = t0 + k h`` (multiplied, never accumulated). The loop
touches only the schedule's arrays and the units' :class:`~cosim.master.unit.Port`
buffers. A step returning more than ``fmi2Warning`` stops the run: the result keeps
every communication point recorded so far and names unit, time and FMI status.

A unit that ends the simulation itself (FMI 2.0: doStep returns fmi2Discard and
``fmi2Terminated`` is true, see :meth:`~cosim.master.unit.Unit.ended`) ends the run
normally: one last point is recorded at the time it reached (fmi2LastSuccessfulTime),
holding its outputs there and the other units' latest exchanged values, and the
recording names it (:attr:`Recording.ended_by`), as fmpy's ``simulate_fmu`` keeps that
point.

String exchanges (the schedule's text slots) run beside the numbers: a unit with String
inputs or outputs gets its port wrapped (:class:`_TextExchange`), so the numeric loop is
the same with and without Strings.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Mapping, Sequence

import numpy as np

from cosim.errors import CosimError
from cosim.master.schedule import Link, Schedule
from cosim.master.unit import Port, StepError, TextPort, Unit, UnitError

__all__ = ["Experiment", "Recording", "simulate", "start", "finish", "propagate_initial_outputs",
           "record_end", "Ended", "call_failure",
           "initialisation_order",
           "ExperimentError"]


class ExperimentError(CosimError, ValueError):
    """Inconsistent start time, step size or stop time."""


@dataclass(frozen=True)
class Experiment:
    """Fixed-step experiment: ``n_steps`` steps of ``step_size`` s from ``start_time`` s."""

    start_time: float
    step_size: float
    n_steps: int

    def __post_init__(self) -> None:
        if not self.step_size > 0:
            raise ExperimentError(f"step_size must be positive, got {self.step_size!r}")
        if self.n_steps < 1:
            raise ExperimentError(f"the experiment needs at least one step, got {self.n_steps}")

    @classmethod
    def between(cls, start_time: float, stop_time: float, step_size: float) -> "Experiment":
        """The experiment from ``start_time`` to ``stop_time``, which must be a whole
        number of steps away (to 1e-9 of a step)."""
        if not step_size > 0:
            raise ExperimentError(f"step_size must be positive, got {step_size!r}")
        n = round((stop_time - start_time) / step_size)
        if n < 1 or abs(n * step_size - (stop_time - start_time)) > 1e-9 * step_size:
            raise ExperimentError(
                f"stop_time - start_time = {stop_time - start_time!r} s is not a positive "
                f"whole number of steps of {step_size!r} s"
            )
        return cls(float(start_time), float(step_size), int(n))

    @property
    def stop_time(self) -> float:
        return self.start_time + self.n_steps * self.step_size

    def time(self, k: int) -> float:
        """Communication point ``t_k = t0 + k h`` (s): multiplied, never accumulated."""
        return self.start_time + k * self.step_size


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
    engine: str = "python"  # the engine that produced it (see cosim.master.engine)
    ended_by: str = ""
    text_names: tuple[str, ...] = ()
    text: tuple[tuple[str, ...], ...] = ()

    @property
    def completed(self) -> bool:
        return self.failure is None

    def column(self, name: str) -> np.ndarray:
        return self.values[:, self.names.index(name)]

    def text_column(self, name: str) -> list[str]:
        j = self.text_names.index(name)
        return [row[j] for row in self.text]


class _TextExchange(Port):
    """A unit's numeric :class:`Port` with its String exchange around it: ``push`` sets
    the String inputs from the text slots, then the numbers; ``pull`` reads the numbers,
    then the String outputs into the text slots."""

    def __init__(self, port: Port, text: TextPort, inputs, outputs, texts: list):
        self._port, self._text, self._texts = port, text, texts
        self._in_slots = [s for _, s in inputs]
        self._out_slots = [s for _, s in outputs]
        self.inputs, self.outputs = port.inputs, port.outputs

    def push(self) -> int:
        self._text.inputs[:] = [self._texts[s] for s in self._in_slots]
        code = self._text.push()
        return code if code > 1 else self._port.push()

    def step(self, t: float, h: float) -> int:
        return self._port.step(t, h)

    def pull(self) -> int:
        code = self._port.pull()
        if code > 1:
            return code
        code = self._text.pull()
        if code <= 1:
            for s, v in zip(self._out_slots, self._text.outputs):
                self._texts[s] = v
        return code


class Ended(Exception):
    """Raised inside the loop when the unit called ``unit`` ended the simulation at ``time``
    s (FMI 2.0: fmi2Discard with fmi2Terminated); the run ends normally there."""

    def __init__(self, unit: str, time: float) -> None:
        super().__init__(unit, time)
        self.unit = unit
        self.time = time


def initialisation_order(schedule: Schedule, initial_links: Sequence[Link]) -> list[int]:
    """Unit indices in the order they are initialised: a unit whose parameters come from
    initial links after the units feeding them, otherwise schedule order. Raises
    :class:`UnitError` naming the units when the initial links form a cycle."""
    index = {n: i for i, n in enumerate(schedule.unit_names)}
    sources_of = {i: {index[l.source.unit] for l in initial_links if index[l.target.unit] == i}
                  for i in range(schedule.n_units)}
    pending = [int(i) for i in schedule.order]
    done: list[int] = []
    while pending:
        for i in pending:
            if sources_of[i] <= set(done):
                break
        else:
            names = ", ".join(schedule.unit_names[i] for i in pending)
            raise UnitError(f"initial links form a cycle among {names}")
        done.append(i)
        pending.remove(i)
    return done


def _initialise(units: Sequence[Unit], schedule: Schedule, experiment: Experiment,
                start_values: Sequence[Mapping[str, float]], initial_links: Sequence[Link]) -> None:
    index = {n: i for i, n in enumerate(schedule.unit_names)}
    for unit, values in zip(units, start_values):
        unit.instantiate(experiment.start_time, experiment.stop_time)
        if values:
            unit.set_start(values)
    for i in initialisation_order(schedule, initial_links):
        links = [l for l in initial_links if index[l.target.unit] == i]
        if links:
            values = {}
            for l in links:
                values[l.target.variable] = float(units[index[l.source.unit]].read([l.source.variable])[0])
            units[i].set_start(values)
        units[i].initialize()


def propagate_initial_outputs(ports: Sequence[Port], schedule: Schedule, units: Sequence[Unit],
                               values: np.ndarray, t0: float) -> None:
    """Make the slot values consistent at ``t0``: ``schedule.init_passes`` passes over
    the units in schedule order, each setting its inputs and reading its outputs.
    A refused value raises :class:`StepError` (phase inputs or outputs)."""
    for _ in range(schedule.init_passes):
        for u in (int(i) for i in schedule.order):
            p = ports[u]
            values.take(schedule.input_slots_of(u), out=p.inputs)
            code = p.push()
            if code > 1:
                raise call_failure(units[u], t0, code, "inputs")
            code = p.pull()
            if code > 1:
                raise call_failure(units[u], t0, code, "outputs")
            values[schedule.output_slots_of(u)] = p.outputs


def start(units: Sequence[Unit], schedule: Schedule, experiment: Experiment,
          start_values: Sequence[Mapping[str, float]] | None,
          initial_links: Sequence[Link], texts: list | None = None) -> tuple[list[Port], np.ndarray]:
    """Instantiate, set the start values, initialise (initial links first) and bind
    every unit, then make the outputs consistent at the start time: the ports and the
    slot values at ``t0``. Every engine that steps :class:`Unit` objects starts here.
    ``texts`` (a list, filled here) receives the text slots of String exchanges; a
    schedule with text slots needs it."""
    if [u.name for u in units] != list(schedule.unit_names):
        raise UnitError("units do not match the schedule's unit names")
    start_values = start_values or [{} for _ in units]
    _initialise(units, schedule, experiment, start_values, initial_links)
    ports = [units[u].bind(schedule.input_names[u], schedule.output_names[u], experiment.step_size)
             for u in range(schedule.n_units)]
    if schedule.text_slot_names:
        if texts is None:
            raise UnitError("this engine does not exchange String variables")
        texts[:] = [""] * len(schedule.text_slot_names)
        for u in range(schedule.n_units):
            ins, outs = schedule.text_inputs[u], schedule.text_outputs[u]
            if ins or outs:
                text = units[u].bind_text([n for n, _ in ins], [n for n, _ in outs])
                ports[u] = _TextExchange(ports[u], text, ins, outs, texts)
    values = np.zeros(schedule.n_slots)
    propagate_initial_outputs(ports, schedule, units, values, experiment.start_time)
    return ports, values


def record_end(ports: Sequence[Port], units: Sequence[Unit], schedule: Schedule, values: np.ndarray,
               row: np.ndarray, unit: int, t: float) -> None:
    """The last point of a run unit ``unit`` ended at ``t`` s: read its outputs there
    into the slots and copy the recorded slots into ``row``. A refused read raises
    :class:`StepError` (phase outputs)."""
    p = ports[unit]
    code = p.pull()
    if code > 1:
        raise call_failure(units[unit], t, code, "outputs")
    values[schedule.output_slots_of(unit)] = p.outputs
    values.take(schedule.record_slots, out=row)


def simulate(
    units: Sequence[Unit],
    schedule: Schedule,
    experiment: Experiment,
    start_values: Sequence[Mapping[str, float]] | None = None,
    initial_links: Sequence[Link] = (),
    progress: Callable[[int, int], None] | None = None,
) -> Recording:
    """Run ``units`` (in the schedule's declaration order) through ``experiment`` with
    the Python loop.

    ``start_values[i]`` are parameters and input values set on unit ``i`` before
    initialisation; ``initial_links`` set a parameter from another unit's output at the
    start time (that unit is initialised first). ``progress(k, n)`` is called about a
    hundred times. The units are closed on return.
    """
    h = experiment.step_size
    n = experiment.n_steps
    data = np.zeros((n + 1, len(schedule.record_slots)))
    rec = schedule.record_slots
    k_done = -1
    failure: StepError | None = None
    ended: Ended | None = None
    texts: list[str] = []
    text_rec = schedule.text_record_slots
    text_rows: list[tuple[str, ...]] = []
    try:
        ports, values = start(units, schedule, experiment, start_values, initial_links, texts)
        values.take(rec, out=data[0])
        if text_rec:
            text_rows.append(tuple(texts[s] for s in text_rec))
        k_done = 0
        plan = [(ports[u], schedule.input_slots_of(u), schedule.output_slots_of(u), u)
                for u in (int(i) for i in schedule.order)]
        every = max(1, n // 100)
        # ndarray.take: the method costs ~0.5 us a call here, the np.take function ~1.5 us.
        take = values.take
        exchange = _EXCHANGES[schedule.algorithm]
        time_of = experiment.time
        for k in range(n):
            t = time_of(k)
            exchange(plan, values, units, t, h)
            take(rec, out=data[k + 1])
            if text_rec:
                text_rows.append(tuple(texts[s] for s in text_rec))
            k_done = k + 1
            if progress is not None and (k + 1) % every == 0:
                progress(k + 1, n)
    except Ended as exc:
        ended = exc
        try:
            record_end(ports, units, schedule, values, data[k_done + 1],
                       schedule.unit_names.index(exc.unit), exc.time)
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
    return finish(schedule, experiment, data, k_done, failure, "python", ended, text_rows)


def finish(schedule: Schedule, experiment: Experiment, data: np.ndarray, k_done: int,
           failure: StepError | None, engine: str = "python", ended: "Ended | None" = None,
           text_rows: Sequence[tuple[str, ...]] = ()) -> Recording:
    """The :class:`Recording` of the points ``0..k_done`` of ``data``; a failure before
    the first point (``k_done < 0``) is raised instead. ``ended``: the last point is at
    the time a unit ended the run."""
    if k_done < 0:
        raise failure if failure is not None else UnitError("initialisation failed")
    kept = k_done + 1
    time = experiment.start_time + np.arange(kept) * experiment.step_size
    ended_by = ""
    if ended is not None:
        time[-1] = ended.time
        ended_by = ended.unit
    values = data[:kept] if kept == len(data) else data[:kept].copy()
    return Recording(schedule.record_names, time, values, failure, engine, ended_by,
                     schedule.text_record_names, tuple(text_rows[:kept]))


def call_failure(unit: Unit, t: float, code: int, phase: str = "step") -> Exception:
    """The exception a call returning ``code`` raises: :class:`StepError`, or
    :class:`Ended` for a step the unit refused because it ended the simulation."""
    if phase == "step" and code == 2:  # fmi2Discard: did the unit end the simulation?
        t_end = unit.ended()
        if t_end is not None:
            return Ended(unit.name, t_end)
    return StepError(unit.name, t, unit.status_text(code), unit.last_message(), phase)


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
