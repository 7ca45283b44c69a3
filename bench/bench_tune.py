"""Tuning costs per variant of scenarios/tuned.yaml (10 s, nominal case, h = 1 ms).

    python bench/bench_tune.py [--variant V ...] [--repeats 5] [--no-tune]

Per variant: the forward objective (one fused rollout and the metrics) and the
objective with its reverse-mode gradient, medians of ``--repeats`` calls after a warm-up
(compilation not counted; it is cached by content), their ratio; the gradient against
central finite differences of the forward objective (step 1e-6 in log space); then
``cosim tune``'s optimiser with the section's budget (wall time, evaluations, objective)
and Nelder-Mead with the same budget: the evaluations and wall time it needed to reach
the gradient result's objective, if it did. Every variant starts from its untuned
defaults (the parameter files of tuned.yaml are left out). The gradient error is
max_i |fd_i - ad_i| / max_i |ad_i| (norm-wise: a learning rate whose derivative is ~0
would make a component-wise ratio meaningless); cmac_smc's sign(s) makes finite
differences straddle switching points, so its error is large by construction.
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import numpy as np

from cosim.scenario import load_scenario
from cosim.tune.optimise import derivative_free, tune
from cosim.tune.problem import tune_problem

ROOT = Path(__file__).resolve().parents[1]


def _median_time(fn, z, repeats):
    fn(z)
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn(z)
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--variant", action="append")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--no-tune", action="store_true", help="costs and gradient check only")
    args = ap.parse_args()
    import dataclasses

    sc = load_scenario(ROOT / "scenarios" / "tuned.yaml")
    sc = dataclasses.replace(sc, variants=tuple(dataclasses.replace(v, overrides=()) for v in sc.variants))
    variants = args.variant or [v for v, p in sc.tune.parameters if p]
    print(f"{'variant':9} {'fwd s':>7} {'grad s':>7} {'ratio':>6} {'|fd-ad|/|ad|_inf':>17} "
          f"{'tune s':>7} {'evals':>6} {'J0':>9} {'J':>9}  {'Nelder-Mead to J':>22}")
    for v in variants:
        problem = tune_problem(sc, v)
        z = problem.nominal_z()
        t0 = time.perf_counter()
        problem.function()
        problem.forward()
        build = time.perf_counter() - t0
        fwd = _median_time(problem.forward(), z, args.repeats)
        grad = _median_time(problem.function(), z, args.repeats)
        dJ = np.asarray(problem.function()(z)[4], dtype=float).ravel()
        errs = []
        for i in range(len(z)):
            zp, zm = z.copy(), z.copy()
            zp[i] += 1e-6
            zm[i] -= 1e-6
            fd = (float(problem.forward()(zp)[0]) - float(problem.forward()(zm)[0])) / 2e-6
            errs.append(abs(fd - dJ[i]))
        err = max(errs) / max(np.max(np.abs(dJ)), 1e-300)
        line = f"{v:9} {fwd:7.3f} {grad:7.3f} {grad / fwd:6.2f} {err:17.2e}"
        if not args.no_tune:
            r = tune(problem)
            nm = derivative_free(problem, r.objective_final, sc.tune.evaluations * sc.tune.starts)
            reached = (f"{nm['reached_after']} evals {nm['reached_wall_s']:.1f} s" if nm["reached_after"]
                       else f"not in {nm['evaluations']} (best {nm['best']:.3g})")
            line += (f" {r.wall_s:7.1f} {r.evaluations:6d} {r.objective_initial:9.4g} {r.objective_final:9.4g}"
                     f"  {reached:>22}")
        print(line + f"   (build {build:.1f} s)", flush=True)


if __name__ == "__main__":
    main()
