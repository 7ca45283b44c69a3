"""`cosim regress`: re-run the scenarios that have baselines and compare their metrics.

    cosim regress [SCENARIO.yaml ...] [--baselines DIR] [--update] [--quiet]

A baseline ``scenarios/baselines/NAME.json`` holds the scenario file (relative to the
baseline), per-metric tolerances and the expected metrics of every variant::

    {"scenario": "../nominal.yaml",
     "tolerances": {"default": {"rel": 1e-6, "abs": 1e-12}, "chattering": {...}},
     "metrics": <the metrics.json document of a run>}

A metric passes when |value - baseline| <= abs + rel |baseline|, with the tolerance of
its name (``e``, ``mse``, ``chattering``, ``rms_path_error``, ...) or ``default``. Every
failure is one line naming scenario, variant and metric; the exit status is then 1.
``--update`` re-runs and rewrites the metrics (keeping the tolerances), creating missing
baselines for the scenarios named on the command line.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

from cosim.errors import CosimError
from cosim.results import flatten, metrics_document
from cosim.scenario import load_scenario, run_scenario

__all__ = ["register", "DEFAULT_TOLERANCES", "BaselineError", "compare", "default_baseline_dir"]

# Relative tolerances allow for libm and compiler differences between machines; the
# chattering measure and maxima of switching controllers move most.
DEFAULT_TOLERANCES = {
    "default": {"rel": 1e-6, "abs": 1e-12},
    "max_abs_e": {"rel": 1e-4, "abs": 1e-12},
    "chattering": {"rel": 1e-3, "abs": 1e-9},
    "max_path_error": {"rel": 1e-4, "abs": 1e-12},
}


class BaselineError(CosimError, ValueError):
    """A missing or malformed baseline file."""


def default_baseline_dir() -> Path:
    from cosim.fmu import project_root

    return project_root() / "scenarios" / "baselines"


def _tolerance(tolerances: dict, key: str) -> tuple[float, float]:
    metric = key.rsplit(".", 1)[-1]
    t = tolerances.get(metric, tolerances.get("default", DEFAULT_TOLERANCES["default"]))
    return float(t.get("rel", 0.0)), float(t.get("abs", 0.0))


def compare(name: str, current: dict, baseline: dict, tolerances: dict) -> list[str]:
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
        rel, abs_ = _tolerance(tolerances, key)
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
    for key in ("scenario", "metrics"):
        if key not in doc:
            raise BaselineError(f"{path}: baseline has no {key!r} key")
    return doc


def _write_baseline(path: Path, scenario_path: Path, tolerances: dict, metrics: dict) -> None:
    rel = Path(_relpath(scenario_path.resolve(), path.parent.resolve()))
    doc = {"scenario": rel.as_posix(), "tolerances": tolerances, "metrics": metrics}
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(doc, indent=2) + "\n", encoding="utf-8")


def _relpath(target: Path, start: Path) -> str:
    import os

    return os.path.relpath(target, start)


def _jobs(args, bdir: Path) -> list[tuple[Path, Path]]:
    """(baseline path, scenario path) pairs to check."""
    if args.scenarios:
        out = []
        for s in args.scenarios:
            scenario = load_scenario(s)
            out.append((bdir / f"{scenario.name}.json", Path(s)))
        return out
    files = sorted(bdir.glob("*.json"))
    if not files:
        raise BaselineError(f"{bdir}: no baselines (create them with cosim regress SCENARIO.yaml --update)")
    return [(f, (f.parent / _read_baseline(f)["scenario"]).resolve()) for f in files]


def _regress(args) -> int:
    bdir = Path(args.baselines) if args.baselines else default_baseline_dir()
    failures = []
    for bpath, spath in _jobs(args, bdir):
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
        print(f"cosim: regress: {line}", file=sys.stderr)
    return 1 if failures else 0


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "regress", help="re-run scenarios and compare their metrics with the baselines",
        description=__doc__.split("\n\n")[0],
    )
    p.add_argument("scenarios", nargs="*", metavar="SCENARIO", help="scenario files (default: every baseline)")
    p.add_argument("--baselines", metavar="DIR", help="baseline folder (default scenarios/baselines)")
    p.add_argument("--update", action="store_true", help="rewrite the baselines from this run")
    p.add_argument("--quiet", action="store_true", help="print failures only")
    p.set_defaults(func=_regress)
