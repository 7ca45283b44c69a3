"""`cosim tune SCENARIO.yaml`: tune each variant's free parameters by exact gradients.

    cosim tune scenarios/tuned_nominal.yaml [--variant V ...] [--stop-time T] [--starts N]
               [--evaluations N] [--json FILE] [--out DIR] [--derivative-free METHOD] [--quiet]

For each variant (default: every variant with free parameters in ``tune.parameters``)
it writes ``DIR/report.html`` (every variant's result in one page), ``DIR/VARIANT.yaml``, a parameter file (``unit.parameter: value``) that a
scenario includes with ``parameter_files:``, and ``DIR/VARIANT.json`` (or ``--json`` for a
single variant) with variant, objective_initial, objective_final, parameters,
evaluations, wall_s. ``--derivative-free Nelder-Mead|Powell`` also runs that method on the
same budget and reports the evaluations it needed to reach the gradient result.

Relative bounds are taken around the file's values or the components' defaults, never
around values already tuned (a scenario including the parameter files written here tunes
within the same bounds). Progress (one line per start and per iteration) goes to stderr;
each start is rated against the best, and every parameter ending on a bound is named.
``--quiet`` prints errors only.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

__all__ = ["register", "write_parameter_file"]


def __getattr__(name: str):
    # the library is imported by the handlers, not when the parser is built (numpy, CasADi)
    if name == "write_parameter_file":
        from cosim.tune.spec import write_parameter_file

        return write_parameter_file
    raise AttributeError(f"module 'cosim.cli.tune' has no attribute {name!r}")


def _tune(args) -> int:
    from cosim.scenario.tune_section import check_tune_bounds
    from cosim.ssp.systems import load_system
    from cosim.tune.problem import TuneError

    scenario = load_system(args.scenario)
    if scenario.tune is None:
        raise TuneError(f"{scenario.path}: no 'tune:' section (see cosim.tune.spec)")
    tuned = [v for v, params in scenario.tune.parameters if params]
    variants = args.variant or tuned
    for v in variants:
        if v not in scenario.variant_names():
            raise TuneError(f"{scenario.path}: no variant {v!r}; variants: {', '.join(scenario.variant_names())}")
    if args.json and len(variants) != 1:
        raise TuneError("--json names one file: give one --variant")
    out = Path(args.out) if args.out else Path("results") / f"{scenario.name}-tune"
    for v in variants:  # every variant's bounds before the first is tuned
        check_tune_bounds(scenario, v)
    documents: list = []
    try:
        _tune_each(scenario, variants, out, args, documents)
    except KeyboardInterrupt as stop:  # Ctrl-C: the variants tuned so far are written whole
        done = [d["variant"] for d in documents]
        kept = f"kept {', '.join(done)} in {out}/" if done else "nothing finished"
        print(f"cosim: interrupted: not tuned: {', '.join(v for v in variants if v not in done)}; {kept}",
              file=sys.stderr)
        return getattr(stop, "exit_status", 130)
    if not args.quiet:
        print(f"parameter files in {out}/")
    return 0


def _tune_each(scenario, variants, out: Path, args, documents: list) -> None:
    """Tune and write each variant in turn (its files and the report under
    :func:`~cosim.report.atomic.deferred_interrupts`); ``documents`` gets each result."""
    from cosim.report.atomic import deferred_interrupts, write_text
    from cosim.report.html.studies import write_tune_report
    from cosim.tune.optimise import derivative_free, tune
    from cosim.tune.problem import tune_problem
    from cosim.tune.spec import write_parameter_file

    for v in variants:
        problem = tune_problem(scenario, v, args.stop_time)
        result = tune(problem, args.starts, args.evaluations, None if args.quiet else _progress)
        doc = result.as_json()
        if args.derivative_free:
            doc["derivative_free"] = derivative_free(problem, result.objective_final,
                                                     args.evaluations or scenario.tune.evaluations,
                                                     args.derivative_free)
        comment = (f"cosim tune {scenario.path} --variant {v}: objective {result.objective_initial:.6g} -> "
                   f"{result.objective_final:.6g} in {result.evaluations} evaluations")
        path = Path(args.json) if args.json else out / f"{v}.json"
        with deferred_interrupts():  # a Ctrl-C meanwhile waits for this variant's files and the report
            write_parameter_file(out / f"{v}.yaml", result.parameters, comment)
            write_text(path, json.dumps(doc, indent=2) + "\n")
            documents.append(doc)
            write_tune_report(out / "report.html", scenario.path, documents, f"{scenario.name}: tuning")
        if not args.quiet:
            values = ", ".join(f"{k} = {x:.6g}" for k, x in result.parameters.items())
            print(f"{v}: objective {result.objective_initial:.6g} -> {result.objective_final:.6g} "
                  f"({result.evaluations} evaluations, {result.wall_s:.1f} s): {values}")
            if len(result.starts) > 1:
                for k, r in enumerate(result.starts, start=1):
                    print(f"  start {k}: objective {r['objective']:.6g}, {r['evaluations']} evaluations: {r['outcome']}")
            for name, side in result.at_bounds.items():
                free = next(f for f in problem.free if f.name == name)
                bound = free.lower if side == "lower" else free.upper
                print(f"  {name} = {result.parameters[name]:.6g} ended on its {side} bound {bound:.6g} "
                      f"(tune.parameters.{v}.{name}: widen it if that is no design limit)")
            if args.derivative_free:
                d = doc["derivative_free"]
                reached = (f"reached it after {d['reached_after']} evaluations" if d["reached_after"]
                           else f"did not reach it in {d['evaluations']} (best {d['best']:.6g})")
                print(f"  {d['method']} (no gradients): {reached}", file=sys.stdout)


def _progress(line: str) -> None:
    print(line, file=sys.stderr, flush=True)


def register(subparsers) -> None:
    p = subparsers.add_parser("tune", help="tune controller gains by gradient through the closed loop",
                              description=__doc__.split("\n\n")[0])
    p.add_argument("scenario", help="scenario YAML file with a tune: section")
    p.add_argument("--variant", action="append", metavar="V", help="tune this variant (repeatable; default: all tuned)")
    p.add_argument("--stop-time", type=float, metavar="T", help="tune on [start_time, T] (s)")
    p.add_argument("--starts", type=int, metavar="N", help="starts (default: the section's)")
    p.add_argument("--evaluations", type=int, metavar="N", help="evaluations per start (default: the section's)")
    p.add_argument("--json", metavar="FILE", help="result JSON for a single variant")
    p.add_argument("--out", metavar="DIR", help="folder for the parameter files (default results/<name>-tune)")
    p.add_argument("--derivative-free", choices=("Nelder-Mead", "Powell"),
                   help="also run this derivative-free method on the same budget")
    p.add_argument("--quiet", action="store_true", help="print errors only")
    p.set_defaults(func=_tune)
