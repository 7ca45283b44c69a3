"""Regression against baselines: re-run a scenario and compare its metrics with a file.

Where baselines live: the baseline of ``DIR/x.yaml`` (scenario name NAME) is
``DIR/baselines/NAME.json`` (:func:`baseline_path`), in a folder beside the scenario
file, so the project's ``scenarios/*.yaml`` have theirs in ``scenarios/baselines/``
(:func:`default_baseline_dir`) and a scenario elsewhere never writes into the project; a
folder given instead holds every baseline.

A baseline ``NAME.json`` holds the scenario file (relative to the baseline), per-metric
tolerances and the expected metrics of every variant (:func:`load_baseline`,
:func:`write_baseline`)::

    {"scenario": "../nominal.yaml",
     "tolerances": {"default": {"rel": 1e-6, "abs": 1e-12}, "chattering": {...}},
     "metrics": <the metrics.json document of a run>}

A metric passes when |value - baseline| <= abs + rel |baseline|, with the tolerance of
its name, else of its reducer (``max_abs``, ``total_variation_rate``, ...), else
``default`` (:func:`tolerance`). A new baseline gets :data:`DEFAULT_TOLERANCES`: the
default and each reducer's own (:class:`cosim.signals.reducers.Reducer` ``tolerance``).
:func:`compare` gives one line per problem naming scenario, variant and metric;
:func:`check_runs` checks one scenario's runs against its baseline, :func:`check_scenario`
runs the scenario first (or rewrites its baseline from the run).
``cosim regress`` (:mod:`cosim.cli.regress`) is the command line over this module.

Signals: a baseline's ``"signals"`` key names ``NAME.signals.parquet`` beside it, checked
by :mod:`cosim.regression_signals` (a tube per variant and signal; docs/regression.md).
Every check, passed or not, is a :class:`CheckedItem` (kind ``metric``, ``signal`` or
``run``) in :attr:`RegressionResult.items`: what JUnit output and reports are built from.
"""

from __future__ import annotations

import json
import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Iterator, Mapping, Sequence

from cosim.errors import CosimError
from cosim.report import flatten, metrics_document
from cosim.report.atomic import deferred_interrupts, write_text
from cosim.signals.reducers import REGISTRY

__all__ = ["DEFAULT_TOLERANCES", "BaselineError", "CheckedItem", "RegressionResult", "default_baseline_dir",
           "write_regress_report", "write_signal_figures", "MAX_FIGURES", "baseline_path", "baseline_jobs", "tolerance", "compare", "compare_items",
           "load_baseline",
           "write_baseline", "check_runs", "check_scenario"]

# Relative tolerances allow for libm and compiler differences between machines.
_DEFAULT = MappingProxyType({"rel": 1e-6, "abs": 1e-12})


class _Tolerances(Mapping):
    """``{"default": ..., REDUCER: {"rel", "abs"}}``: read-only, drawn from the reducer
    registry (the reducers whose ``tolerance`` is not None), default first."""

    def _table(self) -> dict[str, Mapping[str, float]]:
        out: dict[str, Mapping[str, float]] = {"default": _DEFAULT}
        for r in REGISTRY.values():
            if r.tolerance is not None:
                out[r.name] = MappingProxyType({"rel": r.tolerance[0], "abs": r.tolerance[1]})
        return out

    def __getitem__(self, key: str) -> Mapping[str, float]:
        return self._table()[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self._table())

    def __len__(self) -> int:
        return len(self._table())

    def __repr__(self) -> str:
        return f"DEFAULT_TOLERANCES({ {k: dict(v) for k, v in self._table().items()} })"


#: The tolerances of a new baseline, keyed by metric name first, then by reducer, then
#: "default". Read-only; a baseline file carries its own copy.
DEFAULT_TOLERANCES: Mapping[str, Mapping[str, float]] = _Tolerances()


class BaselineError(CosimError, ValueError):
    """A missing or malformed baseline file."""


def default_baseline_dir() -> Path:
    """The project's ``scenarios/baselines/`` (checked when no scenario is named)."""
    from cosim.build import project_root

    return project_root() / "scenarios" / "baselines"


def baseline_path(scenario_path: Path | str, name: str, baselines: Path | str | None = None) -> Path:
    """``baselines/NAME.json`` when a folder is given, else ``baselines/NAME.json`` in the
    scenario file's own folder (see the module docstring)."""
    folder = Path(baselines) if baselines is not None else Path(scenario_path).parent / "baselines"
    return folder / f"{name}.json"


def baseline_jobs(scenarios: Sequence[Path | str], baselines: Path | str | None = None) -> list[tuple[Path, Path]]:
    """(baseline path, scenario path) pairs to check: the named scenarios' baselines, or
    with none named every baseline in ``baselines`` (default: :func:`default_baseline_dir`)
    with the scenario it names."""
    from cosim.ssp import load_system

    if scenarios:
        return [(baseline_path(s, load_system(s).name, baselines), Path(s)) for s in scenarios]
    bdir = Path(baselines) if baselines else default_baseline_dir()
    files = sorted(bdir.glob("*.json"))
    if not files:
        raise BaselineError(f"{bdir}: no baselines (create them with cosim regress SCENARIO.yaml --update)")
    return [(f, (f.parent / load_baseline(f)["scenario"]).resolve()) for f in files]


def tolerance(tolerances: Mapping, metric: str, reducer: str) -> tuple[float, float]:
    """``(rel, abs)`` of ``metric`` (computed by ``reducer``): by name, else by reducer,
    else ``default``."""
    t = tolerances.get(metric) or tolerances.get(reducer) or tolerances.get("default", _DEFAULT)
    return float(t.get("rel", 0.0)), float(t.get("abs", 0.0))


@dataclass(frozen=True)
class CheckedItem:
    """One thing a regression checked, passed or not: what JUnit and reports are built from.

    ``kind`` is ``"metric"``, ``"signal"`` or ``"run"`` (a variant missing from the run, or
    a run that failed: ``name`` is then ``""``); ``message`` is the one-line problem
    (``""`` when it passed); ``values`` the numbers behind the verdict: a metric's
    ``value``, ``baseline``, ``difference``, ``rel``, ``abs``; a signal's ``abs``, ``rel``,
    ``time`` tolerances, ``max_excursion``, ``at`` (s), ``first_failure`` (s or None),
    ``points``."""

    kind: str
    scenario: str
    variant: str
    name: str
    passed: bool
    message: str = ""
    values: Mapping = field(default_factory=dict, compare=False)


def compare_items(name: str, current: dict, baseline: dict, tolerances: Mapping) -> list[CheckedItem]:
    """Every metric of ``baseline`` and ``current`` checked (see the module docstring), plus
    the variants missing or failed: one :class:`CheckedItem` each, failures with their line."""
    cur, base = flatten(current), flatten(baseline)
    items: list[CheckedItem] = []

    def fail(kind, vname, key, message, **values):
        items.append(CheckedItem(kind, name, vname, key, False, message, values))

    for vname in baseline.get("variants", {}):
        if vname not in current.get("variants", {}):
            fail("run", vname, "", f"{name} / {vname}: variant missing from the run")
    for vname, v in current.get("variants", {}).items():
        if not v.get("completed", True):
            fail("run", vname, "", f"{name} / {vname}: run failed: {v.get('failure', '')}")
    for (vname, key), b in base.items():
        if (vname, key) not in cur:
            if vname in current.get("variants", {}):
                fail("metric", vname, key, f"{name} / {vname} / {key}: metric missing from the run", baseline=b)
            continue
        c = cur[(vname, key)]
        reducer = baseline.get("metrics", {}).get(key, {}).get("reducer", "")
        rel, abs_ = tolerance(tolerances, key, reducer)
        c = None if isinstance(c, float) and c != c else c
        if c is None or b is None:  # NaN (an empty window) is written as null
            if c is not b:
                fail("metric", vname, key, f"{name} / {vname} / {key}: {c}, baseline {b}", value=c, baseline=b)
            else:
                items.append(CheckedItem("metric", name, vname, key, True, "", {"value": c, "baseline": b}))
            continue
        values = {"value": c, "baseline": b, "difference": abs(c - b), "rel": rel, "abs": abs_}
        if not abs(c - b) <= abs_ + rel * abs(b):
            fail("metric", vname, key,
                 f"{name} / {vname} / {key}: {c:.9g}, baseline {b:.9g} "
                 f"(differs by {abs(c - b):.3g}; tolerance rel {rel:g}, abs {abs_:g})", **values)
        else:
            items.append(CheckedItem("metric", name, vname, key, True, "", values))
    for (vname, key) in cur:
        if (vname, key) not in base and vname in baseline.get("variants", {}):
            fail("metric", vname, key, f"{name} / {vname} / {key}: not in the baseline (run cosim regress --update)",
                 value=cur[(vname, key)])
    return items


def compare(name: str, current: dict, baseline: dict, tolerances: Mapping) -> list[str]:
    """One line per metric (or variant) that moved past its tolerance or is missing."""
    return [i.message for i in compare_items(name, current, baseline, tolerances) if not i.passed]


def load_baseline(path: Path | str) -> dict:
    """A baseline document, checked (see the module docstring); raises :class:`BaselineError`
    naming the file (and line, or key) otherwise."""
    path = Path(path)
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise BaselineError(f"{path}: baseline not found (create it with cosim regress --update)") from None
    except json.JSONDecodeError as exc:
        raise BaselineError(f"{path}:{exc.lineno}: malformed baseline JSON: {exc.msg}") from None
    if not isinstance(doc, dict):
        raise BaselineError(f"{path}: a baseline is a JSON object with 'scenario' and 'metrics'")
    for key in ("scenario", "metrics"):
        if key not in doc:
            raise BaselineError(f"{path}: baseline has no {key!r} key")
    variants = doc["metrics"].get("variants", {}) if isinstance(doc["metrics"], dict) else None
    if not isinstance(variants, dict):
        raise BaselineError(f"{path}: metrics.variants: expected a mapping of variants")
    for vname, v in variants.items():
        values = v.get("values", {}) if isinstance(v, dict) else None
        if not isinstance(values, dict):
            raise BaselineError(f"{path}: metrics.variants.{vname}.values: expected a mapping of metrics")
        for m, x in values.items():
            if x is not None and (isinstance(x, bool) or not isinstance(x, (int, float))):
                raise BaselineError(f"{path}: metrics.variants.{vname}.values.{m}: expected a number or "
                                    f"null, got {x!r}")
    return doc


def write_baseline(path: Path | str, scenario_path: Path | str, tolerances: Mapping, metrics: dict,
                   signals: str | None = None) -> None:
    """Write a baseline: the scenario relative to it, ``tolerances``, the metrics document
    and the file name of its signal baseline (beside it; :mod:`cosim.regression_signals`)."""
    path = Path(path)
    rel = Path(os.path.relpath(Path(scenario_path).resolve(), path.parent.resolve()))
    plain = {k: dict(v) for k, v in tolerances.items()}
    doc = {"scenario": rel.as_posix(), "tolerances": plain, "metrics": metrics}
    if signals:
        doc["signals"] = signals
    write_text(path, json.dumps(doc, indent=2) + "\n")  # whole; a Ctrl-C meanwhile waits for it


def check_runs(name: str, runs: Sequence, metrics, baseline: Mapping) -> list[str]:
    """The problems of one scenario's ``runs`` (its :class:`~cosim.scenario.VariantRun` s,
    scored by its ``metrics`` spec) against a ``baseline`` document (:func:`load_baseline`),
    with the baseline's tolerances (:data:`DEFAULT_TOLERANCES` when it has none)."""
    current = metrics_document(name, runs, metrics)
    return compare(name, current, baseline["metrics"], baseline.get("tolerances", DEFAULT_TOLERANCES))


@dataclass(frozen=True)
class RegressionResult:
    """One scenario checked (or its baseline rewritten)."""

    scenario: str               # its name
    baseline: Path
    variants: int
    metrics: int                # (variant, metric) values compared
    wall_s: float               # the run's wall time
    problems: tuple[str, ...]   # one line each (see :func:`compare`); empty: it holds
    updated: bool = False       # the baseline was (re)written from this run
    scenario_path: Path | None = None
    document: dict | None = field(default=None, compare=False, repr=False)  # this run's metrics
    items: tuple[CheckedItem, ...] = field(default=(), compare=False, repr=False)  # every check, passed or not
    signals: int = 0            # (variant, signal) pairs compared
    changes: tuple[str, ...] = ()  # what --update changed in the signal baseline
    tubes: tuple = field(default=(), compare=False, repr=False)  # (variant, TubeResult, unit) failing


#: figures drawn per scenario at most (a reversed reference fails nearly every signal;
#: its first failures tell the story, and hundreds of PNGs would bury the report)
MAX_FIGURES = 24


def write_signal_figures(folder: Path | str, results: Sequence[RegressionResult]) -> list[Path]:
    """A PNG per failing signal (:func:`cosim.regression_figures.tube_figure`) in ``folder``:
    ``SCENARIO-VARIANT-SIGNAL.png``, the first :data:`MAX_FIGURES` of each scenario."""
    from cosim.regression_figures import figure_name, tube_figure

    out = []
    for r in results:
        for variant, res, unit in r.tubes[:MAX_FIGURES]:
            title = f"{r.scenario} / {variant} / {res.name}: out of tolerance from t = {res.first_failure:.6g} s"
            out.append(tube_figure(Path(folder) / f"{figure_name(r.scenario, variant, res.name)}.png", res, title,
                                   unit))
    return out


def write_regress_report(path: Path | str, results: Sequence[RegressionResult], figures: Sequence[Path] = ()) -> Path:
    """``report.html`` of a ``cosim regress``: a verdict per scenario, each run's table, the
    failures, the figures of failing signals (:func:`cosim.report.html.studies.write_regress_report`)."""
    from cosim.report.html.studies import write_regress_report as write

    return write(path, [{"scenario": r.scenario, "scenario_path": r.scenario_path or r.baseline,
                         "baseline": r.baseline, "variants": r.variants, "metrics": r.metrics, "wall_s": r.wall_s,
                         "problems": list(r.problems), "updated": r.updated, "document": r.document,
                         "signals": r.signals, "changes": list(r.changes)}
                        for r in results], figures=figures)


def check_scenario(baseline: Path | str, scenario_path: Path | str, update: bool = False) -> RegressionResult:
    """Run the scenario at ``scenario_path`` and compare its metrics with ``baseline`` and
    its signals with the signal baseline the metric baseline names; with ``update``,
    rewrite both from the run instead (keeping the tolerances; creating them with
    :data:`DEFAULT_TOLERANCES` when missing), the problems then being the variants that
    failed and ``changes`` what moved. Raises :class:`BaselineError` for a missing or
    malformed baseline (unless updating a missing one)."""
    from cosim.regression_signals import (
        baseline_from_runs, changes, check_signals, load_selection, load_signal_baseline,
        signal_baseline_path, write_signal_baseline,
    )
    from cosim.scenario import run_scenario
    from cosim.ssp import load_system

    bpath, spath = Path(baseline), Path(scenario_path)
    doc = None if update and not bpath.exists() else load_baseline(bpath)
    scenario = load_system(spath)
    selection = load_selection(scenario)
    t0 = time.perf_counter()
    runs = run_scenario(scenario)
    wall = time.perf_counter() - t0
    current = metrics_document(scenario.name, runs, scenario.metrics)
    tolerances = doc.get("tolerances", DEFAULT_TOLERANCES) if doc else DEFAULT_TOLERANCES
    moved: tuple[str, ...] = ()
    tubes: list = []
    n_signals = 0
    if update:
        sig_path = signal_baseline_path(bpath)
        new = baseline_from_runs(scenario.name, runs, selection)
        old = None
        if sig_path.exists():
            try:
                old = load_signal_baseline(sig_path)
            except CosimError:
                old = None  # unreadable: rewritten whole
        moved = tuple(changes(old, new))
        bpath.parent.mkdir(parents=True, exist_ok=True)  # outside the guard: Ctrl-C here writes nothing
        with deferred_interrupts():  # the pair is written whole (a Ctrl-C meanwhile waits)
            write_signal_baseline(sig_path, new)
            write_baseline(bpath, spath, tolerances, current, sig_path.name)
        items = tuple(CheckedItem("run", scenario.name, r.name, "", False,
                                  f"{scenario.name} / {r.name}: run failed: {r.recording.failure}")
                      for r in runs if not r.recording.completed)
        n_signals = sum(len(v) for v in new.values.values())
    else:
        items = tuple(compare_items(scenario.name, current, doc["metrics"], tolerances))
        if doc.get("signals"):
            stored = load_signal_baseline(bpath.parent / doc["signals"])
            checked = check_signals(scenario.name, runs, stored, selection)
            items += tuple(item for item, _ in checked)
            tubes = [(item.variant, res, item.values.get("unit", "")) for item, res in checked
                     if res is not None and not item.passed and res.first_failure is not None]
            n_signals = len(checked)
    problems = tuple(i.message for i in items if not i.passed)
    return RegressionResult(scenario.name, bpath, len(runs), len(flatten(current)), wall, problems, update,
                            spath, current, items, n_signals, moved, tuple(tubes))
