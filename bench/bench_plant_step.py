"""Benchmark: cost of one plant step (RK4, 4 substeps, h = 1 ms) in compiled C, for the
projected form used by the plant vs the straightforward Lagrangian (Hessians of T through
the closed-form closure).

    python bench/bench_plant_step.py [--calls 200000] [--repeats 9] [--substeps 4]

Each form: CasADi C code generation, gcc -O2, a small C main calling the step in a loop
(state fed back, reset every 1000 calls so it stays at a regular pose), timed with
clock_gettime. Prints the median ns per call over the repeats, and the ratio.
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import subprocess
import tempfile
from pathlib import Path

import casadi as ca

from cosim.components.fivebar import NP, FiveBarParameters
from cosim.components.fivebar import dynamics, lagrangian
from cosim.components.fivebar.integrator import rk4_function

MAIN_C = r"""
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "step.h"

static double now(void) {
    struct timespec ts; clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

int main(int argc, char **argv) {
    long calls = atol(argv[1]);
    int repeats = atoi(argv[2]);
    casadi_int sz_arg, sz_res, sz_iw, sz_w;
    FN_work(&sz_arg, &sz_res, &sz_iw, &sz_w);
    casadi_real *w = malloc(sizeof(casadi_real) * (sz_w + 1));
    casadi_int *iw = malloc(sizeof(casadi_int) * (sz_iw + 1));
    const casadi_real **arg = malloc(sizeof(void *) * (sz_arg + 1));
    casadi_real **res = malloc(sizeof(void *) * (sz_res + 1));
    double x0[4] = {X0}, x[4], xn[4], u[4] = {U}, p[NPAR] = {P}, h = 1e-3;
    double checksum = 0;
    for (int r = 0; r < repeats; ++r) {
        for (int i = 0; i < 4; ++i) x[i] = x0[i];
        double t0 = now();
        for (long k = 0; k < calls; ++k) {
            arg[0] = x; arg[1] = u; arg[2] = p; arg[3] = &h; res[0] = xn;
            FN(arg, res, iw, w, 0);
            if (k % 1000 == 999) { for (int i = 0; i < 4; ++i) x[i] = x0[i]; }
            else { for (int i = 0; i < 4; ++i) x[i] = xn[i]; }
        }
        double t1 = now();
        checksum += x[0];
        printf("%.3f\n", 1e9 * (t1 - t0) / calls);
    }
    fprintf(stderr, "checksum %.17g\n", checksum);
    return 0;
}
"""


def _fmt(values) -> str:
    return ", ".join(repr(float(v)) for v in values)


def time_step(fn: ca.Function, folder: Path, calls: int, repeats: int) -> list[float]:
    """ns per call of ``fn``(x, u, p, h) compiled with gcc -O2, one value per repeat."""
    folder.mkdir(parents=True, exist_ok=True)
    gen = ca.CodeGenerator("step.c", {"with_header": True})
    gen.add(fn)
    gen.generate(str(folder) + "/")
    params = FiveBarParameters()
    x0 = [params.q1_0, params.q2_0, 0.3, -0.2]
    g0 = [0.0689, -0.0679]  # about gravity compensation at the default pose (N.m)
    main = (MAIN_C.replace("FN", fn.name()).replace("X0", _fmt(x0)).replace("NPAR", str(NP))
            .replace("{U}", "{" + _fmt([-g0[0], -g0[1], 0.0, 0.0]) + "}")
            .replace("{P}", "{" + _fmt(params.vector()) + "}"))
    (folder / "main.c").write_text(main)
    exe = folder / "bench"
    subprocess.run(["gcc", "-O2", "-o", str(exe), str(folder / "main.c"), str(folder / "step.c"), "-lm"],
                   check=True)
    out = subprocess.run([str(exe), str(calls), str(repeats)], check=True, capture_output=True, text=True)
    return [float(line) for line in out.stdout.split()]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--calls", type=int, default=200_000)
    ap.add_argument("--repeats", type=int, default=9)
    ap.add_argument("--substeps", type=int, default=4)
    args = ap.parse_args()
    if shutil.which("gcc") is None:
        raise SystemExit("bench_plant_step: needs gcc")
    forms = {
        "projected (plant)": rk4_function(dynamics.ode, 4, 4, NP, args.substeps, "step_projected"),
        "Lagrangian (Hessians)": rk4_function(lagrangian.lagrangian_ode, 4, 4, NP, args.substeps,
                                              "step_lagrangian"),
    }
    medians = {}
    with tempfile.TemporaryDirectory() as tmp:
        for label, fn in forms.items():
            runs = time_step(fn, Path(tmp) / fn.name(), args.calls, args.repeats)
            medians[label] = statistics.median(runs)
            print(f"{label:24s} {fn.n_instructions():6d} SX instructions  "
                  f"median {medians[label]:8.1f} ns/step  (min {min(runs):.1f}, max {max(runs):.1f})")
    a, b = medians.values()
    print(f"ratio Lagrangian / projected: {b / a:.2f}  (RK4, {args.substeps} substeps, h = 1 ms)")


if __name__ == "__main__":
    main()
