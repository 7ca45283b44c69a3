"""What a worker does: run a batch of runs of one variant and score them.

:func:`run_task` is the unit of work shipped to Dask workers. It returns one
:class:`RunResult` per run (status, message, metrics, the band series), never the
recordings, so what travels back and what the driver keeps is small and does not grow
with the run length beyond the band series (:data:`BAND_POINTS` points each).

* Fused engine (every unit a CasADi component): the whole batch is one
  :meth:`~cosim.scenario.batch.FusedVariant.run_batch` call; the fused system is built
  once per worker process and variant (:func:`_fused`). Should the batch raise (a run
  whose initialisation fails raises for the whole batch), its runs are redone one by
  one so that only the bad ones fail.
* Other engines: :func:`~cosim.scenario.run_variant` per run with the run's values as
  overrides (:func:`~cosim.scenario.overrides.with_values`: the values as drawn, checked
  and placed as ``cosim run --set`` does).

Either way a value is checked by the one rule (:func:`~cosim.master.unit.typed_value`)
and a refused one fails its run with the same message (``sweep run ID: NAME=VALUE: ...``).

A run whose recording has a failure (the arm leaves its workspace, a non-finite state)
or which raises is a failed row carrying the message; its metrics are NaN.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from cosim.master.recording import Recording
from cosim.report.metrics import metric_row
from cosim.scenario.schema import Scenario
from cosim.sweep.design import Run
from cosim.sweep.spec import Band

__all__ = ["RunResult", "run_task", "uses_fused", "band_stride", "BAND_POINTS", "OK", "FAILED"]

OK, FAILED = "ok", "failed"
#: samples kept of each band series (every k-th communication point)
BAND_POINTS = 500


@dataclass(frozen=True)
class RunResult:
    run_id: str
    status: str
    message: str = ""
    end_time: float = math.nan  # s, the last recorded point
    metrics: dict[str, float] = field(default_factory=dict)
    bands: dict[str, np.ndarray] = field(default_factory=dict)  # float32, every stride-th point


def band_stride(n_points: int) -> int:
    """Keep every k-th of ``n_points`` samples so that at most :data:`BAND_POINTS` + 1 remain."""
    return max(1, math.ceil((n_points - 1) / BAND_POINTS))


def uses_fused(scenario: Scenario, variant: str) -> bool:
    from cosim.scenario.assembly import choose_scenario_engine

    return choose_scenario_engine(scenario, scenario.variant(variant)).name == "fused"


def _result(run: Run, rec: Recording, scenario: Scenario, bands: Sequence[Band]) -> RunResult:
    end = float(rec.time[-1])
    if rec.failure is not None:
        return RunResult(run.run_id, FAILED, str(rec.failure), end)
    metrics = metric_row(scenario.metrics, rec)
    signals = {name: rec.values[:, i] for i, name in enumerate(rec.names)}
    k = band_stride(len(rec.time))
    series = {b.name: b.expression.evaluate(signals, rec.time)[::k].astype(np.float32) for b in bands}
    return RunResult(run.run_id, OK, "", end, metrics, series)


def _failed(run: Run, exc: BaseException) -> RunResult:
    return RunResult(run.run_id, FAILED, f"{type(exc).__name__}: {exc}".replace("\n", " "))


def _source(runs: Sequence[Run]) -> str:
    """Where a run's values come from, for messages: ``sweep run ID``."""
    return f"sweep run {runs[0].run_id}" if len(runs) == 1 else f"sweep runs {runs[0].run_id}.."


_FUSED: dict[tuple[str, str], object] = {}  # (scenario fingerprint, variant) -> FusedVariant


def _fused(scenario: Scenario, variant: str, key: str):
    from cosim.scenario.batch import fused_variant

    fv = _FUSED.get((key, variant))
    if fv is None:
        fv = _FUSED[(key, variant)] = fused_variant(scenario, variant)
    return fv


def run_task(scenario: Scenario, key: str, variant: str, runs: Sequence[Run],
             bands: Sequence[Band] = (), fused: bool = True) -> list[RunResult]:
    """Run ``runs`` (all of ``variant``) and score them; ``key`` identifies the scenario
    (its fingerprint) for the per-process cache of fused systems."""
    if fused:
        fv = _fused(scenario, variant, key)

        def batch(rs):
            recs = fv.run_batch([r.settings() for r in rs], source=_source(rs))
            return [_result(r, rec, scenario, bands) for r, rec in zip(rs, recs)]

        try:
            return batch(runs)
        except Exception as exc:
            if len(runs) == 1:
                return [_failed(runs[0], exc)]
        out = []
        for r in runs:
            try:
                out += batch([r])
            except Exception as exc:
                out.append(_failed(r, exc))
        return out
    from cosim.scenario import run_variant
    from cosim.scenario.overrides import with_values

    out = []
    for r in runs:
        try:
            sc = with_values(scenario, r.values, _source([r]))
            out.append(_result(r, run_variant(sc, sc.variant(variant)).recording, sc, bands))
        except Exception as exc:
            out.append(_failed(r, exc))
    return out

