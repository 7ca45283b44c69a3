"""`cosim regress`: re-run the scenarios that have baselines and compare their metrics and signals.

    cosim regress [SCENARIO.yaml ...] [--baselines DIR] [--update] [--out DIR] [--quiet] [--junit FILE]

Where baselines live: the baseline of ``DIR/x.yaml`` (scenario name NAME) is
``DIR/baselines/NAME.json``, in a folder beside the scenario file, so the project's
``scenarios/*.yaml`` have theirs in ``scenarios/baselines/`` and a scenario elsewhere
never writes into the project. ``--baselines DIR`` puts (and looks for) every baseline
in DIR instead. Without scenario files, every baseline in ``--baselines DIR`` (default:
the project's ``scenarios/baselines/``) is checked against the scenario it names.

Every failure is one line naming scenario, variant and metric (or signal, with the first
time out of tolerance and the largest excursion); the exit status is then 1.
``--update`` re-runs and rewrites the metrics (keeping the tolerances) and the signal
baselines (NAME.signals.parquet, saying what changed), creating missing baselines for
the scenarios named on the command line. The baseline format, the tolerances and the
comparison are :mod:`cosim.regression` and :mod:`cosim.regression_signals`; this module
parses the arguments and prints. ``--out DIR`` (default ``results/regress``) receives
``report.html``: the verdict of every scenario, its table, the failures and a figure
per failing signal (also in DIR/figures).
"""

from __future__ import annotations

import sys

from cosim.cli import one_line

__all__ = ["register"]


def _regress(args) -> int:
    from pathlib import Path

    from cosim.regression import (
        MAX_FIGURES, baseline_jobs, check_scenario, write_regress_report, write_signal_figures,
    )
    from cosim.report.atomic import WriteInterrupted

    failures: list[str] = []
    results = []
    jobs = list(baseline_jobs(args.scenarios, args.baselines))
    for bpath, spath in jobs:
        try:
            result = check_scenario(bpath, spath, update=args.update)
        except KeyboardInterrupt as stop:  # Ctrl-C: the baselines written so far are whole
            done = [str(r.baseline) for r in results if r.updated]
            if isinstance(stop, WriteInterrupted):  # raised once this baseline was written whole
                done.append(str(bpath))
            kept = f"updated {', '.join(done)}" if done else "no baseline updated"
            left = len(jobs) - len(results) - isinstance(stop, WriteInterrupted)
            print(one_line(f"cosim: interrupted: {left} scenario(s) not checked; {kept}"), file=sys.stderr)
            return getattr(stop, "exit_status", 130)
        results.append(result)
        failures += result.problems
        if args.quiet:
            continue
        if result.updated:
            print(f"updated {bpath} ({result.variants} variants, {result.signals} signals, {result.wall_s:.1f} s)")
            for line in result.changes:
                print(f"  {result.scenario}: {line}")
        else:
            state = "FAIL" if result.problems else "ok"
            signals = f", {result.signals} signals" if result.signals else ""
            print(f"{state:4} {result.scenario}: {result.variants} variants, {result.metrics} metrics{signals}, "
                  f"{result.wall_s:.1f} s")
    out = Path(args.out or Path("results") / "regress")
    figures = write_signal_figures(out / "figures", results)
    report = write_regress_report(out / "report.html", results, figures)
    if args.junit:
        from cosim.cli.junit_options import write_regress_junit

        write_regress_junit(args.junit, results, args.quiet)
    if not args.quiet:
        print(f"report: {report}")
        left = sum(max(0, len(r.tubes) - MAX_FIGURES) for r in results)
        if left:
            print(f"figures: the first {MAX_FIGURES} failing signals of each scenario; {left} more without one")
    for line in failures:
        print(one_line(f"cosim: regress: {line}"), file=sys.stderr)
    return 1 if failures else 0


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "regress", help="re-run scenarios and compare their metrics and signals with the baselines",
        description=__doc__.split("\n\n")[0] + " "
        + " ".join(__doc__.split("\n\n")[2].replace("``", "").split()),
    )
    p.add_argument("scenarios", nargs="*", metavar="SCENARIO", help="scenario files; the baseline of DIR/x.yaml is DIR/baselines/NAME.json "
                   "(default: every baseline in --baselines)")
    p.add_argument("--baselines", metavar="DIR", help="baseline folder for every scenario (default: baselines/ next to each "
                   "scenario file; without scenario files, the project's scenarios/baselines)")
    p.add_argument("--update", action="store_true", help="rewrite the baselines from this run")
    p.add_argument("--out", metavar="DIR", help="folder for report.html and figures/ (default results/regress)")
    p.add_argument("--quiet", action="store_true", help="print failures only")
    p.add_argument("--junit", metavar="FILE", help="write JUnit XML: a test case per scenario, variant and metric")
    p.set_defaults(func=_regress)
