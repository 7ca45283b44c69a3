"""``--junit FILE`` of ``cosim run`` and ``cosim regress``, and ``--fail-on-requirements`` of
``cosim run``: the options and what they do once the checks are done (kept here so the
commands stay short). The XML is :mod:`cosim.report.junit`."""

from __future__ import annotations

import argparse
import sys
from typing import Any, Mapping

__all__ = ["add_requirement_options", "requirements_status", "regress_items", "write_regress_junit"]


def add_requirement_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--junit", metavar="FILE",
                        help="write JUnit XML: a test case per variant's run and per requirement and variant")
    parser.add_argument("--fail-on-requirements", action="store_true",
                        help="exit with status 1 when a requirement fails")


def requirements_status(args, document: Mapping[str, Any], wall_times: Mapping[str, float]) -> int:
    """Write ``--junit``; 1 where ``--fail-on-requirements`` and a requirement fails, else 0."""
    from cosim.report.requirements import checked_items, failed_requirements

    if getattr(args, "junit", None):
        from cosim.report.junit import write_junit

        path = write_junit(args.junit, checked_items(document, wall_times))
        if not getattr(args, "quiet", False):
            print(f"junit: {path}")
    failed = failed_requirements(document)
    if failed and getattr(args, "fail_on_requirements", False):
        print(f"cosim: error: {len(failed)} requirement check(s) fail (--fail-on-requirements)", file=sys.stderr)
        return 1
    return 0


def regress_items(results) -> list:
    """A :class:`~cosim.report.junit.CheckedItem` per scenario, variant and metric compared by
    ``cosim regress`` (each verdict and message from :func:`cosim.regression.compare` on
    that one metric), and per variant its run; a scenario whose baseline was rewritten
    has its runs only."""
    from cosim.regression import DEFAULT_TOLERANCES, compare, load_baseline
    from cosim.report.junit import CheckedItem

    out = []
    for r in results:
        doc = r.document or {"variants": {}}
        suite = r.scenario
        share = r.wall_s / max(1, len(doc["variants"]))  # per-variant times are not kept: an equal share
        for vname, v in doc["variants"].items():
            done = bool(v.get("completed", True))
            why = "" if done else f"run failed: {v.get('failure', '')}"
            out.append(CheckedItem(suite, f"{vname} / run", f"{suite}.run", done, why, why, share))
        if r.updated:
            continue
        base = load_baseline(r.baseline)
        for vname in base["metrics"]["variants"]:
            if vname not in doc["variants"]:
                why = f"{suite} / {vname}: variant missing from the run"
                out.append(CheckedItem(suite, f"{vname} / run", f"{suite}.run", False, why, why))
        tolerances = base.get("tolerances", DEFAULT_TOLERANCES)
        names = dict.fromkeys([*base["metrics"].get("metrics", {}), *doc.get("metrics", {})])
        for vname in doc["variants"]:
            for key in names:
                one = [_only(d, vname, key) for d in (doc, base["metrics"])]
                if not any(key in d["variants"].get(vname, {}).get("values", {}) for d in one):
                    continue
                lines = [x for x in compare(suite, *one, tolerances) if not x.endswith("variant missing from the run")
                         and "run failed" not in x]
                got = one[0]["variants"].get(vname, {}).get("values", {}).get(key)
                want = one[1]["variants"].get(vname, {}).get("values", {}).get(key)
                details = f"value {got!r}, baseline {want!r}\n" + "\n".join(lines)
                out.append(CheckedItem(suite, f"{vname} / {key}", f"{suite}.metric", not lines,
                                       lines[0] if lines else "", details))
    return out


def _only(document, variant: str, metric: str) -> dict:
    """``document`` cut down to one variant's one metric (what :func:`compare` then checks)."""
    v = document["variants"].get(variant)
    variants = {} if v is None else {variant: {**v, "completed": True,
                                                "values": {k: x for k, x in v.get("values", {}).items() if k == metric}}}
    return {"metrics": {k: d for k, d in document.get("metrics", {}).items() if k == metric}, "variants": variants}


def write_regress_junit(path, results, quiet: bool = False) -> None:
    from cosim.report.junit import write_junit

    written = write_junit(path, regress_items(results), name="cosim regress")
    if not quiet:
        print(f"junit: {written}")
