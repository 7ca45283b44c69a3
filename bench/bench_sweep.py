"""Wall time of the Monte Carlo sweep (scenarios/montecarlo.yaml: 4 controllers x 250
plants, 10 s at 1 ms each) with 1 and 2 local Dask workers.

    python bench/bench_sweep.py [--samples 250] [--workers 1 2] [--repeats 1]

Each configuration runs into a fresh folder (nothing skipped), the cluster start
included in the wall time; the report (table, figures) is not. Prints per configuration
the wall time, runs per second, the scaling efficiency against one worker
(t_1 / (n t_n)), the peak resident memory of each worker (``ru_maxrss`` read in the
worker through ``client.run``) and of the driver, then the per-run memory check: the
workers' peak with a quarter of the samples against the full count (flat when the
sweep's memory does not grow with the number of runs).
"""

from __future__ import annotations

import argparse
import resource
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

from cosim.sweep import load_sweep, run_sweep  # noqa: E402


def _peak_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # Linux: kB


def sweep_once(samples: int, workers: int) -> dict:
    """One sweep on a fresh LocalCluster like run_sweep's own (started here so that the
    workers' peak memory can be read before they stop)."""
    import logging

    from distributed import Client, LocalCluster

    scenario, spec = load_sweep(ROOT / "scenarios" / "montecarlo.yaml", samples)
    with tempfile.TemporaryDirectory() as out:
        t0 = time.perf_counter()
        with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                          dashboard_address=None, silence_logs=logging.ERROR) as cluster, \
                Client(cluster) as client:
            res = run_sweep(scenario, spec, Path(out), scheduler=cluster.scheduler_address)
            wall = time.perf_counter() - t0
            peaks = list(client.run(_peak_mb).values())
        failed = sum(r["status"] != "ok" for r in res.store.rows.values())
    return {"runs": res.executed, "wall": wall, "failed": failed, "worker_peak_mb": peaks}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--samples", type=int, default=250)
    ap.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--repeats", type=int, default=1)
    args = ap.parse_args()
    rows = {}
    for w in args.workers:
        runs = [sweep_once(args.samples, w) for _ in range(args.repeats)]
        rows[w] = {"wall": statistics.median(r["wall"] for r in runs), "runs": runs[0]["runs"],
                   "failed": runs[0]["failed"], "peak": max(max(r["worker_peak_mb"] or [0]) for r in runs)}
    t1 = rows[min(rows)]["wall"] * min(rows)
    print(f"montecarlo.yaml, {args.samples} samples x 4 controllers, 10 s at 1 ms each "
          f"(median of {args.repeats}; cluster start included)")
    print("| workers | runs | failed | wall (s) | runs/s | efficiency | worker peak RSS (MB) |")
    print("|---|---|---|---|---|---|---|")
    for w, r in rows.items():
        print(f"| {w} | {r['runs']} | {r['failed']} | {r['wall']:.1f} | {r['runs'] / r['wall']:.1f} | "
              f"{t1 / (w * r['wall']):.2f} | {r['peak']:.0f} |")
    w = max(rows)
    small = sweep_once(max(1, args.samples // 4), w)
    print(f"memory: worker peak {max(small['worker_peak_mb'] or [0]):.0f} MB with {small['runs']} runs "
          f"against {rows[w]['peak']:.0f} MB with {rows[w]['runs']} runs ({w} workers); "
          f"driver peak {_peak_mb():.0f} MB")


if __name__ == "__main__":
    main()
