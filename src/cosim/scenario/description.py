"""A system described before anything is loaded: the one place where the rules run.

:func:`describe` takes a :class:`~cosim.scenario.schema.Scenario` (from a YAML file, an
SSP archive or built in code), one of its variants and the command line's
:class:`~cosim.scenario.overrides.RunOptions` (``--set``, ``--stop-time``, ``--engine``
...), and returns a :class:`SystemDescription`:

* the validated :class:`~cosim.master.experiment.Experiment`
  (:func:`cosim.scenario.timeline.timeline`: step > 0, a whole number of steps);
* one :class:`UnitDescription` per unit: its variables with their full metadata and
  output dependencies, where it comes from (a catalog component, a ``module:function``,
  an FMU by path, an FMU of an SSP archive), its
  :class:`~cosim.master.units.fmi.archive.FmuArchive` when it is an FMU, the backend it
  will run with, and its start values typed by :func:`~cosim.master.unit.typed_value`
  (one rule for every backend and engine) with the value reference of each;
* the engine chosen (from :class:`~cosim.master.engines.registry.UnitKind` s built from
  the descriptions), the :class:`~cosim.master.schedule.Schedule`, the initial links;
* every problem found, each with its file, line and key
  (:class:`~cosim.scenario.located.Problem`).

Project components are described by :func:`cosim.build.variable_table` (no FMU is
built), FMUs by :meth:`FmuArchive.open` (no binary is loaded). Values given outside the
unit's own sections (``--set``, parameter files, sweep rows) are
:class:`~cosim.scenario.schema.Override` s, placed by what the variable is: a
parameter, else (any other variable) a start value, checked by the start rule
(:func:`~cosim.master.unit.start_problem`); a variable the file gives under ``start``
stays there. :func:`cosim.scenario.assembly.assemble` loads units from a description.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Mapping, Sequence

from cosim.errors import CosimError
from cosim.master.engines.registry import Engine, EngineError, UnitKind, choose_engine, get_engine
from cosim.master.experiment import Experiment
from cosim.master.schedule import Link, Schedule, ScheduleError, UnitInterface, build_schedule
from cosim.master.unit import UnitVariable, typed_value
from cosim.scenario.checks import record_list, system_problems
from cosim.scenario.located import Problem, ScenarioError, Where
from cosim.scenario.overrides import RunOptions, apply_options
from cosim.scenario.schema import Override, Scenario, UnitSpec, Variant
from cosim.scenario.timeline import timeline
from cosim.toolchain import have_c_compiler
from cosim.user_components import is_function_reference

if TYPE_CHECKING:
    from cosim.component import Component
    from cosim.master.units.fmi.archive import FmuArchive

__all__ = ["SOURCES", "StartValue", "UnitDescription", "SystemDescription", "describe",
           "variant_of", "resolve_backend", "load_component", "place_overrides"]

#: where a unit comes from: a catalog component, ``package.module:function``, an FMU
#: given by path, an FMU inside an SSP archive
SOURCES = ("component", "function", "fmu", "ssp")


@dataclass(frozen=True)
class StartValue:
    """A value set on a unit before initialisation: ``value`` as the unit takes it
    (:func:`~cosim.master.unit.typed_value`), ``written`` as given, and where."""

    name: str
    value_reference: int
    type: str
    value: float | str
    written: float | str
    where: Where


@dataclass(frozen=True, eq=False)
class UnitDescription:
    """One unit of a described system (see the module docstring). ``spec`` is the unit
    as written with the overrides placed; ``backend`` is ``"fmu"`` or ``"inprocess"``;
    ``fmi_version`` the FMI version it runs as (``""`` in-process)."""

    name: str
    spec: UnitSpec
    source: str
    backend: str
    fmi_version: str
    isolated: bool
    variables: Mapping[str, UnitVariable]
    output_dependencies: Mapping[str, tuple[str, ...]]
    archive: "FmuArchive | None" = field(default=None, repr=False)
    component: "Component | None" = field(default=None, repr=False)
    start: tuple[StartValue, ...] = ()

    def names(self, causality: str) -> tuple[str, ...]:
        return tuple(v.name for v in self.variables.values() if v.causality == causality)

    @property
    def records_any_variable(self) -> bool:
        """Whether the loaded unit reads any variable after each step (an FMU of either
        version, isolated or not), else its outputs only (as the unit classes say)."""
        return self.backend == "fmu"

    def record_problem(self, name: str) -> str | None:
        """Why ``name`` cannot be recorded at every communication point, or None (the
        rule of the unit it will be loaded as)."""
        v = self.variables.get(name)
        if self.records_any_variable:
            return None if v is not None else f"{self.name!r} has no variable {name!r}"
        if v is None or v.causality != "output":
            outputs = ", ".join(self.names("output")) or "none"
            why = f"; {'an' if self.backend == 'inprocess' else 'a'} {self.backend} unit records outputs only" \
                if v is not None else ""
            return f"{self.name!r} has no output {name!r} (outputs: {outputs}){why}"
        return None

    def start_values(self) -> dict[str, float | str]:
        """The typed start values by name, in the order they are set."""
        return {s.name: s.value for s in self.start}

    def by_reference(self) -> dict[tuple[str, int], StartValue]:
        """The start values keyed by (FMI type, value reference)."""
        return {(s.type, s.value_reference): s for s in self.start}

    def settings(self) -> dict[str, float | str]:
        """The start values as written (what a results folder records)."""
        return {s.name: s.written for s in self.start}


@dataclass(frozen=True, eq=False)
class SystemDescription:
    """A variant of a scenario, described (see the module docstring). ``problems`` is
    empty when the system can be assembled; :meth:`check` raises them."""

    scenario: Scenario
    variant: Variant
    experiment: Experiment | None
    units: tuple[UnitDescription, ...]
    engine: Engine | None
    schedule: Schedule | None
    initial_links: tuple[Link, ...]
    problems: tuple[Problem, ...] = ()

    def check(self) -> "SystemDescription":
        """``self``; raises :class:`ScenarioError` with every problem when there are any."""
        if self.problems:
            raise ScenarioError(list(self.problems))
        return self

    def unit(self, name: str) -> UnitDescription:
        for u in self.units:
            if u.name == name:
                return u
        raise KeyError(name)

    def variable(self, name: str) -> UnitVariable | None:
        """The variable ``unit.variable``, or None."""
        unit, _, var = name.partition(".")
        try:
            return self.unit(unit).variables.get(var)
        except KeyError:
            return None

    @property
    def backends(self) -> dict[str, str]:
        return {u.name: u.backend for u in self.units}

    def signal_units(self) -> dict[str, str]:
        """The unit (SI string) of each recorded signal."""
        s = self.check().schedule
        return {n: self.variable(n).unit for n in (*s.record_names, *s.text_record_names)}

    def unit_kinds(self) -> list[UnitKind]:
        return [kind_of(u.spec, self.scenario, u.fmi_version if u.source in ("fmu", "ssp") else "")
                for u in self.units]


def resolve_backend(spec: UnitSpec, scenario: Scenario) -> str:
    """``"fmu"`` or ``"inprocess"`` for ``spec``: an FMU by path is an FMU; a component
    runs as ``backend`` says (``auto``: ``fmu`` where a C compiler exists)."""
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


def kind_of(spec: UnitSpec, scenario: Scenario, fmi_version: str = "") -> UnitKind:
    """What the engine choice knows of a unit: name, whether a component, the backend
    asked for (``"fmu3"`` for an FMI 3.0 FMU given by path), whether isolated."""
    backend = "fmu3" if spec.fmu is not None and fmi_version == "3.0" else spec.backend or scenario.backend
    return (spec.name, spec.fmu is None, backend, spec.isolate is not None)


def load_component(spec: UnitSpec) -> "Component":
    """The Component of ``spec`` (catalog name, or ``module:function`` found beside the
    scenario file: :mod:`cosim.user_components`); raises :class:`ScenarioError` at the
    unit's ``component`` key (or its ``options``)."""
    from cosim import components
    from cosim.user_components import FunctionComponentError, is_function_reference, load_function_component

    options = dict(spec.options)
    where = spec.located("options") if spec.options else spec.where
    at_key = spec.located("component")
    try:
        if is_function_reference(spec.component):
            return load_function_component(spec.component, spec.base, **options)
        return components.load(spec.component, **options)
    except FunctionComponentError as exc:
        raise ScenarioError(Problem(at_key, str(exc))) from None
    except components.UnknownComponentError as exc:
        raise ScenarioError(Problem(spec.where, str(exc))) from None
    except (ImportError, AttributeError) as exc:
        raise ScenarioError(Problem(spec.where, f"cannot load {spec.component!r}: {exc}")) from None
    except (CosimError, TypeError, ValueError) as exc:
        msg = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        prefix = f"component {spec.component!r}: "
        # a component's own option errors may already name it (excitation, table)
        raise ScenarioError(Problem(where, msg if msg.startswith(prefix) else prefix + msg)) from None


def place_overrides(spec: UnitSpec, overrides: Sequence[Override],
                    variables: Mapping[str, UnitVariable]) -> UnitSpec:
    """``spec`` with the overrides of its unit placed (later wins): under ``start`` when
    the file gives the variable there or the unit has it and it is no parameter (the
    start rule then checks it), else under ``parameters``."""
    mine = [o for o in overrides if o.target.unit == spec.name]
    if not mine:
        return spec
    values, start, wheres = dict(spec.parameters), dict(spec.start), dict(spec.key_where)
    for o in mine:
        name = o.target.variable
        v = variables.get(name)
        as_start = name in start or (name not in values and v is not None and v.causality != "parameter")
        table, key = (start, "start") if as_start else (values, "parameters")
        table[name] = o.value
        wheres[f"{key}.{name}"] = o.where
    return dataclasses.replace(spec, parameters=tuple(values.items()), start=tuple(start.items()),
                               key_where=tuple(wheres.items()))


def _unscoped(scenario: Scenario) -> tuple[Override, ...]:
    """The ``--set`` overrides (and sweep rows, tune cases) that reach every variant whose
    unit has the variable; with a single variant, none (they are checked as written)."""
    if len(scenario.comparison()) < 2:
        return ()
    return tuple(o for o in scenario.overrides if o.variant is None)


def _nowhere_problems(scenario: Scenario, variant: Variant, o: Override) -> list[Problem]:
    """``[]`` when another variant's unit has ``o``'s variable (it is skipped here), else
    the one problem naming the variants searched."""
    searched = scenario.comparison()
    for other in searched:
        if other.name == variant.name:
            continue
        spec = next((u for u in scenario.base_units_of(other) if u.name == o.target.unit), None)
        if spec is None:
            continue
        try:
            _, archive, component = _static(spec)
        except ScenarioError:
            continue  # that variant's own description reports it
        names = archive.variables if archive is not None else _component_variables(component, "fmu")[0]
        if o.target.variable in names:
            return []
    return [Problem(o.where, f"{o.target.unit!r} has no variable {o.target.variable!r} in any variant "
                             f"(variants searched: {', '.join(x.name for x in searched)})")]


def _component_variables(component, backend: str):
    """A component's variables as its FMU declares them (``variable_table``), with full
    metadata; in-process without ``time`` and the derivatives (as InProcessUnit)."""
    from cosim.build import variable_table

    table = variable_table(component)
    skip = ("time", "derivative") if backend == "inprocess" else ()
    variables = {
        v.name: UnitVariable(v.name, v.value_reference, v.causality, v.type, v.start, v.unit,
                             v.description, v.variability, v.initial or "", v.min, v.max)
        for v in table.variables if v.kind not in skip
    }
    inputs = {v.value_reference: v.name for v in table.of_kind("input")}
    deps = {y.name: tuple(inputs[vr] for vr in d if vr in inputs)
            for y, d in zip(table.of_kind("output"), table.output_dependencies)}
    return variables, deps, table.fmi_version if backend == "fmu" else ""


def _static(spec: UnitSpec):
    """(source, archive, component) of ``spec``; raises :class:`ScenarioError`."""
    if spec.fmu is not None:
        from cosim.master.units.fmi.archive import FmuArchive

        try:
            archive = FmuArchive.open(spec.fmu)
        except CosimError as exc:
            raise ScenarioError(Problem(spec.where, f"{spec.name}: {exc}")) from None
        if not archive.co_simulation:
            kind = "a Model Exchange FMU without Co-Simulation" if archive.model_exchange else "not a Co-Simulation FMU"
            raise ScenarioError(Problem(spec.where, f"{spec.name}: {archive.path} is {kind}; the master runs "
                                                    "Co-Simulation FMUs"))
        return ("ssp" if spec.ssp is not None else "fmu"), archive, None
    source = "function" if is_function_reference(spec.component) else "component"
    return source, None, load_component(spec)


def _typed_start(spec: UnitSpec, variables: Mapping[str, UnitVariable]) -> tuple[StartValue, ...]:
    out = []
    sections = (("parameters", spec.parameters), ("start", spec.start), ("inputs", spec.inputs))
    seen: dict[str, int] = {}
    for key, items in sections:
        for name, value in items:
            v = variables.get(name)
            if v is None:
                continue
            try:
                typed = typed_value(v, value)
            except ValueError:
                continue  # filed by system_problems
            sv = StartValue(name, v.value_reference, v.type, typed, value, spec.located(f"{key}.{name}"))
            if name in seen:  # a later section wins, as the dict merge of the sections did
                out[seen[name]] = sv
            else:
                seen[name] = len(out)
                out.append(sv)
    return tuple(out)


def variant_of(scenario: Scenario, variant: "str | Variant | None") -> Variant:
    """The :class:`Variant` that ``variant`` names (a name, the object itself, or None for
    the first of the comparison set); an unknown name raises :class:`ScenarioError`
    listing the variants."""
    if isinstance(variant, Variant):
        return variant
    if variant is None:
        return scenario.comparison()[0]
    if not isinstance(variant, str):
        raise ScenarioError(Problem(scenario.where, f"a variant is a name or a Variant, not "
                                    f"{type(variant).__name__}"))
    try:
        return scenario.variant(variant)
    except KeyError:
        raise ScenarioError(Problem(scenario.where, f"no variant {variant!r}; variants: "
                                    f"{', '.join(scenario.variant_names())}")) from None


def describe(source: Scenario | str | Path, variant: str | Variant | None = None,
             overrides: RunOptions | Sequence[str] | None = None) -> SystemDescription:
    """The :class:`SystemDescription` of ``variant`` (default: the first of the
    comparison set) of ``source`` (a :class:`Scenario`, or the path of a scenario YAML
    file) with ``overrides`` (the command line's :class:`RunOptions`, or ``--set``
    texts) applied. Problems are collected in :attr:`SystemDescription.problems`; a file
    that does not load, a command-line option that does not parse, or a variant that
    does not exist raises :class:`ScenarioError`."""
    if isinstance(source, (str, Path)):
        from cosim.scenario.loader import load_scenario

        source = load_scenario(source)
    scenario = source
    if overrides:
        options = overrides if isinstance(overrides, RunOptions) else RunOptions(sets=tuple(overrides))
        scenario = apply_options(scenario, options)
    v = variant_of(scenario, variant)
    problems: list[Problem] = []
    experiment = None
    try:
        experiment = timeline(scenario.start_time, scenario.stop_time, scenario.step_size,
                              Where(scenario.where.file, scenario.where.line, "stop_time"))
    except ScenarioError as exc:
        problems += exc.problems

    def result(units=(), engine=None, schedule=None) -> SystemDescription:
        return SystemDescription(scenario, v, experiment, tuple(units), engine, schedule,
                                 tuple(ls.link for ls in scenario.initial), tuple(problems))

    bases = scenario.base_units_of(v)
    statics = []
    for spec in bases:
        try:
            statics.append(_static(spec))
        except ScenarioError as exc:
            problems += exc.problems
    if len(statics) != len(bases):  # units that cannot be described: nothing more to check
        return result()
    kinds = [kind_of(s, scenario, a.fmi_version if a is not None else "") for s, (_, a, _) in zip(bases, statics)]
    try:
        engine = choose_engine(scenario.engine, kinds)
    except EngineError as exc:
        problems.append(Problem(scenario.engine_where, str(exc)))
        return result()
    overrides_all = scenario.overrides_of(v)
    units = []
    unknown = len(problems)  # the experiment's problems do not stop the checks below
    loose = _unscoped(scenario)
    for o in loose:  # an unscoped --set of a unit this variant does not have
        if o.target.unit not in {b.name for b in bases}:
            problems += _nowhere_problems(scenario, v, o)
    for spec, (src, archive, component) in zip(bases, statics):
        try:
            backend = "fmu" if spec.fmu is not None or spec.isolate is not None else (
                engine.unit_backend or resolve_backend(spec, scenario))
        except ScenarioError as exc:
            problems += exc.problems
            continue
        if archive is not None:
            variables, deps, version = archive.variables, archive.output_dependencies, archive.fmi_version
        else:
            variables, deps, version = _component_variables(component, backend)
        skipped = [o for o in loose if o.target.unit == spec.name and o.target.variable not in variables]
        for o in skipped:
            problems += _nowhere_problems(scenario, v, o)
        placed = place_overrides(spec, [o for o in overrides_all if not any(o is x for x in skipped)],
                                 variables)
        units.append(UnitDescription(spec.name, placed, src, backend, version, spec.isolate is not None,
                                     variables, deps, archive, component, _typed_start(placed, variables)))
    if len(problems) > unknown:
        return result(units, engine)
    problems += system_problems(scenario, v, {u.name: u for u in units})
    if problems:
        return result(units, engine)
    try:
        schedule = build_schedule([UnitInterface.of(u) for u in units],
                                  [ls.link for ls in scenario.connections], scenario.algorithm,
                                  record_list(scenario, units))
    except ScheduleError as exc:  # also AlgebraicLoopError, a ScheduleError
        problems.append(Problem(scenario.connections_where, str(exc)))
        return result(units, engine)
    why = engine.schedule_problem(schedule)
    if why and scenario.engine == "auto":
        engine = get_engine("python")  # the units as the engine chosen loads them: FMUs stay FMUs
    elif why:
        problems.append(Problem(scenario.engine_where, f"engine {scenario.engine!r} cannot run this scenario: {why}"))
    return result(units, engine, schedule)

