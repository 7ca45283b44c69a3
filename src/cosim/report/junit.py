"""JUnit XML of checked items, for CI systems (GitLab, GitHub Actions, Jenkins).

One ``<testsuite>`` per suite (a scenario), one ``<testcase>`` per
:class:`JunitCase` (a variant and what was checked: a metric, a signal, a
requirement, the run itself), in the order given. A failed item has a ``<failure>``
with its one-line ``message`` and its ``details`` (values, tolerances, times) as text.
Times are seconds with millisecond decimals (no exponent: the Jenkins schema's
``SUREFIRE_TIME``). The XML is deterministic for the same items: no timestamp, no host.

    write_junit("results/junit.xml", items)
"""

from __future__ import annotations

import math
import os
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, Sequence

from cosim.report.atomic import write_text
from cosim.scenario.located import printable

__all__ = ["JunitCase", "junit_xml", "write_junit"]


@dataclass(frozen=True)
class JunitCase:
    """One thing checked: ``suite`` (the scenario), ``name`` (the test case, e.g.
    ``cmac_sd / mse_A``), ``classname`` (e.g. ``uncertain.metric``), whether it
    ``passed``, a one-line ``message`` (why it failed), ``details`` (values, bounds,
    times: any text) and the ``seconds`` it took (0 where not measured)."""

    suite: str
    name: str
    classname: str
    passed: bool
    message: str = ""
    details: str = ""
    seconds: float = 0.0


def _time(seconds: float) -> str:
    s = float(seconds)
    return f"{s:.3f}" if math.isfinite(s) and s >= 0 else "0.000"


def _clean(text: str) -> str:
    """Text XML 1.0 can hold: control characters other than tab and newline escaped."""
    return "\n".join(printable(line) for line in str(text).split("\n"))


def junit_xml(items: Iterable[JunitCase], name: str = "cosim") -> str:
    """The JUnit XML document of ``items`` (``<testsuites name=...>``)."""
    suites: dict[str, list[JunitCase]] = {}
    for it in items:
        suites.setdefault(it.suite, []).append(it)
    root = ET.Element("testsuites", name=name)
    total = failures = 0
    total_time = 0.0
    for suite, cases in suites.items():
        failed = sum(not c.passed for c in cases)
        seconds = math.fsum(c.seconds for c in cases if math.isfinite(c.seconds) and c.seconds > 0)
        s = ET.SubElement(root, "testsuite", name=_clean(suite), tests=str(len(cases)), failures=str(failed),
                          errors="0", skipped="0", time=_time(seconds))
        for c in cases:
            case = ET.SubElement(s, "testcase", name=_clean(c.name), classname=_clean(c.classname),
                                 time=_time(c.seconds))
            if not c.passed:
                f = ET.SubElement(case, "failure", message=_clean(c.message.replace("\n", " ")),
                                  type="failure")
                f.text = _clean(c.details or c.message)
        total += len(cases)
        failures += failed
        total_time += seconds
    root.set("tests", str(total))
    root.set("failures", str(failures))
    root.set("errors", "0")
    root.set("time", _time(total_time))
    ET.indent(root)
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="unicode") + "\n"


def write_junit(path: str | os.PathLike, items: Sequence[JunitCase], name: str = "cosim") -> Path:
    """Write :func:`junit_xml` of ``items`` to ``path`` (whole, or not at all); returns it."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    write_text(path, junit_xml(items, name))
    return path
