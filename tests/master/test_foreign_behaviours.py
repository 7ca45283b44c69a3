"""Hand-written FMI 2.0 CS test FMUs (tests/master/foreign_fmu/*.c, one per behaviour) run
through `cosim run` on the python and c engines and through fmpy's `simulate_fmu` with the
same settings: the same points, and the same values.

"The same values": bit for bit for the times, the Integer, Enumeration and String values
and every Real that does not depend on the last bits of the step size. The two masters
call doStep(t_k, h) differently: cosim passes the step size h itself (every engine
does, the fused one included, so that they agree bit for bit), fmpy passes
t_(k+1) - t_k, which differs from h in the last bit or two. An FMU that adds h to its
time (stairs' x = time, gear's v += h ...) then differs by a few units in the last place;
that is bounded here (:data:`ULPS`). Where a behaviour has an independent formulation
(the pulse's integral, the decay's exponential, the String concatenation) the values are
checked against it too."""

import json
import math

import fmpy
import numpy as np
import pytest

from cosim.cli import main
from cosim.report import read_csv
from cosim.report.csv import read_text_columns

pytestmark = pytest.mark.needs_cc


def _run(tmp_path, name, text, engine="python", extra=()):
    path = tmp_path / f"{name}.yaml"
    path.write_text(text)
    out = tmp_path / f"out_{name}_{engine}"
    rc = main(["run", str(path), "--out", str(out), "--quiet", "--no-figures", "--engine", engine, *extra])
    return rc, out


def _ours(out, variant):
    names, data = read_csv(out / f"{variant}.csv")
    return {n: data[:, i] for i, n in enumerate(names)}


def _fmpy(path, stop, h, start_values=None, output=None, **kw):
    r = fmpy.simulate_fmu(str(path), start_time=0.0, stop_time=stop, output_interval=h,
                          start_values=start_values or {}, output=output, fmi_type="CoSimulation", **kw)
    return {n: np.asarray(r[n], dtype=float) for n in r.dtype.names}


#: the most a Real may differ from fmpy's, in units in the last place of the value (see
#: the module docstring: the step size passed differs in its last bits)
ULPS = 8

#: the largest difference seen per test, in ulps (printed with -s)
SEEN: dict = {}


def _same(ours, theirs, unit, exact=()):
    """``ours`` equals fmpy's ``theirs``: times and the ``exact`` columns bit for bit,
    Real columns within :data:`ULPS`."""
    assert np.array_equal(ours["time"], theirs["time"]), (ours["time"], theirs["time"])
    worst = 0.0
    for n in theirs:
        if n == "time":
            continue
        a, b = ours[f"{unit}.{n}"], theirs[n]
        if n in exact:
            assert np.array_equal(a, b), (n, a, b)
            continue
        ulps = np.abs(a - b) / np.spacing(np.maximum(np.abs(a), np.abs(b)))
        worst = max(worst, float(ulps.max()))
        assert ulps.max() <= ULPS, (n, a - b, ulps)
    SEEN[unit] = max(SEEN.get(unit, 0.0), worst)
    print(f"\n{unit}: largest difference from fmpy {worst:g} ulp")
    return worst


@pytest.mark.parametrize("engine", ["python", "c"])
def test_an_fmu_that_ends_the_simulation_ends_the_run_normally(foreign_fmus, tmp_path, engine):
    """stairs ends itself at t_end = 0.85 s inside the step from 0.8 s (fmi2Discard +
    fmi2Terminated): exit 0, the point at 0.85 s kept, the run marked as ended by it. The
    scenario gives no experiment: the DefaultExperiment (stop 2 s, step 0.1 s) is used."""
    rc, out = _run(tmp_path, "stairs", f"components:\n  s: {{fmu: {foreign_fmus['stairs']}}}\n", engine)
    assert rc == 0
    ours = _ours(out, "stairs")
    theirs = _fmpy(foreign_fmus["stairs"], 2.0, 0.1)
    _same(ours, theirs, "s", exact=("level",))
    assert ours["time"][-1] == 0.85 and len(ours["time"]) == 10  # 0, 0.1, ..., 0.8, then 0.85
    assert ours["s.level"].tolist() == [math.floor(t / 0.25) for t in ours["time"]]
    run = json.loads((out / "run.json").read_text())["variants"]["stairs"]
    assert run["completed"] and run["ended_by"] == "s" and run["engine"] == engine
    assert json.loads((out / "metrics.json").read_text())["variants"]["stairs"]["ended_by"] == "s"
    assert "ended early: stairs: s ended the simulation at t = 0.85 s" in (out / "table.txt").read_text()


def test_an_fmu_ending_on_a_later_step_with_a_parameter_from_set(foreign_fmus, tmp_path):
    """t_end given through --set (1.0 s, on the grid): the last step ends exactly there."""
    rc, out = _run(tmp_path, "stairs", f"stop_time: 1.5\ncomponents:\n  s: {{fmu: {foreign_fmus['stairs']}}}\n",
                   "c", ["--set", "s.t_end=0.95"])
    assert rc == 0
    ours = _ours(out, "stairs")
    _same(ours, _fmpy(foreign_fmus["stairs"], 1.5, 0.1, {"t_end": 0.95}), "s", exact=("level",))
    assert ours["time"][-1] == 0.95 and ours["s.x"][-1] == 0.95


def test_string_parameter_input_and_output(foreign_fmus, tmp_path):
    """label: a String parameter and a constant String input; the String output is in the
    CSV. fmpy does not record Strings: they are read from its FMU after each step."""
    text = (f"stop_time: 0.5\nstep_size: 0.1\ncomponents:\n"
            f"  a: {{fmu: {foreign_fmus['label']}, parameters: {{prefix: 'A \"q\", '}}, inputs: {{text: hello}}}}\n")
    rc, out = _run(tmp_path, "label", text, "auto")
    assert rc == 0
    assert json.loads((out / "run.json").read_text())["variants"]["label"]["engine"] == "python"
    seen = []
    theirs = _fmpy(foreign_fmus["label"], 0.5, 0.1, {"prefix": 'A "q", ', "text": "hello"},
                   step_finished=lambda t, rec: seen.append(rec.fmu.getString([2])[0].decode()) or True)
    ours = _ours(out, "label")
    _same(ours, theirs, "a", exact=("steps", "length"))
    messages = read_text_columns(out / "label.csv")["a.message"]
    assert messages[1:] == seen  # the points after each step; the first: 'A "q", hello#0'
    assert messages == [f'A "q", hello#{k}' for k in range(6)]
    assert ours["a.length"].tolist() == [len(m) for m in messages]


def test_string_to_string_connection(foreign_fmus, tmp_path):
    """a.message -> b.text (Gauss-Seidel: b sees a's message after a's step)."""
    text = (f"stop_time: 0.3\nstep_size: 0.1\ncomponents:\n"
            f"  a: {{fmu: {foreign_fmus['label']}, inputs: {{text: x}}}}\n"
            f"  b: {{fmu: {foreign_fmus['label']}, parameters: {{prefix: 'B:'}}}}\n"
            "connections: [a.message -> b.text]\nrecord: [b.message, a.message, b.length]\n")
    rc, out = _run(tmp_path, "chain", text)
    assert rc == 0
    cols = read_text_columns(out / "chain.csv")
    assert cols["a.message"] == [f"n=x#{k}" for k in range(4)]
    # t0: b computed its message from its start text "-" at initialisation; then each step
    # b.message = "B:" + a.message (after a's step k) + "#k"
    assert cols["b.message"] == ["B:-#0"] + [f"B:n=x#{k}#{k}" for k in range(1, 4)]
    assert _ours(out, "chain")["b.length"].tolist() == [len(m) for m in cols["b.message"]]


@pytest.mark.parametrize("engine", ["python", "c"])
def test_enumeration_items_by_name_and_number(foreign_fmus, tmp_path, engine):
    text = (f"stop_time: 1.0\nstep_size: 0.1\ncomponents:\n"
            f"  g: {{fmu: {foreign_fmus['gear']}, parameters: {{gain: 2.5}}, inputs: {{gear: reverse, throttle: 40}}}}\n")
    rc, out = _run(tmp_path, "gear", text, engine)
    assert rc == 0
    ours = _ours(out, "gear")
    _same(ours, _fmpy(foreign_fmus["gear"], 1.0, 0.1, {"gain": 2.5, "gear": -1, "throttle": 40}), "g",
          exact=("gear_out",))
    assert set(ours["g.gear_out"]) == {-1.0} and ours["g.v"][-1] < 0


@pytest.mark.parametrize("engine", ["python", "c"])
def test_states_with_initial_exact_and_recording_locals(foreign_fmus, tmp_path, engine):
    """decay: the state x (local, initial exact) given a start value, and x, der(x) and
    the parameter k recorded beside the output y; the DefaultExperiment step (0.5 s)."""
    text = (f"stop_time: 3.0\ncomponents:\n  d: {{fmu: {foreign_fmus['decay']}, start: {{x: 2.0}}, "
            "parameters: {k: 0.25}}\nrecord: [d.x, d.der(x), d.k, d.y]\n")
    rc, out = _run(tmp_path, "decay", text, engine)
    assert rc == 0
    ours = _ours(out, "decay")
    theirs = _fmpy(foreign_fmus["decay"], 3.0, 0.5, {"x": 2.0, "k": 0.25}, output=["x", "der(x)", "k", "y"])
    # h = 0.5 s is exact in binary: t_(k+1) - t_k == h, so even the Reals are bit-identical
    assert _same(ours, theirs, "d", exact=("k",)) == 0
    t = ours["time"]
    assert np.allclose(ours["d.x"], 2.0 * np.exp(-0.25 * t), rtol=1e-14, atol=0)
    assert np.array_equal(ours["d.der(x)"], -0.25 * ours["d.x"]) and set(ours["d.k"]) == {0.25}


def test_a_start_value_through_set(foreign_fmus, tmp_path):
    text = f"components:\n  d: {{fmu: {foreign_fmus['decay']}}}\nrecord: [d.x]\n"
    rc, out = _run(tmp_path, "decay", text, "c", ["--set", "d.x=3.5"])
    assert rc == 0
    _same(_ours(out, "decay"), _fmpy(foreign_fmus["decay"], 3.0, 0.5, {"x": 3.5}, output=["x"]), "d")


def _pulse_area(t, period=0.35, width=0.12):
    """The integral of the pulse train from 0 to t, in closed form."""
    k = np.floor(t / period)
    return k * width + np.minimum(t - k * period, width)


@pytest.mark.parametrize("engine, h", [("python", 0.1), ("c", 0.1), ("c", 0.125)])
def test_time_events_inside_do_step(foreign_fmus, tmp_path, engine, h):
    """With h = 0.125 s (exact in binary, so fmpy's t_(k+1) - t_k is h) every value is
    bit-identical; with h = 0.1 s the Reals differ by a few ulp (module docstring)."""
    text = (f"stop_time: 2.0\nstep_size: {h}\ncomponents:\n  p: {{fmu: {foreign_fmus['pulse']}, "
            "start: {area: 0.5}}\n")
    rc, out = _run(tmp_path, "pulse", text, engine)
    assert rc == 0
    ours = _ours(out, "pulse")
    worst = _same(ours, _fmpy(foreign_fmus["pulse"], 2.0, h, {"area": 0.5}), "p", exact=("p", "events"))
    assert worst == 0 if h == 0.125 else worst > 0
    t = ours["time"]
    assert np.allclose(ours["p.area"], 0.5 + _pulse_area(t), atol=1e-14)
    if h == 0.125:  # switches on the grid (1.75 s): pulse.c does not count those; see above
        return
    switches = np.array([k * 0.35 + w for k in range(7) for w in (0.0, 0.12)])
    assert ours["p.events"].tolist() == [int(np.sum((switches > 0) & (switches < s + 1e-12))) for s in t]


@pytest.mark.parametrize("engine", ["python", "c"])
def test_a_value_refused_mid_run_keeps_the_recording_and_names_unit_variable_time(
        foreign_fmus, tmp_path, capsys, engine):
    """stairs.level (floor(t / 0.0025): 40 a step) feeds gear.throttle (0..100): gear's
    fmi2SetInteger refuses the first value above 100, before gear's step from that time."""
    text = (f"stop_time: 1.0\nstep_size: 0.1\ncomponents:\n"
            f"  s: {{fmu: {foreign_fmus['stairs']}, parameters: {{t_end: 5.0, period: 0.0025}}}}\n"
            f"  g: {{fmu: {foreign_fmus['gear']}, inputs: {{gear: drive}}}}\n"
            "connections: [s.level -> g.throttle]\n")
    rc, out = _run(tmp_path, "refused", text, engine)
    assert rc == 1
    levels = [math.floor(k * 0.1 / 0.0025) for k in range(11)]  # the C arithmetic, in Python
    k_bad = next(k for k, n in enumerate(levels) if n > 100)  # seen before the step from t_(k-1)
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(
        f"cosim: error: variant refused: g: setting inputs for the step from t = {(k_bad - 1) * 0.1:.6g} s "
        f"failed with fmi2Error: fmi2SetInteger of throttle returned fmi2Error: throttle = "
        f"{levels[k_bad]} is outside 0..100"), err
    ours = _ours(out, "refused")
    assert ours["time"].tolist() == [k * 0.1 for k in range(k_bad)]
    assert ours["s.level"].tolist() == levels[:k_bad]
