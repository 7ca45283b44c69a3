"""What the command line changes: ``--set [VARIANT:]unit.variable=value``, ``--stop-time``,
``--step-size`` and the other run options (:class:`RunOptions`, applied by
:func:`apply_options`).

:func:`parse_override` reads one ``[VARIANT:]unit.variable=value``: a number, true/false
for a Boolean, or a text (a String, an Enumeration item by name; quotes keep a text that
reads as a number or true/false a text). The variable is a parameter or any variable
that can be given a start value (initial exact or approx, an input);
:func:`with_overrides` returns the scenario with the overrides attached
(:attr:`Scenario.overrides`), after checking that the variant exists and that the unit
exists in it (unscoped: in the base system or in some variant). ``VARIANT:`` scopes an
override to that variant; an unscoped one applies to every variant whose unit has the
variable, and is refused only when none has it (checked when the system is described,
:func:`cosim.scenario.description.describe`, which knows the variables). Whether the
value fits its type is checked there too, by the rule every value meets, whatever the
backend or engine; every message names the ``--set`` it came from. ``--stop-time`` and
``--step-size`` are checked by the loader's rule (:func:`cosim.scenario.timeline.timeline`).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Iterable

from cosim.assignments import AssignmentError, parse_value, split_assignment
from cosim.scenario.located import Problem, ScenarioError, Where
from cosim.scenario.schema import BACKENDS, Override, Scenario, parse_endpoint
from cosim.scenario.timeline import timeline

__all__ = ["parse_override", "with_overrides", "with_values", "COMMAND_LINE", "RunOptions",
           "apply_options"]

COMMAND_LINE = "command line"


def parse_override(text: str, variants: Iterable[str] | None = None) -> Override:
    """``[VARIANT:]unit.variable=value`` as an :class:`Override` (the value typed by
    :func:`cosim.assignments.parse_value`); with ``variants`` given, a ``VARIANT`` not
    among them is refused naming them; raises :class:`ScenarioError`."""
    where = Where(COMMAND_LINE, 0, f"--set {text}" if text.isprintable() else f"--set {text!r}")
    try:
        name, value = split_assignment(text, "--set", form="unit.variable=value")
    except AssignmentError:
        name, value = "", ""
    head, colon, rest = name.partition(":")
    variant = None
    if colon and "." not in head:  # VARIANT:unit.variable (a variable's own name may hold ':')
        variant, name = head.strip(), rest
    target = parse_endpoint(name) if name else None
    if target is None or (variant is not None and not variant.isidentifier()):
        raise ScenarioError(Problem(where, "expected [variant:]unit.variable=value" if variant is not None
                                    else "expected unit.variable=value"))
    if variant is not None and variants is not None and variant not in variants:
        raise ScenarioError(Problem(where, f"no variant {variant!r} (variants: {', '.join(variants)})"))
    try:
        return Override(target, parse_value(value), where, variant)
    except AssignmentError as exc:
        raise ScenarioError(Problem(where, str(exc))) from None


def _merged(old: Iterable[Override], new: Iterable[Override]) -> tuple[Override, ...]:
    """``old`` then ``new``, a later override of the same parameter replacing an earlier
    one (an unscoped one also those scoped to a variant), in the order given: the order
    they are placed in, later winning."""
    out: list[Override] = []
    for o in (*old, *new):
        out = [x for x in out if not (x.target == o.target and (o.variant is None or x.variant == o.variant))]
        out.append(o)
    return tuple(out)


def with_overrides(scenario: Scenario, texts: Iterable[str]) -> Scenario:
    """``scenario`` with every ``[VARIANT:]unit.parameter=value`` of ``texts`` applied (a
    later one for the same parameter wins); raises :class:`ScenarioError` naming the
    ``--set``. An unscoped one reaches every variant whose unit has the variable
    (refused when none has it, when described)."""
    names = scenario.variant_names()
    overrides = [parse_override(t, names) for t in texts]
    if not overrides:
        return scenario
    units = {u.name for u in scenario.units} | {u.name for v in scenario.variants for u in v.units}
    for o in overrides:
        if o.variant is not None:
            theirs = [u.name for u in scenario.base_units_of(scenario.variant(o.variant))]
            if o.target.unit not in theirs:
                raise ScenarioError(Problem(o.where, f"no component called {o.target.unit!r} in variant "
                                                     f"{o.variant!r} (components: {', '.join(theirs)})"))
        elif o.target.unit not in units:
            raise ScenarioError(Problem(o.where, f"no component called {o.target.unit!r} "
                                                 f"(components: {', '.join(sorted(units))})"))
    return dataclasses.replace(scenario, overrides=_merged(scenario.overrides, overrides))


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
    return dataclasses.replace(scenario, overrides=_merged(scenario.overrides, overrides))


@dataclass(frozen=True)
class RunOptions:
    """The command line's changes to a scenario: ``sets`` (``--set`` texts),
    ``stop_time`` (``--stop-time``, s), ``backend``, ``engine``, ``algorithm``,
    ``step_size`` (``--step-size``, s); None keeps the file's."""

    sets: tuple[str, ...] = ()
    stop_time: float | None = None
    backend: str | None = None
    engine: str | None = None
    algorithm: str | None = None
    step_size: float | None = None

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
    if options.stop_time is not None or options.step_size is not None:
        given = [f"{flag} {value!r}" for flag, value in (("--stop-time", options.stop_time),
                                                         ("--step-size", options.step_size)) if value is not None]
        stop = scenario.stop_time if options.stop_time is None else float(options.stop_time)
        step = scenario.step_size if options.step_size is None else float(options.step_size)
        # the file's times with the new ones: one rule, one message (the loader's)
        timeline(scenario.start_time, stop, step, Where(COMMAND_LINE, 0, " ".join(given)))
        changes["stop_time"], changes["step_size"] = stop, step
    scenario = dataclasses.replace(scenario, **changes) if changes else scenario
    return with_overrides(scenario, options.sets)
