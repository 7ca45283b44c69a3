"""What the command line changes: ``--set unit.variable=value``, ``--stop-time`` and the
other run options (:class:`RunOptions`, applied by :func:`apply_options`).

:func:`parse_override` reads one ``unit.variable=value``: a number, true/false for a
Boolean, or a text (a String, an Enumeration item by name; quotes keep a text that reads
as a number or true/false a text). The variable is a parameter or any variable that
can be given a start value (initial exact or approx, an input);
:func:`with_overrides` returns the scenario with the overrides
attached (:attr:`Scenario.overrides`), after checking that the unit exists in the base
system or in a variant. Whether the unit has that parameter, and whether the value fits
its type, is checked when the system is described
(:func:`cosim.scenario.description.describe`) by the rule every value meets, whatever
the backend or engine; every message names the ``--set`` it came from. ``--stop-time``
is checked by the loader's rule (:func:`cosim.scenario.timeline.timeline`).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Iterable, Mapping

from cosim.assignments import AssignmentError, parse_value, split_assignment
from cosim.scenario.located import Problem, ScenarioError, Where
from cosim.scenario.schema import BACKENDS, Override, Scenario, parse_endpoint
from cosim.scenario.timeline import timeline

__all__ = ["parse_override", "with_overrides", "with_values", "COMMAND_LINE", "RunOptions",
           "apply_options"]

COMMAND_LINE = "command line"


def parse_override(text: str) -> Override:
    """``unit.variable=value`` as an :class:`Override` (the value typed by
    :func:`cosim.assignments.parse_value`); raises :class:`ScenarioError`."""
    where = Where(COMMAND_LINE, 0, f"--set {text}" if text.isprintable() else f"--set {text!r}")
    try:
        name, value = split_assignment(text, "--set", form="unit.variable=value")
    except AssignmentError:
        name, value = "", ""
    target = parse_endpoint(name) if name else None
    if target is None:
        raise ScenarioError(Problem(where, "expected unit.variable=value"))
    try:
        return Override(target, parse_value(value), where)
    except AssignmentError as exc:
        raise ScenarioError(Problem(where, str(exc))) from None


def with_overrides(scenario: Scenario, texts: Iterable[str]) -> Scenario:
    """``scenario`` with every ``unit.parameter=value`` of ``texts`` applied (a later one
    for the same parameter wins); raises :class:`ScenarioError` naming the ``--set``."""
    overrides = [parse_override(t) for t in texts]
    if not overrides:
        return scenario
    units = {u.name for u in scenario.units} | {u.name for v in scenario.variants for u in v.units}
    for o in overrides:
        if o.target.unit not in units:
            raise ScenarioError(Problem(o.where, f"no component called {o.target.unit!r} "
                                                 f"(components: {', '.join(sorted(units))})"))
    merged = {o.target: o for o in (*scenario.overrides, *overrides)}
    return dataclasses.replace(scenario, overrides=tuple(merged.values()))


def with_values(scenario: Scenario, values: Iterable[tuple[str, float]], source: str) -> Scenario:
    """``scenario`` with ``unit.parameter`` -> value pairs (a sweep row, a tune case) as
    overrides located at ``source`` (``sweep run ID``), the values as they are: checked
    when described like any ``--set``, with no text round trip."""
    overrides = []
    for name, value in values:
        target = parse_endpoint(name)
        where = Where(source, 0, f"{name}={value!r}")
        if target is None:
            raise ScenarioError(Problem(where, "expected unit.variable=value"))
        overrides.append(Override(target, value, where))
    merged = {o.target: o for o in (*scenario.overrides, *overrides)}
    return dataclasses.replace(scenario, overrides=tuple(merged.values()))


@dataclass(frozen=True)
class RunOptions:
    """The command line's changes to a scenario: ``sets`` (``--set`` texts),
    ``stop_time`` (``--stop-time``, s), ``backend``, ``engine``, ``algorithm``; None
    keeps the file's."""

    sets: tuple[str, ...] = ()
    stop_time: float | None = None
    backend: str | None = None
    engine: str | None = None
    algorithm: str | None = None

    def __post_init__(self) -> None:
        if self.backend is not None and self.backend not in BACKENDS:
            raise ScenarioError(Problem(Where(COMMAND_LINE, 0, f"--backend {self.backend}"),
                                        f"not one of {', '.join(BACKENDS)}"))


def apply_options(scenario: Scenario, options: RunOptions) -> Scenario:
    """``scenario`` with ``options`` applied, each checked by the rule the file's value
    meets; raises :class:`ScenarioError` naming the option (``command line: --stop-time
    0.0105: stop_time - start_time = ...``)."""
    changes: dict = {}
    if options.backend:
        changes["backend"] = options.backend
    if options.algorithm:
        from cosim.master.schedule import ALGORITHMS

        if options.algorithm not in ALGORITHMS:
            raise ScenarioError(Problem(Where(COMMAND_LINE, 0, f"--algorithm {options.algorithm}"),
                                        f"not one of {', '.join(ALGORITHMS)}"))
        changes["algorithm"] = options.algorithm
    if options.engine:
        changes["engine"] = options.engine
        changes["engine_where"] = Where(COMMAND_LINE, 0, f"--engine {options.engine}")
    if options.stop_time is not None:
        timeline(scenario.start_time, options.stop_time, scenario.step_size,
                 Where(COMMAND_LINE, 0, f"--stop-time {options.stop_time!r}"))
        changes["stop_time"] = float(options.stop_time)
    scenario = dataclasses.replace(scenario, **changes) if changes else scenario
    return with_overrides(scenario, options.sets)
