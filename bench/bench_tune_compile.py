"""What a cold cache costs tests/tune: compiling each variant's tune gradient.

    python bench/bench_tune_compile.py [--variant pd cmac_smc] [--stop-time 0.4]

Per variant of scenarios/tuned_nominal.yaml cut to ``--stop-time`` (tests/tune uses
0.4 s): the time CasADi takes to generate the C of the objective-with-gradient function,
its size, the compile time at -O2 (what ``compiled_functions`` uses) and -O0, the cost
of one evaluation of each library, and whether the two give bit-identical outputs (they
should: both keep IEEE semantics, -ffp-contract=off). Nothing is cached: every compile
is timed from scratch in a temporary folder.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

import casadi as ca
import numpy as np

from cosim.master.engines.compiled import COMPILE_FLAGS, _generate
from cosim.scenario import load_scenario
from cosim.toolchain import find_c_compiler
from cosim.tune.problem import tune_problem

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--variant", nargs="+", default=["pd", "cmac_smc"])
    ap.add_argument("--stop-time", type=float, default=0.4)
    args = ap.parse_args()
    cc = find_c_compiler()
    if cc is None:
        raise SystemExit("bench_tune_compile: no C compiler")
    scenario = load_scenario(ROOT / "scenarios" / "tuned_nominal.yaml")
    print(f"{'variant':10} {'gen s':>6} {'C kB':>6} {'-O2 s':>6} {'-O0 s':>6} {'-O2 ms':>7} {'-O0 ms':>7}  identical")
    with tempfile.TemporaryDirectory() as tmp:
        for variant in args.variant:
            t0 = time.perf_counter()
            problem = tune_problem(scenario, variant, stop_time=args.stop_time)
            f = problem._graph(True)
            source = _generate("tune_gradient", [f])
            gen_s = time.perf_counter() - t0
            c = Path(tmp) / f"{variant}.c"
            c.write_text(source)
            compile_s, eval_ms, outputs = {}, {}, {}
            z = ca.DM(problem.nominal_z())
            for opt in ("-O2", "-O0"):
                lib = Path(tmp) / f"{variant}{opt}.so"
                t0 = time.perf_counter()
                subprocess.run([cc, opt, *COMPILE_FLAGS[1:], str(c), "-o", str(lib), "-lm"], check=True)
                compile_s[opt] = time.perf_counter() - t0
                g = ca.external(f.name(), str(lib))
                g(z)  # warm-up
                times = []
                for _ in range(5):
                    t0 = time.perf_counter()
                    out = g(z)
                    times.append(time.perf_counter() - t0)
                eval_ms[opt] = 1e3 * statistics.median(times)
                outputs[opt] = [np.asarray(o) for o in out]
            same = all(np.array_equal(a, b) for a, b in zip(outputs["-O2"], outputs["-O0"]))
            print(f"{variant:10} {gen_s:6.2f} {len(source) / 1e3:6.0f} {compile_s['-O2']:6.1f} "
                  f"{compile_s['-O0']:6.1f} {eval_ms['-O2']:7.1f} {eval_ms['-O0']:7.1f}  {same}")


if __name__ == "__main__":
    main()
