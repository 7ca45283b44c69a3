"""The block library's unit rule (components/block.py): one option name per role across
sources, arithmetic, nonlinear, lti, pid, noise and discrete, parameter units derived from the signals', bad
unit strings refused with one line, and the units reaching the FMUs' model descriptions
(FMI 2.0 and 3.0) and the recorded signals on every backend."""

import pytest
import yaml
from fmpy import read_model_description

from cosim.components import load
from cosim.components.block import BlockOptionsError, derived_unit, unit_option
from cosim.errors import CosimError
from cosim.options import OptionsError
from cosim.scenario import load_scenario, run_scenario


def _units(c):
    return {v.name: v.unit for v in c.parameters + c.inputs + c.outputs + c.states}


@pytest.mark.parametrize("terms, unit", [
    ((("V", 1), ("rad", -1)), "V/rad"),                 # a gain, Kp
    ((("", 1), ("s", -1)), "1/s"),                      # a rate of a unitless signal
    ((("rad", 1), ("s", -1)), "rad/s"),
    ((("V", 1), ("rad", -1), ("s", -1)), "V/rad.s"),    # Ki
    ((("V", 1), ("rad", -1), ("s", 1)), "V.s/rad"),     # Kd
    ((("rad/s", 2), ("s", 1)), "rad2/s"),               # a PSD of a rate: s cancels
    ((("V", 1), ("V", -1)), ""),
])
def test_derived_units(terms, unit):
    assert derived_unit(*terms) == unit


@pytest.mark.parametrize("name, options, expected", [
    ("step", {"unit": "rad"}, {"y": "rad", "initial": "rad", "final": "rad", "step_time": "s"}),
    ("ramp", {"unit": "m"}, {"y": "m", "slope": "m/s", "initial": "m", "start_time": "s"}),
    ("sine", {"unit": "V"}, {"y": "V", "amplitude": "V", "bias": "V", "frequency": "Hz", "phase": "rad"}),
    ("pulse", {"unit": "A"}, {"y": "A", "amplitude": "A", "bias": "A", "duty": "", "period": "s"}),
    ("constant", {"unit": "N.m"}, {"y": "N.m", "value": "N.m"}),
    ("saturation", {"unit": "V"}, {"u": "V", "y": "V", "lower": "V", "upper": "V"}),
    ("dead_zone", {"unit": "V"}, {"u": "V", "y": "V", "start": "V", "end": "V"}),
    ("quantizer", {"unit": "rad"}, {"u": "rad", "y": "rad", "interval": "rad"}),
    ("rate_limiter", {"unit": "V"}, {"u": "V", "y": "V", "rising": "V/s", "falling": "V/s",
                                     "initial": "V", "y_last": "V"}),
    ("sum", {"signs": "+-", "unit": "rad"}, {"u1": "rad", "u2": "rad", "y": "rad"}),
    ("gain", {"gains": [2, 3], "input_unit": "rad", "output_unit": ["V", "A"]},
     {"u1": "rad", "u2": "rad", "y1": "V", "y2": "A", "k1": "V/rad", "k2": "A/rad"}),
    ("product", {"ops": "*/", "input_unit": ["V", "A"]}, {"u1": "V", "u2": "A", "y": "V/A"}),
    ("product", {"ops": "**", "input_unit": ["V", "A"], "output_unit": "W"}, {"y": "W"}),
    ("transfer_function", {"input_unit": "V", "output_unit": "rad"}, {"u": "V", "y": "rad", "x1": ""}),
    ("state_space", {"A": [[-1]], "B": [[1, 1]], "C": [[1], [2]], "D": [[0, 0], [0, 0]],
                     "input_unit": ["V", "A"], "output_unit": "rad"},
     {"u1": "V", "u2": "A", "y1": "rad", "y2": "rad"}),
    # pid: gains output/input (times 1/s, s), limits and the integrator in the output's
    # unit, the filter state F integrates D (a term of u): u.s
    ("pid", {"input_unit": "rad", "output_unit": "V"},
     {"r": "rad", "y": "rad", "u": "V", "Kp": "V/rad", "Ki": "V/rad.s", "Kd": "V.s/rad", "N": "1/s",
      "Kb": "1/s", "b": "", "c": "", "upper": "V", "lower": "V", "Ts": "s", "I": "V", "F": "V.s",
      "u_held": "V"}),
    ("pid", {"input_unit": "m/s", "output_unit": "N"}, {"Kp": "N.s/m", "Ki": "N/m", "Kd": "N.s2/m"}),
    ("noise", {"unit": "rad"}, {"y": "rad", "PSD": "rad2.s", "Ts": "s", "y_held": "rad"}),
    ("noise", {"unit": "rad/s"}, {"y": "rad/s", "PSD": "rad2/s"}),  # was rad/s2.s
    ("unit_delay", {"channels": 2, "unit": ["V", "A"]},
     {"u1": "V", "u2": "A", "y1": "V", "y2": "A", "initial1": "V", "initial2": "A", "y2_held": "A"}),
    ("zero_order_hold", {"unit": "rad"}, {"u": "rad", "y": "rad", "y_held": "rad"}),
    ("discrete_transfer_function", {"input_unit": "V", "output_unit": "rad"},
     {"u": "V", "y": "rad", "x0_1": "", "x1": ""}),
    ("discrete_state_space", {"A": [[0.5]], "B": [[1, 1]], "C": [[1], [2]], "D": [[0, 0], [0, 0]],
                              "input_unit": ["V", "A"], "output_unit": "rad"},
     {"u1": "V", "u2": "A", "y1": "rad", "y2": "rad", "y1_held": "rad"}),
])
def test_unit_options_set_signals_and_derive_parameters(name, options, expected):
    got = _units(load(name, **options))
    assert {k: got[k] for k in expected} == expected
    assert set(_units(load(name)).values()) <= {"", "s", "Hz", "rad", "1/s"}  # default: unitless signals


@pytest.mark.parametrize("name, options, words", [
    ("step", {"unit": "rad/s/s"}, "component 'step': option 'unit': unit 'rad/s/s' is not"),
    ("saturation", {"unit": 3}, "component 'saturation': option 'unit': a unit must be a string"),
    ("gain", {"n": 2, "input_unit": ["V"]}, "component 'gain': option 'input_unit' has 1 units for 2 channels"),
    ("product", {"input_unit": ["V", "A"], "output_unit": "N"},
     "component 'product': option 'output_unit' 'N' is not the unit of the product of the inputs, 'V.A'"),
    ("transfer_function", {"output_unit": "N m"}, "component 'transfer_function': option 'output_unit': unit 'N m'"),
    ("state_space", {"input_unit": ["V", "A"]}, "component 'state_space': option 'input_unit' has 2 units for 1"),
    ("pid", {"input_unit": "rad/s/s"}, "component 'pid': option 'input_unit': unit 'rad/s/s' is not"),
    ("pid", {"output_unit": ["V"]}, "component 'pid': option 'output_unit': a unit must be a string"),
    ("noise", {"unit": "m-2"}, "component 'noise': option 'unit': unit 'm-2' is not"),  # m^2 is m2
    ("unit_delay", {"channels": 3, "unit": ["V", "A"]},
     "component 'unit_delay': option 'unit' has 2 units for 3 channels"),
    ("zero_order_hold", {"unit": "N m"}, "component 'zero_order_hold': option 'unit': unit 'N m'"),
    ("discrete_transfer_function", {"output_unit": 1}, "component 'discrete_transfer_function': option "
                                                       "'output_unit': a unit must be a string"),
    ("discrete_state_space", {"output_unit": ["V", "A"]},
     "component 'discrete_state_space': option 'output_unit' has 2 units for 1"),
])
def test_a_bad_unit_is_a_one_line_option_error(name, options, words):
    with pytest.raises(OptionsError) as info:
        load(name, **options)
    assert isinstance(info.value, CosimError) and isinstance(info.value, ValueError)
    assert str(info.value).startswith(words) and "\n" not in str(info.value)


def test_unit_option_helper_for_other_blocks():
    """The helper other families call (pid, discrete, noise), with their own error class."""
    class MyError(OptionsError):
        pass

    assert unit_option("pid", "input_unit", "rad", error=MyError) == "rad"
    assert unit_option("zoh", "unit", "V", 3) == ("V", "V", "V")
    with pytest.raises(MyError, match="component 'pid': option 'output_unit'"):
        unit_option("pid", "output_unit", "V/", error=MyError)
    with pytest.raises(BlockOptionsError):
        unit_option("x", "unit", ["V", "A"])  # one string expected, not a list


LOOP = {"name": "units", "stop_time": 0.01, "step_size": 0.001, "engine": "python",
        "components": {
            "ref": {"component": "step", "options": {"unit": "rad"}},
            "k": {"component": "gain", "options": {"input_unit": "rad", "output_unit": "V"},
                  "parameters": {"k": 2.0}},
            "lim": {"component": "saturation", "options": {"unit": "V"}},
            "motor": {"component": "transfer_function",
                      "options": {"num": [1.0], "den": [0.02, 1.0, 0.0], "input_unit": "V", "output_unit": "rad"}},
            "err": {"component": "sum", "options": {"signs": "+-", "unit": "rad"}}},
        "connections": ["ref.y -> err.u1", "motor.y -> err.u2", "err.y -> k.u", "k.y -> lim.u",
                        "lim.y -> motor.u"],
        "record": ["ref.y", "err.y", "k.y", "lim.y", "motor.y"]}
RECORDED = {"ref.y": "rad", "err.y": "rad", "k.y": "V", "lim.y": "V", "motor.y": "rad"}


def _run(tmp_path, backend):
    doc = {**LOOP, "components": {n: {**u, "backend": backend} for n, u in LOOP["components"].items()}}
    path = tmp_path / f"{backend}.yaml"
    path.write_text(yaml.safe_dump(doc))
    (run,) = run_scenario(load_scenario(path))
    assert run.recording.completed
    return run


def test_recorded_units_in_process(tmp_path):
    assert {s: _run(tmp_path, "inprocess").signal_units.get(s) for s in RECORDED} == RECORDED


def _declared(md):
    return {v.name: v.declaredType.unit if v.declaredType is not None and v.unit is None else v.unit
            for v in md.modelVariables}


#: one block of each family whose units another option sets than the sources'
DESCRIBED = [
    ("gain", {"input_unit": "rad", "output_unit": "V"}, {"u": "rad", "y": "V", "k": "V/rad"}),
    ("pid", {"input_unit": "rad", "output_unit": "V"},
     {"r": "rad", "u": "V", "Kp": "V/rad", "Ki": "V/rad.s", "Kd": "V.s/rad", "upper": "V", "Ts": "s"}),
    ("noise", {"unit": "rad/s"}, {"y": "rad/s", "PSD": "rad2/s"}),
    ("discrete_state_space", {"A": [[0.5]], "B": [[0.5, 0.5]], "C": [[1.0]], "D": [[0.0, 0.0]],
                              "input_unit": ["V", "A"], "output_unit": "rad"}, {"u1": "V", "u2": "A", "y": "rad"}),
]


@pytest.mark.needs_cc
@pytest.mark.parametrize("name, options, expected", DESCRIBED, ids=[d[0] for d in DESCRIBED])
def test_units_in_the_model_descriptions(name, options, expected, tmp_path):
    from cosim.build import build_fmu

    c = load(name, **options)
    for version in ("2.0", "3.0"):
        md = read_model_description(str(build_fmu(c, tmp_path / version, fmi_version=version)))
        declared = _declared(md)
        assert {k: declared[k] for k in expected} == expected, version
        assert set(expected.values()) - {""} <= {u.name for u in md.unitDefinitions}, version


@pytest.mark.needs_cc
def test_units_in_the_fmu_recording(tmp_path, monkeypatch):
    monkeypatch.setenv("COSIM_FMU_DIR", str(tmp_path / "fmus"))
    run = _run(tmp_path, "fmu")
    assert {s: run.signal_units.get(s) for s in RECORDED} == RECORDED


#: the sampled families in one loop: pid (rad -> V), a hold, a discrete motor (V -> rad),
#: noise through a unit delay added to the measurement
SAMPLED = {"name": "sampled_units", "stop_time": 0.02, "step_size": 0.001, "engine": "python",
           "components": {
               "ref": {"component": "step", "options": {"unit": "rad"}, "parameters": {"step_time": 0.0}},
               "pid": {"component": "pid", "options": {"input_unit": "rad", "output_unit": "V"},
                       "parameters": {"Ts": 0.001, "upper": 10.0, "lower": -10.0}},
               "hold": {"component": "zero_order_hold", "options": {"unit": "V", "dt": 0.002}},
               "motor": {"component": "discrete_transfer_function",
                         "options": {"num": [0.01], "den": [1.0, -1.0], "dt": 0.001,
                                     "input_unit": "V", "output_unit": "rad"}},
               "noise": {"component": "noise", "options": {"unit": "rad"},
                         "parameters": {"PSD": 1e-9, "Ts": 0.001}},
               "late": {"component": "unit_delay", "options": {"unit": "rad"}},
               "meas": {"component": "sum", "options": {"signs": "++", "unit": "rad"}}},
           "connections": ["ref.y -> pid.r", "meas.y -> pid.y", "pid.u -> hold.u", "hold.y -> motor.u",
                           "noise.y -> late.u", "motor.y -> meas.u1", "late.y -> meas.u2"],
           "record": ["pid.u", "hold.y", "motor.y", "noise.y", "late.y", "meas.y"]}
SAMPLED_UNITS = {"pid.u": "V", "hold.y": "V", "motor.y": "rad", "noise.y": "rad", "late.y": "rad",
                 "meas.y": "rad"}


def _run_sampled(tmp_path, backend):
    doc = {**SAMPLED, "components": {n: {**u, "backend": backend} for n, u in SAMPLED["components"].items()}}
    path = tmp_path / f"sampled-{backend}.yaml"
    path.write_text(yaml.safe_dump(doc))
    (run,) = run_scenario(load_scenario(path))
    assert run.recording.completed
    return run


def test_sampled_blocks_recorded_units_in_process(tmp_path):
    run = _run_sampled(tmp_path, "inprocess")
    assert {s: run.signal_units.get(s) for s in SAMPLED_UNITS} == SAMPLED_UNITS


@pytest.mark.needs_cc
def test_sampled_blocks_recorded_units_through_fmus(tmp_path, monkeypatch):
    monkeypatch.setenv("COSIM_FMU_DIR", str(tmp_path / "fmus"))
    run = _run_sampled(tmp_path, "fmu")
    assert {s: run.signal_units.get(s) for s in SAMPLED_UNITS} == SAMPLED_UNITS
