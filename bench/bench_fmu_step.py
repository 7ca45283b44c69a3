"""Benchmark: build time of the plant FMU and its cost per fmi2DoStep at h = 1 ms, timed
from a C loop (bench/fmu_step_loop.c, no Python in the loop).

    python bench/bench_fmu_step.py [--builds 3] [--steps 10000] [--repeats 7]

Reports the median over repeats. The plant runs with its default parameters except
g = 0 (horizontal robot: under gravity and no control it reaches a singular pose after
about 3 s), zero torques, and tau1 = 0.01 N m in the set+step+get round.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

import fmpy
from fmpy import extract, read_model_description

from cosim.components import load
from cosim.build import build_fmu

HERE = Path(__file__).resolve().parent


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--builds", type=int, default=3)
    ap.add_argument("--steps", type=int, default=10000)
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--h", type=float, default=1e-3)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        t0 = time.perf_counter()
        component = load("fivebar")
        load_s = time.perf_counter() - t0
        builds = []
        for _ in range(args.builds):
            t0 = time.perf_counter()
            path = build_fmu(component, tmp, force=True)
            builds.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        build_fmu(component, tmp)
        uptodate_s = time.perf_counter() - t0
        folder = extract(str(path), str(tmp / "unzipped"))
        md = read_model_description(folder)
        vr = {v.name: v.valueReference for v in md.modelVariables}
        exe = tmp / "fmu_step_loop"
        headers = Path(fmpy.__file__).parent / "c-code"
        subprocess.run(["cc", "-O2", "-std=c99", f"-I{headers}", str(HERE / "fmu_step_loop.c"),
                        "-o", str(exe), "-ldl"], check=True)
        out = subprocess.run(
            [str(exe), f"{folder}/binaries/{fmpy.platform}/fivebar.so", md.guid, repr(args.h),
             str(args.steps), str(args.repeats), str(vr["tau1"]), str(vr["x"]), str(vr["g"]), "0"],
            check=True, capture_output=True, text=True).stdout
    step = [float(line.split()[1]) for line in out.splitlines()]
    rnd = [float(line.split()[3]) for line in out.splitlines()]
    print(f"plant component construction: {load_s:.2f} s")
    print(f"plant FMU build (generate + compile + zip), median of {args.builds}: "
          f"{statistics.median(builds):.2f} s (min {min(builds):.2f}, max {max(builds):.2f})")
    print(f"up-to-date check (no compile): {uptodate_s:.3f} s")
    print(f"fmi2DoStep at h = {args.h:g} s, median of {args.repeats} x {args.steps}: "
          f"{statistics.median(step) / 1000:.3f} us")
    print(f"fmi2SetReal + fmi2DoStep + fmi2GetReal(x): {statistics.median(rnd) / 1000:.3f} us")


if __name__ == "__main__":
    main()
