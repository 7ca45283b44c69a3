"""The scenario data model: frozen dataclasses, each element knowing where it was written.

A scenario is a system of named units (project components or FMUs by path), the
connections among them, an experiment (start, stop, step, algorithm), what to record,
the metrics to compute and a comparison set of *variants*: the same system once per
variant, a variant replacing whole unit definitions (typically the controller).
See :mod:`cosim.scenario.loader` for the YAML form.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from cosim.master.schedule import Endpoint, Link
from cosim.scenario.located import Where
from cosim.scenario.output_section import OutputSpec

__all__ = [
    "BACKENDS",
    "parse_endpoint",
    "Override",
    "UnitSpec",
    "LinkSpec",
    "Variant",
    "MetricSpec",
    "MetricsSpec",
    "LAYOUTS",
    "LINE_STYLES",
    "PanelSpec",
    "XYSpec",
    "TraceStyle",
    "FigureSpec",
    "TuneParameter",
    "TuneConstraint",
    "TuneCase",
    "TuneSpec",
    "FitSignal",
    "FitExperiment",
    "FitSpec",
    "Scenario",
]

BACKENDS = ("auto", "fmu", "inprocess")
_NOWHERE = Where("", 0, "")


def parse_endpoint(text: str) -> Endpoint | None:
    """``unit.variable`` (the variable may itself contain dots), or None."""
    unit, dot, var = text.strip().partition(".")
    if not dot or not unit.isidentifier() or not var:
        return None
    return Endpoint(unit, var)


@dataclass(frozen=True)
class UnitSpec:
    """One unit: ``component`` (catalog name or ``module:function``) built with
    ``options``, or ``fmu`` (a path). ``parameters``, ``inputs`` and ``start`` (any
    other variable FMI 2.0 lets an importer set: initial exact or approx) are values set
    before initialisation (numbers, or str for Strings and Enumeration items by name); an
    input given a value need not be connected. ``backend`` (project components only)
    overrides the scenario's backend."""

    name: str
    component: str | None = None  # a catalog name, or ``module:function`` beside ``base``
    fmu: Path | None = None
    options: tuple[tuple[str, Any], ...] = ()
    parameters: tuple[tuple[str, float | str], ...] = ()
    inputs: tuple[tuple[str, float | str], ...] = ()
    backend: str | None = None
    where: Where = field(default=_NOWHERE, compare=False)
    key_where: tuple[tuple[str, Where], ...] = field(default=(), compare=False)
    start: tuple[tuple[str, float | str], ...] = ()
    isolate: float | None = None  # run the FMU in a child process; the timeout per call (s)
    isolate_startup: float | None = None  # its start-up limit (s; None: the default)
    ssp: Path | None = None  # the SSP archive the FMU was imported from
    base: Path | None = None  # the folder a ``module:function`` is found in (None: the working directory)

    def located(self, key: str) -> Where:
        """Where ``parameters.NAME``, ``inputs.NAME``, ``start.NAME`` or ``options`` was
        written."""
        return dict(self.key_where).get(key, self.where)

    @property
    def source(self) -> str:
        return f"component {self.component}" if self.component else f"FMU {self.fmu}"


@dataclass(frozen=True)
class Override:
    """A value given outside the file (``--set [VARIANT:]unit.variable=value``): it
    replaces the file's value on that unit in ``variant`` (None: every variant; a
    command-line one then skips the variants whose unit lacks the variable). A
    parameter, or any variable that can be given a start value (checked when the units
    are loaded)."""

    target: Endpoint
    value: float | str
    where: Where = field(default=_NOWHERE, compare=False)
    variant: str | None = None

    @property
    def name(self) -> str:
        """``VARIANT:unit.variable`` or ``unit.variable``, as ``--set`` writes it."""
        return f"{self.variant}:{self.target}" if self.variant else str(self.target)

    def __str__(self) -> str:
        return f"{self.name}={self.value!r}"


@dataclass(frozen=True)
class LinkSpec:
    """``source -> target`` as written, with its place in the file."""

    link: Link
    where: Where = field(default=_NOWHERE, compare=False)


@dataclass(frozen=True)
class Variant:
    """A member of the comparison set: unit definitions replacing or adding to the base."""

    name: str
    label: str
    units: tuple[UnitSpec, ...] = ()
    where: Where = field(default=_NOWHERE, compare=False)
    overrides: tuple["Override", ...] = ()  # from the variant's parameter_files


@dataclass(frozen=True)
class MetricSpec:
    """A named metric: ``reducer`` (see :mod:`cosim.signals.reducers`) of ``expression``
    (an :class:`~cosim.signals.expressions.Expression`) over the samples with
    ``start <= t <= stop`` (s; None: unbounded). ``unit``: the unit the value is shown
    in, converted from the one inferred from the signals (None: chosen from the values;
    see :mod:`cosim.scenario.metrics_section`); ``scale`` (older files; ``unit``
    replaces it): the table shows value / scale in units of "scale unit"; ``group``: a
    rule separates groups in the table."""

    name: str
    reducer: str
    expression: Any
    start: float | None = None
    stop: float | None = None
    unit: str | None = None
    scale: float = 1.0
    label: str = ""
    group: str = ""
    where: Where = field(default=_NOWHERE, compare=False)
    terms: tuple[tuple[str, float], ...] = ()  # a weighted sum of other metrics (reducer "sum")


def _ends(expressions, where) -> list[tuple[Endpoint, Where]]:
    out = []
    for e in expressions:
        for name in e.signals:
            unit, _, var = name.partition(".")
            out.append((Endpoint(unit, var), where))
    return out


@dataclass(frozen=True)
class MetricsSpec:
    """The scenario's metrics and its ``notes:`` (lines printed under their table)."""

    metrics: tuple[MetricSpec, ...] = ()
    notes: tuple[str, ...] = ()

    def signals(self) -> tuple[tuple[Endpoint, Where], ...]:
        """Every signal a metric reads, with where the metric was written."""
        return tuple(x for m in self.metrics if m.expression is not None
                     for x in _ends([m.expression], m.where))

    def names(self) -> tuple[str, ...]:
        return tuple(m.name for m in self.metrics)


LAYOUTS = ("overlay", "rows", "columns")  # how a figure places its variants
LINE_STYLES = ("solid", "dashed", "dotted")


@dataclass(frozen=True)
class PanelSpec:
    """One time plot: ``signals`` (expressions) drawn for every variant, ``reference``
    (expressions) drawn once, dashed, from the first variant. ``baseline`` (a variant
    name): every other variant's signal minus the baseline's, sample by sample. Values
    shown in ``unit`` (converted from the signal's unit) or multiplied by ``scale``.
    ``limits``: horizontal lines, each a number, ``unit.parameter``, ``-unit.parameter``
    (its value per variant) or ``"declared"`` (the plotted variable's declared min/max).
    ``optional``: drawn for the variants that record its signals (a controller's own
    outputs), the others left out; its signals are then not required of every variant."""

    signals: tuple[Any, ...]
    reference: tuple[Any, ...] = ()
    ylabel: str = ""
    unit: str | None = None
    scale: float = 1.0
    baseline: str | None = None
    limits: tuple[float | str, ...] = ("declared",)
    title: str = ""
    where: Where = field(default=_NOWHERE, compare=False)
    optional: bool = False


@dataclass(frozen=True)
class XYSpec:
    """A parametric plot of ``y`` against ``x`` (expressions), each scaled by ``scale``
    (or shown in ``unit``), with an optional reference path ``x_ref``, ``y_ref`` drawn
    once, dashed."""

    x: Any
    y: Any
    x_ref: Any = None
    y_ref: Any = None
    scale: float = 1.0
    xlabel: str = ""
    ylabel: str = ""
    unit: str | None = None


@dataclass(frozen=True)
class TraceStyle:
    """How one variant's curves are drawn in a figure (None: the default): ``order``
    (higher on top), ``alpha``, ``width`` (points), ``style`` (one of LINE_STYLES)."""

    variant: str
    order: int | None = None
    alpha: float | None = None
    width: float | None = None
    style: str | None = None


@dataclass(frozen=True)
class FigureSpec:
    """``figures/NAME.png``: time panels, or one x-y plot. ``layout``: every variant on
    one axes (``overlay``), or one row / column of axes per variant (shared axes);
    ``zoom``: time windows (s) drawn as extra columns; ``events``: vertical markers, each
    a time (s) or ``unit.parameter`` (its value per variant); ``styles``: per variant;
    ``variants``: the variants shown (empty: every one run)."""

    name: str
    title: str = ""
    panels: tuple[PanelSpec, ...] = ()
    xy: XYSpec | None = None
    where: Where = field(default=_NOWHERE, compare=False)
    layout: str = "overlay"
    zoom: tuple[tuple[float, float], ...] = ()
    events: tuple[float | str, ...] = ()
    styles: tuple[TraceStyle, ...] = ()
    variants: tuple[str, ...] = ()

    def expressions(self) -> list:
        """The expressions every variant must be able to evaluate (optional panels left out)."""
        out = [e for p in self.panels if not p.optional for e in (*p.signals, *p.reference)]
        if self.xy is not None:
            out += [e for e in (self.xy.x, self.xy.y, self.xy.x_ref, self.xy.y_ref) if e is not None]
        return out

    def signals(self) -> list[tuple[Endpoint, Where]]:
        return _ends(self.expressions(), self.where)

    def style_of(self, variant: str) -> TraceStyle:
        for s in self.styles:
            if s.variant == variant:
                return s
        return TraceStyle(variant)


@dataclass(frozen=True)
class TuneParameter:
    """A free parameter ``unit.name`` within [lower, upper] (optimised in log space when
    ``log``); ``relative`` r instead: [nominal / r, nominal r]."""

    name: str
    lower: float | None = None
    upper: float | None = None
    log: bool = False
    relative: float | None = None
    where: Where = field(default=_NOWHERE, compare=False)

    def bounds(self, nominal: float) -> tuple[float, float]:
        """``(lower, upper)`` around ``nominal`` (the rule of ``cosim tune`` and ``cosim
        fit``, who pass :func:`cosim.scenario.tune_section.declared_values`: the file's
        value or the component's default, not a tuned one); ValueError when relative
        bounds meet a nominal value <= 0."""
        if self.relative is None:
            return float(self.lower), float(self.upper)
        if not nominal > 0:
            raise ValueError(f"relative bounds need a positive nominal value; {self.name} is {nominal!r}")
        return float(nominal / self.relative), float(nominal * self.relative)


@dataclass(frozen=True)
class TuneConstraint:
    """``lower <= metric <= upper`` (either may be None)."""

    metric: str
    lower: float | None = None
    upper: float | None = None
    where: Where = field(default=_NOWHERE, compare=False)


@dataclass(frozen=True)
class TuneCase:
    """A case the objective is evaluated on: parameter values over the scenario's."""

    name: str
    values: tuple[tuple[str, float], ...] = ()
    where: Where = field(default=_NOWHERE, compare=False)


@dataclass(frozen=True)
class TuneSpec:
    """The ``tune:`` section: ``objective`` is sum(weight x metric) on each case, the
    cases combined by ``combine`` ("sum" or "worst"); ``parameters`` per variant."""

    objective: tuple[tuple[str, float], ...]
    parameters: tuple[tuple[str, tuple[TuneParameter, ...]], ...]
    constraints: tuple[TuneConstraint, ...] = ()
    cases: tuple[TuneCase, ...] = (TuneCase("as_written"),)
    combine: str = "sum"
    evaluations: int = 60
    starts: int = 1
    seed: int = 0
    where: Where = field(default=_NOWHERE, compare=False)

    def parameters_of(self, variant: str) -> tuple[TuneParameter, ...]:
        return dict(self.parameters).get(variant, ())


@dataclass(frozen=True)
class FitSignal:
    """A recorded ``signal`` compared with the log's ``column``: residual
    (simulated - measured) / ``noise`` (the measurement's standard deviation, in the
    signal's unit)."""

    signal: str
    column: str
    noise: float = 1.0
    where: Where = field(default=_NOWHERE, compare=False)


@dataclass(frozen=True)
class FitExperiment:
    """One experiment of a ``fit:`` section: ``scenario`` (None: the file holding the
    section) and ``variant`` run against the log ``log`` (time column ``time``);
    ``drive`` (input ``unit.name`` <- column) replaces those inputs by the log,
    ``compare`` the residuals; the window ``start``..``stop`` (s, None: unbounded);
    ``initial`` free parameters of this experiment alone; ``values`` known parameter values
    over the scenario's (``set:``); ``validation``: held out."""

    name: str
    log: Path
    scenario: Path | None = None
    variant: str | None = None
    time: str = "time"
    drive: tuple[tuple[str, str], ...] = ()
    compare: tuple[FitSignal, ...] = ()
    start: float | None = None
    stop: float | None = None
    initial: tuple[TuneParameter, ...] = ()
    validation: bool = False
    where: Where = field(default=_NOWHERE, compare=False)
    values: tuple[tuple[str, float, Where], ...] = ()  # known parameter values of this experiment


@dataclass(frozen=True)
class FitSpec:
    """The ``fit:`` section (:mod:`cosim.scenario.fit_section`): free ``parameters``
    shared by every experiment, least-squares options and identifiability bounds."""

    parameters: tuple[TuneParameter, ...]
    experiments: tuple[FitExperiment, ...]
    loss: str = "linear"
    f_scale: float = 1.0
    starts: int = 1
    seed: int = 0
    max_evaluations: int = 100
    max_relative_std_error: float = 0.5
    max_correlation: float = 0.99
    where: Where = field(default=_NOWHERE, compare=False)

    @property
    def fitted(self) -> tuple[FitExperiment, ...]:
        return tuple(e for e in self.experiments if not e.validation)

    @property
    def held_out(self) -> tuple[FitExperiment, ...]:
        return tuple(e for e in self.experiments if e.validation)


@dataclass(frozen=True)
class Scenario:
    """A validated scenario file (structure only; variables are checked on assembly)."""

    path: Path
    name: str
    description: str
    start_time: float
    stop_time: float
    step_size: float
    algorithm: str
    backend: str
    units: tuple[UnitSpec, ...]
    connections: tuple[LinkSpec, ...]
    initial: tuple[LinkSpec, ...] = ()
    record: tuple[tuple[Endpoint, Where], ...] | None = None  # None: every output
    variants: tuple[Variant, ...] = ()
    metrics: MetricsSpec = MetricsSpec()
    where: Where = field(default=_NOWHERE, compare=False)
    connections_where: Where = field(default=_NOWHERE, compare=False)
    engine: str = "auto"  # see cosim.master.engines.registry
    engine_where: Where = field(default=_NOWHERE, compare=False)
    overrides: tuple[Override, ...] = ()
    figures: tuple[FigureSpec, ...] | None = None  # None: a figure per unit of what is recorded
    tune: TuneSpec | None = None
    parameter_overrides: tuple[Override, ...] = ()  # from the scenario's parameter_files
    fit: FitSpec | None = None
    requirements: tuple = ()  # RequirementSpec s (cosim.scenario.requirements_section)
    output: OutputSpec | None = None  # None: every point to CSV (cosim.scenario.output_section)

    def variant_names(self) -> tuple[str, ...]:
        return tuple(v.name for v in self.comparison())

    def comparison(self) -> tuple[Variant, ...]:
        """The variants to run: the declared ones, or the base system alone."""
        return self.variants or (Variant(self.name, self.name, (), self.where),)

    def variant(self, name: str) -> Variant:
        for v in self.comparison():
            if v.name == name:
                return v
        raise KeyError(name)

    def base_units_of(self, variant: Variant) -> tuple[UnitSpec, ...]:
        """The base units with the variant's replacements, in declaration order, as
        written (no overrides)."""
        replaced = {u.name: u for u in variant.units}
        out = [replaced.pop(u.name, u) for u in self.units]
        out += [u for u in variant.units if u.name in replaced]
        return tuple(out)

    def overrides_of(self, variant: Variant) -> tuple[Override, ...]:
        """Every override of ``variant``, later winning: the scenario's parameter files,
        the variant's, then ``--set`` (those scoped to another variant left out)."""
        mine = tuple(o for o in self.overrides if o.variant in (None, variant.name))
        return (*self.parameter_overrides, *variant.overrides, *mine)

    def units_of(self, variant: Variant) -> tuple[UnitSpec, ...]:
        """:meth:`base_units_of` with the overrides written in, without knowing the units'
        variables (a variable the file gives under ``start`` stays there, any other goes
        under ``parameters``). What runs is placed by
        :func:`cosim.scenario.description.place_overrides`, which knows them."""
        return tuple(_overridden(u, self.overrides_of(variant)) for u in self.base_units_of(variant))


def _overridden(spec: UnitSpec, overrides: tuple[Override, ...]) -> UnitSpec:
    mine = [o for o in overrides if o.target.unit == spec.name]
    if not mine:
        return spec
    values = dict(spec.parameters)
    start = dict(spec.start)
    wheres = dict(spec.key_where)
    for o in mine:
        table, key = (start, "start") if o.target.variable in start else (values, "parameters")
        table[o.target.variable] = o.value
        wheres[f"{key}.{o.target.variable}"] = o.where
    return replace(spec, parameters=tuple(values.items()), start=tuple(start.items()),
                   key_where=tuple(wheres.items()))
