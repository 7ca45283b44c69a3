"""Cost per communication step of the uncertain cmac_sd loop on every engine, against
libcosim, the raw ctypes floor and the units' own step costs measured from C.

    python bench/bench_engines.py [--stop-time 10] [--repeats 5] [--batch 100]

Rows (medians of interleaved repeats, h = 1 ms, four units):

* ours: python loop (FMU backend, in-process backend), the c engine, the fused engine
  (compiled C, CasADi VM); per step from the progress callbacks, so loading, building
  and initialisation are not counted (they are in the wall time below);
* libcosim and the raw ctypes loop of ``bench_masters.py``;
* ``sum of units from C``: each FMU's fmi2DoStep timed from a C loop
  (``fmu_step_loop.c``; the plant with g = 0 and zero torque, the others with their
  default inputs), added up: what any master must pay for the units themselves.

Then a fused batch of ``--batch`` runs (controller.zeta1 spread over +-20 %) against one
run, per run, and the wall time of ``cosim run scenarios/uncertain.yaml`` with figures
once the build caches are warm (a fresh process each time).
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import fmpy
import numpy as np
from fmpy import extract, read_model_description

from bench_masters import VARIANT, _System, run_libcosim, run_raw_loop
from cosim.scenario import assemble, load_scenario
from cosim.scenario.batch import fused_variant

ROOT = Path(__file__).resolve().parents[1]
HERE = Path(__file__).resolve().parent


def _scenario(stop_time, engine, backend):
    s = load_scenario(ROOT / "scenarios" / "uncertain.yaml")
    s = dataclasses.replace(s, stop_time=stop_time, engine=engine, backend=backend)
    return s, s.variant(VARIANT)


def run_engine(stop_time: float, engine: str, backend: str = "auto", vm: bool = False) -> dict:
    s, v = _scenario(stop_time, engine, backend)
    a = assemble(s, v)
    if vm:  # the fused engine without a compiler: the same functions in CasADi's VM
        import cosim.toolchain as build

        real = build.find_c_compiler
        build.find_c_compiler = lambda: None
    marks: list[tuple[int, float]] = []
    try:
        rec = a.simulate(lambda k, n: marks.append((k, time.perf_counter())))
    finally:
        if vm:
            build.find_c_compiler = real
    assert rec.completed, rec.failure
    (k0, m0), (k1, m1) = marks[0], marks[-1]
    return {"steps": (m1 - m0) / (k1 - k0) * a.experiment.n_steps, "n": a.experiment.n_steps,
            "engine": rec.engine}


def unit_costs_from_c(system: _System, steps: int = 10000, repeats: int = 5) -> dict[str, float]:
    """us per fmi2DoStep of each FMU of the loop, timed from C."""
    out: dict[str, float] = {}
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        exe = tmp / "fmu_step_loop"
        headers = Path(fmpy.__file__).parent / "c-code"
        subprocess.run(["cc", "-O2", "-std=c99", f"-I{headers}", str(HERE / "fmu_step_loop.c"),
                        "-o", str(exe), "-ldl"], check=True)
        for name, path in system.paths.items():
            folder = extract(str(path), str(tmp / name))
            md = read_model_description(folder)
            vr = {v.name: v.valueReference for v in md.modelVariables}
            ins = [v.name for v in md.modelVariables if v.causality == "input"]
            outs = [v.name for v in md.modelVariables if v.causality == "output"]
            args = [str(exe), f"{folder}/binaries/{fmpy.platform}/{md.coSimulation.modelIdentifier}.so",
                    md.guid, repr(system.h), str(steps), str(repeats)]
            if ins:
                args += [str(vr[ins[0]]), str(vr[outs[0]])]
                if "g" in vr:  # the plant: horizontal, so zero torque stays in the workspace
                    args += [str(vr["g"]), "0"]
            text = subprocess.run(args, check=True, capture_output=True, text=True).stdout
            out[name] = statistics.median(float(line.split()[1]) for line in text.splitlines()) / 1e3
    return out


def batch_per_run(stop_time: float, size: int) -> tuple[float, float]:
    """Seconds per run: a fused batch of ``size`` runs, and one run."""
    s, _ = _scenario(stop_time, "fused", "auto")
    fv = fused_variant(s, VARIANT)
    z0 = fv.P[fv.system.index("controller.zeta1")]
    sets = [{"controller.zeta1": z} for z in np.linspace(0.8 * z0, 1.2 * z0, size)]
    fv.run_batch(sets[:1])  # warm
    t0 = time.perf_counter()
    fv.run_batch(sets[:1])
    one = time.perf_counter() - t0
    t0 = time.perf_counter()
    recs = fv.run_batch(sets)
    many = (time.perf_counter() - t0) / size
    assert all(r.completed for r in recs)
    return many, one


def cosim_run_wall() -> float:
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        subprocess.run([str(Path(sys.executable).parent / "cosim"), "run", "scenarios/uncertain.yaml",
                        "--out", tmp, "--quiet"], cwd=ROOT, check=True)
        return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--stop-time", type=float, default=10.0)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--batch", type=int, default=100)
    args = ap.parse_args()
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level

    log_output_level(CosimLogLevel.FATAL)
    system = _System(args.stop_time)  # builds the FMUs (not timed)
    T = args.stop_time
    rows = {
        "python loop, FMU backend": lambda: run_engine(T, "python", "fmu"),
        "python loop, in-process": lambda: run_engine(T, "python", "inprocess"),
        "c engine (FMUs)": lambda: run_engine(T, "c"),
        "fused, compiled C": lambda: run_engine(T, "fused"),
        "fused, CasADi VM": lambda: run_engine(T, "fused", vm=True),
        "libcosim": lambda: run_libcosim(system),
        "raw ctypes loop (floor)": lambda: run_raw_loop(system),
    }
    for run in rows.values():
        run()  # warm-up: imports, compiled caches
    results: dict[str, list[float]] = {r: [] for r in rows}
    for _ in range(args.repeats):
        for r, run in rows.items():
            res = run()
            results[r].append(1e6 * res["steps"] / res["n"])
    med = {r: statistics.median(v) for r, v in results.items()}
    units = unit_costs_from_c(system)
    total = sum(units.values())
    print(f"uncertain.yaml / {VARIANT}, {round(T / system.h)} steps of {system.h * 1e3:g} ms, "
          f"median of {args.repeats} interleaved repeats")
    print(f"{'':28} {'us/step':>8} {'x units':>8}")
    for r, us in med.items():
        print(f"{r:28} {us:8.2f} {us / total:8.2f}")
    print(f"{'sum of units from C':28} {total:8.2f} {1.0:8.2f}   "
          + ", ".join(f"{n} {u:.2f}" for n, u in units.items()))
    many, one = batch_per_run(T, args.batch)
    print(f"fused batch of {args.batch}: {1e3 * many:.1f} ms a run; one run: {1e3 * one:.1f} ms "
          f"(ratio {many / one:.2f})")
    walls = [cosim_run_wall() for _ in range(3)]
    print(f"cosim run scenarios/uncertain.yaml (figures, warm caches): median {statistics.median(walls):.2f} s "
          f"of {', '.join(f'{w:.2f}' for w in walls)}")


if __name__ == "__main__":
    main()
