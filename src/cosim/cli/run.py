"""`cosim run SCENARIO.yaml`: run every variant, write the results folder, print the table.

    cosim run scenarios/uncertain.yaml [--out DIR] [--variant NAME ...] [--backend B]
              [--engine E] [--algorithm A] [--stop-time T] [--step-size H]
              [--set [VARIANT:]UNIT.PARAM=VALUE ...] [--no-figures]
              [--figure-format png,svg,pdf] [--dpi N] [--quiet]
              [--junit FILE] [--fail-on-requirements]
              [--format csv|parquet|mat] [--output-interval S | --record-every N]
              [--checkpoint-every S]
    cosim run --resume DIR

The results go to ``results/<scenario name>/`` (``--out`` to choose). A progress bar runs
on stderr; ``--quiet`` prints nothing but errors. A variant whose step fails keeps what it
recorded; every failure is reported as one line and the exit status is 1. The recordings
are streamed to their files as the run goes (docs/output.md); ``--format`` and
``--output-interval``/``--record-every`` override the scenario's ``output:`` section. The
``--checkpoint-every S`` makes a run that a kill does not lose, ``--resume DIR`` continues
it (:mod:`cosim.cli.checkpoint_options`). The report package and the engines are
imported inside the handler: ``cosim --help`` and the
other subcommands do not pay for them.
"""

from __future__ import annotations

import dataclasses

import sys
import warnings
import time
from pathlib import Path

from cosim.cli import one_line
from cosim.cli.figure_options import add_figure_options
from cosim.errors import CosimError
from cosim.master.schedule import ALGORITHMS
from cosim.master.engines.registry import ENGINE_NAMES
from cosim.scenario.overrides import RunOptions, apply_options
from cosim.scenario.schema import BACKENDS, Scenario
from cosim.cli.checkpoint_options import add_checkpoint_options
from cosim.cli.junit_options import add_requirement_options, requirements_status
from cosim.scenario.output_section import OUTPUT_FORMATS, OutputOptionError, output_plan

#: cosim.report.figure_render.DEFAULT_DPI, not imported here so that importing this module
#: does not load the report package (tests/cli/test_run.py checks they agree)
DEFAULT_DPI = 110

__all__ = ["register", "ProgressBar", "RunOptionError", "apply_overrides", "run_options"]


class RunOptionError(CosimError, ValueError):
    """A command-line option that does not fit the scenario."""


class ProgressBar:
    """A one-line text progress bar on ``stream`` (stderr), one per variant."""

    def __init__(self, label: str, stream=None, width: int = 30) -> None:
        self.label = label
        self.stream = stream or sys.stderr
        self.width = width
        self.start = time.perf_counter()

    def __call__(self, k: int, n: int) -> None:
        live = getattr(self.stream, "isatty", lambda: False)()
        if not live and k < n:
            return  # not a terminal: one line at the end, no carriage returns in logs
        filled = int(self.width * k / n)
        bar = "#" * filled + "." * (self.width - filled)
        elapsed = time.perf_counter() - self.start
        end = "\n" if k >= n else ""
        prefix = "\r" if live else ""
        self.stream.write(f"{prefix}{self.label:<28} [{bar}] {100 * k / n:5.1f}% {elapsed:6.1f} s{end}")
        self.stream.flush()


def run_options(args) -> RunOptions:
    """The :class:`RunOptions` of the parsed command line."""
    return RunOptions(tuple(getattr(args, "set", None) or ()), getattr(args, "stop_time", None),
                      getattr(args, "backend", None), getattr(args, "engine", None),
                      getattr(args, "algorithm", None), getattr(args, "step_size", None))


def apply_overrides(scenario: Scenario, args) -> Scenario:
    """``scenario`` with the command line's options applied, each checked by the rule the
    file's value meets (:func:`cosim.scenario.overrides.apply_options`)."""
    selected = getattr(args, "variant", None) or ()
    for name in selected:
        if name not in scenario.variant_names():
            raise RunOptionError(
                f"{scenario.path}: no variant {name!r}; variants: {', '.join(scenario.variant_names())}"
            )
    if selected and scenario.variants:
        # only the variants run: an unscoped --set that none of them has is refused
        scenario = dataclasses.replace(
            scenario, variants=tuple(v for v in scenario.variants if v.name in selected))
    return apply_options(scenario, run_options(args))


def _plan(scenario: Scenario, args):
    """The output plan: the command line over the scenario's ``output:`` section."""
    return output_plan(getattr(scenario, "output", None), scenario.step_size, getattr(args, "format", None),
                       getattr(args, "output_interval", None), getattr(args, "record_every", None))


def _run(args) -> int:
    if getattr(args, "resume", None):
        return _resume(args)
    return _run_once(args)


def _resume(args) -> int:
    """``--resume DIR``: the killed run's own command line, from its latest checkpoint."""
    import os

    from cosim.cli import build_parser
    from cosim.cli.checkpoint_options import CheckpointOptionError, resume_argv

    if args.scenario is not None:
        raise CheckpointOptionError(f"--resume {args.resume} continues a run with its own command line; "
                                    f"give no scenario file ({args.scenario}) and no other options")
    work, argv, cwd = resume_argv(args.resume)
    if cwd is not None and Path(cwd) != Path.cwd():
        os.chdir(cwd)  # its paths are relative to where it was started
    again = build_parser().parse_args(["run", *argv])
    again.argv = argv
    return _run_once(again, work)


def _run_once(args, resume_work: Path | None = None) -> int:
    if args.scenario is None:
        print("cosim: error: run: give a scenario file (or --resume DIR)", file=sys.stderr)
        return 2
    try:  # checked before the scenario is read: a usage error (exit 2), as argparse's own
        output_plan(None, 1.0, args.format, None, args.record_every)
        if args.output_interval is not None and args.record_every is not None:
            output_plan(None, 1.0, None, args.output_interval, args.record_every)
    except OutputOptionError as exc:
        print(one_line(f"cosim: error: {exc}"), file=sys.stderr)
        return 2
    from cosim.report import format_table, scenario_title, write_results
    from cosim.report.atomic import WriteInterrupted, deferred_interrupts
    from cosim.report.folder import ResultsStream
    from cosim.scenario import run_scenario
    from cosim.scenario.execute import Interrupted
    from cosim.report.requirements import check_requirements
    from cosim.ssp.systems import load_system

    scenario = apply_overrides(load_system(args.scenario), args)
    try:
        plan = _plan(scenario, args)
    except OutputOptionError as exc:  # --output-interval against this run's step
        print(one_line(f"cosim: error: {exc}"), file=sys.stderr)
        return 2
    check_requirements(scenario)  # a requirement that cannot be checked stops before any step
    out = Path(args.out) if args.out else Path("results") / scenario.name
    quiet = args.quiet
    every = args.checkpoint_every
    work, checkpointing, resume_from = resume_work, None, None
    if every is not None or work is not None:
        from cosim.cli.checkpoint_options import run_identity_of, start_work
        from cosim.master.checkpoint import Checkpointing, latest

        names = [v.name for v in scenario.comparison() if not args.variant or v.name in args.variant]
        if len(names) != 1:
            print(one_line(f"cosim: error: --checkpoint-every: checkpoints are of one run; choose one "
                           f"variant with --variant (this run has {', '.join(names) or 'none'})"), file=sys.stderr)
            return 2
        argv = list(getattr(args, "argv", None) or ())
        if work is None:
            work = start_work(out, argv, every)
        else:
            resume_from = latest(work / "checkpoints")
            every = resume_from.every_s
        checkpointing = Checkpointing(work / "checkpoints", every, run_identity_of(scenario.path, names[0], argv))

    def progress(variant):
        return None if quiet else ProgressBar(f"{variant.name}")

    stream = None
    try:  # staged beside out from the start; a folder not ours fails now, before any step
        with deferred_interrupts():  # a Ctrl-C here: not a half-made staging folder
            stream = ResultsStream(scenario, out, plan, work=work, resume=resume_from is not None)
    except KeyboardInterrupt:
        if stream is not None:
            stream.abort()
        print(file=sys.stderr)
        names = [v.name for v in scenario.comparison() if not args.variant or v.name in args.variant]
        print(f"cosim: interrupted: not run: {', '.join(names)}; nothing finished", file=sys.stderr)
        return 130
    written = False
    try:
        try:
            with warnings.catch_warnings(record=True) as caught:  # for run.json and the report
                warnings.simplefilter("default")
                runs = run_scenario(scenario, progress, tuple(args.variant or ()), stream.sinks,
                                    checkpointing, resume_from)
        except Interrupted as stop:  # Ctrl-C: keep every variant that finished
            print(file=sys.stderr)
            if work is not None:
                print(f"cosim: interrupted: the run goes on from its last checkpoint with "
                      f"cosim run --resume {out}", file=sys.stderr)
                return 130
            if stop.runs:
                try:
                    written = True
                    write_results(scenario, stop.runs, out, figures=False, not_run=stop.not_run, stream=stream)
                except WriteInterrupted:  # a second Ctrl-C: the folder is in all the same
                    pass
            kept = f"kept {', '.join(r.name for r in stop.runs)} in {out}/" if stop.runs else "nothing finished"
            print(f"cosim: interrupted: not run: {', '.join(stop.not_run)}; {kept}", file=sys.stderr)
            return 130
        noted = list(dict.fromkeys(one_line(f"{w.category.__name__}: {w.message}") for w in caught))
        for line in noted:
            print(f"cosim: warning: {line}", file=sys.stderr)
        try:
            written = True
            doc = write_results(scenario, runs, out, figures=not args.no_figures,
                                figure_formats=args.figure_format, dpi=args.dpi, warnings=noted,
                                warn=lambda line: print(one_line(f"cosim: warning: {line}"), file=sys.stderr),
                                stream=stream)
        except WriteInterrupted as stop:  # Ctrl-C while writing: the write was finished first
            print(f"cosim: interrupted: every variant had finished; kept {', '.join(r.name for r in runs)} "
                  f"in {out}/", file=sys.stderr)
            return stop.exit_status
    finally:
        if not written and work is None:  # an error or Ctrl-C before the write: no staging folder left
            stream.abort()
    if not quiet:
        print(format_table(doc, scenario_title(scenario)), end="")
        walls = ", ".join(f"{r.name} {r.wall_time:.1f} s" for r in runs)
        backends = sorted({b for r in runs for b in r.backends.values()})
        engines = sorted({r.engine for r in runs})
        print(f"results in {out}/  (engine {', '.join(engines)}; backend {'+'.join(backends)}; "
              f"wall time {walls})")
        print(f"report: {out / 'report.html'}")
    failed = [r for r in runs if not r.recording.completed]
    for r in failed:
        print(one_line(f"cosim: error: variant {r.name}: {r.recording.failure} (kept {r.recording.points} "
                       f"samples to t = {r.recording.last_time:.6g} s in {out / (r.name + '.' + plan.format)})"),
              file=sys.stderr)
    return max(1 if failed else 0, requirements_status(args, doc, {r.name: r.wall_time for r in runs}))


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "run", help="run a scenario file: every variant, results folder, table",
        description=__doc__.split("\n\n")[0],
    )
    p.add_argument("scenario", nargs="?",
                   help="scenario YAML file (e.g. scenarios/uncertain.yaml) or SSP archive")
    p.add_argument("--out", help="results folder (default results/<scenario name>)")
    p.add_argument("--variant", action="append", metavar="NAME", help="run only this variant (repeatable)")
    p.add_argument("--backend", choices=BACKENDS, help="override the scenario's backend")
    p.add_argument("--engine", choices=ENGINE_NAMES,
                   help="how to step: auto (fused where every unit is CasADi, else c where a "
                        "C compiler exists, else python), fused, c, python")
    p.add_argument("--algorithm", choices=ALGORITHMS, help="override the scenario's algorithm")
    p.add_argument("--set", action="append", metavar="[VARIANT:]UNIT.PARAM=VALUE",
                   help="override a parameter (repeatable; recorded in run.json): in VARIANT only, or "
                        "in every variant whose unit has it")
    p.add_argument("--stop-time", type=float, metavar="T", help="override stop_time (s)")
    p.add_argument("--step-size", type=float, metavar="H",
                   help="override step_size (s; a whole number of steps to stop_time, as in the file)")
    p.add_argument("--no-figures", action="store_true", help="skip the figures")
    add_figure_options(p, DEFAULT_DPI)
    p.add_argument("--quiet", action="store_true", help="no progress bar and no table")
    p.add_argument("--format", metavar="|".join(OUTPUT_FORMATS),
                   help="the recordings' file format (default: the scenario's output.format, else csv)")
    p.add_argument("--output-interval", type=float, metavar="S",
                   help="write a point every S s (a whole number of steps; not with --record-every)")
    p.add_argument("--record-every", type=int, metavar="N",
                   help="write every N-th communication point and the last (not with --output-interval)")
    add_requirement_options(p)
    add_checkpoint_options(p)
    p.set_defaults(func=_run)
