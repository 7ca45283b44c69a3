"""The runs of a sweep, fixed up front from the seed: what each run sets, and its id.

:func:`design` draws every value in the driver before anything runs, so the table does
not depend on how many workers there are or in which order they finish:

* one matrix of uniforms ``U`` (samples x random parameters) from
  ``numpy.random.default_rng(seed)``, filled row by row, so the first N rows are the
  same for any sample count (``--samples 500`` after 250 keeps the first 250 runs);
* each random parameter maps its column through its inverse CDF
  (:mod:`cosim.sweep.spec`), ``relative`` ones around the variant's nominal value;
* the same draws serve every variant and every grid point (common random numbers:
  the controllers are compared on the same plants, the grid points on the same draws);
* grids give the full factorial in declaration order; run ``sample`` index
  ``grid_point * samples + draw``.

A run's id is the SHA-256 (first 16 hex digits) of the scenario file's bytes, the
variant and the ``unit.parameter=repr(value)`` settings, so rerunning a sweep skips what
is done and a changed scenario file runs again. ``repr`` of a float round-trips, so
``cosim run FILE --variant V --set unit.parameter=VALUE`` with a row's printed values
sets exactly the values the sweep ran (the runs themselves set the values as drawn,
:func:`cosim.scenario.overrides.with_values`).

The nominal values and the checks read the variant's description
(:func:`cosim.scenario.description.describe`): nothing is built or loaded. Every drawn
value is checked against its parameter by the rule of every front door
(:func:`~cosim.master.unit.value_problem`) before anything runs, and before drawing, every
distribution's whole support against the declared range (:func:`_check_supports`).
"""

from __future__ import annotations

import hashlib
import itertools
from dataclasses import dataclass

import numpy as np

from cosim.master.unit import interval_problem, value_problem
from cosim.scenario.description import SystemDescription, describe
from cosim.scenario.located import Problem, ScenarioError
from cosim.scenario.schema import Scenario
from cosim.sweep.spec import (DISTRIBUTIONS, Grid, LogUniform, Normal, Relative, RelativeNormal, SweepSpec,
                              Uniform)

__all__ = ["Run", "run_id", "sweep_variants", "nominal_values", "design"]


@dataclass(frozen=True)
class Run:
    """One run: a variant with ``values`` (``unit.parameter`` -> value) set."""

    run_id: str
    variant: str
    sample: int
    values: tuple[tuple[str, float], ...]

    def settings(self) -> dict[str, float]:
        return dict(self.values)

    def set_args(self) -> tuple[str, ...]:
        """The ``--set`` arguments that reproduce this run with ``cosim run``."""
        return tuple(f"{name}={value!r}" for name, value in self.values)


def run_id(fingerprint: str, variant: str, values) -> str:
    text = "\n".join([fingerprint, variant, *(f"{n}={float(v)!r}" for n, v in values)])
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def sweep_variants(scenario: Scenario, spec: SweepSpec) -> tuple[str, ...]:
    """The variants the sweep covers (``sweep.variants`` or all), checked."""
    names = scenario.variant_names()
    for v in spec.variants:
        if v not in names:
            raise ScenarioError(Problem(spec.variants_where, f"no variant {v!r}; variants: {', '.join(names)}"))
    chosen = spec.variants or names
    if spec.baseline is not None and spec.baseline not in chosen:
        raise ScenarioError(Problem(spec.baseline_where, f"the baseline {spec.baseline!r} is not one of the "
                                                         f"sweep's variants: {', '.join(chosen)}"))
    return chosen


def nominal_values(scenario: Scenario, variant: str, spec: SweepSpec,
                   described: SystemDescription | None = None) -> dict[str, float]:
    """Each swept parameter's value in ``variant`` without the sweep (the file's value or
    the unit's default), after checking that it is a parameter of that unit, that no
    initial link overwrites it and that every band's signals are recorded. ``described``:
    the variant's checked description, when the caller has it."""
    d = described if described is not None else describe(scenario, variant).check()
    initial = {str(link.target) for link in d.initial_links}
    out = {}
    for p in spec.parameters:
        try:
            unit = d.unit(p.target.unit)
        except KeyError:
            unit = None
        var = unit.variables.get(p.target.variable) if unit is not None else None
        if unit is None:
            why = f"no component called {p.target.unit!r} in variant {variant!r}"
        elif var is None or var.causality != "parameter":
            why = f"{p.target.unit} has no parameter {p.target.variable!r} (variant {variant!r})"
        elif p.name in initial:
            why = "set at the start by an initial link; sweeping it would change nothing"
        else:
            why = None
        if why:
            raise ScenarioError(Problem(p.where, why))
        nominal = unit.start_values().get(p.target.variable, var.start)
        if nominal is None and p.relative:
            raise ScenarioError(Problem(p.where, "relative needs a nominal value, and the unit gives none"))
        out[p.name] = float(nominal) if nominal is not None else float("nan")
    recorded = set(d.schedule.record_names)
    for b in spec.bands:
        missing = [s for s in b.expression.signals if s not in recorded]
        if missing:
            raise ScenarioError(Problem(b.where, f"signal {missing[0]} is not recorded (add it to record:)"))
    return out


_KIND = dict(zip((Grid, Uniform, Normal, LogUniform, Relative, RelativeNormal), DISTRIBUTIONS))


def _check_supports(d: SystemDescription, variant: str, spec: SweepSpec, nominal: dict[str, float]) -> None:
    """No distribution reaches outside its parameter's declared range, whatever the seed
    or sample count: a sweep is refused for what it could draw, not for what one seed
    happened to draw. An untruncated normal reaching outside is refused too (never
    clipped: clipping would pile draws on the bound, where a mass or length of 0 is
    the singularity the range exists to keep out); the message says how much of its
    mass lies outside and asks for ``bounds:``. Grids are values, not distributions: each
    is checked by the value rule, as the ``--set`` reproducing its run would be."""
    for p in spec.random:
        var = d.variable(p.name)
        dist = p.distribution
        lo, hi = dist.support(nominal[p.name])
        why = interval_problem(var, lo, hi, p.name)
        if why is None:
            continue
        kind = _KIND[type(dist)]
        normal = dist.around(nominal[p.name]) if isinstance(dist, RelativeNormal) else dist
        if isinstance(normal, Normal) and (lo == -np.inf or hi == np.inf):
            mass = normal.mass_outside(-np.inf if var.min is None else var.min,
                                       np.inf if var.max is None else var.max)
            text = (f"{kind} draws (mean {normal.mean:g}, sd {normal.sd:g}, not truncated) {why} "
                    f"({100 * mass:.3g} % of them would); give it bounds: [low, high] within the range")
        else:
            text = f"{kind} draws within {lo:g}..{hi:g} {why}"
        raise ScenarioError(Problem(p.where, f"{text} (variant {variant!r})"))


def _check_values(d: SystemDescription, variant: str, spec: SweepSpec, runs: list[Run]) -> None:
    """Every drawn value fits its parameter (type, range), as a ``--set`` of it must."""
    where = {p.name: p.where for p in spec.parameters}
    for r in runs:
        for name, value in r.values:
            why = value_problem(d.variable(name), value)
            if why:
                raise ScenarioError(Problem(where[name], f"{name}: {why} (run {r.sample} of variant {variant!r})"))


def design(scenario: Scenario, spec: SweepSpec) -> list[Run]:
    """Every run of the sweep, variant by variant (see the module docstring)."""
    variants = sweep_variants(scenario, spec)
    grids, random = spec.grids, spec.random
    samples = spec.samples if spec.samples is not None else 1
    U = np.random.default_rng(spec.seed).random((samples, len(random)))
    U[U == 0.0] = 0.5**54  # the inverse normal CDF of 0 is -inf
    points = list(itertools.product(*(p.distribution.values for p in grids)))
    runs = []
    for variant in variants:
        described = describe(scenario, variant).check()
        nominal = nominal_values(scenario, variant, spec, described)
        _check_supports(described, variant, spec, nominal)
        first = len(runs)
        drawn = {p.name: p.distribution.draw(U[:, j], nominal[p.name]) for j, p in enumerate(random)}
        for g, point in enumerate(points):
            fixed = dict(zip((p.name for p in grids), point))
            for s in range(samples):
                by_name = {**fixed, **{n: float(col[s]) for n, col in drawn.items()}}
                values = tuple((p.name, float(by_name[p.name])) for p in spec.parameters)
                runs.append(Run(run_id(spec.fingerprint, variant, values), variant, g * samples + s, values))
        _check_values(described, variant, spec, runs[first:])
    return runs
