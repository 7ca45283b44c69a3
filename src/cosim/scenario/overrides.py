"""Values given outside the scenario file: ``--set unit.variable=value``.

:func:`parse_override` reads one ``unit.variable=value``: a number, true/false for a
Boolean, or a text (a String, an Enumeration item by name; quotes keep a text that reads
as a number or true/false a text). The variable is a parameter or any variable that
can be given a start value (initial exact or approx, an input);
:func:`with_overrides` returns the scenario with the overrides
attached (:attr:`Scenario.overrides`), after checking that the unit exists in the base
system or in a variant. Whether the unit has that parameter, and whether the value fits
its type, is checked when the units are loaded, like a value written in the file; every
message names the ``--set`` it came from.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Iterable

from cosim.scenario.loader import parse_endpoint
from cosim.scenario.located import Problem, ScenarioError, Where
from cosim.scenario.schema import Override, Scenario

__all__ = ["parse_override", "with_overrides", "COMMAND_LINE"]

COMMAND_LINE = "command line"


def parse_override(text: str) -> Override:
    """``unit.variable=value`` as an :class:`Override`; raises :class:`ScenarioError`."""
    where = Where(COMMAND_LINE, 0, f"--set {text}" if text.isprintable() else f"--set {text!r}")
    name, eq, value = text.partition("=")
    target = parse_endpoint(name) if eq else None
    if target is None:
        raise ScenarioError(Problem(where, "expected unit.variable=value"))
    v = value.strip()
    if len(v) >= 2 and v[0] == v[-1] and v[0] in "'\"":
        return Override(target, v[1:-1], where)  # quoted: a text
    if v.lower() in ("true", "false"):
        return Override(target, 1.0 if v.lower() == "true" else 0.0, where)
    try:
        number = float(v)
    except ValueError:
        return Override(target, v, where)  # a text: checked against the variable's type at load
    if not math.isfinite(number):
        raise ScenarioError(Problem(where, f"the value {v!r} is not finite"))
    return Override(target, number, where)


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
