"""The one check of an experiment's times, for every front door (the scenario file, an
FMU's DefaultExperiment, an SSP's, ``--stop-time`` of ``cosim run`` and ``cosim tune``).

:func:`timeline_problem` applies the rule of :meth:`cosim.master.experiment.Experiment.between`
(step > 0, stop after start, a whole number of steps to 1e-9 of a step) and says what is
wrong in the words a scenario file reads (the key and the message);
:func:`timeline` returns the :class:`~cosim.master.experiment.Experiment` or raises a
located :class:`~cosim.scenario.located.ScenarioError`.
"""

from __future__ import annotations

from cosim.master.experiment import Experiment, ExperimentError
from cosim.scenario.located import Problem, ScenarioError, Where

__all__ = ["timeline_problem", "timeline"]


def timeline_problem(start: float, stop: float, step: float) -> tuple[str, str] | None:
    """``(key, message)`` of what makes ``start``, ``stop``, ``step`` (s) no experiment,
    or None."""
    if not step > 0:
        return "step_size", f"must be positive, got {step!r}"
    if not stop > start:
        return "stop_time", f"must be after start_time ({start!r}), got {stop!r}"
    try:
        Experiment.between(start, stop, step)
    except ExperimentError:
        return "stop_time", (f"stop_time - start_time = {stop - start!r} s is not a whole number "
                             f"of steps of {step!r} s")
    return None


def timeline(start: float, stop: float, step: float, where: Where) -> Experiment:
    """The experiment from ``start`` to ``stop`` by ``step``; raises :class:`ScenarioError`
    at ``where`` (its key replaced by the offending one unless it names an option such as
    ``--stop-time``)."""
    why = timeline_problem(start, stop, step)
    if why is not None:
        key, message = why
        if where.line > 0 or not where.key:
            where = Where(where.file, where.line, key)
        raise ScenarioError(Problem(where, message))
    return Experiment.between(start, stop, step)
