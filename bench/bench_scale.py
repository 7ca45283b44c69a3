"""Long runs streamed to disk: wall time, peak memory and bytes written against the stop time.

    python bench/bench_scale.py [--quick] [--level library|cli] [--stop-times 10,100,1000,3600]
                                [--engines fused,c] [--formats none,csv,parquet,mat]
                                [--json FILE] [--csv-before REV]

uncertain/cmac_sd (h = 1 ms) at each stop time, engine and format, each measurement in a
fresh process (peak RSS from ``wait4``, so one run's memory never counts for another):

* ``--level library`` (the default until ``cosim run --format`` exists): the variant
  assembled as ``cosim.scenario.execute.run_variant`` does and simulated with sinks, so
  stepping and writing are told apart: ``steps`` (a sink that drops the points: the
  engine and the hand-over alone), ``metrics`` (``MetricSink``: the scenario's metrics
  from the chunks), then ``csv``/``parquet``/``mat`` (``MetricSink`` and the writer).
  ``sim_s`` is the simulate call (``sim_cpu_s`` its CPU time, every thread), ``wall_s``
  and ``cpu_s`` the whole process; on a loaded machine the CPU times are the ones to read.
* ``--level cli``: ``cosim run scenarios/uncertain.yaml --variant cmac_sd --stop-time T
  --no-figures --engine E --format F`` (``none``: left out); refused, naming the option,
  while ``cosim run`` has no ``--format``.

Then the slope and intercept of wall time, peak RSS and bytes against the stop time (least
squares over the stop times), per engine and format; and CSV formatting per row against
the writer of ``--csv-before`` (a git revision, default the commit before streaming came
in), on the same recorded points. ``--quick``: stop times 10 and 100 s. The fused system
is compiled once beforehand (cached), so no run counts a compile.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = ROOT / "scenarios" / "uncertain.yaml"
VARIANT = "cmac_sd"
STOP_TIMES = (10.0, 100.0, 1000.0, 3600.0)
QUICK_STOP_TIMES = (10.0, 100.0)
LIBRARY_SINKS = ("steps", "metrics", "csv", "parquet", "mat")
CLI_FORMATS = ("none", "csv", "parquet", "mat")
#: the last commit before recordings were streamed (csv.py's %.17g writer)
CSV_BEFORE = "c7fb678"


# -- one measurement, in a child process --------------------------------------------------
class _Drop:
    """A sink that drops every point: what stepping and the hand-over cost alone."""

    def append(self, time, values) -> None:
        pass

    def close(self) -> None:
        pass


def _child(stop_time: float, engine: str, sinks_kind: str, out: Path, background: bool = False) -> dict:
    import dataclasses

    from cosim.report.stream_metrics import MetricSink
    from cosim.report.writers import open_writer
    from cosim.scenario import assemble, load_scenario

    s = load_scenario(SCENARIO)
    s = dataclasses.replace(s, stop_time=stop_time, engine=engine)
    a = assemble(s, s.variant(VARIANT))
    names = a.schedule.record_names
    writer = None
    if sinks_kind == "steps":
        sinks = [_Drop()]
    else:
        sinks = [MetricSink(s.metrics, names)]
        if sinks_kind != "metrics":
            writer = open_writer(sinks_kind, out / f"run.{sinks_kind}", names, a.signal_units())
            if background:
                from cosim.master.recording import Background

                writer = Background(writer)
            sinks.append(writer)
    t0, c0 = time.perf_counter(), time.process_time()
    rec = a.simulate(None, sinks)
    sim, sim_cpu = time.perf_counter() - t0, time.process_time() - c0
    a.close()
    assert rec.completed, rec.failure
    return {"sim_s": sim, "sim_cpu_s": sim_cpu, "points": rec.points, "engine_used": rec.engine,
            "bytes": writer.bytes_written if writer is not None else 0}


def _run_child(cmd: list[str]) -> tuple[float, float, float, str]:
    """(wall s, CPU s, peak RSS MB, stdout) of ``cmd``, its own CPU time and peak RSS
    from ``wait4`` (CPU time: what a loaded machine's wall time hides)."""
    t0 = time.perf_counter()
    with tempfile.TemporaryFile("w+") as out, tempfile.TemporaryFile("w+") as err:
        p = subprocess.Popen(cmd, stdout=out, stderr=err, text=True)
        _, status, ru = os.wait4(p.pid, 0)
        wall = time.perf_counter() - t0
        p.returncode = os.waitstatus_to_exitcode(status)
        out.seek(0)
        err.seek(0)
        if p.returncode != 0:
            raise SystemExit(f"{' '.join(cmd)}: exit {p.returncode}\n{err.read().strip()[-2000:]}")
        return wall, ru.ru_utime + ru.ru_stime, ru.ru_maxrss / 1024, out.read()


def measure_library(stop_time: float, engine: str, sinks_kind: str, background: bool = False) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        wall, cpu, rss, out = _run_child([sys.executable, __file__, "--child", str(stop_time), engine,
                                          sinks_kind, tmp] + (["background"] if background else []))
    row = json.loads(out.strip().splitlines()[-1])
    return {"stop_time": stop_time, "engine": engine, "sinks": sinks_kind, "wall_s": wall,
            "cpu_s": cpu, "peak_mb": rss, **row}


def _cli_has_format() -> bool:
    help_text = subprocess.run([sys.executable, "-m", "cosim.cli", "run", "--help"],
                               capture_output=True, text=True).stdout
    return "--format" in help_text


def measure_cli(stop_time: float, engine: str, fmt: str) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [sys.executable, "-m", "cosim.cli", "run", str(SCENARIO), "--variant", VARIANT,
               "--stop-time", f"{stop_time:g}", "--no-figures", "--quiet", "--engine", engine,
               "--out", tmp]
        if fmt != "none":
            cmd += ["--format", fmt]
        wall, cpu, rss, _ = _run_child(cmd)
        size = sum(f.stat().st_size for f in Path(tmp).rglob("*") if f.is_file())
    return {"stop_time": stop_time, "engine": engine, "sinks": fmt, "wall_s": wall,
            "cpu_s": cpu, "peak_mb": rss, "bytes": size}


# -- CSV per row against the writer before streaming ----------------------------------------
def _module_at(rev: str, path: str, name: str):
    source = subprocess.run(["git", "-C", str(ROOT), "show", f"{rev}:{path}"], check=True,
                            capture_output=True, text=True).stdout
    tmp = Path(tempfile.mkdtemp()) / f"{name}.py"
    tmp.write_text(source)
    spec = importlib.util.spec_from_file_location(name, tmp)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def csv_per_row(rev: str, stop_time: float = 20.0, repeats: int = 5) -> dict:
    """CPU us per row of the whole-recording CSV writer now, the streaming CsvWriter, and
    the writer at ``rev``, on the points of one fused run in memory (best of ``repeats``)."""
    import dataclasses

    from cosim.report.csv import CsvWriter, write_csv
    from cosim.scenario import load_scenario
    from cosim.scenario.execute import run_variant

    s = dataclasses.replace(load_scenario(SCENARIO), stop_time=stop_time, engine="fused")
    run = run_variant(s, VARIANT)
    rec, units = run.recording, run.signal_units
    old = _module_at(rev, "src/cosim/report/csv.py", "csv_before")
    out: dict[str, float] = {}
    with tempfile.TemporaryDirectory() as tmp:
        def streamed(path):
            w = CsvWriter(path, rec.names, units)
            for i in range(0, len(rec.time), 16384):
                w.append(rec.time[i:i + 16384], rec.values[i:i + 16384])
            w.close()

        for name, fn in (("before", lambda p: old.write_csv(rec, p, units)),
                         ("now", lambda p: write_csv(rec, p, units)), ("streamed", streamed)):
            best = float("inf")
            for _ in range(repeats):  # CPU time (one thread): what a loaded machine leaves alone
                t0 = time.process_time()
                fn(Path(tmp) / f"{name}.csv")
                best = min(best, time.process_time() - t0)
            out[f"{name}_us_per_row"] = best / len(rec.time) * 1e6
        same = (Path(tmp) / "now.csv").read_bytes() == (Path(tmp) / "streamed.csv").read_bytes()
    out["rows"] = len(rec.time)
    out["columns"] = len(rec.names) + 1
    out["speedup"] = out["before_us_per_row"] / out["now_us_per_row"]
    out["streamed_speedup"] = out["before_us_per_row"] / out["streamed_us_per_row"]
    out["streamed_equals_whole"] = same
    return out


# -- slopes and the table ------------------------------------------------------------------
def slopes(rows: list[dict]) -> list[dict]:
    """Least-squares slope and intercept of wall, peak RSS and bytes against stop time,
    per engine and sinks (at least two stop times)."""
    out = []
    for key in dict.fromkeys((r["engine"], r["sinks"]) for r in rows):
        group = [r for r in rows if (r["engine"], r["sinks"]) == key]
        if len({r["stop_time"] for r in group}) < 2:
            continue
        T = np.array([r["stop_time"] for r in group])
        fit = {"engine": key[0], "sinks": key[1]}
        for q in ("wall_s", "cpu_s", "sim_s", "sim_cpu_s", "peak_mb", "bytes"):
            if all(q in r for r in group):
                slope, intercept = np.polyfit(T, [r[q] for r in group], 1)
                fit[q] = {"per_s": float(slope), "at_0": float(intercept)}
        out.append(fit)
    return out


def _table(rows: list[dict]) -> str:
    lines = [f"{'stop s':>7} {'engine':>6} {'sinks':>8} {'wall s':>8} {'cpu s':>8} {'sim s':>8} "
             f"{'sim cpu':>8} {'peak MB':>8} {'bytes':>12}"]
    for r in rows:
        sim = f"{r['sim_s']:8.2f} {r['sim_cpu_s']:8.2f}" if "sim_s" in r else f"{'':>17}"
        lines.append(f"{r['stop_time']:7g} {r['engine']:>6} {r['sinks']:>8} {r['wall_s']:8.2f} "
                     f"{r['cpu_s']:8.2f} {sim} {r['peak_mb']:8.0f} {r['bytes']:12d}")
    return "\n".join(lines)


def _slope_table(fits: list[dict]) -> str:
    lines = [f"{'engine':>6} {'sinks':>8} {'wall s/s':>9} {'cpu s/s':>9} {'sim s/s':>9} {'MB/s':>9} "
             f"{'MB at 0':>8} {'bytes/s':>10}"]
    for f in fits:
        sim = f"{f['sim_s']['per_s']:9.4f}" if "sim_s" in f else f"{'':>9}"
        lines.append(f"{f['engine']:>6} {f['sinks']:>8} {f['wall_s']['per_s']:9.4f} "
                     f"{f['cpu_s']['per_s']:9.4f} {sim} "
                     f"{f['peak_mb']['per_s']:9.4f} {f['peak_mb']['at_0']:8.0f} "
                     f"{f['bytes']['per_s']:10.0f}")
    return "\n".join(lines)


def _costs(rows: list[dict]) -> str:
    """Stepping against metrics and each writer at the longest stop time of each engine
    (library level): each as the difference from the run without it."""
    lines = []
    for engine in dict.fromkeys(r["engine"] for r in rows):
        T = max((r["stop_time"] for r in rows if r["engine"] == engine), default=None)
        at = {r["sinks"]: r for r in rows if r["engine"] == engine and r["stop_time"] == T and "sim_s" in r}
        if "steps" not in at or "metrics" not in at:
            continue
        parts = [f"{engine} at {T:g} s (simulate: wall / CPU s)"]
        for kind, base in (("steps", None), ("metrics", "steps"), ("csv", "metrics"),
                           ("parquet", "metrics"), ("mat", "metrics")):
            if kind in at:
                w, c = at[kind]["sim_s"], at[kind]["sim_cpu_s"]
                if base is not None:
                    w, c = w - at[base]["sim_s"], c - at[base]["sim_cpu_s"]
                parts.append(f"{kind} {'+' if base else ''}{w:.2f} / {c:.2f}")
        lines.append(", ".join(parts))
    return "\n".join(lines)


def _prepare(engines) -> None:
    """Compile the fused system and build the FMUs (or find them cached) once, outside
    every measurement."""
    for engine in engines:
        _child(1.0, engine, "steps", Path(tempfile.gettempdir()))


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == ["--child"]:
        stop_time, engine, kind, out = argv[1:5]
        print(json.dumps(_child(float(stop_time), engine, kind, Path(out), argv[5:6] == ["background"])))
        return 0
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="stop times 10 and 100 s")
    ap.add_argument("--level", choices=("library", "cli"), default="library")
    ap.add_argument("--stop-times", help="comma-separated, s (default 10,100,1000,3600)")
    ap.add_argument("--engines", default="fused,c")
    ap.add_argument("--formats", help="library: steps,metrics,csv,parquet,mat; cli: none,csv,parquet,mat")
    ap.add_argument("--json", type=Path, default=ROOT / "results" / "bench_scale.json")
    ap.add_argument("--csv-before", default=CSV_BEFORE, help="git revision of the CSV writer to compare")
    ap.add_argument("--no-csv-compare", action="store_true")
    ap.add_argument("--background", action="store_true",
                    help="library: each writer fed from its own thread (cosim.master.recording.Background)")
    ap.add_argument("--repeat", type=int, default=1, help="runs per point; the fastest kept")
    args = ap.parse_args(argv)
    stop_times = (tuple(float(x) for x in args.stop_times.split(",")) if args.stop_times
                  else QUICK_STOP_TIMES if args.quick else STOP_TIMES)
    engines = tuple(args.engines.split(","))
    kinds = tuple(args.formats.split(",")) if args.formats else (
        LIBRARY_SINKS if args.level == "library" else CLI_FORMATS)
    allowed = LIBRARY_SINKS if args.level == "library" else CLI_FORMATS
    bad = [k for k in kinds if k not in allowed]
    if bad:
        ap.error(f"--formats {','.join(bad)}: --level {args.level} takes {','.join(allowed)}")
    if args.level == "cli" and not _cli_has_format():
        ap.error("--level cli: cosim run has no --format option yet; use --level library")
    _prepare(engines)
    rows = []
    for T in stop_times:
        for engine in engines:
            for kind in kinds:
                tries = [measure_library(T, engine, kind, args.background) if args.level == "library"
                         else measure_cli(T, engine, kind) for _ in range(max(1, args.repeat))]
                row = min(tries, key=lambda r: r["wall_s"])
                rows.append(row)
                print(_table([row]).splitlines()[1], flush=True)
    fits = slopes(rows)
    result = {"level": args.level, "background": args.background, "variant": f"{SCENARIO.name}:{VARIANT}", "rows": rows, "slopes": fits}
    print("\n" + _table(rows) + "\n\nslopes against the stop time (least squares)\n" + _slope_table(fits))
    costs = _costs(rows)
    if costs:
        print("\n" + costs)
    if not args.no_csv_compare:
        result["csv"] = c = csv_per_row(args.csv_before)
        print(f"\nCSV per row ({c['rows']} rows x {c['columns']} columns): before ({args.csv_before}) "
              f"{c['before_us_per_row']:.2f} us, now {c['now_us_per_row']:.2f} us ({c['speedup']:.1f}x), "
              f"streamed {c['streamed_us_per_row']:.2f} us ({c['streamed_speedup']:.1f}x)"
              + ("" if c["streamed_equals_whole"] else "; STREAMED FILE DIFFERS"))
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps(result, indent=1) + "\n")
    print(f"\nsaved {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
