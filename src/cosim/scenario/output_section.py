"""Reading the ``output:`` section of a scenario file: how ``cosim run`` writes the recordings.

::

    output:
      format: parquet      # csv (default) | parquet | mat
      interval: 0.01       # s between written points, a whole number of steps
      # every: 10          # or: every 10th communication point (not with interval)

Without the section every point goes to CSV. The command line (``--format``,
``--output-interval``, ``--record-every``) overrides the file: an interval or an every
given there replaces the file's either. Decimation keeps the points ``0, N, 2N, ...`` and
the last one (:class:`cosim.master.recording.Decimated`); the metrics see every point
whatever is written. :func:`output_plan` turns the section and the options into the
:class:`OutputPlan` of a run, checking the interval against the run's step with the
one rule of whole numbers of steps (:meth:`cosim.master.experiment.Experiment.between`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import yaml

from cosim.errors import CosimError
from cosim.master.experiment import Experiment, ExperimentError
from cosim.scenario.located import NodeReader, Problem, ScenarioError, Where

__all__ = ["OUTPUT_FORMATS", "OUTPUT_KEYS", "OutputSpec", "OutputPlan", "OutputOptionError",
           "parse_output", "output_plan"]

#: the formats cosim run writes, the default first (the same as cosim.report.writers.FORMATS,
#: which sits above this layer; tests/scenario/test_output_section.py checks they agree)
OUTPUT_FORMATS = ("csv", "parquet", "mat")
OUTPUT_KEYS = ("format", "interval", "every")
_NOWHERE = Where("", 0, "output")


class OutputOptionError(CosimError, ValueError):
    """A command-line output option that cannot be used (the message names the option)."""


@dataclass(frozen=True)
class OutputSpec:
    """The ``output:`` section as written: None where a key is not given."""

    format: str | None = None
    interval: float | None = None  # s
    every: int | None = None
    where: Where = field(default=_NOWHERE, compare=False)


@dataclass(frozen=True)
class OutputPlan:
    """What a run writes: ``format``, every ``every``-th point (1: all), and the interval
    (s) it was asked as, if any (for run.json)."""

    format: str = "csv"
    every: int = 1
    interval: float | None = None


def _every(r: NodeReader, node: yaml.Node, key: str) -> int | None:
    v = r.value(node) if isinstance(node, yaml.ScalarNode) else None
    if isinstance(v, bool) or not isinstance(v, int) or v < 1:
        r.problem(node, key, f"expected a whole number >= 1, got {r.kind(node)}")
        return None
    return v


def parse_output(r: NodeReader, node: yaml.Node) -> OutputSpec | None:
    """The :class:`OutputSpec` of the ``output`` node (problems go to ``r``); unknown
    keys are refused. The interval is checked against the step in :func:`output_plan`."""
    m = r.mapping(node, "output", OUTPUT_KEYS)
    if m is None:
        return None
    fmt = r.string(m["format"][1], "output.format", OUTPUT_FORMATS) if "format" in m else None
    interval = r.number(m["interval"][1], "output.interval", True) if "interval" in m else None
    every = _every(r, m["every"][1], "output.every") if "every" in m else None
    if "interval" in m and "every" in m:
        r.problem(m["every"][0], "output.every", "give interval or every, not both")
        return None
    if ("format" in m and fmt is None) or ("interval" in m and interval is None) or ("every" in m and every is None):
        return None
    where = r.where(m["interval"][0], "output.interval") if "interval" in m else r.where(node, "output")
    return OutputSpec(fmt, interval, every, where)


def _steps(interval: float, step_size: float) -> int | None:
    """Communication steps in ``interval`` s, or None when it is not a whole number of them."""
    try:
        return Experiment.between(0.0, interval, step_size).n_steps
    except ExperimentError:
        return None


def output_plan(spec: OutputSpec | None, step_size: float, fmt: str | None = None,
                interval: float | None = None, every: int | None = None) -> OutputPlan:
    """The plan of a run with step ``step_size`` s: the options ``fmt``, ``interval``
    (``--output-interval``), ``every`` (``--record-every``) override the file's ``spec``.
    Raises :class:`OutputOptionError` naming the option, or a located
    :class:`ScenarioError` at ``output.interval`` for the file's value."""
    spec = spec or OutputSpec()
    if interval is not None and every is not None:
        raise OutputOptionError("--output-interval and --record-every: give one, not both")
    if fmt is not None and fmt not in OUTPUT_FORMATS:
        raise OutputOptionError(f"--format {fmt!r}: use one of {', '.join(OUTPUT_FORMATS)}")
    fmt = fmt or spec.format or OUTPUT_FORMATS[0]
    if every is not None:
        if isinstance(every, bool) or int(every) != every or every < 1:
            raise OutputOptionError(f"--record-every {every!r}: a whole number >= 1")
        return OutputPlan(fmt, int(every), None)
    if interval is not None:
        if not interval > 0 or interval != interval or interval == float("inf"):
            raise OutputOptionError(f"--output-interval {interval!r}: must be a positive number of seconds")
        n = _steps(interval, step_size)
        if n is None:
            raise OutputOptionError(f"--output-interval {interval!r}: not a whole number of steps of {step_size!r} s")
        return OutputPlan(fmt, n, float(interval))
    if spec.interval is not None:
        n = _steps(spec.interval, step_size)
        if n is None:
            raise ScenarioError(Problem(spec.where, f"{spec.interval!r} s is not a whole number of steps "
                                                    f"of {step_size!r} s"))
        return OutputPlan(fmt, n, spec.interval)
    return OutputPlan(fmt, spec.every or 1, None)
