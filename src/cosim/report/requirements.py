"""A scenario's requirements checked on its runs: the ``requirements`` of metrics.json and
the table printed after the metrics.

Each :class:`~cosim.scenario.requirements_section.RequirementSpec` is resolved per variant
(:func:`resolve`): a bound with a unit is converted to the expression's (or metric's)
unit, a parameter bound or event time takes the value the variant runs with (from its
system description, converted from the parameter's declared unit), and the verdicts
come from :mod:`cosim.signals.requirements` (a metric bound from the metric's value).
A unit of another dimension, an unknown parameter or a signal not recorded is a
:class:`~cosim.scenario.located.ScenarioError` naming the requirement
(:func:`check_requirements`, before any step). A streamed run resolves
:func:`variant_checks` before it starts, feeds a
:class:`~cosim.signals.requirements.RequirementSink` with every point and passes the
sink's verdicts to :func:`requirements_document` (the same document as from memory).

The ``requirements`` of metrics.json, in the file's order::

    [{"id", "text", "check", "unit",                      # unit: the margin's (the bound's)
      "variants": {VARIANT: {"passed", "margin", "at",    # at: time of the worst sample (s)
                             "settling_time", "message"}}}]
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Mapping, Sequence

from cosim.errors import CosimError
from cosim.report.metrics import pretty_unit
from cosim.scenario.located import Problem, ScenarioError
from cosim.scenario.requirements_section import RequirementSpec
from cosim.signals.requirements import Condition, MetricBound, SignalCheck, Verdict, check_signals
from cosim.units import UnitError, conversion_factor

__all__ = ["resolve", "VariantChecks", "variant_checks", "check_requirements", "requirements_document",
           "requirement_cells",
           "format_requirements", "failed_requirements", "checked_items", "variant_parameters"]


def _problem(req: RequirementSpec, message: str) -> ScenarioError:
    return ScenarioError(Problem(req.where, message))


def _known(unit: str | None) -> bool:
    return bool(unit) and unit != "1"


def _factor(req: RequirementSpec, have: str | None, want: str | None, what: str) -> float:
    """The factor from ``have`` to ``want`` (1 where either is unknown or they are equal)."""
    if not _known(have) or not _known(want) or have == want:
        return 1.0
    try:
        return conversion_factor(have, want)
    except UnitError:
        raise _problem(req, f"{what} is in {want!r}, the bound in {have!r} (another dimension)") from None


def variant_parameters(scenario, variant: str) -> dict[str, tuple[float, str]]:
    """``{unit.parameter: (value, unit)}`` of ``variant``, from its system description."""
    from cosim.scenario.description import describe

    out: dict[str, tuple[float, str]] = {}
    d = describe(scenario, variant)
    for u in d.units:
        starts = u.start_values()
        for n, v in u.variables.items():
            x = starts.get(n, v.start)
            if v.causality == "parameter" and isinstance(x, (int, float)) and not isinstance(x, bool):
                out[f"{u.name}.{n}"] = (float(x), v.unit or "")
    return out


def _parameter(req: RequirementSpec, name: str, parameters: Mapping, variant: str) -> tuple[float, str]:
    if name not in parameters:
        raise _problem(req, f"no parameter {name!r} in variant {variant!r}")
    return parameters[name]


def resolve(req: RequirementSpec, variant: str, signal_units: Mapping[str, str],
            parameters: Mapping[str, tuple[float, str]], metric_units: Mapping[str, str] | None = None):
    """``(check, unit)``: a :class:`SignalCheck` or :class:`MetricBound` for ``variant``
    and the unit its margin is in."""
    if req.metric is not None:
        have = (metric_units or {}).get(req.metric, "")
        unit = req.unit or have
        to_metric = _factor(req, req.unit, have, f"metric {req.metric!r}")
        low = None if req.low is None else req.low * to_metric
        high = None if req.high is None else req.high * to_metric
        return MetricBound(low, high, 1.0 / to_metric), unit
    missing = [s for s in req.expression.signals if s not in signal_units]
    if missing:
        raise _problem(req, f"{', '.join(missing)} not recorded in variant {variant!r} (add it to record:)")
    expr_unit = req.expression.unit(signal_units)
    b = req.bound
    if b.parameter is not None:
        value, unit = _parameter(req, b.parameter, parameters, variant)
        value = -value if b.negative else value
    else:
        value, unit = b.value, b.unit
        if unit is not None and not _known(expr_unit):
            raise _problem(req, f"the unit of {req.expression.text!r} is not known; give the bound "
                                f"without a unit (in the signal's unit)")
    to_expr = _factor(req, unit, expr_unit, repr(req.expression.text))
    unit = unit or expr_unit
    after = req.after
    if isinstance(after, str):
        t, t_unit = _parameter(req, after, parameters, variant)
        after = t * _factor(req, t_unit, "s", f"the event time {req.after!r}")
    cond = Condition(req.expression, req.op, value * to_expr)
    check = SignalCheck(req.form, cond, req.start, req.stop, after, req.within, 1.0 / to_expr)
    return check, unit


@dataclass(frozen=True)
class VariantChecks:
    """The requirements of one variant, resolved: ``signal`` (for a
    :class:`~cosim.signals.requirements.RequirementSink`), ``metric`` (checked on the
    metric values) and each requirement's margin unit."""

    signal: dict[str, SignalCheck]
    metric: dict[str, tuple[str, MetricBound]]  # id -> (metric name, bound)
    units: dict[str, str]

    def verdicts(self, signal: Mapping[str, Verdict], metric_values: Mapping[str, float]) -> dict[str, Verdict]:
        """Every requirement's verdict: ``signal`` the sink's, the metric bounds on ``metric_values``."""
        out = dict(signal)
        for k, (name, bound) in self.metric.items():
            out[k] = bound.verdict(metric_values.get(name, math.nan))
        return out


def variant_checks(scenario, variant: str, signal_units: Mapping[str, str],
                   metric_units: Mapping[str, str] | None = None,
                   parameters: Mapping[str, tuple[float, str]] | None = None) -> VariantChecks:
    """:func:`resolve` of each requirement of ``scenario`` for ``variant`` (``signal_units``:
    the recorded signals' units; ``parameters`` default: :func:`variant_parameters`)."""
    if parameters is None:
        parameters = variant_parameters(scenario, variant)
    signal, metric, units = {}, {}, {}
    for r in getattr(scenario, "requirements", ()):
        check, units[r.id] = resolve(r, variant, signal_units, parameters, metric_units)
        if isinstance(check, SignalCheck):
            signal[r.id] = check
        else:
            metric[r.id] = (r.metric, check)
    return VariantChecks(signal, metric, units)


def check_requirements(scenario) -> None:
    """Resolve every requirement for every variant from the system descriptions (what will
    be recorded, with the variables' declared units); raises :class:`ScenarioError` naming
    the requirement's file, line and id for the first that cannot be checked."""
    if not getattr(scenario, "requirements", ()):
        return
    from cosim.scenario.description import describe
    from cosim.scenario.metrics_section import metric_units

    chosen = None if scenario.record is None else {f"{e.unit}.{e.variable}" for e, _ in scenario.record}
    for name in scenario.variant_names():
        d = describe(scenario, name)
        units = {f"{u.name}.{n}": v.unit or "" for u in d.units for n, v in u.variables.items()
                 if u.record_problem(n) is None}
        munits = metric_units(scenario.metrics, units)
        if chosen is not None:
            units = {k: x for k, x in units.items() if k in chosen}
        variant_checks(scenario, name, units, munits)


def requirements_document(scenario, runs: Sequence, document: Mapping[str, Any],
                          verdicts: Mapping[str, Mapping[str, Verdict]] | None = None) -> list[dict[str, Any]]:
    """The ``requirements`` of metrics.json (module docstring) for ``runs`` of ``scenario``,
    ``document`` its metrics document (the metric values and units). ``verdicts``: per
    variant, the signal verdicts of a streamed run's :class:`RequirementSink` (fed every
    point); without them they are computed from each run's recording in memory."""
    reqs = getattr(scenario, "requirements", ())
    if not reqs:
        return []
    munits = {k: d.get("unit", "") for k, d in document.get("metrics", {}).items()}
    out = [{"id": r.id, "text": r.text, "check": r.check_text(), "unit": "", "variants": {}} for r in reqs]
    for run in runs:
        values = document["variants"].get(run.name, {}).get("values", {})
        try:
            parameters = variant_parameters(scenario, run.name)
        except (CosimError, KeyError):  # a system that cannot be described again (an SSP without its files)
            parameters = {}
        checks = variant_checks(scenario, run.name, run.signal_units, munits, parameters)
        if verdicts is not None and run.name in verdicts:
            signal = verdicts[run.name]
        else:
            rec = run.recording
            signal = check_signals(checks.signal, rec.time, rec.values, rec.names, rec.completed) \
                if checks.signal else {}
        got = checks.verdicts(signal, values)
        for entry, r in zip(out, reqs):
            v = got[r.id]
            entry["unit"] = checks.units[r.id]
            entry["variants"][run.name] = {"passed": v.passed, "margin": v.margin, "at": v.at,
                                           "settling_time": v.settling_time, "message": v.message}
    return out


def failed_requirements(document: Mapping[str, Any]) -> list[str]:
    """One line per (requirement, variant) that fails: id, variant, margin, where."""
    out = []
    for r in document.get("requirements", ()):
        unit = pretty_unit(r.get("unit") or "")
        for name, v in r["variants"].items():
            if not v["passed"]:
                margin = v["margin"]
                m = "nan" if margin is None or margin != margin else f"{margin:+.4g}"
                out.append(f"requirement {r['id']} / {name}: fails by margin {m}{' ' + unit if unit else ''}: "
                           f"{v['message']} ({r['check']})")
    return out


def requirement_cells(document: Mapping[str, Any]) -> tuple[tuple[str, ...], tuple[tuple[str, ...], ...]]:
    """``(header, rows)`` of the requirements table: ``id (unit)``, ``pass``/``FAIL`` and the
    margin per variant (one number format per row), the text last."""
    from cosim.report.table import format_row

    variants = document.get("variants", {})
    names = list(variants)
    header = ("Requirement (margin)", *(variants[n]["label"] for n in names), "text")
    rows = []
    for r in document.get("requirements", ()):
        unit = pretty_unit(r.get("unit") or "")
        got = [r["variants"].get(n) for n in names]
        margins = format_row([None if g is None or g["margin"] is None else g["margin"] for g in got])
        cells = [f"{r['id']} ({unit})" if unit and unit != "1" else r["id"]]
        cells += ["-" if g is None else f"{'pass' if g['passed'] else 'FAIL'} {m}" for g, m in zip(got, margins)]
        rows.append((*cells, r["text"]))
    return header, tuple(rows)


def format_requirements(document: Mapping[str, Any]) -> str:
    """The requirements table for the terminal (empty without requirements), then one line
    per failure with its worst time."""
    if not document.get("requirements"):
        return ""
    header, rows = requirement_cells(document)
    widths = [max(len(x[i]) for x in (header, *rows)) for i in range(len(header) - 1)]

    def line(cells):
        parts = [c.ljust(widths[0]) if i == 0 else c.rjust(widths[i]) for i, c in enumerate(cells[:-1])]
        return "  ".join(parts + [cells[-1]]).rstrip()

    rule = "-" * max(len(line(header)), max(len(line(r)) for r in rows))
    lines = [rule, line(header), rule, *(line(r) for r in rows), rule]
    lines += failed_requirements(document)
    return "\n".join(lines) + "\n"


def checked_items(document: Mapping[str, Any], wall_times: Mapping[str, float] | None = None) -> list:
    """The :class:`~cosim.report.junit.JunitCase` s of a run's metrics document: per
    variant its run (failed where it stopped early; ``wall_times`` its seconds), then each
    requirement (``VARIANT / ID``, class ``SCENARIO.requirement``)."""
    from cosim.report.junit import JunitCase

    suite = str(document.get("scenario", ""))
    out = []
    for name, v in document.get("variants", {}).items():
        done = bool(v.get("completed", True))
        message = "" if done else f"run failed at t = {v.get('end_time', math.nan):.6g} s: {v.get('failure', '')}"
        out.append(JunitCase(suite, f"{name} / run", f"{suite}.run", done, message, message,
                               float((wall_times or {}).get(name, 0.0))))
    for r in document.get("requirements", ()):
        unit = r.get("unit") or ""
        for name, v in r["variants"].items():
            m = v["margin"]
            margin = "nan" if m is None or m != m else f"{m:+.6g}{' ' + unit if unit else ''}"
            at = "" if v["at"] is None else f" at t = {v['at']:.6g} s"
            settle = "" if v.get("settling_time") is None else f"; settling time {v['settling_time']:.6g} s"
            details = f"{r['text']}\ncheck: {r['check']}\nmargin {margin}{at}{settle}\n{v['message']}"
            out.append(JunitCase(suite, f"{name} / {r['id']}", f"{suite}.requirement", bool(v["passed"]),
                                   f"{r['id']}: margin {margin}: {v['message']}", details))
    return out
