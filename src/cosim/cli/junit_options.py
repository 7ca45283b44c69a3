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
    """A :class:`~cosim.report.junit.JunitCase` per item ``cosim regress`` checked (its
    :attr:`~cosim.regression.RegressionResult.items`: metrics, signals, failed runs) and a
    passing run case per variant that ran; per-variant times are not kept, so each run
    case gets an equal share of the scenario's wall time."""
    from cosim.report.junit import JunitCase

    out = []
    for r in results:
        suite = r.scenario
        variants = list((r.document or {}).get("variants", {}))
        share = r.wall_s / max(1, len(variants))
        failed = {i.variant for i in r.items if i.kind == "run"}
        out += [JunitCase(suite, f"{v} / run", f"{suite}.run", True, "", "", share) for v in variants if v not in failed]
        for i in r.items:
            details = "\n".join(f"{k}: {x!r}" for k, x in i.values.items()) or i.message
            out.append(JunitCase(suite, f"{i.variant} / {i.name or 'run'}", f"{suite}.{i.kind}", i.passed,
                                 i.message, details, share if i.kind == "run" else 0.0))
    return out


def write_regress_junit(path, results, quiet: bool = False) -> None:
    from cosim.report.junit import write_junit

    written = write_junit(path, regress_items(results), name="cosim regress")
    if not quiet:
        print(f"junit: {written}")
