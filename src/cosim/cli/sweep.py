"""`cosim sweep FILE`: a parameter sweep or Monte Carlo over a scenario, on Dask.

    cosim sweep scenarios/montecarlo.yaml [--samples N] [--out DIR] [--scheduler ADDRESS]
                [--workers N] [--batch N] [--no-figures] [--figure-format png,svg,pdf]
                [--dpi N] [--quiet]

FILE is a scenario with a ``sweep:`` section or a sweep file naming a scenario (see
:mod:`cosim.sweep.spec`). Results go to ``results/<scenario name>-sweep/``: runs.parquet,
bands.parquet, summary.md and the figures (overview, bands, sensitive); the terminal
gets a short summary (the ranking with win rates, the top parameters); a rerun skips the runs already there. Without
``--scheduler`` a local Dask cluster of ``--workers`` processes runs the tasks. The exit
status is 1 when a run failed. Ctrl-C writes the runs finished so far and says how many;
the same command resumes (130 is the exit status).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

from cosim.cli.figure_options import add_figure_options

DEFAULT_WORKERS = 2  # as cosim.sweep.execute.DEFAULT_WORKERS (checked by a test); kept here
# so that building the command line does not import Dask and scipy (0.3 s for every command)

__all__ = ["register", "SweepProgress"]


class SweepProgress:
    """``runs done/total, failed, ETA`` on one line of ``stream`` (stderr)."""

    def __init__(self, stream=None, width: int = 30) -> None:
        self.stream = stream or sys.stderr
        self.width = width
        self.start = time.perf_counter()
        self.first: int | None = None

    def __call__(self, done: int, failed: int, total: int) -> None:
        if self.first is None:
            self.first = done  # runs found already done: not part of the rate
        live = getattr(self.stream, "isatty", lambda: False)()
        if not live and done < total:
            return
        elapsed = time.perf_counter() - self.start
        ran = done - self.first
        eta = f"{elapsed / ran * (total - done):5.0f} s" if ran and done < total else "    -  "
        filled = int(self.width * done / total) if total else self.width
        bar = "#" * filled + "." * (self.width - filled)
        prefix, end = ("\r" if live else ""), ("\n" if done >= total else "")
        self.stream.write(f"{prefix}runs [{bar}] {done}/{total}  failed {failed}  "
                          f"elapsed {elapsed:5.0f} s  ETA {eta}{end}")
        self.stream.flush()


def _positive(text: str) -> int:
    import argparse

    try:
        n = int(text)
    except ValueError:
        n = 0
    if n < 1:
        raise argparse.ArgumentTypeError(f"expected a whole number >= 1, got {text!r}")
    return n


def _sweep(args) -> int:
    from cosim.sweep import load_sweep, run_sweep, short_summary, write_report

    from cosim.report.atomic import WriteInterrupted, deferred_interrupts
    from cosim.sweep.execute import SweepInterrupted

    scenario, spec = load_sweep(args.file, args.samples)
    out = Path(args.out) if args.out else Path("results") / f"{scenario.name}-sweep"
    try:
        result = run_sweep(scenario, spec, out, scheduler=args.scheduler, workers=args.workers,
                           batch=args.batch, progress=None if args.quiet else SweepProgress())
    except SweepInterrupted as stop:
        if not args.quiet and sys.stderr.isatty():
            print(file=sys.stderr)  # end the live progress line
        print(f"cosim: sweep interrupted: {stop.saved} of {stop.total} runs saved in {stop.folder}/; "
              f"rerun the same command to resume", file=sys.stderr)
        return 130
    except WriteInterrupted as stop:  # during the last flush: the tables are whole
        print(f"cosim: sweep interrupted: every run had finished; saved in {out}/; "
              f"rerun the same command for the report", file=sys.stderr)
        return stop.exit_status
    try:
        with deferred_interrupts():  # Ctrl-C waits for the summary, figures and report
            report = write_report(scenario, spec, result, out, figures=not args.no_figures,
                                  formats=args.figure_format, dpi=args.dpi)
    except WriteInterrupted as stop:
        print(f"cosim: sweep interrupted: every run had finished; kept the runs and the report in {out}/",
              file=sys.stderr)
        return stop.exit_status
    failed = sum(report.summary.failed.values())
    if not args.quiet:
        note = f"{result.executed} runs now, {result.skipped} found done, wall time {result.wall_time:.1f} s"
        print(short_summary(report.overview, out, [p.name for p in report.files], note), end="")
    if failed:
        print(f"cosim: sweep: {failed} run(s) failed; see status and message in {out / 'runs.parquet'}",
              file=sys.stderr)
    return 1 if failed else 0


def register(subparsers) -> None:
    p = subparsers.add_parser("sweep", help="parameter sweep or Monte Carlo over a scenario (Dask)",
                              description=__doc__.split("\n\n")[0])
    p.add_argument("file", help="scenario with a sweep: section, or a sweep file")
    p.add_argument("--samples", type=_positive, metavar="N", help="Monte Carlo draws (replaces sweep.samples)")
    p.add_argument("--out", help="results folder (default results/<scenario name>-sweep)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="an existing Dask scheduler, tcp://HOST:PORT")
    p.add_argument("--workers", type=_positive, default=DEFAULT_WORKERS,
                   help=f"local worker processes (default {DEFAULT_WORKERS}; ignored with --scheduler)")
    p.add_argument("--batch", type=_positive, metavar="N", help="runs per task (default 25 fused, 2 otherwise)")
    p.add_argument("--no-figures", action="store_true", help="skip the figures")
    add_figure_options(p, None)
    p.add_argument("--quiet", action="store_true", help="no progress bar and no table")
    p.set_defaults(func=_sweep)
