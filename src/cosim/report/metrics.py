"""Tracking metrics of a run, per joint and for the task-space path.

Per joint, with e = q_ref - q (eq. 12 of the paper) sampled at every communication
point t_0..t_n (n + 1 samples):

* ``e``: mean error, mean(e) in rad (signed, as the paper's Tables III/IV, which print
  negative values);
* ``mean_abs_e``: mean(|e|) in rad;
* ``mse``: mean(e^2) in rad^2;
* ``max_abs_e``: max |e| in rad;
* ``rms_tau``: sqrt(mean(tau^2)) in N.m;
* ``chattering``: total variation of tau per second, sum |tau_k+1 - tau_k| / (t_n - t_0)
  in N.m/s (large for a switching control signal, small for a smooth one).

Path: ``rms_path_error`` sqrt(mean((x - x_ref)^2 + (y - y_ref)^2)) and ``max_path_error``
in m. A run that stopped early is scored on what it recorded and marked incomplete.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from types import MappingProxyType
from typing import Any, Mapping, Sequence

import numpy as np

from cosim.master import Recording
from cosim.scenario.schema import MetricsSpec

__all__ = ["JOINT_METRICS", "PATH_METRICS", "joint_metrics", "path_metrics", "run_metrics", "metric_row",
           "metrics_document", "write_metrics", "flatten"]

JOINT_METRICS = ("e", "mean_abs_e", "mse", "max_abs_e", "rms_tau", "chattering")
PATH_METRICS = ("rms_path_error", "max_path_error")


def joint_metrics(time: np.ndarray, q: np.ndarray, q_ref: np.ndarray, tau: np.ndarray) -> dict[str, float]:
    """The joint metrics of the module docstring."""
    e = q_ref - q
    duration = float(time[-1] - time[0]) if len(time) > 1 else 0.0
    tv = float(np.sum(np.abs(np.diff(tau))))
    return {
        "e": float(np.mean(e)),
        "mean_abs_e": float(np.mean(np.abs(e))),
        "mse": float(np.mean(e**2)),
        "max_abs_e": float(np.max(np.abs(e))),
        "rms_tau": float(math.sqrt(np.mean(tau**2))),
        "chattering": tv / duration if duration > 0 else 0.0,
    }


def path_metrics(x, y, x_ref, y_ref) -> dict[str, float]:
    d2 = (x - x_ref) ** 2 + (y - y_ref) ** 2
    return {
        "rms_path_error": float(math.sqrt(np.mean(d2))),
        "max_path_error": float(math.sqrt(np.max(d2))),
    }


def metric_row(spec: MetricsSpec, recording: Recording) -> dict[str, float]:
    """Every metric of ``recording`` by its flat name (as :func:`flatten` names them)."""
    doc = {"variants": {"run": run_metrics(recording, spec)}}
    return {k: v for (_, k), v in flatten(doc).items()}


def run_metrics(recording: Recording, spec: MetricsSpec) -> dict[str, Any]:
    """``{"joints": {name: {...}}, "path": {...}}`` for one recording."""
    col = recording.column
    out: dict[str, Any] = {"joints": {}}
    for j in spec.joints:
        out["joints"][j.name] = joint_metrics(
            recording.time, col(str(j.position)), col(str(j.reference)), col(str(j.torque))
        )
    if spec.path is not None:
        p = spec.path
        out["path"] = path_metrics(col(str(p.x)), col(str(p.y)), col(str(p.x_ref)), col(str(p.y_ref)))
    return out


# Read-only: each document gets its own copy.
_UNITS = MappingProxyType({
    "e": "rad", "mean_abs_e": "rad", "mse": "rad^2", "max_abs_e": "rad",
    "rms_tau": "N.m", "chattering": "N.m/s", "rms_path_error": "m", "max_path_error": "m",
})


def metrics_document(scenario_name: str, runs: Sequence, spec: MetricsSpec) -> dict[str, Any]:
    """The metrics JSON of a scenario run: per variant label, completeness, metrics."""
    variants = {}
    for r in runs:
        rec = r.recording
        entry = {
            "label": r.label,
            "completed": rec.completed,
            "end_time": float(rec.time[-1]),
        }
        if rec.failure is not None:
            entry["failure"] = str(rec.failure)
        entry.update(run_metrics(rec, spec))
        variants[r.name] = entry
    return {"scenario": scenario_name, "units": dict(_UNITS), "variants": variants}


def write_metrics(document: Mapping[str, Any], path: str | Path) -> Path:
    """JSON with repr-exact floats in a fixed key order (deterministic bytes)."""
    path = Path(path)
    path.write_text(json.dumps(document, indent=2) + "\n", encoding="utf-8")
    return path


def flatten(document: Mapping[str, Any]) -> dict[tuple[str, str], float]:
    """``{(variant, "A.mse" or "path.rms_path_error"): value}`` of a metrics document."""
    out: dict[tuple[str, str], float] = {}
    for vname, v in document.get("variants", {}).items():
        for jname, metrics in v.get("joints", {}).items():
            for m, value in metrics.items():
                out[(vname, f"{jname}.{m}")] = value
        for m, value in v.get("path", {}).items():
            out[(vname, f"path.{m}")] = value
    return out
