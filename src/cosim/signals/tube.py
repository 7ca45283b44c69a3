"""The tolerance tube around a baseline signal: absolute + relative, widened in time.

A run point ``(t, y)`` passes when some point of the baseline within ``[t - dt, t + dt]``
is within ``abs + rel |b|`` of ``y`` (as Simulink Test's lead/lag tolerance and FMPy's
``validate_signal`` band). The baseline is piecewise linear between its samples, so over
the window its values span ``[min b, max b]``: the window's samples plus the baseline
interpolated at ``t - dt`` and ``t + dt``. With ``0 <= rel < 1`` both ``b - abs - rel|b|``
and ``b + abs + rel|b|`` increase with ``b``, so the tube is

    lower(t) = min b - abs - rel |min b|,   upper(t) = max b + abs + rel |max b|

and ``y`` passes when ``lower <= y <= upper``. The running min/max over windows of any
length come from a sparse table (``O(n log n)`` numpy, no Python loop over points).
The excursion of a point is how far it lies outside the tube (0 inside).

:data:`UNIT_TOLERANCES` is the one table of defaults per unit (``rad``, ``N.m``, ``V``,
...), read by ``cosim regress`` and ``cosim compare``; :func:`default_tolerance` picks
from it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Mapping

import numpy as np

from cosim.errors import CosimError

__all__ = ["Tolerance", "TubeError", "TubeResult", "UNIT_TOLERANCES", "default_tolerance", "tube_bounds",
           "check_tube"]


class TubeError(CosimError, ValueError):
    """A tolerance or signal the tube cannot be built from (the message names it)."""


@dataclass(frozen=True)
class Tolerance:
    """``abs`` (in the signal's unit), ``rel`` (fraction of |baseline|, below 1) and
    ``time`` (s, the lead/lag allowed)."""

    abs: float = 0.0
    rel: float = 0.0
    time: float = 0.0

    def __post_init__(self) -> None:
        for key in ("abs", "rel", "time"):
            v = getattr(self, key)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v < 0:
                raise TubeError(f"tolerance {key}: expected a finite number >= 0, got {v!r}")
        if not self.rel < 1:
            raise TubeError(f"tolerance rel: expected a fraction below 1, got {self.rel!r}")

    def replace(self, **changes) -> "Tolerance":
        """This tolerance with some of ``abs``, ``rel``, ``time`` replaced (None: kept)."""
        values = {"abs": self.abs, "rel": self.rel, "time": self.time}
        values.update({k: float(v) for k, v in changes.items() if v is not None})
        return Tolerance(**values)


# Defaults per unit: absolute tolerances of about a micro-unit (a tracking error is
# milliradians: a relative tolerance on an absolute angle would hide it, so rel is only
# 1e-6, for large values) and one 1 ms step of lead/lag, so libm and compiler differences
# between machines pass while a 10 ms lag or a sign flip does not. Other units take "".
UNIT_TOLERANCES: Mapping[str, Tolerance] = MappingProxyType({
    "": Tolerance(abs=1e-9, rel=1e-6, time=0.001),
    "rad": Tolerance(abs=1e-6, rel=1e-6, time=0.001),
    "rad/s": Tolerance(abs=1e-5, rel=1e-6, time=0.001),
    "rad/s2": Tolerance(abs=1e-4, rel=1e-6, time=0.001),
    "m": Tolerance(abs=1e-7, rel=1e-6, time=0.001),
    "N.m": Tolerance(abs=1e-5, rel=1e-6, time=0.001),
    "V": Tolerance(abs=1e-5, rel=1e-6, time=0.001),
    "A": Tolerance(abs=1e-6, rel=1e-6, time=0.001),
    "s": Tolerance(abs=1e-9, rel=1e-9, time=0.0),
})


def default_tolerance(unit: str) -> Tolerance:
    """The tolerance of a signal in ``unit`` (:data:`UNIT_TOLERANCES`; ``""`` for others)."""
    return UNIT_TOLERANCES.get(unit, UNIT_TOLERANCES[""])


def _sparse(values: np.ndarray, op) -> list[np.ndarray]:
    levels = [values]
    span = 1
    while 2 * span <= len(values):
        prev = levels[-1]
        levels.append(op(prev[:-span], prev[span:]))
        span *= 2
    return levels


def _range_query(levels: list[np.ndarray], lo: np.ndarray, hi: np.ndarray, op, empty: float) -> np.ndarray:
    """op over values[lo..hi] (inclusive) per query; ``empty`` where lo > hi."""
    out = np.full(lo.shape, empty)
    ok = lo <= hi
    if not ok.any():
        return out
    a, b = lo[ok], hi[ok]
    k = np.floor(np.log2(b - a + 1)).astype(int)
    first = np.empty(a.shape)
    second = np.empty(a.shape)
    for level in np.unique(k):  # at most log2(n) groups, each vectorised
        sel = k == level
        table = levels[level]
        first[sel] = table[a[sel]]
        second[sel] = table[b[sel] - (1 << level) + 1]
    out[ok] = op(first, second)
    return out


def tube_bounds(base_time: np.ndarray, base_values: np.ndarray, times: np.ndarray,
                tol: Tolerance) -> tuple[np.ndarray, np.ndarray]:
    """(lower, upper) of the tube at ``times`` around the baseline (see the module
    docstring); ``times`` outside the baseline's range see its first/last value held."""
    bt = np.asarray(base_time, dtype=float)
    bv = np.asarray(base_values, dtype=float)
    t = np.asarray(times, dtype=float)
    left, right = np.interp(t - tol.time, bt, bv), np.interp(t + tol.time, bt, bv)
    lo_b, hi_b = np.minimum(left, right), np.maximum(left, right)
    if tol.time > 0 and len(bt) > 1:
        lo = np.searchsorted(bt, t - tol.time, side="left")
        hi = np.searchsorted(bt, t + tol.time, side="right") - 1
        lo_b = np.fmin(lo_b, _range_query(_sparse(bv, np.fmin), lo, hi, np.fmin, np.inf))
        hi_b = np.fmax(hi_b, _range_query(_sparse(bv, np.fmax), lo, hi, np.fmax, -np.inf))
    return lo_b - tol.abs - tol.rel * np.abs(lo_b), hi_b + tol.abs + tol.rel * np.abs(hi_b)


@dataclass(frozen=True)
class TubeResult:
    """One signal checked: the verdict, the first time out of the tube, the largest
    excursion (how far outside) and when, the largest plain difference from the baseline
    at the same time, and the arrays behind them (for figures)."""

    name: str
    passed: bool
    tolerance: Tolerance
    points: int
    first_failure: float | None     # s; None when it passed
    max_excursion: float            # 0 when it passed
    at: float | None                # s, where the excursion is largest (None when passed)
    max_error: float                # max |run - baseline(t)|, no tolerance applied
    max_error_at: float | None
    time: np.ndarray = field(repr=False, compare=False, default=None)
    run: np.ndarray = field(repr=False, compare=False, default=None)
    baseline: np.ndarray = field(repr=False, compare=False, default=None)
    lower: np.ndarray = field(repr=False, compare=False, default=None)
    upper: np.ndarray = field(repr=False, compare=False, default=None)

    def message(self, where: str = "") -> str:
        """One line: ``where / name: ...`` (empty text when it passed)."""
        if self.passed:
            return ""
        head = f"{where} / {self.name}" if where else self.name
        tol = self.tolerance
        return (f"{head}: out of tolerance from t={self.first_failure:.6g} s; largest excursion "
                f"{self.max_excursion:.3g} at t={self.at:.6g} s (tolerance abs {tol.abs:g}, rel {tol.rel:g}, "
                f"time {tol.time:g} s)")


def check_tube(name: str, times, run_values, base_time, base_values, tol: Tolerance) -> TubeResult:
    """``run_values`` at ``times`` against the tube of the baseline (``base_time``,
    ``base_values``, strictly increasing times). A NaN in the run passes only where the
    baseline is NaN too; NaNs of the baseline are left out of it otherwise."""
    t = np.asarray(times, dtype=float)
    y = np.asarray(run_values, dtype=float)
    bt = np.asarray(base_time, dtype=float)
    bv = np.asarray(base_values, dtype=float)
    if t.shape != y.shape or bt.shape != bv.shape:
        raise TubeError(f"{name}: times and values differ in length")
    if len(bt) == 0 or len(t) == 0:
        raise TubeError(f"{name}: no samples to compare")
    finite = np.isfinite(bv)
    b_nan_at = np.isnan(np.interp(t, bt, np.where(finite, 0.0, np.nan))) if not finite.all() else np.zeros(len(t), bool)
    if not finite.any():
        raise TubeError(f"{name}: the baseline has no finite value")
    lower, upper = tube_bounds(bt[finite], bv[finite], t, tol)
    b_at = np.interp(t, bt[finite], bv[finite])
    with np.errstate(invalid="ignore"):
        excursion = np.maximum(np.maximum(lower - y, y - upper), 0.0)
    excursion = np.where(np.isnan(y), np.where(b_nan_at, 0.0, np.inf), excursion)
    bad = np.flatnonzero(excursion > 0)
    err = np.where(np.isnan(y), np.where(b_nan_at, 0.0, np.inf), np.abs(y - b_at))
    je = int(np.argmax(err))
    arrays = dict(time=t, run=y, baseline=b_at, lower=lower, upper=upper)
    if bad.size == 0:
        return TubeResult(name, True, tol, len(t), None, 0.0, None, float(err[je]), float(t[je]), **arrays)
    j = int(np.argmax(excursion))
    return TubeResult(name, False, tol, len(t), float(t[bad[0]]), float(excursion[j]), float(t[j]),
                      float(err[je]), float(t[je]), **arrays)
