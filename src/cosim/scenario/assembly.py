"""From a scenario variant to runnable units: backend choice, loading, variable checks.

Backend of a project component (key ``backend``, per scenario or per unit):

* ``inprocess``: the CasADi functions in this process (no compiler needed);
* ``fmu``: the component built into an FMU by :func:`cosim.build.build_fmu` (cached:
  rebuilt only when its sources change) and run through fmpy; needs a C compiler;
* ``auto`` (default): ``fmu`` where a C compiler exists, else ``inprocess``.

Units given by ``fmu: PATH`` always run as FMUs. Variables are checked against what
the loaded units declare: unknown parameters, inputs and connection ends, inputs fed
twice or not at all, initial links, recorded and metric signals, start values (settable
at all, and fitting the model description: type, 32-bit range, min/max, Enumeration
items); each problem names the file, line and key where it was written, and every
problem is reported. Whatever cannot be recorded is known here, before any unit is
initialised. An engine that cannot step what the loaded units exchange (Strings on the
c engine) is replaced by the Python loop under ``engine: auto``, else refused.
"""

from __future__ import annotations

import hashlib
import importlib
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping

from cosim.errors import CosimError
from cosim.toolchain import have_c_compiler
from cosim.master import (
    Endpoint,
    Experiment,
    FmuUnit,
    InProcessUnit,
    Link,
    Schedule,
    ScheduleError,
    Unit,
    UnitInterface,
    build_schedule,
)
from cosim.master.engines.registry import Engine, EngineError, choose_engine, get_engine
from cosim.master.units.fmi.fmi3 import Fmu3Unit, fmi_version_of
from cosim.master.units.isolated import IsolatedUnit
from cosim.master.recording import Recording
from cosim.master.unit import connection_problem, start_problem, value_problem
from cosim.scenario.located import Problem, ScenarioError, Where
from cosim.scenario.overrides import COMMAND_LINE
from cosim.scenario.schema import Scenario, UnitSpec, Variant

__all__ = ["Assembly", "assemble", "choose_scenario_engine", "resolve_backend", "have_c_compiler",
           "system_problems"]


def resolve_backend(spec: UnitSpec, scenario: Scenario) -> str:
    """``"fmu"`` or ``"inprocess"`` for ``spec`` (see the module docstring)."""
    if spec.fmu is not None:
        return "fmu"
    wanted = spec.backend or scenario.backend
    if wanted == "auto":
        return "fmu" if have_c_compiler() else "inprocess"
    if wanted == "fmu" and not have_c_compiler():
        where = spec.located("backend") if spec.backend else scenario.where
        raise ScenarioError(
            Problem(where, f"backend 'fmu' for {spec.name!r} needs a C compiler; none found")
        )
    return wanted


def _component(spec: UnitSpec):
    """The Component of ``spec`` (catalog name or ``module:function``)."""
    from cosim import components

    options = dict(spec.options)
    where = spec.located("options") if spec.options else spec.where
    try:
        if ":" in spec.component:
            module, _, fn = spec.component.partition(":")
            factory = getattr(importlib.import_module(module), fn)
            return factory(**options)
        return components.load(spec.component, **options)
    except components.UnknownComponentError as exc:
        raise ScenarioError(Problem(spec.where, str(exc))) from None
    except (ImportError, AttributeError) as exc:
        raise ScenarioError(Problem(spec.where, f"cannot load {spec.component!r}: {exc}")) from None
    except (CosimError, TypeError, ValueError) as exc:
        msg = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise ScenarioError(Problem(where, f"component {spec.component!r}: {msg}")) from None


def _fmu_cache_dir(spec: UnitSpec) -> Path:
    from cosim.build import default_fmu_dir

    if not spec.options:
        return default_fmu_dir()  # the same FMU as `cosim build`
    key = json.dumps(sorted(spec.options), sort_keys=True, default=repr)
    digest = hashlib.sha256(f"{spec.component}\0{key}".encode()).hexdigest()[:12]
    return default_fmu_dir() / "options" / f"{spec.component.replace(':', '_')}-{digest}"


def _fmu_unit(spec: UnitSpec, path) -> Unit:
    try:
        if spec.isolate is not None:
            return IsolatedUnit(path, spec.name, spec.isolate)
        if fmi_version_of(path) == "3.0":
            return Fmu3Unit(path, spec.name)
        return FmuUnit(path, spec.name)
    except CosimError as exc:
        raise ScenarioError(Problem(spec.where, str(exc))) from None


def _open(spec: UnitSpec, backend: str) -> Unit:
    if spec.fmu is not None:
        return _fmu_unit(spec, spec.fmu)
    component = _component(spec)
    if backend == "inprocess":
        return InProcessUnit(component, spec.name)
    from cosim.build import FmuBuildError, build_fmu

    try:
        path = build_fmu(component, _fmu_cache_dir(spec))
    except FmuBuildError as exc:
        raise ScenarioError(Problem(spec.where, f"building the FMU failed: {exc}")) from None
    return _fmu_unit(spec, path)


def system_problems(
    scenario: Scenario, variant: Variant, units: Mapping[str, Unit]
) -> list[Problem]:
    """Variable-level problems of ``variant`` given its loaded ``units``."""
    problems: list[Problem] = []
    specs = {s.name: s for s in scenario.units_of(variant)}

    def var(end: Endpoint, causality: tuple[str, ...]) -> str | None:
        unit = units.get(end.unit)
        if unit is None:
            return f"no component called {end.unit!r} (components: {', '.join(units)})"
        v = unit.variables.get(end.variable)
        kind = " or ".join(causality)
        if v is None or v.causality not in causality:
            choices = ", ".join(unit.names(causality[0]))
            return f"{end.unit!r} has no {kind} {end.variable!r} ({causality[0]}s: {choices or 'none'})"
        return None

    fed: dict[Endpoint, Link] = {}
    for ls in scenario.connections:
        msg = var(ls.link.source, ("output",)) or var(ls.link.target, ("input",))
        if msg:
            problems.append(Problem(ls.where, msg))
        elif ls.link.target in fed:
            problems.append(Problem(ls.where, f"input {ls.link.target} is already fed by {fed[ls.link.target].source}"))
        else:
            fed[ls.link.target] = ls.link  # even when refused below: the input is not "unconnected"
            why = connection_problem(units[ls.link.source.unit].variables[ls.link.source.variable],
                                     units[ls.link.target.unit].variables[ls.link.target.variable])
            if why:
                problems.append(Problem(ls.where, f"{ls.link}: {why}"))
    for ls in scenario.initial:
        msg = var(ls.link.source, ("output",)) or var(ls.link.target, ("parameter",))
        if msg:
            problems.append(Problem(ls.where, msg))
            continue
        if units[ls.link.source.unit].output_dependencies.get(ls.link.source.variable):
            problems.append(Problem(ls.where, f"{ls.link.source} depends on inputs; an initial link needs an output that does not"))
    for o in (*scenario.parameter_overrides, *variant.overrides, *scenario.overrides):
        if o.target.unit not in specs:
            problems.append(Problem(o.where, f"no component called {o.target.unit!r} in variant "
                                             f"{variant.name!r} (components: {', '.join(specs)})"))
    for name, spec in specs.items():
        unit = units[name]
        for pname, value in spec.parameters:
            v = unit.variables.get(pname)
            where = spec.located(f"parameters.{pname}")
            if where.file == COMMAND_LINE and v is not None:  # --set: a parameter or any start value
                why = start_problem(v)
                if why:
                    problems.append(Problem(where, f"{name}.{pname} {why}"))
                elif why := value_problem(v, value):
                    problems.append(Problem(where, f"{name}.{pname}: {why}"))
            elif v is None or v.causality != "parameter":
                choices = ", ".join(unit.names("parameter"))
                hint = " (give it under 'start')" if v is not None and not start_problem(v) else ""
                problems.append(Problem(where, f"{name!r} has no parameter {pname!r}{hint} "
                                               f"(parameters: {choices or 'none'})"))
            elif why := value_problem(v, value):
                problems.append(Problem(where, f"{name}.{pname}: {why}"))
        for sname, value in spec.start:
            v = unit.variables.get(sname)
            where = spec.located(f"start.{sname}")
            if v is None:
                problems.append(Problem(where, f"{name!r} has no variable {sname!r}"))
            elif why := start_problem(v):
                problems.append(Problem(where, f"{name}.{sname} {why}"))
            elif why := value_problem(v, value):
                problems.append(Problem(where, f"{name}.{sname}: {why}"))
        given = set()
        for iname, value in spec.inputs:
            v = unit.variables.get(iname)
            where = spec.located(f"inputs.{iname}")
            if v is None or v.causality != "input":
                choices = ", ".join(unit.names("input"))
                problems.append(Problem(where, f"{name!r} has no input {iname!r} (inputs: {choices or 'none'})"))
            elif Endpoint(name, iname) in fed:
                problems.append(Problem(where, f"input {name}.{iname} is connected and also given a value"))
            elif why := value_problem(v, value):
                problems.append(Problem(where, f"{name}.{iname}: {why}"))
            given.add(iname)
        for iname, _ in spec.start:
            given.add(iname)
        for iname in unit.names("input"):
            if Endpoint(name, iname) not in fed and iname not in given:
                problems.append(Problem(spec.where, f"input {name}.{iname} is not connected (connect it or give it a value under 'inputs')"))
    for end, where in scenario.record or ():
        msg = _record_problem(end, units)
        if msg:
            problems.append(Problem(where, msg))
    for end, where in _report_signals(scenario):
        msg = _record_problem(end, units)
        if not msg and units[end.unit].variables[end.variable].type == "String":
            msg = f"{end} is a String; metrics and figures take numbers"
        if msg:
            problems.append(Problem(where, msg))
    return problems


def _record_problem(end: Endpoint, units: Mapping[str, Unit]) -> str | None:
    unit = units.get(end.unit)
    if unit is None:
        return f"no component called {end.unit!r} (components: {', '.join(units)})"
    return unit.record_problem(end.variable)


def _report_signals(scenario: Scenario) -> list[tuple[Endpoint, Where]]:
    """The signals the metrics and figures read (recorded whether listed or not)."""
    out = list(scenario.metrics.signals())
    for f in scenario.figures or ():
        out += f.signals()
    return out


@dataclass
class Assembly:
    """Everything an engine needs for one variant, and the engine chosen."""

    variant: Variant
    units: list[Unit]
    backends: dict[str, str]
    schedule: Schedule
    experiment: Experiment
    start_values: list[dict[str, float | str]]
    initial_links: tuple[Link, ...]
    engine: Engine | None = None

    def signal_units(self) -> dict[str, str]:
        """The unit of each recorded signal, from its unit's variable."""
        by_name = {u.name: u for u in self.units}
        out = {}
        for name in (*self.schedule.record_names, *self.schedule.text_record_names):
            unit, _, var = name.partition(".")
            out[name] = by_name[unit].variables[var].unit
        return out

    def simulate(self, progress=None) -> Recording:
        """Run the variant on its engine; the units are closed on return."""
        engine = self.engine or get_engine("python")
        return engine.simulate(self.units, self.schedule, self.experiment, self.start_values,
                               self.initial_links, progress)

    def close(self) -> None:
        for u in self.units:
            u.close()


def _record(scenario: Scenario, units: list[Unit]) -> list[Endpoint]:
    if scenario.record is None:
        ends = [Endpoint(u.name, y) for u in units for y in u.names("output")]
    else:
        ends = [e for e, _ in scenario.record]
    for e, _ in _report_signals(scenario):
        if e not in ends:
            ends.append(e)
    return ends


def choose_scenario_engine(scenario: Scenario, variant: Variant) -> Engine:
    """The engine ``scenario.engine`` names for ``variant`` (``auto``: the fastest that
    applies, see :func:`cosim.master.engines.registry.choose_engine`); raises :class:`ScenarioError`
    at the ``engine`` key when the one asked for cannot run it."""
    kinds = [(s.name, s.fmu is None, "fmu3" if s.fmu is not None and fmi_version_of(s.fmu) == "3.0"
              else s.backend or scenario.backend, s.isolate is not None)  # FMI 3.0: "fmu3"
             for s in scenario.units_of(variant)]
    try:
        return choose_engine(scenario.engine, kinds)
    except EngineError as exc:
        raise ScenarioError(Problem(scenario.engine_where, str(exc))) from None


def assemble(scenario: Scenario, variant: Variant) -> Assembly:
    """Choose the engine, load and check the units of ``variant``; raises
    :class:`ScenarioError`."""
    specs = scenario.units_of(variant)
    engine = choose_scenario_engine(scenario, variant)
    units: list[Unit] = []
    backends: dict[str, str] = {}
    try:
        for spec in specs:
            backend = "fmu" if spec.fmu is not None or spec.isolate is not None else (
                engine.unit_backend or resolve_backend(spec, scenario))
            units.append(_open(spec, backend))
            backends[spec.name] = backend
        problems = system_problems(scenario, variant, {u.name: u for u in units})
        if problems:
            raise ScenarioError(problems)
        links = [ls.link for ls in scenario.connections]
        try:
            schedule = build_schedule(
                [UnitInterface.of(u) for u in units], links, scenario.algorithm,
                _record(scenario, units),
            )
        except ScheduleError as exc:  # also AlgebraicLoopError, a ScheduleError
            raise ScenarioError(Problem(scenario.connections_where, str(exc))) from None
        why = engine.schedule_problem(schedule)
        if why and scenario.engine == "auto":
            engine = get_engine("python")  # loads units as the c engine does: FMUs stay FMUs
        elif why:
            raise ScenarioError(Problem(scenario.engine_where,
                                        f"engine {scenario.engine!r} cannot run this scenario: {why}"))
        experiment = Experiment.between(scenario.start_time, scenario.stop_time, scenario.step_size)
    except BaseException:
        for u in units:
            u.close()
        raise
    start_values = [dict(s.parameters) | dict(s.start) | dict(s.inputs) for s in specs]
    return Assembly(
        variant, units, backends, schedule, experiment, start_values,
        tuple(ls.link for ls in scenario.initial), engine,
    )
