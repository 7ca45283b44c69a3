"""Source blocks (constant, step, ramp, sine, pulse): closed forms on the master's clock,
switching instants on the step the user expects (1 ns early, as the excitation), declared
ranges and status errors, linearize, and the same recording on every engine and FMU."""

import math
from fractions import Fraction

import numpy as np
import pytest

from cosim.cli import main
from cosim.components import load
from cosim.components.block import BlockOptionsError
from cosim.components.excitation import SLACK
from cosim.errors import CosimError

from block_runs import block_scenario, record

H = 1e-3
BLOCKS = ("constant", "step", "ramp", "sine", "pulse")
# one unit of each block, at values other than the defaults
UNITS = {
    "c": ("constant", {"value": -2.5}),
    "st": ("step", {"initial": 0.5, "final": -1.5, "step_time": 0.29}),
    "r": ("ramp", {"slope": 3.0, "start_time": 0.1, "initial": 0.25}),
    "s": ("sine", {"amplitude": 2.0, "frequency": 3.0, "phase": 0.4, "bias": 0.1}),
    "p": ("pulse", {"amplitude": 2.0, "period": 0.01, "duty": 0.3, "delay": 0.005, "bias": -1.0}),
}


def _scenario(folder, units, stop=0.5, name="sources"):
    return block_scenario(folder, units, stop=stop, step=H, name=name)


def _catalog_units(units=UNITS):
    return {u: {"component": block, "parameters": params} for u, (block, params) in units.items()}


def _switch_step(instant: float) -> int:
    """The first clock step k with k h >= instant, in exact decimal arithmetic."""
    return math.ceil(Fraction(repr(instant)) / Fraction(repr(H)))


def test_closed_forms_on_the_master_clock(tmp_path):
    rec = record(_scenario(tmp_path, _catalog_units()))
    t = rec.time
    k = np.arange(len(t))
    assert np.array_equal(rec.column("c.y"), np.full(len(t), -2.5))
    assert np.array_equal(rec.column("st.y"), np.where(k >= _switch_step(0.29), -1.5, 0.5))
    ramp = np.where(t <= 0.1, 0.25, 0.25 + 3.0 * (t - 0.1))
    assert np.max(np.abs(rec.column("r.y") - ramp)) < 1e-14
    # frequency in Hz: 3 cycles a second (sin(3 t) in rad/s would be off by ~4)
    sine = 0.1 + 2.0 * np.sin(2 * np.pi * 3.0 * t + 0.4)
    assert np.max(np.abs(rec.column("s.y") - sine)) < 1e-12
    assert np.max(np.abs(rec.column("s.y") - (0.1 + 2.0 * np.sin(3.0 * t + 0.4)))) > 1.0
    # pulse: 10 steps a period, on for 3 of them, first edge at step 5
    on = (k >= 5) & ((k - 5) % 10 < 3)
    assert np.array_equal(rec.column("p.y"), np.where(on, 1.0, -1.0))


# 1.026 and 1.034: the unit's clock t_(k-1) + h reads just below them (see below)
INSTANTS = [0.29, 0.3, 0.147, 0.0115, 1.026, 1.034]


@pytest.mark.parametrize("instant", INSTANTS)
def test_step_lands_on_the_first_clock_step_at_or_after_its_time(tmp_path, instant):
    sc = _scenario(tmp_path, _catalog_units({"st": ("step", {"step_time": instant})}), stop=1.1)
    y = record(sc).column("st.y")
    k = _switch_step(instant)
    assert np.all(y[:k] == 0.0) and np.all(y[k:] == 1.0), instant


def test_the_slack_is_needed_on_this_clock():
    # a unit reads its outputs at t_(k-1) + h (t_(k-1) = (k-1) h from the master), which
    # rounds below k h for these: without the 1 ns the step would come a step late there
    late = [x for x in INSTANTS if (_switch_step(x) - 1) * H + H < x]
    assert late == [1.026, 1.034] and SLACK < H * 1e-3


def test_pulse_edges_over_many_periods_with_a_period_that_is_not_binary(tmp_path):
    # period 0.03 s = 30 steps, duty 0.1 = 3 steps, delay 0.017 s = 17 steps
    sc = _scenario(tmp_path, _catalog_units({"p": ("pulse", {"period": 0.03, "duty": 0.1,
                                                              "delay": 0.017})}), stop=3.0)
    y = record(sc).column("p.y")
    k = np.arange(len(y))
    on = (k >= 17) & ((k - 17) % 30 < 3)
    assert np.array_equal(y, np.where(on, 1.0, 0.0))
    assert on.sum() == 3 * 100  # 3 steps in each of 100 periods (the last starts at 2.987 s)


def test_pulse_duty_zero_and_one_are_off_and_on(tmp_path):
    sc = _scenario(tmp_path, _catalog_units({"off": ("pulse", {"duty": 0.0, "period": 0.01}),
                                             "on": ("pulse", {"duty": 1.0, "period": 0.01})}), stop=0.1)
    rec = record(sc)
    assert np.all(rec.column("off.y") == 0.0) and np.all(rec.column("on.y") == 1.0)


def test_out_of_range_parameters_are_refused_at_load_with_one_line(tmp_path):
    for params, words in (({"period": -1.0}, "p.period: must be >= 0"),
                          ({"duty": 1.5}, "p.duty: must be within 0..1")):
        with pytest.raises(CosimError) as info:
            record(_scenario(tmp_path, _catalog_units({"p": ("pulse", params)})))
        assert words in str(info.value) and "sources.yaml" in str(info.value)
        assert "\n" not in str(info.value)


def test_a_zero_period_is_a_status_error_at_the_start(tmp_path):
    """0 is inside the declared 0..inf (min is inclusive) but divides: status 2."""
    sc = _scenario(tmp_path, _catalog_units({"p": ("pulse", {"period": 0.0})}))
    with pytest.raises(CosimError, match="pulse: period must be > 0"):
        record(sc)
    comp = load("pulse")
    assert int(comp.status(0.0, [], [], [1.0, 0.0, 0.5, 0.0, 0.0])) == 2
    assert int(comp.status(0.0, [], [], comp.default_parameters())) == 0


@pytest.mark.parametrize("block", BLOCKS)
def test_sources_take_only_a_unit_option(block):
    with pytest.raises(BlockOptionsError) as info:
        load(block, amplitude=2)
    assert str(info.value) == f"component {block!r}: unknown option(s) amplitude; known: unit"
    comp = load(block)
    assert comp.inputs == () and comp.names("outputs") == ("y",) and comp.states == ()


def test_linearize_of_a_source_is_one_line(capsys):
    assert main(["linearize", "sine"]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "has no inputs and no states" in err


# -- every engine and the FMUs -------------------------------------------------------------

@pytest.fixture(scope="module")
def fmus(catalog_fmu):
    """{(block, FMI version): FMU path}, each built once per session (conftest.py)."""
    return {(b, v): catalog_fmu(b, v) for b in BLOCKS for v in ("2.0", "3.0")}


@pytest.mark.needs_cc
def test_every_engine_and_fmu_gives_the_in_process_recording_bit_for_bit(fmus, tmp_path):
    ref = record(_scenario(tmp_path, _catalog_units()))
    assert np.array_equal(record(_scenario(tmp_path, _catalog_units()), "fused").values, ref.values)
    for version in ("2.0", "3.0"):
        units = {u: {"fmu": str(fmus[block, version]), "parameters": params}
                 for u, (block, params) in UNITS.items()}
        sc = _scenario(tmp_path, units, name=f"fmu{version[0]}")
        for engine in ("python", "c"):
            rec = record(sc, engine, "fmu")
            assert np.array_equal(rec.time, ref.time)
            assert np.array_equal(rec.values, ref.values), (version, engine)
    assert all(np.ptp(ref.column(f"{u}.y")) > 0.5 for u in UNITS if u != "c")  # signals ran
