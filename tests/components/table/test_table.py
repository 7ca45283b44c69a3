"""The table component: a log played as outputs, the same in-process, fused and (see
test_table_fmu.py) as an FMU; options checked with one-line messages."""

import dataclasses
import math

import casadi as ca
import numpy as np
import pytest

from cosim import components
from cosim.components import table
from cosim.errors import CosimError
from cosim.logs import Log, read_log, write_log
from cosim.scenario import load_scenario, run_variant


def make_log(path, n=120, seed=0, dt=0.01):
    """A log with uneven steps from t=0.05 s: a ramp-like column, a noisy one, a step one."""
    rng = np.random.default_rng(seed)
    t = 0.05 + np.concatenate([[0.0], np.cumsum(rng.uniform(0.5, 1.5, n - 1) * dt)])
    cols = {"a": np.cumsum(rng.normal(size=n)), "b": rng.normal(size=n) * 3,
            "c": np.repeat(rng.integers(-2, 3, n // 10 + 1), 10)[:n].astype(float)}
    log = Log(t, cols, {"time": "s", "a": "V", "b": "rad", "c": ""}, "made")
    write_log(path, log)
    return read_log(path)


def _eval(c, fn, times):
    n = len(times)
    e = ca.DM(0, n)
    return np.array(getattr(c, fn).map(n)(times, e, e, e))


def test_outputs_follow_the_log_linear_hold_and_offset(tmp_path):
    log = make_log(tmp_path / "l.csv")
    c = table.component(file=str(tmp_path / "l.csv"), interpolation={"c": "hold"}, offset=0.25)
    assert c.names("outputs") == ("a", "b", "c") and c.nu == c.nx == c.np == 0
    assert [v.unit for v in c.outputs] == ["V", "rad", ""]
    t = np.linspace(0.0, 2.0, 3001)
    y = _eval(c, "output", t)
    for i, (name, mode) in enumerate([("a", "linear"), ("b", "linear"), ("c", "hold")]):
        assert np.array_equal(y[i], log.at(name, t - 0.25, mode))  # Log.at: the same weights
    # at the sample times every interpolation gives the sample itself (no offset: t - 0.25
    # would not give back the sample time exactly)
    c0 = table.component(file=str(tmp_path / "l.csv"), interpolation={"a": "hold", "c": "hold"})
    ys = _eval(c0, "output", log.time)
    assert all(np.array_equal(ys[i], log.columns[n]) for i, n in enumerate("abc"))
    # hold: constant up to the next sample, linear: halfway between samples
    mid = (log.time[:-1] + log.time[1:]) / 2
    ym = _eval(c0, "output", mid)
    assert np.array_equal(ym[2], log.columns["c"][:-1])
    assert ym[1] == pytest.approx((log.columns["b"][:-1] + log.columns["b"][1:]) / 2, rel=1e-12, abs=1e-12)
    # outside: the first and the last value held
    yo = _eval(c, "output", np.array([-5.0, 50.0]))
    assert np.array_equal(yo[:, 0], [log.columns[n][0] for n in "abc"])
    assert np.array_equal(yo[:, 1], [log.columns[n][-1] for n in "abc"])
    assert not _eval(c, "status", np.array([-5.0, 50.0])).any()


def test_outside_error_is_a_status_naming_the_range(tmp_path):
    log = make_log(tmp_path / "l.csv")
    c = table.component(file=str(tmp_path / "l.csv"), outside="error", offset=1.0)
    t0, t1 = log.time_range
    codes = _eval(c, "status", np.array([t0 + 1.0 - 1e-9, t0 + 1.0, t1 + 1.0, t1 + 1.0 + 1e-9])).ravel()
    assert codes.tolist() == [1, 0, 0, 1]
    assert str(tmp_path / "l.csv") in c.status_messages[0] and repr(t1) in c.status_messages[0]


def test_fused_gradient_of_a_linear_column(tmp_path):
    """d y / d t through the interpolant: the slope of the segment."""
    log = make_log(tmp_path / "l.csv")
    c = table.component(file=str(tmp_path / "l.csv"))
    t = ca.SX.sym("t")
    e = ca.SX(0, 1)
    slope = ca.Function("s", [t], [ca.jacobian(c.output(t, e, e, e)[0], t)])
    k = 7
    tm = (log.time[k] + log.time[k + 1]) / 2
    expected = (log.columns["a"][k + 1] - log.columns["a"][k]) / (log.time[k + 1] - log.time[k])
    assert float(slope(tm)) == pytest.approx(expected, rel=1e-12)


def unit_times(points, h):
    """The time a unit is at when its outputs are read at each communication point: t0,
    then t_k + h after the step from t_k (FMI: the FMU's time), which may differ from
    t_(k+1) = t0 + (k+1) h in the last bit."""
    return np.concatenate([points[:1], points[:-1] + h])


def _scenario(tmp_path, extra="", stop=1.2):
    (tmp_path / "logs").mkdir(exist_ok=True)
    log = make_log(tmp_path / "logs" / "l.csv")
    text = f"""\
stop_time: {stop}
step_size: 0.001
components:
  log:
    component: table
    options: {{file: logs/l.csv, interpolation: {{c: hold}}{extra}}}
"""
    (tmp_path / "s.yaml").write_text(text)
    return load_scenario(tmp_path / "s.yaml"), log


@pytest.mark.parametrize("engine", ["python", "fused"])
def test_in_a_scenario_relative_to_the_file_on_each_engine(tmp_path, engine, monkeypatch):
    sc, log = _scenario(tmp_path)
    monkeypatch.chdir(tmp_path / "logs")  # the file is found from the scenario's folder
    sc = dataclasses.replace(sc, engine=engine, backend="inprocess")
    rec = run_variant(sc, sc.variant(sc.variant_names()[0])).recording
    assert rec.completed and rec.engine.startswith(engine)
    seen = unit_times(rec.time, sc.step_size)
    for name, mode in (("a", "linear"), ("b", "linear"), ("c", "hold")):
        assert np.array_equal(rec.column(f"log.{name}"), log.at(name, seen, mode))


@pytest.mark.parametrize("engine", ["python", "fused"])
def test_a_run_past_the_log_fails_naming_the_time(tmp_path, engine):
    sc, log = _scenario(tmp_path, ", outside: error", stop=2.0)
    sc = dataclasses.replace(sc, engine=engine, backend="inprocess", start_time=0.05)
    run = run_variant(sc, sc.variant(sc.variant_names()[0]))
    rec = run.recording
    assert not rec.completed
    assert "outside the range" in str(rec.failure) and "l.csv" in str(rec.failure)
    assert rec.time[-1] <= log.time[-1] + 1e-12 and rec.time[-1] > log.time[-1] - 0.0011


def test_cache_follows_the_file_content(tmp_path):
    path = tmp_path / "l.csv"
    make_log(path, seed=1)
    first = components.load("table", file=str(path))
    assert components.load("table", file=str(path)) is first  # cached while unchanged
    make_log(path, seed=2)
    second = components.load("table", file=str(path))
    assert second is not first and second.outputs[0].start != first.outputs[0].start


def test_options_and_logs_that_cannot_drive_outputs(tmp_path):
    path = tmp_path / "l.csv"
    with pytest.raises(table.TableOptionsError, match="option file .* is required"):
        table.component()
    with pytest.raises(table.TableOptionsError, match="unknown option.*colums"):
        table.component(file=str(path), colums=["a"])
    make_log(path)
    with pytest.raises(CosimError, match="outside must be one of hold, error"):
        table.component(file=str(path), outside="extrapolate")
    with pytest.raises(CosimError, match=r"interpolation names 'd', not an output"):
        table.component(file=str(path), interpolation={"d": "hold"})
    with pytest.raises(CosimError, match=r"interpolation of 'a' must be one of linear, hold, got 'cubic'"):
        table.component(file=str(path), interpolation={"a": "cubic"})
    with pytest.raises(CosimError, match=r"l\.csv: no column 'z'; it has a, b, c"):
        table.component(file=str(path), columns=["z"])
    with pytest.raises(CosimError, match="offset must be a finite number"):
        table.component(file=str(path), offset=math.nan)
    path.write_text("time,q 1,ok\n0,1,2\n1,2,\n")
    with pytest.raises(CosimError, match=r"column 'q 1' of .*l\.csv is not an identifier"):
        table.component(file=str(path))
    with pytest.raises(CosimError, match=r"column 'ok' of .*l\.csv is NaN at t=1\.0 s"):
        table.component(file=str(path), columns=["ok"])


def test_scenario_reports_a_missing_log_at_the_unit(tmp_path):
    (tmp_path / "s.yaml").write_text("stop_time: 1\nstep_size: 0.1\ncomponents:\n"
                                     "  log: {component: table, options: {file: nope.csv}}\n")
    sc = load_scenario(tmp_path / "s.yaml")
    with pytest.raises(CosimError, match=r"s\.yaml:\d+: .*nope\.csv: no such file"):
        run_variant(sc, sc.variant(sc.variant_names()[0]))
