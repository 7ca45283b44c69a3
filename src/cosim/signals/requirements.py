"""Requirements checked on recorded signals: ``always``, ``eventually``, ``never``, ``settle``.

A :class:`Condition` is ``expression OP bound`` (``OP`` one of ``< <= > >=``) with the
bound already in the expression's unit. Its *slack* at a sample is ``bound - y`` for
``<``/``<=`` and ``y - bound`` for ``>``/``>=``: positive where the condition holds with
room (``<`` needs slack > 0, ``<=`` slack >= 0). Over the samples of a window
``[start, stop]`` (s; 1e-9 relative, as metrics' windows):

* ``always``: every sample holds; margin = the smallest slack, at its sample;
* ``never``: no sample holds; margin = minus the largest slack, at its sample;
* ``eventually``: some sample holds; margin = the largest slack, at its sample;
* ``settle``: after the event time ``event``, the condition holds from
  ``event + within`` to the window's end; margin = the smallest slack there, at its
  sample; the settling time is ``t_s - event``, ``t_s`` the first sample from which the
  condition holds on every later sample (0 when it held from the event on; None when
  it never settles).

A margin is positive when the check passes (zero passes for ``<=``/``>=`` only) and is
reported in the bound's unit (``factor``: expression unit -> bound unit). Ties go to the
first sample. A NaN sample in the window fails the check (margin NaN, at the NaN). A run
that stopped before the window's end fails every form but an ``eventually`` already
met: what was not recorded is not known to hold.

:class:`RequirementSink` is a recording sink (``append(time, values)``, ``close()``):
chunk by chunk it gives the same verdicts as :func:`check_signals` on the whole
recording, whatever the chunking (minima, maxima and first/last times do not depend
on where a chunk ends). :class:`MetricBound` checks a metric's value against ``min``
and/or ``max``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np

from cosim.signals.expressions import Expression

__all__ = ["OPERATORS", "FORMS", "Condition", "SignalCheck", "MetricBound", "Verdict", "RequirementSink",
           "check_signals"]

OPERATORS = ("<", "<=", ">", ">=")
FORMS = ("always", "eventually", "never", "settle")
_REL = 1e-9  # window ends: t_k = t0 + k h is rounded (as cosim.report.metrics._window)


@dataclass(frozen=True)
class Condition:
    """``expression OP bound``, ``bound`` in the expression's unit."""

    expression: Expression
    op: str
    bound: float

    def __post_init__(self) -> None:
        if self.op not in OPERATORS:
            raise ValueError(f"operator {self.op!r} is not one of {', '.join(OPERATORS)}")

    def slack(self, y: np.ndarray) -> np.ndarray:
        return self.bound - y if self.op in ("<", "<=") else y - self.bound

    def met(self, slack: float) -> bool:
        """The condition holds at a sample of this slack (IEEE subtraction keeps the sign)."""
        return slack > 0 if self.op in ("<", ">") else slack >= 0


@dataclass(frozen=True)
class SignalCheck:
    """One temporal form of a condition over ``[start, stop]`` (None: the recording's
    first / last sample); ``settle`` also has ``event`` and ``within`` (s)."""

    form: str
    condition: Condition
    start: float | None = None
    stop: float | None = None
    event: float | None = None
    within: float | None = None
    factor: float = 1.0  # slack * factor: the margin in the bound's unit

    def __post_init__(self) -> None:
        if self.form not in FORMS:
            raise ValueError(f"form {self.form!r} is not one of {', '.join(FORMS)}")
        if (self.form == "settle") != (self.event is not None and self.within is not None):
            raise ValueError("settle needs event and within; the other forms take neither")


@dataclass(frozen=True)
class MetricBound:
    """``low <= value <= high`` (either may be None) in the metric's unit; ``factor``:
    metric unit -> bound unit, for the margin."""

    low: float | None = None
    high: float | None = None
    factor: float = 1.0

    def verdict(self, value: float) -> "Verdict":
        if value is None or not math.isfinite(value):
            return Verdict(False, math.nan, None, None, f"the metric is {value!r}")
        f = self.factor  # the message in the bound's unit, as the margin
        gaps = []
        if self.high is not None:
            gaps.append((self.high - value, f"max {self.high * f:.6g}"))
        if self.low is not None:
            gaps.append((value - self.low, f"min {self.low * f:.6g}"))
        gap, which = min(gaps, key=lambda g: g[0])
        passed = gap >= 0
        return Verdict(passed, gap * f, None, None,
                       f"{value * f:.6g} {'within' if passed else 'beyond'} {which}")


@dataclass(frozen=True)
class Verdict:
    """A requirement's result: ``margin`` in the bound's unit (positive: met), ``at`` the
    time (s) of the worst (for ``eventually`` the best) sample, ``settling_time`` (s)."""

    passed: bool
    margin: float
    at: float | None
    settling_time: float | None
    message: str


def _lo(x: float) -> float:
    return x - _REL * max(1.0, abs(x))


def _hi(x: float) -> float:
    return x + _REL * max(1.0, abs(x))


class _Tracker:
    """The running state of one :class:`SignalCheck`."""

    def __init__(self, check: SignalCheck) -> None:
        self.check = check
        self.n = 0                      # samples in the checked region
        self.extreme = math.nan         # min slack (always, settle) or max slack (never, eventually)
        self.at: float | None = None
        self.nan_at: float | None = None
        # settle: samples from the event on
        self.seen_event = False
        self.first_after_event: float | None = None
        self.last_bad: float | None = None
        self.settled_at: float | None = None  # first sample after the last violation

    _STATE = ("n", "extreme", "at", "nan_at", "seen_event", "first_after_event", "last_bad", "settled_at")

    def state(self) -> dict:
        """The running state (plain numbers: checkpoints of a run)."""
        return {k: getattr(self, k) for k in self._STATE}

    def restore(self, state: dict) -> None:
        for k in self._STATE:
            setattr(self, k, state[k])

    def _region(self) -> tuple[float | None, float | None]:
        c = self.check
        if c.form == "settle":
            return c.event + c.within, c.stop
        return c.start, c.stop

    def add(self, t: np.ndarray, y: np.ndarray) -> None:
        c = self.check
        s = c.condition.slack(y)
        if c.form == "settle":
            self._settle(t, s)
        a, b = self._region()
        keep = np.ones(len(t), dtype=bool)
        if a is not None:
            keep &= t >= _lo(a)
        if b is not None:
            keep &= t <= _hi(b)
        if not keep.any():
            return
        t, s = t[keep], s[keep]
        self.n += len(t)
        bad = np.isnan(s)
        if bad.any() and self.nan_at is None:
            self.nan_at = float(t[int(np.argmax(bad))])
        if bad.all():
            return
        low = c.form in ("always", "settle")
        i = int(np.nanargmin(s) if low else np.nanargmax(s))
        v = float(s[i])
        if self.at is None or (v < self.extreme if low else v > self.extreme):
            self.extreme, self.at = v, float(t[i])

    def _settle(self, t: np.ndarray, s: np.ndarray) -> None:
        c = self.check
        keep = t >= _lo(c.event)
        if c.stop is not None:
            keep &= t <= _hi(c.stop)
        if not keep.any():
            return
        t, s = t[keep], s[keep]
        if self.first_after_event is None:
            self.first_after_event = float(t[0])
        ok = s > 0 if c.condition.op in ("<", ">") else s >= 0  # NaN is not met
        if self.last_bad is not None and self.settled_at is None and ok[0]:
            self.settled_at = float(t[0])  # the violation ended a chunk
        bad = np.flatnonzero(~ok)
        if len(bad):
            k = int(bad[-1])
            self.last_bad = float(t[k])
            self.settled_at = float(t[k + 1]) if k + 1 < len(t) else None

    def verdict(self, end: float, completed: bool) -> Verdict:
        c = self.check
        f = c.factor
        stop_known = completed or (c.stop is not None and c.stop <= _hi(end))
        settling = None
        if c.form == "settle" and self.first_after_event is not None:
            settling = (0.0 if self.last_bad is None else
                        None if self.settled_at is None else self.settled_at - c.event)
        if self.nan_at is not None:
            return Verdict(False, math.nan, self.nan_at, settling, f"NaN at t = {self.nan_at:.6g} s")
        if self.n == 0 or self.at is None:
            a, b = self._region()
            span = f"[{'start' if a is None else f'{a:g}'}, {'end' if b is None else f'{b:g}'}] s"
            return Verdict(False, math.nan, None, settling, f"no sample in {span} (recorded to t = {end:.6g} s)")
        margin = -self.extreme * f if c.form == "never" else self.extreme * f
        if c.form == "never":
            passed = not c.condition.met(self.extreme)
        else:
            passed = c.condition.met(self.extreme)
        where = f"at t = {self.at:.6g} s"
        if c.form == "eventually":
            message = f"{'met' if passed else 'closest'} {where}"
        elif c.form == "never":
            message = f"{'nearest' if passed else 'met'} {where}"
        elif c.form == "always":
            message = f"{'worst' if passed else 'violated'} {where}"
        else:
            when = "never settles" if settling is None else f"settles {settling:.6g} s after {c.event:g} s"
            message = f"{when}; worst after {c.event + c.within:g} s {where}"
        if not stop_known and not (c.form == "eventually" and passed):
            return Verdict(False, margin, self.at, settling,
                           f"recorded only to t = {end:.6g} s; {message}")
        return Verdict(passed, margin, self.at, settling, message)


class RequirementSink:
    """Verdicts of ``checks`` (``{id: SignalCheck}``) over the signals ``names`` (the
    recording's columns), fed chunk by chunk."""

    def __init__(self, checks: Mapping[str, SignalCheck], names: Sequence[str]) -> None:
        self.names = tuple(names)
        self._trackers = {k: _Tracker(c) for k, c in checks.items()}
        self._end: float | None = None

    def append(self, time: np.ndarray, values: np.ndarray) -> None:
        time = np.asarray(time, dtype=float)
        if not len(time):
            return
        self._end = float(time[-1])
        signals = {n: values[:, i] for i, n in enumerate(self.names)}
        with np.errstate(all="ignore"):
            for tr in self._trackers.values():
                y = np.broadcast_to(tr.check.condition.expression.evaluate(signals, time), time.shape)
                tr.add(time, np.asarray(y, dtype=float))

    def close(self) -> None:
        pass

    def checkpoint(self) -> dict:
        """Every check's running state (checkpoints of a run)."""
        return {"end": self._end, "checks": {k: tr.state() for k, tr in self._trackers.items()}}

    def restore(self, state: dict) -> None:
        self._end = state["end"]
        for k, tr in self._trackers.items():
            tr.restore(state["checks"][k])

    def verdicts(self, completed: bool = True) -> dict[str, Verdict]:
        """Each check's :class:`Verdict`; ``completed``: the run reached its stop time."""
        end = self._end if self._end is not None else -math.inf
        return {k: tr.verdict(end, completed) for k, tr in self._trackers.items()}


def check_signals(checks: Mapping[str, SignalCheck], time: np.ndarray, values: np.ndarray,
                  names: Sequence[str], completed: bool = True) -> dict[str, Verdict]:
    """The verdicts of ``checks`` on a whole recording (one chunk of a :class:`RequirementSink`)."""
    sink = RequirementSink(checks, names)
    sink.append(time, values)
    return sink.verdicts(completed)
