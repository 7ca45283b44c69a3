"""Reducers: one number from a signal sampled at the communication points.

Each reducer takes the samples ``y`` (at least one) at times ``t`` (s) inside a metric's
time window and returns a float; :func:`reduce_symbolic` is the same on a CasADi row
(for gradients). With ``n`` samples and ``T = t[-1] - t[0]``:

============================ =====================================  ==============
reducer                      value                                  unit
============================ =====================================  ==============
``mean``                     sum(y) / n                             u
``mean_abs``                 sum(|y|) / n                           u
``mean_square``              sum(y^2) / n                           u^2
``rms``                      sqrt(sum(y^2) / n)                     u
``std``                      sqrt(mean((y - mean y)^2))             u
``max`` / ``min``            largest / smallest sample              u
``max_abs``                  max |y|                                u
``integral``                 trapezoidal integral over t            u.s
``total_variation``          sum |y[k+1] - y[k]|                    u
``total_variation_rate``     total_variation / T (0 for T = 0)      u/s
``final``                    y[-1]                                  u
============================ =====================================  ==============

``total_variation_rate`` of a torque is the paper's chattering measure (N.m/s: large for
a switching control, small for a smooth one).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["REDUCERS", "reduce", "reduce_symbolic", "reduced_unit"]

REDUCERS = ("mean", "mean_abs", "mean_square", "rms", "std", "max", "min", "max_abs",
            "integral", "total_variation", "total_variation_rate", "final")


def reduce(name: str, t: np.ndarray, y: np.ndarray) -> float:
    """Reducer ``name`` of the samples ``y`` at times ``t``."""
    y = np.asarray(y, dtype=float)
    n = len(y)
    duration = float(t[-1] - t[0]) if n > 1 else 0.0
    with np.errstate(all="ignore"):
        if name == "mean":
            return float(np.mean(y))
        if name == "mean_abs":
            return float(np.mean(np.abs(y)))
        if name == "mean_square":
            return float(np.mean(y ** 2))
        if name == "rms":
            return float(math.sqrt(np.mean(y ** 2)))
        if name == "std":
            return float(np.std(y))
        if name == "max":
            return float(np.max(y))
        if name == "min":
            return float(np.min(y))
        if name == "max_abs":
            return float(np.max(np.abs(y)))
        if name == "integral":
            return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(t))) if n > 1 else 0.0
        if name == "total_variation":
            return float(np.sum(np.abs(np.diff(y))))
        if name == "total_variation_rate":
            return float(np.sum(np.abs(np.diff(y)))) / duration if duration > 0 else 0.0
        if name == "final":
            return float(y[-1])
    raise ValueError(f"unknown reducer {name!r}; reducers are {', '.join(REDUCERS)}")


def reduce_symbolic(name: str, t: np.ndarray, y):
    """The same on a CasADi row ``y`` (1 x n); ``t`` numeric."""
    import casadi as ca

    n = y.numel()
    duration = float(t[-1] - t[0]) if n > 1 else 0.0
    if name == "mean":
        return ca.sum2(y) / n
    if name == "mean_abs":
        return ca.sum2(ca.fabs(y)) / n
    if name == "mean_square":
        return ca.sumsqr(y) / n
    if name == "rms":
        return ca.sqrt(ca.sumsqr(y) / n)
    if name == "std":
        return ca.sqrt(ca.sumsqr(y - ca.sum2(y) / n) / n)
    if name == "max":
        return ca.mmax(y)
    if name == "min":
        return ca.mmin(y)
    if name == "max_abs":
        return ca.mmax(ca.fabs(y))
    if name == "integral":
        return ca.sum2(0.5 * (y[:, 1:] + y[:, :-1]) * ca.DM(np.diff(t)).T) if n > 1 else ca.MX(0)
    if name in ("total_variation", "total_variation_rate"):
        tv = ca.sum2(ca.fabs(y[:, 1:] - y[:, :-1])) if n > 1 else ca.MX(0)
        if name == "total_variation":
            return tv
        return tv / duration if duration > 0 else ca.MX(0)
    if name == "final":
        return y[:, n - 1]
    raise ValueError(f"unknown reducer {name!r}; reducers are {', '.join(REDUCERS)}")


def reduced_unit(name: str, unit: str) -> str:
    """The unit of reducer ``name`` applied to a signal in ``unit``."""
    if not unit:
        return {"integral": "s", "total_variation_rate": "1/s"}.get(name, "")
    if name == "mean_square":
        return f"{unit}^2"
    if name == "integral":
        return f"{unit}.s"
    if name == "total_variation_rate":
        return f"{unit}/s"
    return unit
