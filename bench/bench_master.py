"""Wall time of the master: the project scenarios with the FMU and in-process backends.

    python bench/bench_master.py [--stop-time T]

Prints, per scenario and backend, the assembly time (component construction, FMU build
check), the stepping time and the cost per communication step for every variant.
"""

from __future__ import annotations

import argparse
import dataclasses
import time
from pathlib import Path

from cosim.master import simulate
from cosim.scenario import assemble, have_c_compiler, load_scenario

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--stop-time", type=float, default=None)
    args = ap.parse_args()
    backends = ["inprocess"] + (["fmu"] if have_c_compiler() else [])
    print(f"{'scenario':10} {'backend':9} {'variant':9} {'assemble s':>10} {'step s':>8} {'us/step':>8}")
    for name in ("nominal", "uncertain"):
        base = load_scenario(ROOT / "scenarios" / f"{name}.yaml")
        if args.stop_time:
            base = dataclasses.replace(base, stop_time=args.stop_time)
        for backend in backends:
            s = dataclasses.replace(base, backend=backend)
            total = 0.0
            for v in s.comparison():
                t0 = time.perf_counter()
                a = assemble(s, v)
                t1 = time.perf_counter()
                rec = simulate(a.units, a.schedule, a.experiment, a.start_values, a.initial_links)
                t2 = time.perf_counter()
                n = a.experiment.n_steps
                total += t2 - t0
                assert rec.completed, rec.failure
                print(f"{name:10} {backend:9} {v.name:9} {t1 - t0:10.2f} {t2 - t1:8.2f} {1e6 * (t2 - t1) / n:8.1f}")
            print(f"{name:10} {backend:9} {'total':9} {total:10.2f}")


if __name__ == "__main__":
    main()
