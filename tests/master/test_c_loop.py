"""The c engine: the C loop over FMUs against the Python loop over the same FMUs, bit for
bit (Gauss-Seidel and Jacobi, Real/Integer/Boolean ports of a foreign FMU), and the
failures the Python loop reports: an FMU returning fmi2Error from its step, and a value
an FMU refuses (fmi2GetReal of an infinity), each with the recording so far kept."""

import numpy as np
import pytest
import toys
from test_fmu_foreign import foreign  # noqa: F401  (fixture: tally.fmu)

from cosim.build import build_fmu
from cosim.master import (
    Endpoint as E,
    Experiment,
    FmuUnit,
    Link,
    UnitInterface,
    build_schedule,
    simulate,
)
from cosim.master.engines.c_loop import CEngine

pytestmark = pytest.mark.needs_cc

LINKS = [Link(E("plant", v), E("ctrl", v)) for v in ("q1", "q2", "dq1", "dq2")] + [
    Link(E("ctrl", v), E("plant", v)) for v in ("tau1", "tau2")
] + [Link(E("g", "t_out"), E("ctrl", "q_ref")), Link(E("plant", "q1"), E("g", "u"))]
RECORD = [E("plant", "q1"), E("plant", "dq2"), E("ctrl", "tau1"), E("ctrl", "tau2"), E("g", "y")]


@pytest.fixture(scope="module")
def toy_fmus(tmp_path_factory):
    out = tmp_path_factory.mktemp("toys")
    return {name: build_fmu(make(), out) for name, make in
            (("plant", toys.oscillator), ("ctrl", toys.spring), ("g", toys.gain),
             ("fz", lambda: toys.fuse(limit=0.08)), ("bu", lambda: toys.blowup(t_bad=0.2)))}


def _run(engine, paths, names, links, record, algorithm, exp, start=None):
    units = [FmuUnit(paths[n], n) for n in names]
    s = build_schedule([UnitInterface.of(u) for u in units], links, algorithm, record)
    if engine == "c":
        return CEngine().simulate(units, s, exp, start)
    return simulate(units, s, exp, start)


@pytest.mark.parametrize("algorithm", ["gauss_seidel", "jacobi"])
def test_c_loop_equals_the_python_loop_bit_for_bit(toy_fmus, algorithm):
    exp = Experiment(0.0, 1e-3, 437)  # not a whole number of progress chunks
    start = [{"m": 0.7}, {"k": 5.0}, {}]
    args = (toy_fmus, ["plant", "ctrl", "g"], LINKS, RECORD, algorithm, exp, start)
    py, c = _run("python", *args), _run("c", *args)
    assert c.engine == "c" and c.completed
    assert np.array_equal(c.values, py.values) and np.array_equal(c.time, py.time)
    assert np.ptp(py.column("ctrl.tau1")) > 0.1


def test_calls_of_at_most_chunk_points_steps_stream_the_same_points(toy_fmus, monkeypatch):
    import cosim.master.engines.c_loop as c_loop
    from cosim.master.recording import MemorySink

    exp = Experiment(0.0, 1e-3, 2437)
    start = [{"m": 0.7}, {"k": 5.0}, {}]
    args = (toy_fmus, ["plant", "ctrl", "g"], LINKS, RECORD, "gauss_seidel", exp, start)
    whole = _run("c", *args)
    monkeypatch.setattr(c_loop, "CHUNK_POINTS", 7)  # calls of 7 steps, not n / 100 = 24
    calls = []
    monkeypatch.setattr(c_loop.Recorder, "add", lambda self, rows, add=c_loop.Recorder.add:
                        (calls.append(len(rows)), add(self, rows))[1])
    units = [FmuUnit(toy_fmus[n], n) for n in ["plant", "ctrl", "g"]]
    s = build_schedule([UnitInterface.of(u) for u in units], LINKS, "gauss_seidel", RECORD)
    mem = MemorySink(exp.n_steps + 1, len(RECORD))
    CEngine().simulate(units, s, exp, start, sinks=[mem])
    assert calls[0] == 1 and set(calls[1:-1]) == {7} and sum(calls) == exp.n_steps + 1
    assert mem.data.tobytes() == whole.values.tobytes() and mem.time.tobytes() == whole.time.tobytes()


@pytest.mark.parametrize("algorithm", ["gauss_seidel", "jacobi"])
def test_foreign_fmu_with_integer_and_boolean_ports(foreign, toy_fmus, algorithm):  # noqa: F811
    paths = {"tally": foreign["tally"], "g": toy_fmus["g"]}
    links = [Link(E("tally", "n"), E("g", "u")), Link(E("g", "y"), E("tally", "u"))]
    record = [E("tally", "y"), E("tally", "n"), E("tally", "flag"), E("g", "y")]
    start = [{"k": 3, "inc": 2, "hold": 0.0}, {"k": 0.5}]
    exp = Experiment(0.0, 0.1, 10)
    args = (paths, ["tally", "g"], links, record, algorithm, exp, start)
    py, c = _run("python", *args), _run("c", *args)
    assert np.array_equal(c.values, py.values)
    assert c.column("tally.n")[-1] == 20 and set(c.column("tally.flag")) == {0.0, 1.0}


def test_a_failing_fmu_step_is_reported_as_the_python_loop_does(toy_fmus):
    links = LINKS + [Link(E("plant", "q1"), E("fz", "u"))]
    record = RECORD + [E("fz", "z")]
    exp = Experiment(0.0, 1e-3, 2000)
    args = (toy_fmus, ["plant", "ctrl", "g", "fz"], links, record, "gauss_seidel", exp,
            [{"q1_0": 0.25}, {}, {}, {}])
    py, c = _run("python", *args), _run("c", *args)
    assert py.failure is not None and py.failure.unit == "fz" and 0.05 < py.failure.time < 1.9
    assert str(c.failure) == str(py.failure) and "fuse blown" in c.failure.detail
    assert np.array_equal(c.values, py.values)


@pytest.mark.parametrize("engine", ["python", "c"])
def test_a_refused_value_keeps_the_recording_and_names_unit_variable_and_time(toy_fmus, engine):
    """blowup.y turns +inf after 0.2 s; our wrapper's fmi2GetReal refuses to hand it out."""
    links = [Link(E("g", "t_out"), E("bu", "u")), Link(E("bu", "y"), E("g2", "u"))]
    paths = {"g": toy_fmus["g"], "bu": toy_fmus["bu"], "g2": toy_fmus["g"]}
    record = [E("bu", "y"), E("g2", "y")]
    rec = _run(engine, paths, ["g", "bu", "g2"], links, record, "gauss_seidel", Experiment(0.0, 0.01, 50))
    f = rec.failure
    assert f is not None and (f.unit, f.phase, f.status) == ("bu", "outputs", "fmi2Error")
    assert f.time == pytest.approx(0.2)  # the step from 0.2 s gives bu.y = inf at 0.21 s
    assert str(f).startswith("bu: reading outputs after the step from t = 0.2 s failed with "
                             "fmi2Error: fmi2GetReal of y returned fmi2Error: fmi2GetReal: y is inf")
    assert len(rec.time) == 21 and np.all(np.isfinite(rec.values))
    assert rec.column("bu.y")[-1] == pytest.approx(0.2)  # t_out of the last good point


def test_the_python_and_c_refusals_agree(toy_fmus):
    links = [Link(E("g", "t_out"), E("bu", "u")), Link(E("bu", "y"), E("g2", "u"))]
    paths = {"g": toy_fmus["g"], "bu": toy_fmus["bu"], "g2": toy_fmus["g"]}
    args = (paths, ["g", "bu", "g2"], links, [E("bu", "y"), E("g2", "y")], "jacobi",
            Experiment(0.0, 0.01, 50))
    py, c = _run("python", *args), _run("c", *args)
    assert str(c.failure) == str(py.failure) and np.array_equal(c.values, py.values)


# -- FMI 3.0 ------------------------------------------------------------------------------

import foreign3  # noqa: E402
from cosim.master import Unit  # noqa: E402
from cosim.master.units.fmi import open_fmu  # noqa: E402


@pytest.fixture(scope="module")
def fmus3(tmp_path_factory):
    """The toys as FMI 3.0 FMUs, the foreign stack and mix (FMI 3.0), the gain as FMI 2.0."""
    out3, out2 = tmp_path_factory.mktemp("toys3"), tmp_path_factory.mktemp("gain2")
    paths = {name: build_fmu(make(), out3, fmi_version="3.0") for name, make in
             (("plant", toys.oscillator), ("ctrl", toys.spring), ("g", toys.gain),
              ("fz", lambda: toys.fuse(limit=0.08)), ("bu", lambda: toys.blowup(t_bad=0.2)))}
    paths.update(stack=foreign3.build_fmu3("stack", out3), mix=foreign3.build_fmu3("mix", out3),
                 gain2=build_fmu(toys.gain(k=0.5), out2))
    return paths


def _run_any(engine, paths, names, links, record, algorithm, exp, start=None):
    """As :func:`_run`, each FMU opened by its own FMI version (``open_fmu``)."""
    units: list[Unit] = [open_fmu(paths[n.split(":")[-1]], n.split(":")[0]) for n in names]
    s = build_schedule([UnitInterface.of(u) for u in units], links, algorithm, record)
    if engine == "c":
        return CEngine().simulate(units, s, exp, start)
    return simulate(units, s, exp, start)


@pytest.mark.parametrize("algorithm", ["gauss_seidel", "jacobi"])
def test_c_loop_steps_fmi3_fmus_as_the_python_loop_does(toy_fmus, fmus3, algorithm):
    exp = Experiment(0.0, 1e-3, 437)
    start = [{"m": 0.7}, {"k": 5.0}, {}]
    args = (fmus3, ["plant", "ctrl", "g"], LINKS, RECORD, algorithm, exp, start)
    py, c = _run_any("python", *args), _run_any("c", *args)
    assert c.engine == "c" and c.completed
    assert np.array_equal(c.values, py.values) and np.array_equal(c.time, py.time)
    fmi2 = _run("c", toy_fmus, *args[1:])  # the same components as FMI 2.0 FMUs
    assert np.array_equal(c.values, fmi2.values)
    assert np.ptp(c.column("ctrl.tau1")) > 0.1


MIXED_LINKS = [Link(E("stack", "n"), E("gain", "u")), Link(E("gain", "y"), E("stack", "u")),
               Link(E("gain", "y"), E("mix", "w[2]"))]
MIXED_RECORD = [E("stack", "y[2,1]"), E("stack", "y[3,2]"), E("stack", "n"), E("stack", "positive"),
                E("gain", "y"), E("mix", "s"), E("mix", "z")]


@pytest.mark.parametrize("algorithm", ["gauss_seidel", "jacobi"])
def test_a_mix_of_fmi2_and_fmi3_with_arrays_is_bit_identical(fmus3, algorithm):
    """stack (3.0: array outputs, Int32, Boolean) -> gain (2.0) -> one element of mix's
    input array w (3.0): w[1] and w[3] are fed by no connection and keep their values."""
    exp = Experiment(0.0, 0.1, 30)
    start = [{"gains[2]": 5.0, "inc": 2}, {"k": 0.5}, {}]
    args = (fmus3, ["stack", "gain:gain2", "mix"], MIXED_LINKS, MIXED_RECORD, algorithm, exp, start)
    py, c = _run_any("python", *args), _run_any("c", *args)
    assert c.completed and np.array_equal(c.values, py.values)
    # mix: s integrates w[1] + 10 w[2] + 100 w[3] with w[1] = 1 and w[3] = 3 held; z = w[2]
    # as set for the step just taken (gain.y: after it with Gauss-Seidel, before with Jacobi)
    z = c.column("mix.z")
    assert z[-1] >= 28  # gain.y = 0.5 n, n += 2 (one step later through Jacobi's delays)
    expected = np.concatenate([[0.0], np.cumsum(0.1 * (1.0 + 10.0 * z[1:] + 300.0))])
    assert np.allclose(c.column("mix.s"), expected, rtol=0, atol=1e-9)
    assert c.column("stack.n")[-1] == 60 and set(c.column("stack.positive")) == {0.0, 1.0}


def test_a_failing_fmi3_step_is_reported_as_the_python_loop_does(fmus3):
    links = LINKS + [Link(E("plant", "q1"), E("fz", "u"))]
    record = RECORD + [E("fz", "z")]
    args = (fmus3, ["plant", "ctrl", "g", "fz"], links, record, "gauss_seidel",
            Experiment(0.0, 1e-3, 2000), [{"q1_0": 0.25}, {}, {}, {}])
    py, c = _run_any("python", *args), _run_any("c", *args)
    assert py.failure is not None and (py.failure.unit, py.failure.status) == ("fz", "fmi3Error")
    assert 0.05 < py.failure.time < 1.9 and "fuse blown" in c.failure.detail
    assert str(c.failure) == str(py.failure) and np.array_equal(c.values, py.values)


@pytest.mark.parametrize("case", ["step", "outputs"])
def test_a_foreign_fmi3_failure_names_unit_time_call_and_the_fmus_words(fmus3, case):
    """mix's step fails above its limit; with no limit its acc overflows and
    fmi3GetFloat64 refuses to hand s out."""
    start = [{"w[1]": 1e308, "limit": 50.0 if case == "step" else float("inf")}]
    args = (fmus3, ["mix"], [], [E("mix", "s"), E("mix", "z")], "gauss_seidel",
            Experiment(0.0, 0.1, 40), start)
    py, c = _run_any("python", *args), _run_any("c", *args)
    f = c.failure
    assert str(f) == str(py.failure) and np.array_equal(c.values, py.values)
    if case == "step":
        assert str(f) == "mix: step from t = 0 s failed with fmi3Error: fmi3DoStep: acc exceeds limit"
    else:
        assert (f.phase, f.status) == ("outputs", "fmi3Error") and len(c.time) == 18  # 1e307 a step
        assert f.detail == "fmi3GetFloat64 of s, z returned fmi3Error: fmi3GetFloat64: s is inf"


def test_the_uncertain_scenario_with_fmi3_fmus_is_bit_identical_on_c_and_python(tmp_path):
    """scenarios/uncertain.yaml, every component an FMI 3.0 FMU of ours (the CMAC's weights
    are arrays there), each variant on both engines."""
    from test_fmu3 import _uncertain

    from cosim.scenario import load_scenario, run_scenario

    path = _uncertain(tmp_path, "3.0")
    c_path = tmp_path / "uncertain_c.yaml"
    c_path.write_text(path.read_text().replace("engine: python", "engine: c"))
    py, c = (run_scenario(load_scenario(p)) for p in (path, c_path))
    assert [r.variant.name for r in c] == ["cmac_sd", "cmac_smc", "rbf", "pd"]
    for a, b in zip(py, c):
        assert (a.engine, b.engine) == ("python", "c") and b.recording.completed
        assert b.recording.names == a.recording.names
        assert np.array_equal(b.recording.values, a.recording.values), b.variant.name


@pytest.mark.parametrize("engine", ["python", "c"])
def test_an_unconnected_element_keeps_the_start_value_set_on_it(fmus3, engine):
    """mix.w[2] fed by a connection, w[3] given the start value 7 (declared: 3)."""
    rec = _run_any(engine, fmus3, ["src:mix", "mix"], [Link(E("src", "z"), E("mix", "w[2]"))],
                   [E("mix", "s")], "gauss_seidel", Experiment(0.0, 0.1, 1), [{}, {"w[3]": 7.0}])
    assert rec.column("mix.s")[-1] == 0.1 * (1.0 + 10.0 * 2.0 + 100.0 * 7.0)
