"""Cost of running a unit in a child process (``isolate:``), per communication step.

    python bench/bench_isolation.py [--repeats 5] [--stop-time 10] [--fmi-version 3.0]

The uncertain cmac_sd loop on the python engine (FMU backend; with ``--fmi-version 3.0``
every component an FMI 3.0 FMU), with no unit isolated, with the plant isolated, and with
all four isolated; medians of interleaved repeats, per step from the progress callbacks
(loading and the children's start-up not counted). One isolated unit costs one pipe
round trip a step (inputs, doStep, outputs).
"""

from __future__ import annotations

import argparse
import dataclasses
import re
import statistics
import tempfile
import time
from pathlib import Path

from cosim.scenario import assemble, load_scenario

ROOT = Path(__file__).resolve().parents[1]


def scenario_file(fmi_version: str, folder: Path) -> Path:
    """scenarios/uncertain.yaml, for FMI 3.0 with each component replaced by its FMU."""
    source = ROOT / "scenarios" / "uncertain.yaml"
    if fmi_version == "2.0":
        return source
    from cosim.build import build_fmu, default_fmu_dir
    from cosim.components import load

    paths: dict[str, Path] = {}

    def fmu(match):
        name = match.group(1)
        if name not in paths:
            paths[name] = build_fmu(load(name), default_fmu_dir(), fmi_version=fmi_version)
        return f"fmu: {paths[name]}"
    path = folder / "uncertain_fmi3.yaml"
    path.write_text(re.sub(r"component: (\w+)", fmu, source.read_text()))
    return path


def run(path: Path, isolated: tuple[str, ...], stop_time: float) -> float:
    s = load_scenario(path)
    units = tuple(dataclasses.replace(u, isolate=60.0) if u.name in isolated else u for u in s.units)
    variants = tuple(dataclasses.replace(v, units=tuple(
        dataclasses.replace(u, isolate=60.0) if u.name in isolated else u for u in v.units)) for v in s.variants)
    s = dataclasses.replace(s, units=units, variants=variants, stop_time=stop_time, engine="python", backend="fmu")
    a = assemble(s, s.variant("cmac_sd"))
    marks = []
    rec = a.simulate(lambda k, n: marks.append((k, time.perf_counter())))
    assert rec.completed, rec.failure
    (k0, m0), (k1, m1) = marks[0], marks[-1]
    return 1e6 * (m1 - m0) / (k1 - k0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--stop-time", type=float, default=10.0)
    ap.add_argument("--fmi-version", choices=("2.0", "3.0"), default="2.0")
    args = ap.parse_args()
    cases = {"none isolated": (), "plant isolated": ("plant",),
             "all four isolated": ("reference", "plant", "disturbance", "controller")}
    with tempfile.TemporaryDirectory() as folder:
        path = scenario_file(args.fmi_version, Path(folder))
        for c in cases.values():
            run(path, c, 0.1)  # warm-up: builds, imports
        res = {k: [] for k in cases}
        for _ in range(args.repeats):
            for k, c in cases.items():
                res[k].append(run(path, c, args.stop_time))
    base = statistics.median(res["none isolated"])
    print(f"uncertain.yaml / cmac_sd, FMI {args.fmi_version}, python engine, median of {args.repeats}")
    for k, v in res.items():
        m = statistics.median(v)
        print(f"{k:20} {m:8.1f} us/step   (+{m - base:6.1f} us, x{m / base:.2f})")


if __name__ == "__main__":
    main()
