"""Arithmetic blocks (gain, sum, product): exact closed forms in a loop of sources, the
division-by-zero status, option errors, linearize's D, and every engine and FMU alike."""

import json

import numpy as np
import pytest

from cosim.build import build_fmu
from cosim.cli import main
from cosim.components import load
from cosim.components.block import BlockOptionsError

from block_runs import block_scenario, record

H = 1e-3
DRIVERS = {
    "s": {"component": "sine", "parameters": {"amplitude": 1.5, "frequency": 2.0, "bias": 0.2}},
    "r": {"component": "ramp", "parameters": {"slope": -0.75, "initial": 0.3}},
    "c": {"component": "constant", "parameters": {"value": 1.25}},
}
BLOCKS = {  # unit: (block, options, parameters)
    "g": ("gain", {"gains": [2.0, -0.5, 3.0]}, {"k2": -4.0}),
    "sm": ("sum", {"signs": "+-+"}, {}),
    "pr": ("product", {"ops": ["*", "*", "/"]}, {}),
}
WIRES = ["s.y -> g.u1", "r.y -> g.u2", "c.y -> g.u3",
         "s.y -> sm.u1", "r.y -> sm.u2", "c.y -> sm.u3",
         "s.y -> pr.u1", "r.y -> pr.u2", "c.y -> pr.u3"]


def _scenario(folder, units, connections, stop=1.0, name="arith"):
    return block_scenario(folder, units, connections, stop=stop, step=H, name=name)


def _catalog_blocks():
    return {u: {"component": b, "options": o, "parameters": p} for u, (b, o, p) in BLOCKS.items()}


def test_closed_forms_bit_for_bit(tmp_path):
    rec = record(_scenario(tmp_path, DRIVERS | _catalog_blocks(), WIRES))
    s, r, c = (rec.column(f"{u}.y") for u in "src")
    assert np.ptp(s) > 2 and np.ptp(r) > 0.5
    # gains: the option's defaults, k2 overridden as a parameter
    for name, k, u in (("g.y1", 2.0, s), ("g.y2", -4.0, r), ("g.y3", 3.0, c)):
        assert np.array_equal(rec.column(name), k * u), name
    assert np.array_equal(rec.column("sm.y"), s - r + c)
    assert np.array_equal(rec.column("pr.y"), s * r / c)


def test_a_divisor_at_zero_stops_the_run_with_one_line(tmp_path):
    # r = 0.3 - 0.75 t is never exactly 0 on this clock; 0.5 - 20 t is 0 at t = 0.025 s
    units = {"s": DRIVERS["s"], "r": {"component": "ramp", "parameters": {"slope": -20.0, "initial": 0.5}},
             "pr": {"component": "product", "options": {"ops": "*/"}}}
    rec = record(_scenario(tmp_path, units, ["s.y -> pr.u1", "r.y -> pr.u2"], stop=0.1),
                  completed=False)
    message = str(rec.failure)
    assert "product: input u2 divides and is 0" in message and "\n" not in message
    assert abs(rec.failure.time - 0.024) < 1e-12 and np.all(np.isfinite(rec.column("pr.y")))
    comp = load("product", ops="*/")
    assert int(comp.status(0.0, [], [1.0, 0.0], [])) == 2
    assert int(comp.status(0.0, [], [0.0, 1.0], [])) == 0  # a zero factor is fine
    assert comp.default_parameters() == [] and [v.start for v in comp.inputs] == [1.0, 1.0]


def test_names_follow_the_library_rule():
    assert load("gain").names("inputs") == ("u",) and load("gain").names("parameters") == ("k",)
    g = load("gain", n=2)
    assert g.names("inputs") == ("u1", "u2") and g.names("outputs") == ("y1", "y2")
    assert g.names("parameters") == ("k1", "k2") and g.default_parameters() == [1.0, 1.0]
    assert load("sum", signs="-").names("inputs") == ("u",)
    assert load("sum", signs="++-").names("inputs") == ("u1", "u2", "u3")


@pytest.mark.parametrize("block, options, words", [
    ("gain", {"n": 2, "gains": [1, 2, 3]}, "option 'n' (2) differs from the 3 'gains'"),
    ("gain", {"n": 0}, "option 'n' must be a positive integer"),
    ("gain", {"gains": []}, "option 'gains' must be a non-empty list of finite numbers"),
    ("gain", {"gains": [1, float("nan")]}, "option 'gains' must be"),
    ("gain", {"k": 2}, "unknown option(s) k; known: gains, input_unit, n, output_unit"),
    ("sum", {"signs": "+*"}, "option 'signs' must be a non-empty string or list of '+' and '-'"),
    ("sum", {"signs": ""}, "option 'signs' must be"),
    ("product", {"ops": "*+"}, "option 'ops' must be a non-empty string or list of '*' and '/'"),
])
def test_bad_options_are_one_line_naming_block_and_option(block, options, words):
    with pytest.raises(BlockOptionsError) as info:
        load(block, **options)
    message = str(info.value)
    assert words in message and message.startswith(f"component {block!r}") and "\n" not in message


def _linearize(tmp_path, *argv):
    path = tmp_path / "lin.json"
    assert main(["linearize", *argv, "--json", str(path)]) == 0
    data = json.loads(path.read_text())
    assert data["A"] == [] and data["B"] == []
    return np.array(data["D"])


def test_linearize_gives_the_closed_form_d(tmp_path):
    D = _linearize(tmp_path, "gain", "--option", "n=3", "--u", "1", "2", "3", "--param", "k1=2.5", "k3=-7")
    assert np.array_equal(D, np.diag([2.5, 1.0, -7.0]))
    assert np.array_equal(_linearize(tmp_path, "sum", "--option", "signs=+--", "--u", "4", "5", "6"),
                          [[1.0, -1.0, -1.0]])
    D = _linearize(tmp_path, "product", "--option", "ops=*/", "--u", "3", "2")
    assert np.allclose(D, [[1 / 2, -3 / 4]], rtol=1e-15, atol=0)


# -- every engine and the FMUs -------------------------------------------------------------

@pytest.fixture(scope="module")
def fmus():
    """{(unit, FMI version): FMU path} of the blocks with their options, built once."""
    return {(u, v): build_fmu(load(b, **o), fmi_version=v)
            for u, (b, o, _) in BLOCKS.items() for v in ("2.0", "3.0")}


@pytest.mark.needs_cc
def test_every_engine_and_fmu_gives_the_in_process_recording_bit_for_bit(fmus, tmp_path):
    ref = record(_scenario(tmp_path, DRIVERS | _catalog_blocks(), WIRES))
    fused = record(_scenario(tmp_path, DRIVERS | _catalog_blocks(), WIRES), "fused")
    assert np.array_equal(fused.values, ref.values)
    drivers = {u: d | {"backend": "fmu"} for u, d in DRIVERS.items()}
    for version in ("2.0", "3.0"):
        blocks = {u: {"fmu": str(fmus[u, version]), "parameters": p} for u, (_, _, p) in BLOCKS.items()}
        sc = _scenario(tmp_path, drivers | blocks, WIRES, name=f"fmu{version[0]}")
        for engine in ("python", "c"):
            rec = record(sc, engine, "fmu")
            assert rec.names == ref.names and np.array_equal(rec.time, ref.time)
            assert np.array_equal(rec.values, ref.values), (version, engine)
