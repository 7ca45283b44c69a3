"""Every scenario in scenarios/, every variant, on every engine: the fused and c engines
against the Python loop on the same units, every recorded signal over the run (cut to
5 s, past the uncertainty's switch-on at 4 s). Bit-identical: the same arithmetic in the
same order (CasADi SX, C without contraction)."""

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from cosim.scenario import load_scenario, run_variant
from cosim.sweep import is_sweep_file

pytestmark = pytest.mark.needs_cc

# Every run is cut to CUT seconds: the four runs of a 10 s variant at full length cost
# 6.7 s instead of 4.4 s here, some 75 s more for the 32 such variants (measured once at full
# length: fused, c and the python loop on FMUs bit-identical on all 36 variants, 116 s).
CUT = 5.0  # s

SCENARIOS = sorted(p for p in (Path(__file__).resolve().parents[2] / "scenarios").glob("*.yaml")
                   if not is_sweep_file(p))  # a sweep file names one of these


def _cases():
    for path in SCENARIOS:
        sc = load_scenario(path)
        for v in sc.variant_names():
            yield pytest.param(path, v, id=f"{path.stem}-{v}")


def _run(sc, variant, engine, backend="auto", algorithm=None):
    sc = dataclasses.replace(sc, engine=engine, backend=backend, algorithm=algorithm or sc.algorithm,
                             stop_time=min(sc.stop_time, sc.start_time + CUT))
    return run_variant(sc, sc.variant(variant)).recording


@pytest.mark.parametrize("path, variant", list(_cases()))
def test_fused_and_c_equal_the_python_loop(path, variant):
    sc = load_scenario(path)
    py_inprocess = _run(sc, variant, "python", "inprocess")
    py_fmu = _run(sc, variant, "python", "fmu")
    fused = _run(sc, variant, "fused")
    c = _run(sc, variant, "c")
    assert fused.engine == "fused (compiled C)" and c.engine == "c"
    steps = round(min(sc.stop_time - sc.start_time, CUT) / sc.step_size)  # replay.yaml: 2 s
    assert py_inprocess.completed and len(py_inprocess.time) == steps + 1 and steps >= 2000
    assert np.array_equal(fused.values, py_inprocess.values)
    assert np.array_equal(c.values, py_fmu.values)
    assert np.array_equal(py_fmu.values, py_inprocess.values)


@pytest.mark.parametrize("variant", ["cmac_sd", "cmac_smc"])
def test_jacobi_on_every_engine(variant):
    sc = load_scenario(SCENARIOS[0].parent / "uncertain.yaml")
    runs = {e: _run(sc, variant, e, "inprocess" if e in ("python", "fused") else "fmu", "jacobi")
            for e in ("python", "fused", "c")}
    gs = _run(sc, variant, "fused")
    assert np.array_equal(runs["fused"].values, runs["python"].values)
    assert np.array_equal(runs["c"].values, runs["python"].values)
    assert not np.array_equal(gs.values, runs["python"].values)  # Jacobi is not Gauss-Seidel
