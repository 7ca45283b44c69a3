"""The results of a scenario run as objects: :class:`Results` (the run) holding one
:class:`VariantResult` per variant.

Both :func:`cosim.run` and :func:`cosim.load_results` build them with
:func:`results_from_documents` from the same three things a results folder holds
(:mod:`cosim.report.folder`): the run's facts (``run.json``), the metrics document
(``metrics.json``) and each variant's recorded columns (``VARIANT.csv``), so a run and
the folder it wrote compare equal (``==``: arrays bit for bit, NaN equal to NaN).

``to_pandas()`` needs pandas (the optional extra ``cosim[pandas]``); ``_repr_html_``
(:mod:`cosim.api.html`) is what a notebook shows.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from typing import Any, Iterator, Mapping

import numpy as np

from cosim.errors import CosimError

__all__ = ["Results", "VariantResult", "ResultsKeyError", "results_from_documents", "require_pandas"]


def require_pandas():
    """The pandas module, or an ImportError naming the extra that installs it."""
    try:
        import pandas
    except ImportError:
        raise ImportError("to_pandas() needs pandas: pip install 'cosim[pandas]' (or pip install pandas)") from None
    return pandas


def _same(a: Any, b: Any) -> bool:
    """Equal values, arrays bit for bit, NaN equal to NaN, inside mappings and sequences."""
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return (isinstance(a, np.ndarray) and isinstance(b, np.ndarray) and a.shape == b.shape
                and a.dtype == b.dtype and bool(np.array_equal(a, b, equal_nan=a.dtype.kind == "f")))
    if isinstance(a, Mapping) and isinstance(b, Mapping):
        return list(a) == list(b) and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return type(a) is type(b) and a == b


class _Compared:
    """``==`` field by field with :func:`_same` (dataclasses' own ``==`` fails on arrays),
    leaving out fields marked ``compare=False`` (wall time: no two runs share it)."""

    def __eq__(self, other: object) -> bool:
        if type(other) is not type(self):
            return NotImplemented
        return all(_same(getattr(self, f.name), getattr(other, f.name)) for f in fields(self) if f.compare)

    __hash__ = None  # mutable arrays inside


@dataclass(frozen=True, eq=False, repr=False)
class VariantResult(_Compared):
    """One variant's run: ``time`` (s), ``signals`` by recorded name (``unit.variable``)
    with their ``units``, Strings in ``texts``, ``metrics`` with ``metric_units``,
    ``requirements`` (verdicts by name; empty while scenarios declare none), and the
    facts of the run: the ``engine`` used, each unit's backend, whether it completed,
    the failure that stopped it (one line) or the unit that ended it, wall time (s, not
    compared by ``==``)."""

    name: str
    label: str
    time: np.ndarray
    signals: Mapping[str, np.ndarray]
    units: Mapping[str, str]
    metrics: Mapping[str, float]
    metric_units: Mapping[str, str]
    engine: str
    backends: Mapping[str, str]
    completed: bool
    failure: str | None = None
    ended_by: str | None = None
    wall_time: float = field(default=0.0, compare=False)
    texts: Mapping[str, tuple[str, ...]] = field(default_factory=dict)
    requirements: Mapping[str, bool] = field(default_factory=dict)

    def __getitem__(self, name: str) -> np.ndarray:
        """The recorded signal ``name`` (``"plant.q1"``); ``"time"`` is the time."""
        if name == "time":
            return self.time
        try:
            return self.signals[name]
        except KeyError:
            raise ResultsKeyError(f"variant {self.name!r} recorded no signal {name!r} "
                                  f"(recorded: {', '.join(self.signals)})") from None

    def to_pandas(self):
        """The signals as a DataFrame indexed by ``time`` (s), one column per signal
        (Strings after the numbers); ``.attrs["units"]`` maps each column to its unit."""
        pd = require_pandas()
        columns: dict[str, Any] = dict(self.signals)
        columns.update({n: list(v) for n, v in self.texts.items()})
        frame = pd.DataFrame(columns, index=pd.Index(self.time, name="time"))
        frame.attrs["units"] = {n: self.units.get(n, "") for n in columns}
        return frame

    def __repr__(self) -> str:
        """One line a terminal can show: the arrays are summarised, not printed."""
        span = f"{self.time[0]:g}..{self.time[-1]:g} s, {len(self.time)} points" if len(self.time) else "no points"
        state = "completed" if self.completed else f"failed: {self.failure}"
        metrics = ", ".join(f"{k}={v:.4g}" for k, v in list(self.metrics.items())[:4])
        more = ", ..." if len(self.metrics) > 4 else ""
        return (f"<VariantResult {self.name!r}: {span}, {len(self.signals)} signals, {state}, "
                f"engine {self.engine}; metrics {metrics}{more}>")

    def _repr_html_(self) -> str:
        from cosim.api.html import variant_html

        return variant_html(self)


class ResultsKeyError(CosimError, KeyError):
    """A variant or signal that the results do not hold (the message lists what they do)."""

    def __str__(self) -> str:  # KeyError quotes its argument; keep the sentence as is
        return str(self.args[0]) if self.args else ""


@dataclass(frozen=True, eq=False, repr=False)
class Results(_Compared, Mapping[str, VariantResult]):
    """A scenario run: its ``variants`` by name (``results["pd"]``; iterating gives the
    names in run order) and the facts shared by all: ``scenario`` (name) and ``path``
    (its file), ``start_time``, ``stop_time``, ``step_size`` (s), ``algorithm``, the
    ``engine`` asked for (each variant records the one used), the ``overrides`` applied
    (``unit.parameter`` -> value) and the variants an interruption left out (``not_run``)."""

    scenario: str
    path: str
    start_time: float
    stop_time: float
    step_size: float
    algorithm: str
    engine: str
    overrides: Mapping[str, Any]
    variants: Mapping[str, VariantResult]
    not_run: tuple[str, ...] = ()
    metrics_document: Mapping[str, Any] = field(default_factory=dict, compare=False)  # metrics.json: the table

    def __getitem__(self, name: str) -> VariantResult:
        try:
            return self.variants[name]
        except KeyError:
            raise ResultsKeyError(f"no results for variant {name!r} (results: "
                                  f"{', '.join(self.variants)})") from None

    def __iter__(self) -> Iterator[str]:
        return iter(self.variants)

    def __len__(self) -> int:
        return len(self.variants)

    def to_pandas(self):
        """The metrics as a DataFrame: one row per variant, one column per metric;
        ``.attrs["units"]`` maps each metric to its unit. Each variant's signals:
        ``results[name].to_pandas()``."""
        pd = require_pandas()
        names = list(dict.fromkeys(m for v in self.variants.values() for m in v.metrics))
        rows = [[v.metrics.get(m, math.nan) for m in names] for v in self.variants.values()]
        frame = pd.DataFrame(rows, index=pd.Index(list(self.variants), name="variant"), columns=names)
        units = next(iter(self.variants.values())).metric_units if self.variants else {}
        frame.attrs["units"] = {m: units.get(m, "") for m in names}
        return frame

    def __repr__(self) -> str:
        head = (f"<Results {self.scenario!r}: {len(self.variants)} variants "
                f"({', '.join(self.variants)}), {self.start_time:g}..{self.stop_time:g} s at "
                f"h = {self.step_size:g} s>")
        return "\n".join([head, *(f"  {v!r}" for v in self.variants.values())])

    def _repr_html_(self) -> str:
        from cosim.api.html import results_html

        return results_html(self)


def _number(x: Any) -> float:
    return math.nan if x is None else float(x)  # metrics.json writes NaN as null


def results_from_documents(run: Mapping[str, Any], metrics: Mapping[str, Any],
                           recorded: Mapping[str, tuple[np.ndarray, dict, dict]]) -> Results:
    """:class:`Results` from a run's facts (``run.json``'s content), its metrics document
    (``metrics.json``'s) and, per variant, ``(time, {signal: values}, {signal: texts})``."""
    definitions = metrics.get("metrics", {})
    metric_units = {m: d.get("unit", "") for m, d in definitions.items()}
    variants = {}
    for name, facts in run["variants"].items():
        time, signals, texts = recorded[name]
        scored = metrics.get("variants", {}).get(name, {})
        units = facts.get("signal_units", {})
        variants[name] = VariantResult(
            name=name, label=facts.get("label", name), time=time, signals=signals,
            units={n: units.get(n, "") for n in (*signals, *texts)},
            metrics={m: _number(v) for m, v in scored.get("values", {}).items()},
            metric_units=dict(metric_units), engine=facts.get("engine", ""),
            backends=dict(facts.get("backends", {})), completed=bool(facts.get("completed", True)),
            failure=facts.get("failure"), ended_by=facts.get("ended_by"),
            wall_time=float(facts.get("wall_time_s", 0.0)),
            texts={n: tuple(v) for n, v in texts.items()})
    return Results(
        scenario=metrics.get("scenario", ""), path=run.get("scenario", ""),
        start_time=float(run.get("start_time", 0.0)), stop_time=float(run["stop_time"]),
        step_size=float(run["step_size"]), algorithm=run.get("algorithm", ""),
        engine=run.get("engine", ""), overrides=dict(run.get("overrides", {})),
        variants=variants, not_run=tuple(run.get("not_run", ())), metrics_document=metrics)
