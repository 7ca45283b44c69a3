"""Nonlinear blocks (saturation, dead_zone, rate_limiter, quantizer): closed forms in a loop
of sources, quantizer ties (half away from zero, not numpy's half to even), the rate
limiter's per-step law, limits the wrong way round, linearize, every engine and FMU alike."""

import json
from decimal import ROUND_HALF_UP, Decimal

import numpy as np
import pytest
import yaml

from cosim.cli import main
from cosim.components import load
from cosim.errors import CosimError
from cosim.scenario import load_scenario

from block_runs import block_scenario, record

H = 1e-3
SINE = {"component": "sine", "parameters": {"amplitude": 2.0, "frequency": 1.5, "bias": 0.1}}
# -1 until 0.1 s, +1 until 0.5 s, then -1: a rise and a fall for the rate limiter
PULSE = {"component": "pulse", "parameters": {"amplitude": 2.0, "bias": -1.0, "period": 10.0,
                                               "duty": 0.04, "delay": 0.1}}
BLOCKS = {  # unit: (block, parameters, driver)
    "sat": ("saturation", {"lower": -0.7, "upper": 1.2}, "s"),
    "dz": ("dead_zone", {"start": -0.4, "end": 0.9}, "s"),
    "q": ("quantizer", {"interval": 0.3}, "s"),
    "rl": ("rate_limiter", {"rising": 5.0, "falling": -2.0, "initial": 0.0}, "p"),
}
WIRES = [f"{d}.y -> {u}.u" for u, (_, _, d) in BLOCKS.items()]


def _scenario(folder, units, connections, stop=2.0, name="nonlinear"):
    return block_scenario(folder, units, connections, stop=stop, step=H, name=name)


def _units(blocks=BLOCKS):
    return {"s": SINE, "p": PULSE} | {u: {"component": b, "parameters": p} for u, (b, p, _) in blocks.items()}


def _round_half_away(v: float) -> float:
    return float(Decimal(v).quantize(Decimal(1), rounding=ROUND_HALF_UP))  # exact decimal


def test_closed_forms(tmp_path):
    rec = record(_scenario(tmp_path, _units(), WIRES))
    s = rec.column("s.y")
    assert np.array_equal(rec.column("sat.y"), np.clip(s, -0.7, 1.2))
    assert np.array_equal(rec.column("dz.y"), np.where(s > 0.9, s - 0.9, np.where(s < -0.4, s + 0.4, 0.0)))
    q = np.array([0.3 * _round_half_away(v / 0.3) for v in s])
    assert np.array_equal(rec.column("q.y"), q) and len(np.unique(q)) == 14  # s in -1.9..2.1: levels -6..7 of 0.3


def test_rate_limiter_moves_at_its_rates_per_communication_step(tmp_path):
    rec = record(_scenario(tmp_path, _units(), WIRES))
    y, u = rec.column("rl.y"), rec.column("p.y")
    k = np.arange(len(y))
    assert u[99] == -1 and u[100] == 1 and u[499] == 1 and u[500] == -1
    # y_0 = initial; falls 2 h a step towards -1 (y_k uses the input held over the step to
    # t_k: Gauss-Seidel, the pulse's at t_k), rises 5 h a step from
    # step 100 until it reaches 1 (step 339: -0.198 + 240 * 0.005 > 1), falls from 500
    expect = np.select([k < 100, k < 339, k < 500],
                       [-2 * H * k, -0.198 + 5 * H * (k - 99), 1.0],
                       np.maximum(1.0 - 2 * H * (k - 499), -1.0))
    assert np.max(np.abs(y - expect)) < 1e-12
    assert y[0] == 0.0 and y[339] == 1.0 and y[1499] == -1.0 and y[-1] == -1.0
    assert np.min(np.diff(y)) > -2 * H - 1e-15 and np.max(np.diff(y)) < 5 * H + 1e-15


def test_rate_limiter_rule_is_per_step_of_length_h(tmp_path):
    """At h = 4 ms a step moves 4 times as far: the rates are per second, not per sample."""
    units = {"p": PULSE, "rl": {"component": "rate_limiter", "parameters": {"rising": 5.0}}}
    doc = {"name": "h4", "stop_time": 0.4, "step_size": 0.004, "components": units,
           "connections": ["p.y -> rl.u"]}
    (tmp_path / "h4.yaml").write_text(yaml.safe_dump(doc))
    y = record(load_scenario(tmp_path / "h4.yaml")).column("rl.y")
    assert np.allclose(np.diff(y[:25]), -1.0 * 0.004, rtol=1e-9)  # falling -1 (default)
    assert np.allclose(np.diff(y[25:60]), 5.0 * 0.004, rtol=1e-9)


def test_rate_limiter_substeps_add_up_to_the_whole_step():
    from cosim.master.units.inprocess import advance

    comp = load("rate_limiter")
    p = [0.3, -0.2, 0.0]
    for u, h, expect in ((5.0, 3.0, 0.9), (-5.0, 2.5, -0.5), (0.4, 3.0, 0.4)):  # 3 and 3 substeps
        x, y, codes = advance(comp, 0.0, [0.0], [u], p, h)
        assert abs(float(y) - expect) < 1e-15 and not np.any(np.array(codes)), (u, h)


@pytest.mark.parametrize("v, expect", [
    (0.5, 1.0), (-0.5, -1.0), (1.5, 2.0), (2.5, 3.0), (-2.5, -3.0), (0.49999999999999994, 0.0),
    (1.4999999999999998, 1.0), (0.0, 0.0), (-0.2, -0.0), (7.3, 7.0),
])
def test_quantizer_ties_round_away_from_zero(v, expect):
    comp = load("quantizer")
    assert float(comp.output(0.0, [], [v], [1.0])) == expect
    assert _round_half_away(v) == expect
    if abs(v) % 2 == 0.5:  # numpy (and Python) round half to even: 0.5 -> 0, 2.5 -> 2
        assert float(np.round(v)) != expect


def test_quantizer_with_an_interval_of_a_quarter():
    comp = load("quantizer")
    y = [float(comp.output(0.0, [], [v], [0.25])) for v in (0.125, -0.125, 0.375, 0.1249999)]
    assert y == [0.25, -0.25, 0.5, 0.0]


@pytest.mark.parametrize("block, params, words", [
    ("saturation", {"lower": 1.0, "upper": -1.0}, "saturation: lower limit above upper limit"),
    ("dead_zone", {"start": 0.5, "end": 0.1}, "dead_zone: start of the dead zone above its end"),
    ("quantizer", {"interval": 0.0}, "quantizer: interval must be > 0"),
])
@pytest.mark.parametrize("backend", ["inprocess", pytest.param("fmu", marks=pytest.mark.needs_cc)])
def test_inconsistent_parameters_fail_at_initialisation_with_one_line(tmp_path, block, params, words, backend):
    sc = _scenario(tmp_path, {"s": SINE, "b": {"component": block, "parameters": params}}, ["s.y -> b.u"])
    with pytest.raises(CosimError) as info:
        record(sc, "python", backend)
    assert words in str(info.value) and "\n" not in str(info.value)


@pytest.mark.parametrize("block, params, words", [
    ("rate_limiter", {"rising": -1.0}, "b.rising: must be >= 0, got -1.0"),
    ("rate_limiter", {"falling": 1.0}, "b.falling: must be <= 0, got 1.0"),
    ("quantizer", {"interval": -0.1}, "b.interval: must be >= 0, got -0.1"),
])
def test_out_of_range_parameters_are_refused_at_load(tmp_path, block, params, words):
    sc = _scenario(tmp_path, {"s": SINE, "b": {"component": block, "parameters": params}}, ["s.y -> b.u"])
    with pytest.raises(CosimError) as info:
        record(sc)
    assert words in str(info.value) and "nonlinear.yaml" in str(info.value)


def _d(tmp_path, block, u, *params):
    path = tmp_path / "lin.json"
    argv = ["linearize", block, "--u", str(u), "--json", str(path)] + (["--param", *params] if params else [])
    assert main(argv) == 0
    return json.loads(path.read_text())["D"]


@pytest.mark.parametrize("block, u, d", [
    ("saturation", 0.3, 1.0), ("saturation", 1.5, 0.0), ("saturation", -4.0, 0.0),
    ("dead_zone", 0.2, 0.0), ("dead_zone", 0.7, 1.0), ("dead_zone", -3.0, 1.0),
    ("quantizer", 0.3, 0.0), ("quantizer", 0.25, 0.0),
])
def test_linearize_gives_the_local_slope(tmp_path, block, u, d):
    assert _d(tmp_path, block, u) == [[d]]


def test_linearize_at_moved_limits(tmp_path):
    assert _d(tmp_path, "saturation", 1.5, "upper=2") == [[1.0]]
    assert _d(tmp_path, "dead_zone", 0.7, "end=1") == [[0.0]]


def test_linearize_of_the_rate_limiter_is_one_line(capsys):
    assert main(["linearize", "rate_limiter"]) == 1
    err = capsys.readouterr().err
    assert "discrete (no derivative)" in err and err.count("\n") == 1


# -- every engine and the FMUs -------------------------------------------------------------

@pytest.fixture(scope="module")
def fmus(catalog_fmu):
    """{(block, FMI version): FMU path}, each built once per session (conftest.py)."""
    return {(u, v): catalog_fmu(b, v) for u, (b, _, _) in BLOCKS.items() for v in ("2.0", "3.0")}


@pytest.mark.needs_cc
def test_every_engine_and_fmu_gives_the_in_process_recording_bit_for_bit(fmus, tmp_path):
    ref = record(_scenario(tmp_path, _units(), WIRES))
    assert np.array_equal(record(_scenario(tmp_path, _units(), WIRES), "fused").values, ref.values)
    drivers = {"s": SINE | {"backend": "fmu"}, "p": PULSE | {"backend": "fmu"}}
    for version in ("2.0", "3.0"):
        blocks = {u: {"fmu": str(fmus[u, version]), "parameters": p} for u, (_, p, _) in BLOCKS.items()}
        sc = _scenario(tmp_path, drivers | blocks, WIRES, name=f"fmu{version[0]}")
        for engine in ("python", "c"):
            rec = record(sc, engine, "fmu")
            assert rec.names == ref.names and np.array_equal(rec.time, ref.time)
            assert np.array_equal(rec.values, ref.values), (version, engine)
