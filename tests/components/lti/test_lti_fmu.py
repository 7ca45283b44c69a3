"""The continuous LTI blocks as FMUs (FMI 2.0 and 3.0, built by the project's builder)
give the in-process unit's outputs bit for bit, and declare D's feedthrough."""

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from cosim.build import build_fmu
from cosim.components import load

from block_runs import block_scenario, record

pytestmark = pytest.mark.needs_cc

CASES = {
    "transfer_function": {"num": [1.0, 0.5, 4.0], "den": [1.0, 0.4, 4.0]},          # D = 1
    "state_space": {"A": [[0.0, 1.0], [-9.0, -0.6]], "B": [[0.0, 0.0], [1.0, 2.0]],
                    "C": [[1.0, 0.0], [0.0, 1.0]], "D": [[0.0, 0.0], [0.0, 0.3]], "x0": [0.5, 0.0]},
    "transfer_function_rk4": {"num": [3.0], "den": [1.0, 3.0], "method": "rk4", "max_step": 2.5e-4},
}
SOURCE = {"component": "excitation", "options": {"signal": "multisine", "channels": 2, "harmonics": [1, 6]},
          "parameters": {"f_base": 2.0}}


def block_of(case):
    return case.removesuffix("_rk4")


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    out = tmp_path_factory.mktemp("lti_fmus")
    built = {}
    for case, options in CASES.items():
        c = load(block_of(case), **options)
        built[case] = {v: build_fmu(c, out / case / v, fmi_version=v) for v in ("2.0", "3.0")}
    return built


def _record(tmp_path, case, unit):
    c = load(block_of(case), **CASES[case])
    links = [f"src.u{i + 1} -> blk.{n}" for i, n in enumerate(c.names("inputs"))]
    sc = block_scenario(tmp_path, {"src": SOURCE, "blk": unit}, links, stop=0.5, step=0.001, name=case)
    return c, record(sc, "python", None)


@pytest.mark.parametrize("version", ["2.0", "3.0"])
@pytest.mark.parametrize("case", list(CASES))
def test_fmu_outputs_equal_the_in_process_unit_bit_for_bit(fmus, case, version, tmp_path):
    fmu = fmus[case][version]
    if version == "2.0":
        assert validate_fmu(str(fmu)) == []
    c, ref = _record(tmp_path, case, {"component": block_of(case), "options": CASES[case],
                                      "backend": "inprocess"})
    _, got = _record(tmp_path, case, {"fmu": str(fmu)})
    assert np.array_equal(ref.time, got.time)
    for n in c.names("outputs"):
        a, b = ref.column(f"blk.{n}"), got.column(f"blk.{n}")
        assert np.array_equal(a, b), n
        assert np.ptp(a) > 0.05, n  # the block responded


def test_fmu_model_structure_lists_feedthrough_where_D_is_nonzero(fmus):
    md = read_model_description(str(fmus["state_space"]["2.0"]))
    deps = {o.variable.name: sorted(d.name for d in o.dependencies if d.causality == "input")
            for o in md.outputs}
    assert deps == {"y1": [], "y2": ["u2"]}


def test_three_engines_agree_bit_for_bit(tmp_path):
    units = {"src": SOURCE,
             "tf": {"component": "transfer_function", "options": CASES["transfer_function"]},
             "ss": {"component": "state_space", "options": CASES["state_space"]}}
    links = ["src.u1 -> tf.u", "tf.y -> ss.u1", "src.u2 -> ss.u2"]
    recs = {}
    for engine in ("python", "fused", "c"):
        sc = block_scenario(tmp_path, units, links, stop=0.3, step=0.001, name=engine)
        recs[engine] = record(sc, engine, "fmu" if engine == "c" else None)
        assert recs[engine].engine.startswith(engine)
    for engine in ("fused", "c"):
        assert np.array_equal(recs[engine].values, recs["python"].values), engine
    assert np.ptp(recs["python"].column("ss.y2")) > 0.05
