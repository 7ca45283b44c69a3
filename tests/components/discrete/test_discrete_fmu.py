"""The discrete blocks as FMUs (FMI 2.0 and 3.0): the in-process unit's outputs bit for
bit (Gauss-Seidel, a step that does not divide dt), DefaultExperiment stepSize = dt, and
the three engines bit-identical."""

import numpy as np
import pytest
from fmpy import read_model_description

from cosim.build import build_fmu
from cosim.components import load

from block_runs import block_scenario, record

pytestmark = pytest.mark.needs_cc

CASES = {
    "unit_delay": {"channels": 2},
    "zero_order_hold": {"dt": 0.01},
    "discrete_transfer_function": {"num": [1.0, 0.2, 0.1], "den": [1.0, -1.2, 0.5], "dt": 0.01},  # D = 1
    "discrete_state_space": {"A": [[0.9, 0.2], [-0.1, 0.8]], "B": [[1.0, 0.0], [0.5, 1.0]],
                             "C": [[1.0, 0.0]], "D": [[0.0, 0.3]], "x0": [0.3, -0.2], "dt": 0.01},
}
SOURCE = {"component": "excitation", "options": {"signal": "multisine", "channels": 2, "harmonics": [1, 4]},
          "parameters": {"f_base": 3.0}}


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    out = tmp_path_factory.mktemp("discrete_fmus")
    return {case: {v: build_fmu(load(case, **o), out / case / v, fmi_version=v) for v in ("2.0", "3.0")}
            for case, o in CASES.items()}


def _record(tmp_path, case, unit, engine="python"):
    c = load(case, **CASES[case])
    links = [f"src.u{i + 1} -> blk.{n}" for i, n in enumerate(c.names("inputs"))]
    sc = block_scenario(tmp_path, {"src": SOURCE, "blk": unit}, links, stop=0.3, step=0.004,
                        name=f"{case}_{engine}")
    return c, record(sc, engine, "fmu" if engine == "c" else None)


@pytest.mark.parametrize("version", ["2.0", "3.0"])
@pytest.mark.parametrize("case", list(CASES))
def test_fmu_outputs_equal_the_in_process_unit_bit_for_bit(fmus, case, version, tmp_path):
    c, ref = _record(tmp_path, case, {"component": case, "options": CASES[case], "backend": "inprocess"})
    _, got = _record(tmp_path, case, {"fmu": str(fmus[case][version])})
    for n in c.names("outputs"):
        a, b = ref.column(f"blk.{n}"), got.column(f"blk.{n}")
        assert np.array_equal(a, b), n
        assert np.ptp(a) > 0.05, n
    md = read_model_description(str(fmus[case][version]))
    dt = CASES[case].get("dt")
    if dt is not None:  # the sample period is the FMU's DefaultExperiment stepSize
        assert float(md.defaultExperiment.stepSize) == dt


def test_three_engines_agree_bit_for_bit(tmp_path):
    case = "discrete_transfer_function"
    recs = {e: _record(tmp_path, case, {"component": case, "options": CASES[case]}, engine=e)[1]
            for e in ("python", "fused", "c")}
    for e in ("fused", "c"):
        assert np.array_equal(recs[e].values, recs["python"].values), e
