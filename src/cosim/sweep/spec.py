"""The ``sweep:`` section: which parameters vary, how, for which variants.

In a scenario file (beside ``components:``), or in a sweep file that names a scenario::

    scenario: uncertain.yaml          # sweep file only; relative to this file
    sweep:
      variants: [cmac_sd, pd]         # default: every variant of the scenario
      baseline: pd                    # paired differences against it (default: the first variant)
      samples: 250                    # Monte Carlo draws (per grid point)
      seed: 1                         # numpy Generator seed (default 0)
      parameters:                     # unit.parameter: one distribution each
        controller.zeta1: {grid: [0.05, 0.07]}           # full factorial over grids
        plant.m1: {uniform: [0.06, 0.07]}                # kg
        plant.J1: {normal: {mean: 8.7e-5, sd: 5e-6, bounds: [7e-5, 1e-4]}}  # truncated
        controller.lambda: {log_uniform: [1, 100]}
        plant.L1: {relative: 0.01}                       # nominal * (1 +- 0.01), uniform
        plant.m2: {relative_normal: {sd: 0.05, bounds: 0.1}}  # sd and bounds as fractions
      bands:                          # time series drawn as median and 5-95 % bands
        abs_e_A: abs(reference.q1_ref - plant.q1)

Grids alone give the full factorial; distributions need ``samples``; both give every
grid point times ``samples`` draws. :func:`load_sweep` returns the scenario and the
:class:`SweepSpec`, or raises a one-line :class:`~cosim.scenario.located.ScenarioError`
naming file, line and key (unknown keys included). Whether the variants, parameters and
band signals exist, and whether every drawn value fits its parameter, is checked against
the described variants in :mod:`cosim.sweep.design` (nothing is built or loaded). A
distribution whose support (``support(nominal)``: grid ends, uniform or truncation
bounds, nominal +- fraction) reaches outside the parameter's declared min/max is refused
there, whatever the seed; so is a ``normal`` without ``bounds`` on a bounded parameter.
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml
from scipy.special import ndtr, ndtri

from cosim.master.schedule import Endpoint
from cosim.signals.expressions import Expression, ExpressionError, parse_expression
from cosim.scenario.loader import load_scenario, parse_endpoint
from cosim.scenario.located import NodeReader, Problem, ScenarioError, Where, compose_file
from cosim.scenario.schema import Scenario

__all__ = [
    "Grid", "Uniform", "Normal", "LogUniform", "Relative", "RelativeNormal", "Distribution",
    "SweepParameter", "Band", "SweepSpec", "load_sweep", "is_sweep_file", "DISTRIBUTIONS",
]

_NOWHERE = Where("", 0, "")


@dataclass(frozen=True)
class Grid:
    """Each of ``values`` in turn (full factorial with the other grids)."""

    values: tuple[float, ...]

    def support(self, nominal: float) -> tuple[float, float]:
        return min(self.values), max(self.values)


@dataclass(frozen=True)
class Uniform:
    low: float
    high: float

    def draw(self, u: np.ndarray, nominal: float) -> np.ndarray:
        return self.low + (self.high - self.low) * u

    def support(self, nominal: float) -> tuple[float, float]:
        return self.low, self.high


@dataclass(frozen=True)
class Normal:
    """Normal(mean, sd) truncated to [low, high] (infinite bounds: not truncated)."""

    mean: float
    sd: float
    low: float = -math.inf
    high: float = math.inf

    def draw(self, u: np.ndarray, nominal: float) -> np.ndarray:
        # inverse CDF of the truncated normal: one uniform in, one value out
        a, b = ndtr((self.low - self.mean) / self.sd), ndtr((self.high - self.mean) / self.sd)
        return np.clip(self.mean + self.sd * ndtri(a + u * (b - a)), self.low, self.high)

    def support(self, nominal: float) -> tuple[float, float]:
        return self.low, self.high

    def mass_outside(self, lo: float, hi: float) -> float:
        """The probability of a draw outside ``lo..hi`` (the truncation included)."""
        a, b = ndtr((self.low - self.mean) / self.sd), ndtr((self.high - self.mean) / self.sd)
        inside = ndtr((min(hi, self.high) - self.mean) / self.sd) - ndtr((max(lo, self.low) - self.mean) / self.sd)
        return float(max(0.0, 1.0 - max(inside, 0.0) / (b - a)))


@dataclass(frozen=True)
class LogUniform:
    low: float
    high: float

    def draw(self, u: np.ndarray, nominal: float) -> np.ndarray:
        return np.exp(math.log(self.low) + (math.log(self.high) - math.log(self.low)) * u)

    def support(self, nominal: float) -> tuple[float, float]:
        return self.low, self.high


@dataclass(frozen=True)
class Relative:
    """Uniform in nominal * (1 - fraction, 1 + fraction)."""

    fraction: float

    def draw(self, u: np.ndarray, nominal: float) -> np.ndarray:
        return nominal * (1.0 + self.fraction * (2.0 * u - 1.0))

    def support(self, nominal: float) -> tuple[float, float]:
        ends = nominal * (1.0 - self.fraction), nominal * (1.0 + self.fraction)
        return min(ends), max(ends)


@dataclass(frozen=True)
class RelativeNormal:
    """Normal(nominal, sd |nominal|) truncated to nominal +- bound |nominal| (fractions)."""

    sd: float
    bound: float

    def around(self, nominal: float) -> Normal:
        s = abs(nominal)
        return Normal(nominal, self.sd * s, nominal - self.bound * s, nominal + self.bound * s)

    def draw(self, u: np.ndarray, nominal: float) -> np.ndarray:
        return self.around(nominal).draw(u, nominal)

    def support(self, nominal: float) -> tuple[float, float]:
        return self.around(nominal).support(nominal)


Distribution = Grid | Uniform | Normal | LogUniform | Relative | RelativeNormal
DISTRIBUTIONS = ("grid", "uniform", "normal", "log_uniform", "relative", "relative_normal")


@dataclass(frozen=True)
class SweepParameter:
    target: Endpoint
    distribution: Distribution
    where: Where = field(default=_NOWHERE, compare=False)

    @property
    def name(self) -> str:
        return str(self.target)

    @property
    def relative(self) -> bool:
        return isinstance(self.distribution, (Relative, RelativeNormal))


@dataclass(frozen=True)
class Band:
    """A signal expression drawn against t as median and 5-95 % over the runs."""

    name: str
    expression: Expression
    where: Where = field(default=_NOWHERE, compare=False)


@dataclass(frozen=True)
class SweepSpec:
    """A validated ``sweep:`` section. ``fingerprint`` is the SHA-256 of the scenario
    file's bytes (part of every run id); ``scenario_path`` the scenario file."""

    scenario_path: Path
    fingerprint: str
    parameters: tuple[SweepParameter, ...]
    variants: tuple[str, ...] = ()  # () : every variant
    samples: int | None = None
    seed: int = 0
    bands: tuple[Band, ...] = ()
    where: Where = field(default=_NOWHERE, compare=False)
    variants_where: Where = field(default=_NOWHERE, compare=False)
    baseline: str | None = None  # None: the first variant (cosim.sweep.ranking)
    baseline_where: Where = field(default=_NOWHERE, compare=False)

    @property
    def grids(self) -> tuple[SweepParameter, ...]:
        return tuple(p for p in self.parameters if isinstance(p.distribution, Grid))

    @property
    def random(self) -> tuple[SweepParameter, ...]:
        return tuple(p for p in self.parameters if not isinstance(p.distribution, Grid))


def _pair(r: NodeReader, node: yaml.Node, key: str) -> tuple[float, float] | None:
    items = r.sequence(node, key)
    if items is None:
        return None
    if len(items) != 2:
        r.problem(node, key, f"expected [low, high], got {len(items)} value(s)")
        return None
    lo, hi = (r.number(n, f"{key}[{i}]") for i, n in enumerate(items))
    if lo is None or hi is None:
        return None
    if not lo < hi:
        r.problem(node, key, f"expected low < high, got [{lo!r}, {hi!r}]")
        return None
    return lo, hi


def _fraction(r: NodeReader, node: yaml.Node, key: str) -> float | None:
    x = r.number(node, key, positive=True)
    if x is not None and not x < 1:
        r.problem(node, key, f"a fraction of the nominal below 1 (0.1 is +-10 %), got {x!r}")
        return None
    return x


def _distribution(r: NodeReader, node: yaml.Node, key: str) -> Distribution | None:
    m = r.mapping(node, key, DISTRIBUTIONS)
    if m is None:
        return None
    if len(m) != 1:
        if not r.problems or r.problems[-1].where.key != key:
            r.problem(node, key, f"give exactly one of {', '.join(DISTRIBUTIONS)}")
        return None
    (kind, (_, v)), = m.items()
    k = f"{key}.{kind}"
    if kind == "grid":
        items = r.sequence(v, k)
        if items is None:
            return None
        values = [r.number(n, f"{k}[{i}]") for i, n in enumerate(items)]
        if not values:
            r.problem(v, k, "an empty grid")
            return None
        return None if None in values else Grid(tuple(values))
    if kind in ("uniform", "log_uniform"):
        pair = _pair(r, v, k)
        if pair is None:
            return None
        if kind == "log_uniform" and not pair[0] > 0:
            r.problem(v, k, f"log_uniform needs 0 < low, got {pair[0]!r}")
            return None
        return (Uniform if kind == "uniform" else LogUniform)(*pair)
    if kind == "relative":
        x = _fraction(r, v, k)
        return None if x is None else Relative(x)
    if kind == "normal":
        nm = r.mapping(v, k, ("mean", "sd", "bounds"), ("mean", "sd"))
        if nm is None or "mean" not in nm or "sd" not in nm:
            return None
        mean = r.number(nm["mean"][1], f"{k}.mean")
        sd = r.number(nm["sd"][1], f"{k}.sd", positive=True)
        bounds = _pair(r, nm["bounds"][1], f"{k}.bounds") if "bounds" in nm else (-math.inf, math.inf)
        if None in (mean, sd, bounds):
            return None
        if not bounds[0] <= mean <= bounds[1]:
            r.problem(nm["bounds"][1], f"{k}.bounds", f"the mean {mean!r} is outside the bounds")
            return None
        return Normal(mean, sd, *bounds)
    nm = r.mapping(v, k, ("sd", "bounds"), ("sd", "bounds"))  # relative_normal
    if nm is None or "sd" not in nm or "bounds" not in nm:
        return None
    sd, bound = _fraction(r, nm["sd"][1], f"{k}.sd"), _fraction(r, nm["bounds"][1], f"{k}.bounds")
    return None if None in (sd, bound) else RelativeNormal(sd, bound)


def _sweep(r: NodeReader, node: yaml.Node, scenario_path: Path, knode: yaml.Node,
           samples_override: int | None) -> SweepSpec | None:
    keys = ("variants", "baseline", "parameters", "samples", "seed", "bands")
    m = r.mapping(node, "sweep", keys, ("parameters",))
    if m is None or "parameters" not in m:
        return None
    params = []
    for name, (pk, pv) in (r.mapping(m["parameters"][1], "sweep.parameters") or {}).items():
        key = f"sweep.parameters.{name}"
        target = parse_endpoint(name)
        if target is None:
            r.problem(pk, key, f"expected unit.parameter, got {name!r}")
            continue
        d = _distribution(r, pv, key)
        if d is not None:
            params.append(SweepParameter(target, d, r.where(pk, key)))
    if "parameters" in m and not params and not r.problems:
        r.problem(m["parameters"][1], "sweep.parameters", "no parameters to sweep")
    variants: tuple[str, ...] = ()
    if "variants" in m:
        items = r.sequence(m["variants"][1], "sweep.variants") or []
        variants = tuple(s for i, n in enumerate(items) if (s := r.string(n, f"sweep.variants[{i}]")))
    baseline = r.string(m["baseline"][1], "sweep.baseline") if "baseline" in m else None
    samples = None
    if "samples" in m:
        samples = _count(r, m["samples"][1], "sweep.samples")
    seed = 0
    if "seed" in m:
        s = r.value(m["seed"][1]) if isinstance(m["seed"][1], yaml.ScalarNode) else None
        if isinstance(s, bool) or not isinstance(s, int) or s < 0:
            r.problem(m["seed"][1], "sweep.seed", f"expected a whole number >= 0, got {r.kind(m['seed'][1])}")
        else:
            seed = s
    bands = []
    band_nodes = (r.mapping(m["bands"][1], "sweep.bands") or {}) if "bands" in m else {}
    for name, (bk, bv) in band_nodes.items():
        key = f"sweep.bands.{name}"
        text = r.string(bv, key)
        if not name.isidentifier():
            r.problem(bk, key, f"band names must be identifiers, got {name!r}")
        elif text is not None:
            try:
                bands.append(Band(name, parse_expression(text), r.where(bk, key)))
            except ExpressionError as exc:
                r.problem(bv, key, str(exc))
    if samples_override is not None:
        samples = samples_override
    if r.problems:
        return None
    if any(not isinstance(p.distribution, Grid) for p in params) and samples is None:
        r.problem(knode, "sweep.samples", "distributions need a sample count (samples: N or --samples N)")
    return SweepSpec(
        scenario_path, _fingerprint(scenario_path), tuple(params), variants, samples, seed, tuple(bands),
        r.where(knode, "sweep"), r.where(m["variants"][0], "sweep.variants") if "variants" in m else r.where(knode, "sweep"),
        baseline, r.where(m["baseline"][1], "sweep.baseline") if "baseline" in m else r.where(knode, "sweep"),
    )


def _count(r: NodeReader, node: yaml.Node, key: str) -> int | None:
    v = r.value(node) if isinstance(node, yaml.ScalarNode) else None
    if isinstance(v, bool) or not isinstance(v, int) or v < 1:
        r.problem(node, key, f"expected a whole number >= 1, got {r.kind(node)}")
        return None
    return v


def _fingerprint(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _top(path: Path) -> tuple[NodeReader, yaml.MappingNode]:
    root = compose_file(path)
    r = NodeReader(str(path))
    if not isinstance(root, yaml.MappingNode):
        raise ScenarioError(Problem(r.where(root, "(top level)"), "expected a mapping of keys"))
    return r, root


def _keys(root: yaml.MappingNode) -> dict[str, tuple[yaml.Node, yaml.Node]]:
    return {k.value: (k, v) for k, v in root.value if isinstance(k, yaml.ScalarNode)}


def is_sweep_file(path: str | Path) -> bool:
    """True for a sweep file (a top-level ``scenario:`` key naming the scenario)."""
    try:
        return "scenario" in _keys(_top(Path(path))[1])
    except ScenarioError:
        return False


def load_sweep(path: str | Path, samples: int | None = None) -> tuple[Scenario, SweepSpec]:
    """The scenario and its :class:`SweepSpec` from a scenario file with a ``sweep:``
    section or a sweep file; ``samples`` (``--samples``) replaces the file's count.
    Raises :class:`ScenarioError` (one line: file, line, key)."""
    path = Path(path)
    r, root = _top(path)
    keys = _keys(root)
    if "scenario" in keys:  # a sweep file
        m = r.mapping(root, "", ("scenario", "sweep"), ("scenario", "sweep"))
        name = r.string(m["scenario"][1], "scenario") if m and "scenario" in m else None
        scenario_path = (path.parent / name).resolve() if name else None
        if scenario_path is not None and not scenario_path.is_file():
            r.problem(m["scenario"][1], "scenario", f"scenario file not found: {scenario_path}")
            scenario_path = None
    else:
        scenario_path = path
        if "sweep" not in keys:
            r.problem(root, "sweep", "missing required key (the sweep section)")
    if r.problems or scenario_path is None:
        raise ScenarioError(r.problems)
    scenario = load_scenario(scenario_path)
    knode, node = keys["sweep"]
    if samples is not None and (isinstance(samples, bool) or not isinstance(samples, int) or samples < 1):
        raise ScenarioError(Problem(Where("command line", 0, "--samples"),
                                    f"expected a whole number >= 1, got {samples!r}"))
    spec = _sweep(r, node, scenario_path, knode, samples)
    if r.problems or spec is None:
        raise ScenarioError(r.problems)
    return scenario, spec
