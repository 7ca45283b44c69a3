"""`cosim regress`: re-run the scenarios that have baselines and compare their metrics.

    cosim regress [SCENARIO.yaml ...] [--baselines DIR] [--update] [--quiet]

Where baselines live: the baseline of ``DIR/x.yaml`` (scenario name NAME) is
``DIR/baselines/NAME.json``, in a folder beside the scenario file, so the project's
``scenarios/*.yaml`` have theirs in ``scenarios/baselines/`` and a scenario elsewhere
never writes into the project. ``--baselines DIR`` puts (and looks for) every baseline
in DIR instead. Without scenario files, every baseline in ``--baselines DIR`` (default:
the project's ``scenarios/baselines/``) is checked against the scenario it names.

A baseline ``NAME.json`` holds the scenario file (relative to the baseline), per-metric
tolerances and the expected metrics of every variant::

    {"scenario": "../nominal.yaml",
     "tolerances": {"default": {"rel": 1e-6, "abs": 1e-12}, "chattering": {...}},
     "metrics": <the metrics.json document of a run>}

A metric passes when |value - baseline| <= abs + rel |baseline|, with the tolerance of
its name, else of its reducer (``max_abs``, ``total_variation_rate``, ...), else ``default``. Every
failure is one line naming scenario, variant and metric; the exit status is then 1.
``--update`` re-runs and rewrites the metrics (keeping the tolerances), creating missing
baselines for the scenarios named on the command line.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path
from types import MappingProxyType
from typing import Mapping

from cosim.cli import one_line
from cosim.errors import CosimError
from cosim.report import flatten, metrics_document
from cosim.scenario import load_scenario, run_scenario

__all__ = ["register", "DEFAULT_TOLERANCES", "BaselineError", "compare", "default_baseline_dir",
           "baseline_path"]

# Relative tolerances allow for libm and compiler differences between machines; maxima
# and the total variation of switching signals move most. Keyed by metric name first,
# then by reducer, then "default". Read-only; a baseline file carries its own copy.
DEFAULT_TOLERANCES: Mapping[str, Mapping[str, float]] = MappingProxyType({
    "default": MappingProxyType({"rel": 1e-6, "abs": 1e-12}),
    "max_abs": MappingProxyType({"rel": 1e-4, "abs": 1e-12}),
    "max": MappingProxyType({"rel": 1e-4, "abs": 1e-12}),
    "min": MappingProxyType({"rel": 1e-4, "abs": 1e-12}),
    "total_variation": MappingProxyType({"rel": 1e-3, "abs": 1e-9}),
    "total_variation_rate": MappingProxyType({"rel": 1e-3, "abs": 1e-9}),
})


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


def _tolerance(tolerances: Mapping, metric: str, reducer: str) -> tuple[float, float]:
    t = tolerances.get(metric) or tolerances.get(reducer) or tolerances.get("default", DEFAULT_TOLERANCES["default"])
    return float(t.get("rel", 0.0)), float(t.get("abs", 0.0))


def compare(name: str, current: dict, baseline: dict, tolerances: Mapping) -> list[str]:
    """One line per metric (or variant) that moved past its tolerance or is missing."""
    cur, base = flatten(current), flatten(baseline)
    lines = []
    for vname in baseline.get("variants", {}):
        if vname not in current.get("variants", {}):
            lines.append(f"{name} / {vname}: variant missing from the run")
    for vname, v in current.get("variants", {}).items():
        if not v.get("completed", True):
            lines.append(f"{name} / {vname}: run failed: {v.get('failure', '')}")
    for (vname, key), b in base.items():
        if (vname, key) not in cur:
            if vname in current.get("variants", {}):
                lines.append(f"{name} / {vname} / {key}: metric missing from the run")
            continue
        c = cur[(vname, key)]
        reducer = baseline.get("metrics", {}).get(key, {}).get("reducer", "")
        rel, abs_ = _tolerance(tolerances, key, reducer)
        c = None if isinstance(c, float) and c != c else c
        if c is None or b is None:  # NaN (an empty window) is written as null
            if c is not b:
                lines.append(f"{name} / {vname} / {key}: {c}, baseline {b}")
            continue
        if not abs(c - b) <= abs_ + rel * abs(b):
            lines.append(
                f"{name} / {vname} / {key}: {c:.9g}, baseline {b:.9g} "
                f"(differs by {abs(c - b):.3g}; tolerance rel {rel:g}, abs {abs_:g})"
            )
    for (vname, key) in cur:
        if (vname, key) not in base and vname in baseline.get("variants", {}):
            lines.append(f"{name} / {vname} / {key}: not in the baseline (run cosim regress --update)")
    return lines


def _read_baseline(path: Path) -> dict:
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


def _write_baseline(path: Path, scenario_path: Path, tolerances: Mapping, metrics: dict) -> None:
    rel = Path(_relpath(scenario_path.resolve(), path.parent.resolve()))
    plain = {k: dict(v) for k, v in tolerances.items()}
    doc = {"scenario": rel.as_posix(), "tolerances": plain, "metrics": metrics}
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(doc, indent=2) + "\n", encoding="utf-8")


def _relpath(target: Path, start: Path) -> str:
    import os

    return os.path.relpath(target, start)


def _jobs(args) -> list[tuple[Path, Path]]:
    """(baseline path, scenario path) pairs to check."""
    if args.scenarios:
        return [(baseline_path(s, load_scenario(s).name, args.baselines), Path(s))
                for s in args.scenarios]
    bdir = Path(args.baselines) if args.baselines else default_baseline_dir()
    files = sorted(bdir.glob("*.json"))
    if not files:
        raise BaselineError(f"{bdir}: no baselines (create them with cosim regress SCENARIO.yaml --update)")
    return [(f, (f.parent / _read_baseline(f)["scenario"]).resolve()) for f in files]


def _regress(args) -> int:
    failures = []
    for bpath, spath in _jobs(args):
        baseline = None if args.update and not bpath.exists() else _read_baseline(bpath)
        scenario = load_scenario(spath)
        t0 = time.perf_counter()
        runs = run_scenario(scenario)
        wall = time.perf_counter() - t0
        doc = metrics_document(scenario.name, runs, scenario.metrics)
        if args.update:
            tolerances = baseline.get("tolerances", DEFAULT_TOLERANCES) if baseline else DEFAULT_TOLERANCES
            _write_baseline(bpath, spath, tolerances, doc)
            if not args.quiet:
                print(f"updated {bpath} ({len(runs)} variants, {wall:.1f} s)")
            failures += [f"{scenario.name} / {r.name}: run failed: {r.recording.failure}"
                         for r in runs if not r.recording.completed]
            continue
        lines = compare(scenario.name, doc, baseline["metrics"], baseline.get("tolerances", DEFAULT_TOLERANCES))
        failures += lines
        if not args.quiet:
            n = len(flatten(doc))
            state = "FAIL" if lines else "ok"
            print(f"{state:4} {scenario.name}: {len(runs)} variants, {n} metrics, {wall:.1f} s")
    for line in failures:
        print(one_line(f"cosim: regress: {line}"), file=sys.stderr)
    return 1 if failures else 0


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "regress", help="re-run scenarios and compare their metrics with the baselines",
        description=__doc__.split("\n\n")[0] + " "
        + " ".join(__doc__.split("\n\n")[2].replace("``", "").split()),
    )
    p.add_argument("scenarios", nargs="*", metavar="SCENARIO", help="scenario files; the baseline of DIR/x.yaml is DIR/baselines/NAME.json "
                   "(default: every baseline in --baselines)")
    p.add_argument("--baselines", metavar="DIR", help="baseline folder for every scenario (default: baselines/ next to each "
                   "scenario file; without scenario files, the project's scenarios/baselines)")
    p.add_argument("--update", action="store_true", help="rewrite the baselines from this run")
    p.add_argument("--quiet", action="store_true", help="print failures only")
    p.set_defaults(func=_regress)
