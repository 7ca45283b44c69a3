"""The start every engine that steps :class:`~cosim.master.unit.Unit` objects shares:
instantiation, start values, initial links, initialisation, binding the ports and the
outputs made consistent at ``t0``; the last point of a run a unit ends itself; the error
a failed call raises.

A unit that ends the simulation itself (a doStep returning Discard after which
:meth:`~cosim.master.unit.Unit.ended` gives the time it reached; FMI 2.0:
``fmi2Terminated`` true, asked of an isolated FMU in its own process) ends the run
normally: one last point is recorded at the time it reached (fmi2LastSuccessfulTime),
holding its outputs there and the other units' latest exchanged values, and the
recording names it (:attr:`~cosim.master.recording.Recording.ended_by`), as fmpy's
``simulate_fmu`` keeps that point.

String exchanges (the schedule's text slots) run beside the numbers: a unit with String
inputs or outputs gets its port wrapped (:class:`_TextExchange`), so the numeric loop is
the same with and without Strings.
"""

from __future__ import annotations

from typing import Mapping, Sequence

import numpy as np

from cosim.master.experiment import Experiment
from cosim.master.recording import Ended
from cosim.master.schedule import Link, Schedule
from cosim.master.unit import Port, StepError, TextPort, Unit, UnitError

__all__ = ["start", "propagate_initial_outputs", "record_end", "Ended", "call_failure",
           "initialisation_order"]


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


def call_failure(unit: Unit, t: float, code: int, phase: str = "step") -> Exception:
    """The exception a call returning ``code`` raises: :class:`StepError`, or
    :class:`Ended` for a step the unit refused because it ended the simulation."""
    if phase == "step" and code == 2:  # Discard (FMI 2.0 and 3.0): did the unit end the simulation?
        t_end = unit.ended()
        if t_end is not None:
            return Ended(unit.name, t_end)
    return StepError(unit.name, t, unit.status_text(code), unit.last_message(), phase)
