"""Running a sweep on Dask distributed: batches of runs as tasks, results as they come.

:func:`run_sweep` draws the design (:mod:`cosim.sweep.design`), drops the runs already
in the results folder, cuts the rest into tasks (``batch`` runs of one variant each,
fixed before anything runs) and submits them to a Dask cluster: a ``LocalCluster`` of
``workers`` processes with one thread each, or the scheduler at ``scheduler``
(``tcp://HOST:PORT``; its workers need this package installed and the scenario's FMU
paths readable). Results are added to the :class:`~cosim.sweep.results.ResultsStore` as
each task finishes and written every ``flush_every`` seconds and at the end (also on
Ctrl-C).

Ctrl-C: the local cluster's processes are started ignoring SIGINT (a terminal sends it to
the whole process group; only this process stops), the results so far are written and
:class:`SweepInterrupted` says how many of the design's runs are saved; a rerun skips them.

Failures: a failed run is a failed row (see :mod:`cosim.sweep.tasks`) and the sweep goes
on. A task whose worker dies is retried once on another worker (the local cluster's
scheduler is started with ``allowed-failures = 1``; a task that raises is resubmitted
once, ``retries=1``); after that its runs are failed rows whose message starts with
:data:`~cosim.sweep.results.LOST`, tried again by the next rerun.
"""

from __future__ import annotations

import logging
import signal
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Sequence

from cosim.scenario.metrics_section import check_metric_units
from cosim.scenario.schema import Scenario
from cosim.sweep.design import Run, design, sweep_variants
from cosim.sweep.results import LOST, ResultsStore
from cosim.sweep.spec import SweepSpec
from cosim.sweep.summary import signal_units
from cosim.sweep.tasks import FAILED, RunResult, run_task, uses_fused

__all__ = ["SweepRun", "SweepInterrupted", "run_sweep", "tasks_of", "metric_names", "DEFAULT_WORKERS"]

DEFAULT_WORKERS = 2
#: runs per task on the fused engine (one run_batch call) and on the others
FUSED_BATCH, OTHER_BATCH = 25, 2


@dataclass(frozen=True)
class SweepRun:
    """What :func:`run_sweep` did: the design, the store, how many ran now."""

    runs: tuple[Run, ...]
    store: ResultsStore
    executed: int
    skipped: int
    wall_time: float


def metric_names(scenario: Scenario) -> tuple[str, ...]:
    """The metric columns: the scenario's metrics, in definition order (the keys of
    :func:`~cosim.report.metrics.metric_row`)."""
    return scenario.metrics.names()


def tasks_of(runs: Sequence[Run], fused: dict[str, bool], batch: int | None = None) -> list[list[Run]]:
    """``runs`` cut into tasks: consecutive runs of one variant, ``batch`` at most."""
    out: list[list[Run]] = []
    for r in runs:
        size = batch or (FUSED_BATCH if fused[r.variant] else OTHER_BATCH)
        if out and out[-1][0].variant == r.variant and len(out[-1]) < size:
            out[-1].append(r)
        else:
            out.append([r])
    return out


class SweepInterrupted(KeyboardInterrupt):
    """Ctrl-C during a sweep: ``saved`` of the design's ``total`` runs have results in
    ``folder`` (a rerun skips them)."""

    def __init__(self, saved: int, total: int, folder: Path) -> None:
        super().__init__(f"interrupted: {saved} of {total} runs saved in {folder}/")
        self.saved, self.total, self.folder = saved, total, folder


def _client(scheduler: str | None, workers: int):
    import dask
    from distributed import Client, LocalCluster

    if scheduler:
        return Client(scheduler, timeout="30s"), None
    # a task whose worker dies is rescheduled once, then fails with KilledWorker
    main = threading.current_thread() is threading.main_thread()
    # the worker processes inherit an ignored SIGINT: Ctrl-C reaches this process alone
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN) if main else None
    try:
        with dask.config.set({"distributed.scheduler.allowed-failures": 1}):
            # no dashboard; the scheduler's HTTP server (health checks) on a free port, so
            # that two sweeps at once do not warn "Port 8787 is already in use"
            cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                   dashboard_address=None, silence_logs=logging.ERROR,
                                   scheduler_kwargs={"dashboard_address": ":0"})
    finally:
        if main:
            signal.signal(signal.SIGINT, previous)
    return Client(cluster), cluster


def run_sweep(scenario: Scenario, spec: SweepSpec, out: Path, *, scheduler: str | None = None,
              workers: int = DEFAULT_WORKERS, batch: int | None = None, flush_every: float = 2.0,
              progress: Callable[[int, int, int], None] | None = None,
              task: Callable = run_task) -> SweepRun:
    """Run the sweep into ``out`` (see the module docstring). ``progress(done, failed,
    total)`` is called as results arrive; ``task`` is the worker function (a test may
    wrap :func:`~cosim.sweep.tasks.run_task`)."""
    t0 = time.perf_counter()
    runs = tuple(design(scenario, spec))
    variants = sweep_variants(scenario, spec)
    check_metric_units(scenario.metrics, signal_units(scenario))  # the report's units, refused before any run
    store = ResultsStore(out, [p.name for p in spec.parameters], metric_names(scenario),
                         [b.name for b in spec.bands], variants)
    done = store.done()
    todo = [r for r in runs if r.run_id not in done]
    skipped = len(runs) - len(todo)
    n_failed = sum(1 for r in runs if r.run_id in done and store.rows[r.run_id]["status"] == FAILED)
    if progress is not None:
        progress(skipped, n_failed, len(runs))
    if not todo:
        return SweepRun(runs, store, 0, skipped, time.perf_counter() - t0)
    fused = {v: uses_fused(scenario, v) for v in variants}
    groups = tasks_of(todo, fused, batch)
    finished = skipped
    client, cluster = _client(scheduler, workers)
    interrupted = False
    try:
        from distributed import as_completed

        futures = {}
        for i, group in enumerate(groups):
            f = client.submit(task, scenario, spec.fingerprint, group[0].variant, group, spec.bands,
                              fused[group[0].variant], retries=1, pure=False, key=f"sweep-{i}-{group[0].run_id}")
            futures[f] = group
        last = time.perf_counter()
        for f in as_completed(list(futures)):
            group = futures.pop(f)
            try:
                results: list[RunResult] = f.result()
            except Exception as exc:  # the task failed twice, or its worker died twice
                why = f"{LOST} (twice): {type(exc).__name__}: {exc}".replace("\n", " ")
                results = [RunResult(r.run_id, FAILED, why) for r in group]
            f.release()
            for r, res in zip(group, results):
                store.add(r, res)
                n_failed += res.status == FAILED
            finished += len(group)
            if progress is not None:
                progress(finished, n_failed, len(runs))
            if time.perf_counter() - last >= flush_every:
                store.flush()
                last = time.perf_counter()
    except KeyboardInterrupt:
        interrupted = True
    finally:
        try:
            store.flush()  # whole even if a Ctrl-C comes now (it is raised after the files)
        except KeyboardInterrupt:
            interrupted = True
        _close(client, cluster, quiet=interrupted)
    if interrupted:
        raise SweepInterrupted(len(store.done() & {r.run_id for r in runs}), len(runs), store.folder)
    return SweepRun(runs, store, len(todo), skipped, time.perf_counter() - t0)


def _close(client, cluster, quiet: bool) -> None:
    """Close the client and the local cluster; after Ctrl-C with Dask's logging silenced
    (the tasks cancelled mid-run are no errors to report)."""
    if quiet:
        logging.getLogger("distributed").setLevel(logging.CRITICAL)
    try:
        client.close()
        if cluster is not None:
            cluster.close()
    except Exception:
        if not quiet:
            raise
