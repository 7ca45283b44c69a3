"""The least-squares problem of a ``fit:`` section: residuals and their exact Jacobian.

:func:`fit_problem` builds a :class:`FitProblem` from a scenario with a ``fit:`` section.
Each experiment is one variant of a scenario (the section's own file or another), its
inputs driven by the log where ``drive:`` says so (a ``table`` unit reading the log,
connected in place of whatever fed those inputs), assembled as a fused system
(:func:`cosim.scenario.batch.fused_variant`). The free parameters are

    z = [shared parameters..., each fitted experiment's estimate_initial...]

in optimisation space (``log(value)`` where ``log: true``). The residuals of one
experiment are, for every compared signal and every communication point t_k kept by
:func:`cosim.fit.measured.aligned`,

    r = (y_sim(t_k; z) - y_meas(t_k)) / noise

stacked over signals and experiments. ``jacobian()`` is the compiled CasADi function
``z -> (r, dr/dz, failed)``: the whole rollout of every experiment differentiated in
forward mode (one direction per free parameter: few parameters, many residuals), then
generated as C, compiled once and cached by content
(:func:`cosim.master.engines.compiled.compiled_functions`), like ``cosim tune``.
``residuals()`` is the same without derivatives; ``failed`` counts the steps whose unit
status was not 0 (the run left its valid range: the residuals are then meaningless).

Held-out experiments (``validation: true``) have their own function of the shared
parameters alone (:meth:`FitProblem.validation`).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path

import casadi as ca
import numpy as np

from cosim.errors import CosimError
from cosim.fit.measured import Measured, aligned, read_columns
from cosim.master.engines.compiled import compiled_functions
from cosim.master.schedule import Endpoint, Link
from cosim.scenario.batch import FusedVariant, fused_variant
from cosim.scenario.located import Problem, ScenarioError
from cosim.scenario.loader import load_scenario
from cosim.scenario.schema import FitExperiment, LinkSpec, Scenario, TuneParameter, UnitSpec, parse_endpoint

__all__ = ["FitProblem", "FitError", "Free", "Experiment", "fit_problem", "DRIVE_UNIT"]

#: the unit that plays an experiment's log into the driven inputs
DRIVE_UNIT = "fit_log"


class FitError(CosimError, ValueError):
    """A fit that cannot be set up or solved (names the section, experiment or parameter)."""


@dataclass(frozen=True)
class Free:
    """A free parameter: ``name`` (``unit.parameter``), its bounds, log scale and nominal
    value; ``experiment`` None for a shared one."""

    name: str
    lower: float
    upper: float
    log: bool
    nominal: float
    experiment: str | None = None

    @property
    def label(self) -> str:
        return self.name if self.experiment is None else f"{self.experiment}:{self.name}"

    def to_z(self, p):
        return np.log(p) if self.log else p

    def to_p(self, z):
        return np.exp(z) if self.log else z


@dataclass(frozen=True)
class Experiment:
    """One experiment set up: its spec, the fused variant and the measured signals."""

    spec: FitExperiment
    fv: FusedVariant
    measured: tuple[Measured, ...]

    @property
    def name(self) -> str:
        return self.spec.name

    @property
    def times(self) -> np.ndarray:
        exp = self.fv.system.experiment
        return exp.start_time + np.arange(exp.n_steps + 1) * exp.step_size


def _free(p: TuneParameter, fv: FusedVariant, experiment: str | None, owner: str) -> Free:
    if p.name not in fv.system.parameters:
        raise ScenarioError(Problem(p.where, f"{owner} has no parameter {p.name!r}"))
    nominal = float(fv.P[fv.system.index(p.name)])
    if p.relative is not None:
        if not nominal > 0:
            raise ScenarioError(Problem(p.where, f"relative bounds need a positive nominal value; "
                                                 f"{p.name} is {nominal!r} in {owner}"))
        lower, upper = nominal / p.relative, nominal * p.relative
    else:
        lower, upper = p.lower, p.upper
    return Free(p.name, float(lower), float(upper), p.log, nominal, experiment)


def _with_drive(scenario: Scenario, variant: str, e: FitExperiment) -> Scenario:
    """``scenario`` with a ``table`` unit playing ``e.log`` into the driven inputs (any
    connection into them removed; a constant input value is overridden by the link)."""
    from cosim import components

    if "table" not in components.CATALOG:
        raise ScenarioError(Problem(e.where, "drive: needs the catalog component 'table' (logs as "
                                             "inputs), which this build does not have"))
    columns = list(dict.fromkeys(c for _, c in e.drive))
    table = UnitSpec(DRIVE_UNIT, component="table", where=e.where,
                     options=(("file", str(e.log)), ("time", e.time), ("columns", columns),
                              ("interpolation", "linear"), ("outside", "hold")))
    targets = {parse_endpoint(t) for t, _ in e.drive}
    links = tuple(l for l in scenario.connections if l.link.target not in targets)
    links += tuple(LinkSpec(Link(Endpoint(DRIVE_UNIT, c), parse_endpoint(t)), e.where) for t, c in e.drive)
    units = tuple(u if u.name not in {t.unit for t in targets} else dataclasses.replace(
        u, inputs=tuple((k, v) for k, v in u.inputs if Endpoint(u.name, k) not in targets))
        for u in scenario.units)
    variants = tuple(dataclasses.replace(v, units=tuple(
        u if u.name not in {t.unit for t in targets} else dataclasses.replace(
            u, inputs=tuple((k, v2) for k, v2 in u.inputs if Endpoint(u.name, k) not in targets))
        for u in v.units)) for v in scenario.variants)
    return dataclasses.replace(scenario, units=units + (table,), connections=links, variants=variants)


def _setup(scenario: Scenario, e: FitExperiment) -> Experiment:
    where = e.where
    if e.scenario is not None:
        try:
            scenario = load_scenario(e.scenario)
        except ScenarioError as exc:
            raise ScenarioError([Problem(where, f"scenario {e.scenario}: {p}") for p in exc.problems][:1]) from None
    names = scenario.variant_names()
    variant = e.variant
    if variant is None:
        if len(names) != 1:
            raise ScenarioError(Problem(where, f"{scenario.path.name} has {len(names)} variants; "
                                               f"name one with variant: ({', '.join(names)})"))
        variant = names[0]
    elif variant not in names:
        raise ScenarioError(Problem(where, f"no variant {variant!r} in {scenario.path.name} "
                                           f"(variants: {', '.join(names)})"))
    if scenario.record is not None:  # the compared signals are recorded whatever the file says
        have = {end for end, _ in scenario.record}
        extra = tuple((parse_endpoint(s.signal), s.where) for s in e.compare
                      if parse_endpoint(s.signal) not in have)
        scenario = dataclasses.replace(scenario, record=scenario.record + extra)
    if e.drive:
        scenario = _with_drive(scenario, variant, e)
    fv = fused_variant(scenario, variant)
    if e.values:  # checked as any value set on a parameter, named where written
        P = fv.P.copy()
        for name, value, w in e.values:
            value = fv.check(name, value, str(w))
            P[fv.system.index(name)] = value
        fv = dataclasses.replace(fv, P=P)
    recorded = set(fv.system.schedule.record_names)
    for s in e.compare:
        if s.signal not in recorded:
            raise ScenarioError(Problem(s.where, f"no output {s.signal!r} in variant {variant!r} of "
                                                 f"{scenario.path.name}"))
    t_log, cols = read_columns(e.log, e.time, [s.column for s in e.compare], where)
    exp = Experiment(e, fv, ())
    measured = tuple(aligned(exp.times, t_log, cols, e.compare, e.start, e.stop))
    for m, s in zip(measured, e.compare):
        if m.index.size == 0:
            raise ScenarioError(Problem(s.where, f"no sample of column {s.column!r} inside the window and "
                                                 f"the run's time range (log {t_log[0]:g}..{t_log[-1]:g} s)"))
    return Experiment(e, fv, measured)


class FitProblem:
    """See the module docstring."""

    def __init__(self, scenario: Scenario, experiments: tuple[Experiment, ...],
                 held_out: tuple[Experiment, ...]) -> None:
        spec = scenario.fit
        self.scenario, self.spec = scenario, spec
        self.experiments, self.held_out = experiments, held_out
        shared = []
        for p in spec.parameters:
            frees = [_free(p, e.fv, None, f"experiment {e.name!r} (variant {e.fv.variant!r})")
                     for e in experiments + held_out]
            shared.append(frees[0])
        local = [_free(p, e.fv, e.name, f"experiment {e.name!r}") for e in experiments for p in e.spec.initial]
        self.free = tuple(shared + local)
        labels = [f.label for f in self.free]
        for f in self.free:
            if f.experiment is not None and f.name in {s.name for s in shared}:
                where = next(p.where for p in spec.parameters if p.name == f.name)
                raise ScenarioError(Problem(where, f"{f.name} is both shared and estimated per experiment "
                                                   f"in {f.experiment!r}"))
        assert len(set(labels)) == len(labels)
        self.n_shared = len(shared)
        self._fns: dict = {}

    # -- spaces -----------------------------------------------------------------------
    @property
    def names(self) -> tuple[str, ...]:
        """Labels of the free parameters (``exp:unit.param`` for per-experiment ones)."""
        return tuple(f.label for f in self.free)

    def bounds_z(self) -> tuple[np.ndarray, np.ndarray]:
        lo = np.array([f.to_z(f.lower) if np.isfinite(f.lower) else -np.inf for f in self.free])
        hi = np.array([f.to_z(f.upper) if np.isfinite(f.upper) else np.inf for f in self.free])
        return lo, hi

    def z_of(self, values) -> np.ndarray:
        return np.array([f.to_z(float(v)) for f, v in zip(self.free, values)])

    def p_of(self, z) -> np.ndarray:
        return np.array([f.to_p(float(x)) for f, x in zip(self.free, z)])

    def nominal_z(self) -> np.ndarray:
        return self.z_of([min(max(f.nominal, f.lower), f.upper) for f in self.free])

    @property
    def n_residuals(self) -> int:
        return sum(m.index.size for e in self.experiments for m in e.measured)

    def blocks(self, experiments=None) -> list[tuple[str, Measured]]:
        """``(experiment, measured)`` in residual order."""
        return [(e.name, m) for e in (self.experiments if experiments is None else experiments)
                for m in e.measured]

    # -- the symbolic residuals --------------------------------------------------------
    def _residuals(self, experiments, free, z: ca.MX) -> tuple[ca.MX, ca.MX]:
        r, failed = [], []
        for e in experiments:
            system = e.fv.system
            P0 = ca.MX(ca.DM(e.fv.P))
            entries = [P0[i] for i in range(P0.numel())]
            for k, f in enumerate(free):
                if f.experiment is None or f.experiment == e.name:
                    entries[system.index(f.name)] = ca.exp(z[k]) if f.log else z[k]
            V, codes = system.rollout_function()(ca.vertcat(*entries), ca.DM(e.fv.UC))
            signals = system.signals(V)
            for m in e.measured:
                row = signals[m.signal][0, [int(i) for i in m.index]]
                r.append((row.T - ca.DM(m.values)) / m.noise)
            failed.append(ca.sum1(ca.sum2(codes != 0)))
        return ca.vertcat(*r), ca.vertcat(*failed)

    def _functions(self, key: str, experiments, free) -> dict:
        if key not in self._fns:
            n_z = len(free)
            z = ca.MX.sym("z", n_z)
            r, failed = self._residuals(experiments, free, z)
            # forward mode: one directional derivative per free parameter (the identity's columns)
            J = ca.jtimes(r, z, ca.MX.eye(n_z))
            fns = [ca.Function(f"{key}_jacobian", [z], [r, J, failed], ["z"], ["r", "J", "failed"]),
                   ca.Function(f"{key}_residuals", [z], [r, failed], ["z"], ["r", "failed"])]
            self._fns[key] = compiled_functions(key, fns)
        return self._fns[key]

    def jacobian(self) -> ca.Function:
        """``z -> (r, dr/dz, failed per experiment)``, compiled and cached."""
        return self._functions("fit", self.experiments, self.free)["fit_jacobian"]

    def residuals(self) -> ca.Function:
        """``z -> (r, failed per experiment)``."""
        return self._functions("fit", self.experiments, self.free)["fit_residuals"]

    def validation(self) -> ca.Function:
        """``z_shared -> (r, failed)`` of the held-out experiments at their nominal initial
        values."""
        shared = self.free[:self.n_shared]
        return self._functions("fit_validation", self.held_out, shared)["fit_validation_residuals"]

    def compile_mode(self) -> str:
        self.jacobian()
        return self._fns["fit"].mode


def fit_problem(scenario: Scenario) -> FitProblem:
    """The :class:`FitProblem` of ``scenario`` (which must have a ``fit:`` section); raises
    :class:`ScenarioError` (file:line: key: ...) or :class:`FitError`."""
    if scenario.fit is None:
        raise FitError(f"{scenario.path}: no 'fit:' section (see cosim.scenario.fit_section)")
    fitted = tuple(_setup(scenario, e) for e in scenario.fit.fitted)
    held = tuple(_setup(scenario, e) for e in scenario.fit.held_out)
    return FitProblem(scenario, fitted, held)

