"""`cosim fit` costs: 6 rig parameters from two 10 s experiments at 1 kHz.

    python bench/bench_fit.py [--system rig|rig_pd|toy] [--repeats 3] [--no-baselines] [--stop-time T]

The logs are made honestly: each experiment (``rig``: the PRBS and the chirp variants of
scenarios/rig_identification.yaml, the rig open loop in volts; ``rig_pd``: the PD loop of
scenarios/rig_nominal.yaml and of scenarios/rig_uncertain.yaml, disturbance from 4 s) is
run at "true" parameters away from the defaults (plant J1, J2 +20 %, srv02 Beq, tau_c
+30 %, Rm +10 %, link mass m3 +10 %) with the quantised encoders, and Gaussian noise of
1e-4 rad from a seed is added to the encoder angles. The fit compares the model's exact
joint angles (``plant.q1``, ``plant.q2``, noise 4.5e-4 rad: quantisation + noise) with
those columns, starting from the defaults; in the closed loop the encoders are set
unquantised in the fitted model (``set: {encoder.quantised: 0}``: a quantiser's
derivative is 0, it would cut the controller's feedback out of the Jacobian).

Measured, medians of ``--repeats``: setup with the first compile (a fresh cache, once),
setup on a warm cache, the fit (least_squares, exact forward-mode Jacobian); one
residual and one Jacobian evaluation; the Jacobian against central differences of the
residuals (step 1e-6 in z; max over columns of max|J - fd| / max|J|); then the same
problem with scipy's 2-point finite-difference Jacobian and with Nelder-Mead on the cost:
evaluations and wall time until they reach the exact fit's cost x (1 + 1e-6), if they do.
``--system toy`` runs the same on tests/toy_fit_system.py (3 parameters, one 10 s experiment).
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))  # the toy system

TRUTH = {"plant.J1": 1.2, "plant.J2": 1.2, "srv02.Beq": 1.3, "srv02.tau_c": 1.3, "srv02.Rm": 1.1, "plant.m3": 1.1}

IDENT_FIT = """
fit:
  parameters:
    plant.J1: {relative: 3, log: true}
    plant.J2: {relative: 3, log: true}
    srv02.Beq: {relative: 3, log: true}
    srv02.tau_c: {relative: 3, log: true}
    srv02.Rm: {relative: 2, log: true}
    plant.m3: {relative: 2, log: true}
  experiments:
    prbs:
      variant: prbs
      log: prbs.csv
      compare: {plant.q1: {column: q1_m, noise: 4.5e-4}, plant.q2: {column: q2_m, noise: 4.5e-4}}
    chirp:
      variant: chirp
      log: chirp.csv
      compare: {plant.q1: {column: q1_m, noise: 4.5e-4}, plant.q2: {column: q2_m, noise: 4.5e-4}}
  starts: 1
  max_evaluations: 50
"""

RIG_FIT = """
fit:
  parameters:
    plant.J1: {relative: 3, log: true}
    plant.J2: {relative: 3, log: true}
    srv02.Beq: {relative: 3, log: true}
    srv02.tau_c: {relative: 3, log: true}
    srv02.Rm: {relative: 2, log: true}
    plant.m3: {relative: 2, log: true}
  experiments:
    nominal:
      variant: pd
      log: nominal.csv
      set: {encoder.quantised: 0}
      compare: {plant.q1: {column: q1_m, noise: 5.0e-4}, plant.q2: {column: q2_m, noise: 5.0e-4}}
    uncertain:
      scenario: rig_uncertain.yaml
      variant: pd
      log: uncertain.csv
      set: {encoder.quantised: 0}
      compare: {plant.q1: {column: q1_m, noise: 5.0e-4}, plant.q2: {column: q2_m, noise: 5.0e-4}}
  starts: 1
  max_evaluations: 50
"""


def _log(folder: Path, scenario_path: Path, variant: str, values: dict, columns: dict, name: str, seed: int,
         noise: float) -> None:
    from cosim.scenario import load_scenario
    from cosim.scenario.batch import fused_variant

    fv = fused_variant(load_scenario(scenario_path), variant)
    rec = fv.run_batch([values])[0]
    assert rec.failure is None, rec.failure
    rng = np.random.default_rng(seed)
    data = [rec.time] + [rec.column(s) + noise * rng.standard_normal(rec.time.size) for s in columns.values()]
    np.savetxt(folder / f"{name}.csv", np.column_stack(data), delimiter=",",
               header=",".join(["time", *columns]), comments="", fmt="%.17g")


def _stop(text: str, stop: float | None) -> str:
    return text if stop is None else text.replace("stop_time: 10.0", f"stop_time: {stop}")


def ident_folder(folder: Path, stop: float | None = None) -> Path:
    """scenarios/rig_identification.yaml: PRBS and chirp voltages open loop."""
    from cosim.scenario import load_scenario
    from cosim.scenario.batch import fused_variant

    (folder / "rig_identification.yaml").write_text(
        _stop((ROOT / "scenarios" / "rig_identification.yaml").read_text(), stop))
    nominal = fused_variant(load_scenario(folder / "rig_identification.yaml"), "prbs")
    truth = {k: f * float(nominal.P[nominal.system.index(k)]) for k, f in TRUTH.items()}
    cols = {"q1_m": "encoder.q1_m", "q2_m": "encoder.q2_m"}
    for seed, variant in enumerate(("prbs", "chirp"), 1):
        _log(folder, folder / "rig_identification.yaml", variant, truth, cols, variant, seed, 1e-4)
    path = folder / "fit.yaml"
    path.write_text((folder / "rig_identification.yaml").read_text() + IDENT_FIT)
    return path, truth


def rig_folder(folder: Path, stop: float | None = None) -> Path:
    """The PD loops of scenarios/rig_nominal.yaml and rig_uncertain.yaml (closed loop)."""
    from cosim.scenario import load_scenario
    from cosim.scenario.batch import fused_variant

    for name in ("rig_nominal", "rig_uncertain"):
        (folder / f"{name}.yaml").write_text(_stop((ROOT / "scenarios" / f"{name}.yaml").read_text(), stop))
    nominal = fused_variant(load_scenario(folder / "rig_nominal.yaml"), "pd")
    truth = {k: f * float(nominal.P[nominal.system.index(k)]) for k, f in TRUTH.items()}
    cols = {"q1_m": "encoder.q1_m", "q2_m": "encoder.q2_m"}
    _log(folder, folder / "rig_nominal.yaml", "pd", truth, cols, "nominal", 1, 1e-4)
    _log(folder, folder / "rig_uncertain.yaml", "pd", truth, cols, "uncertain", 2, 1e-4)
    path = folder / "fit.yaml"
    path.write_text((folder / "rig_nominal.yaml").read_text() + RIG_FIT)
    return path, truth


def toy_folder(folder: Path, stop: float | None = None) -> Path:
    from toy_fit_system import FIT_SECTION, TRUTH as TOY_TRUTH, toy_fit_folder

    section = FIT_SECTION.replace("  starts: 2", "  starts: 1")
    return toy_fit_folder(folder, section=section, stop=stop or 10.0), {**TOY_TRUTH, "sines:plant.x0": 0.06}


def _median(fn, repeats):
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def _reached(trace, target, t0):
    for n, best, t in trace:
        if best <= target:
            return n, t - t0
    return None, None


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--system", choices=("rig", "rig_pd", "toy"), default="rig")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--stop-time", type=float, help="shorter experiments (s), for a quick look")
    ap.add_argument("--no-baselines", action="store_true")
    ap.add_argument("--nelder-mead-budget", type=int, default=2000)
    args = ap.parse_args(argv)
    work = Path(tempfile.mkdtemp(prefix="bench-fit-"))
    os.environ["XDG_CACHE_HOME"] = str(work / "cache")  # a fresh compile cache: the first compile is measured
    from cosim.fit.problem import fit_problem
    from cosim.fit.solve import Evaluator, fit
    from cosim.scenario import load_scenario

    path, truth = {"rig": ident_folder, "rig_pd": rig_folder, "toy": toy_folder}[args.system](work, args.stop_time)
    rows = []

    def setup():
        p = fit_problem(load_scenario(path))
        p.compile_mode()  # generates and compiles (or loads) every function
        return p

    t0 = time.perf_counter()
    problem = setup()
    cold = time.perf_counter() - t0
    warm, problem = _median(setup, args.repeats)
    n_p, N = len(problem.free), problem.n_residuals
    print(f"{args.system}: {n_p} parameters, {len(problem.experiments)} experiments, {N} residuals, "
          f"{problem.compile_mode()}")
    rows.append(("setup with the first compile (fresh cache)", f"{cold:.2f} s", "once"))
    rows.append(("setup, cached", f"{warm:.2f} s", "median"))
    z0 = problem.nominal_z()
    t_r, _ = _median(lambda: problem.residuals()(z0), max(args.repeats, 5))
    t_j, (r, J, _) = _median(lambda: problem.jacobian()(z0), max(args.repeats, 5))
    rows.append(("one residual evaluation", f"{t_r * 1e3:.1f} ms", "median"))
    rows.append(("one residual + Jacobian evaluation", f"{t_j * 1e3:.1f} ms", f"{t_j / t_r:.2f} x residual"))
    J = np.asarray(J)
    worst = 0.0
    for i in range(n_p):
        zp, zm = z0.copy(), z0.copy()
        zp[i] += 1e-6
        zm[i] -= 1e-6
        fd = (np.asarray(problem.residuals()(zp)[0]).ravel() - np.asarray(problem.residuals()(zm)[0]).ravel()) / 2e-6
        worst = max(worst, float(np.max(np.abs(J[:, i] - fd)) / np.max(np.abs(J[:, i]))))
    rows.append(("Jacobian vs central differences (max column rel. error)", f"{worst:.2e}", "step 1e-6 in z"))
    t_fit, result = _median(lambda: fit(problem), args.repeats)
    ev = result.evaluations
    rows.append(("fit, exact Jacobian (trf)", f"{t_fit:.2f} s",
                 f"{ev['jacobians']} Jacobians + {ev['residuals']} residuals, cost {result.cost_initial:.4g} -> "
                 f"{result.cost:.6g}"))
    rows.append(("fit, total with the first compile", f"{cold + t_fit:.2f} s", "goal < 20 s"))
    target = result.cost * (1 + 1e-6)
    if not args.no_baselines:
        from scipy.optimize import least_squares, minimize

        lo, hi = problem.bounds_z()
        e = Evaluator(problem)
        t0 = time.perf_counter()
        least_squares(e.fun, z0, jac="2-point", bounds=(lo, hi), method="trf", x_scale="jac",
                      max_nfev=problem.spec.max_evaluations * (n_p + 1))
        n, t = _reached(e.trace, target, t0)
        rows.append(("fit, scipy 2-point finite differences (trf)",
                     f"{t:.2f} s" if t is not None else f"not reached ({time.perf_counter() - t0:.1f} s)",
                     f"{n} residual evaluations to the same cost" if n else
                     f"best {e.best[0]:.6g} after {e.nfev} evaluations"))
        e = Evaluator(problem)
        t0 = time.perf_counter()
        minimize(lambda z: 0.5 * float(np.sum(e.fun(z) ** 2)), z0, method="Nelder-Mead",
                 bounds=list(zip(lo, hi)), options={"maxfev": args.nelder_mead_budget, "xatol": 1e-10,
                                                    "fatol": 1e-10})
        n, t = _reached(e.trace, target, t0)
        rows.append(("Nelder-Mead on the cost",
                     f"{t:.2f} s" if t is not None else f"not reached ({time.perf_counter() - t0:.1f} s)",
                     f"{n} evaluations to the same cost" if n else
                     f"best {e.best[0]:.6g} after {e.nfev} evaluations"))
    width = max(len(a) for a, _, _ in rows)
    print(f"{'what':<{width}}  {'value':>12}  note")
    for a, b, c in rows:
        print(f"{a:<{width}}  {b:>12}  {c}")
    print("\nestimates (truth, estimate, std error, |error| / std error):")
    for name, v, s in zip(result.names, result.estimates, result.std_errors):
        t = truth.get(name, float("nan"))
        print(f"  {name:<16} {t:12.6g} {v:12.6g} {s:10.3g} {abs(v - t) / s:6.2f}")
    for w in result.warnings:
        print(f"warning: {w}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
