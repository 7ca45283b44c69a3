"""`cosim fit SCENARIO.yaml`: parameters from measured logs by least squares with exact Jacobians.

    cosim fit FILE [--variant V] [--json FILE] [--out DIR] [--starts N]
              [--max-evaluations N] [--jacobian exact|2-point|3-point] [--no-figures] [--quiet]

Reads the scenario's ``fit:`` section (:mod:`cosim.scenario.fit_section`), fits the free
parameters to every experiment's log (:mod:`cosim.fit`) and writes ``DIR/fit.json``
(estimates, std_errors, correlation, fit_percent, validation, evaluations, wall_s, cost,
starts, warnings), ``DIR/parameters.yaml`` (a parameter file for ``parameter_files:``)
and ``DIR/figures/EXPERIMENT.png``; ``--json FILE`` writes the JSON there too.
``--jacobian 2-point`` (or ``3-point``) lets the iterations use scipy's finite
differences instead of the exact forward-mode Jacobian (cheaper per iteration on smooth
problems whose nominal step is cheap; see bench/bench_fit.py); the standard errors come
from the exact Jacobian at the estimates either way. ``--variant V`` is the variant of every experiment on this file that names none. Each
parameter the data cannot identify is named in a warning on stderr (and in the JSON).
"""

from __future__ import annotations

import dataclasses
import json
import sys
import time
from pathlib import Path

__all__ = ["register", "JACOBIANS"]

#: the Jacobians the iterations may use (scipy least_squares names for the differences)
JACOBIANS = ("exact", "2-point", "3-point")


def _fit(args) -> int:
    from cosim.fit.problem import FitError, fit_problem
    from cosim.fit.results import result_document, signal_fits, validation_fits, write_results
    from cosim.fit.solve import fit
    from cosim.scenario.loader import load_scenario

    scenario = load_scenario(args.scenario)
    if scenario.fit is None:
        raise FitError(f"{scenario.path}: no 'fit:' section (see cosim.scenario.fit_section)")
    if args.starts is not None and args.starts < 1:
        raise FitError(f"--starts: expected a whole number >= 1, got {args.starts}")
    if args.max_evaluations is not None and args.max_evaluations < 1:
        raise FitError(f"--max-evaluations: expected a whole number >= 1, got {args.max_evaluations}")
    if args.variant:
        if args.variant not in scenario.variant_names():
            raise FitError(f"{scenario.path}: no variant {args.variant!r}; variants: "
                           f"{', '.join(scenario.variant_names())}")
        spec = scenario.fit
        exps = tuple(e if e.variant or e.scenario else dataclasses.replace(e, variant=args.variant)
                     for e in spec.experiments)
        scenario = dataclasses.replace(scenario, fit=dataclasses.replace(spec, experiments=exps))
    t0 = time.perf_counter()
    problem = fit_problem(scenario)
    mode = problem.compile_mode()
    problem.residuals()
    if problem.held_out:
        problem.validation()
    setup_s = time.perf_counter() - t0
    result = fit(problem, args.starts, args.max_evaluations, args.jacobian)
    fits = signal_fits(problem, result.residuals)
    held, held_ok = validation_fits(problem, result)
    doc = result_document(problem, result, fits, held, held_ok, setup_s)
    doc["mode"] = mode
    doc["jacobian"] = args.jacobian
    out = Path(args.out) if args.out else Path("results") / f"{scenario.name}-fit"
    write_results(out, problem, result, doc, fits, held, not args.no_figures)
    if args.json:
        path = Path(args.json)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(doc, indent=2) + "\n", encoding="utf-8")
    for w in result.warnings:
        print(f"cosim: warning: {w}", file=sys.stderr)
    if not held_ok:
        print("cosim: warning: a validation run failed at the estimates", file=sys.stderr)
    if not args.quiet:
        print(f"fit of {len(problem.free)} parameters to {result.n_residuals} residuals "
              f"({len(problem.experiments)} experiments, {mode}): cost {result.cost_initial:.6g} -> "
              f"{result.cost:.6g}, {result.evaluations['jacobians']} Jacobians + "
              f"{result.evaluations['residuals']} residual evaluations, {result.wall_s:.1f} s "
              f"(setup {setup_s:.1f} s)")
        width = max(len(n) for n in result.names)
        for n, v, s in zip(result.names, result.estimates, result.std_errors):
            print(f"  {n:<{width}} = {v:.6g} +- {s:.3g}")
        for f in fits:
            print(f"  fit {f['experiment']}/{f['signal']}: {f['fit_percent']:.2f} %")
        for f in held:
            print(f"  validation {f['experiment']}/{f['signal']}: {f['fit_percent']:.2f} %")
        print(f"results in {out}/")
    return 0 if result.ok else 1


def register(subparsers) -> None:
    p = subparsers.add_parser("fit", help="fit parameters to measured logs (least squares, exact Jacobians)",
                              description=__doc__.split("\n\n")[0])
    p.add_argument("scenario", help="scenario YAML file with a fit: section")
    p.add_argument("--variant", metavar="V", help="variant of the experiments on this file that name none")
    p.add_argument("--json", metavar="FILE", help="also write the result JSON here")
    p.add_argument("--out", metavar="DIR", help="results folder (default results/<name>-fit)")
    p.add_argument("--starts", type=int, metavar="N", help="starts (default: the section's)")
    p.add_argument("--max-evaluations", type=int, metavar="N", help="residual evaluations per start")
    p.add_argument("--jacobian", choices=JACOBIANS, default="exact",
                   help="the iterations' Jacobian: exact (forward mode, default) or scipy's finite "
                        "differences; the standard errors use the exact one")
    p.add_argument("--no-figures", action="store_true", help="write no figures")
    p.add_argument("--quiet", action="store_true", help="print warnings and errors only")
    p.set_defaults(func=_fit)
