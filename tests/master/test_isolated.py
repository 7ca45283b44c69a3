"""Units in a child process (``isolate:``): a third-party FMU that segfaults, aborts or
hangs becomes a failure naming unit and time, with the recording kept; without faults an
isolated unit gives the same values as one in this process."""

import subprocess
import sys
import tempfile
import zipfile
from pathlib import Path

import numpy as np
import pytest

from cosim.cli import main
from cosim.toolchain import find_c_compiler
from cosim.master import UnitError
from cosim.scenario import load_scenario, run_scenario

pytestmark = pytest.mark.needs_cc

HERE = Path(__file__).resolve().parent / "fault_fmu"


@pytest.fixture(scope="module")
def fault_fmu(tmp_path_factory):
    import fmpy

    tmp = tmp_path_factory.mktemp("fault")
    so = tmp / "fault.so"
    headers = Path(fmpy.__file__).parent / "c-code"
    skeleton = HERE.parent / "foreign_fmu"
    subprocess.run([find_c_compiler(), "-std=c99", "-O2", "-fPIC", "-shared", f"-I{headers}", f"-I{skeleton}",
                    str(HERE / "fault.c"), "-o", str(so)], check=True)
    path = tmp / "fault.fmu"
    with zipfile.ZipFile(path, "w") as z:
        z.writestr("modelDescription.xml", (HERE / "modelDescription.xml").read_text())
        z.writestr(f"binaries/{fmpy.platform}/fault.so", so.read_bytes())
    return path


def _scenario(tmp_path, fmu, mode, isolate="true", name="s.yaml"):
    text = f"""\
stop_time: 0.2
step_size: 0.01
components:
  fault:
    fmu: {fmu}
    parameters: {{mode: {mode}, t_fault: 0.05}}
    inputs: {{u: 0.5}}
    {"isolate: " + isolate if isolate else ""}
record: [fault.y]
"""
    path = tmp_path / name
    path.write_text(text)
    return path


@pytest.mark.parametrize("mode, what", [(1, "the FMU's process died (SIGSEGV) during exchange"),
                                        (2, "the FMU's process died (SIGABRT) during exchange"),
                                        (3, "no answer within the 1 s timeout (fmi2DoStep); its process was killed")])
def test_a_crash_or_hang_is_a_failure_with_the_recording_kept(tmp_path, fault_fmu, mode, what,
                                                             monkeypatch):
    path = _scenario(tmp_path, fault_fmu, mode, "{timeout: 1}" if mode == 3 else "true")
    scratch = tmp_path / "tmp"
    scratch.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(scratch))
    (run,) = run_scenario(load_scenario(path))
    # what the killed child extracted went into a folder the parent removed
    assert not [p.name for p in scratch.iterdir() if p.name.startswith("cosim-isolated-")]
    rec = run.recording
    f = rec.failure
    assert f is not None and (f.unit, f.status) == ("fault", "fmi2Fatal")
    assert f.time == pytest.approx(0.05) and f.detail == what
    assert str(f) == f"fault: step from t = 0.05 s failed with fmi2Fatal: {what}"
    assert np.allclose(rec.time, np.arange(6) * 0.01)
    assert np.allclose(rec.column("fault.y")[1:], rec.time[1:] + 0.5)


def test_without_faults_isolated_equals_in_process(tmp_path, fault_fmu):
    a = run_scenario(load_scenario(_scenario(tmp_path, fault_fmu, 0, "true", "a.yaml")))[0].recording
    b = run_scenario(load_scenario(_scenario(tmp_path, fault_fmu, 0, "", "b.yaml")))[0].recording
    assert a.completed and np.array_equal(a.values, b.values) and len(a.time) == 21


def test_the_command_line_goes_on_and_names_unit_and_time(tmp_path, fault_fmu, capsys):
    path = _scenario(tmp_path, fault_fmu, 1)
    assert main(["run", str(path), "--out", str(tmp_path / "out"), "--no-figures", "--quiet"]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"cosim: error: variant s: fault: step from t = 0.05 s failed with fmi2Fatal: the FMU's "
                   f"process died (SIGSEGV) during exchange (kept 6 samples to t = 0.05 s in {tmp_path / 'out' / 's.csv'})"]
    assert len((tmp_path / "out" / "s.csv").read_text().splitlines()) == 7


def test_not_isolated_the_segfault_takes_the_process_down(tmp_path, fault_fmu):
    """Why isolation exists: the same FMU in this process kills it (here, a child)."""
    path = _scenario(tmp_path, fault_fmu, 1, "")
    code = "import sys; from cosim.cli import main; sys.exit(main(sys.argv[1:]))"
    proc = subprocess.run([sys.executable, "-c", code, "run", str(path), "--out", str(tmp_path / "o"),
                           "--no-figures", "--quiet"], capture_output=True, timeout=120)
    assert proc.returncode == -11  # SIGSEGV


def test_isolation_refuses_what_it_cannot_be(tmp_path, fault_fmu):
    from cosim.scenario import ScenarioError

    text = _scenario(tmp_path, fault_fmu, 0).read_text().replace("isolate: true", "isolate: {timeout: -1}")
    (tmp_path / "bad.yaml").write_text(text)
    with pytest.raises(ScenarioError, match=r"bad.yaml:\d+: components.fault.isolate.timeout: must be positive"):
        load_scenario(tmp_path / "bad.yaml")

    for bad, msg in (("{startup_timeout: 0}", "isolate.startup_timeout: must be positive"),
                     ("{timeout: 1, startup: 5}", r"isolate.startup: unknown key .startup.; allowed: timeout, startup_timeout")):
        (tmp_path / "bad.yaml").write_text(text.replace("isolate: {timeout: -1}", "isolate: " + bad))
        with pytest.raises(ScenarioError, match=msg):
            load_scenario(tmp_path / "bad.yaml")


def test_a_slow_start_up_is_not_held_to_the_step_timeout(tmp_path, fault_fmu, monkeypatch):
    """The child sleeps 2.5 s before loading the FMU (the test hook): with a 1 s step
    timeout the run still completes, because start-up has its own limit (60 s)."""
    monkeypatch.setenv("COSIM_TEST_ISOLATED_STARTUP_DELAY", "2.5")
    scenario = load_scenario(_scenario(tmp_path, fault_fmu, 0, "{timeout: 1}"))
    assert scenario.units[0].isolate == 1.0 and scenario.units[0].isolate_startup is None
    (run,) = run_scenario(scenario)
    assert run.recording.completed and len(run.recording.time) == 21


def test_the_start_up_limit_fires_with_its_own_message(tmp_path, fault_fmu, monkeypatch):
    from cosim.master.units.isolated import IsolatedUnit

    monkeypatch.setenv("COSIM_TEST_ISOLATED_STARTUP_DELAY", "30")
    scenario = load_scenario(_scenario(tmp_path, fault_fmu, 0, "{timeout: 20, startup_timeout: 1.5}"))
    assert scenario.units[0].isolate_startup == 1.5
    with pytest.raises(UnitError, match=r"^fault: no answer within the 1.5 s start-up limit \(__init__\); "
                                        r"its process was killed$"):
        IsolatedUnit(fault_fmu, "fault", 20, 1.5)


# -- the whole contract through the pipe ---------------------------------------------------

import foreign3  # noqa: E402
import toys  # noqa: E402

from cosim.build import build_fmu  # noqa: E402
from cosim.master import Endpoint as E, Experiment, Link, UnitInterface, build_schedule, simulate  # noqa: E402
from cosim.master.units.fmi import open_fmu  # noqa: E402
from cosim.master.units.isolated import IsolatedUnit  # noqa: E402


def test_a_self_terminating_fmu_isolated_ends_the_run_normally(tmp_path, foreign_fmus):
    """stairs ends itself at 0.85 s (fmi2Discard + fmi2Terminated): asked through the
    pipe, the run ends there as it does in this process."""
    runs = {}
    for isolate in ("true", ""):
        path = tmp_path / f"stairs{bool(isolate)}.yaml"
        path.write_text(f"components:\n  s:\n    fmu: {foreign_fmus['stairs']}\n"
                        + (f"    isolate: {isolate}\n" if isolate else ""))
        (run,) = run_scenario(load_scenario(path))
        runs[bool(isolate)] = run.recording
    rec, here = runs[True], runs[False]
    assert rec.completed and rec.ended_by == "s" and rec.time[-1] == 0.85 and len(rec.time) == 10
    assert np.array_equal(rec.values, here.values) and np.array_equal(rec.time, here.time)


def _stack_scenario(tmp_path, name, isolate, big=False):
    from test_fmu3 import SCENARIO

    stack = foreign3.build_fmu3("stack", tmp_path)
    gain = build_fmu(toys.gain(k=0.5), tmp_path)
    text = SCENARIO.format(stack=stack, gain=gain, enabled="true")
    if isolate:
        text = text.replace("  stack:\n", "  stack:\n    isolate: true\n")
    if big:  # the step from 0.2 s fails (acc exceeds 100)
        text = text.replace("gains[2]: 5.0", "gains[2]: 5.0e4").replace("k: 0.5", "k: 500")
    path = tmp_path / f"{name}.yaml"
    path.write_text(text)
    return run_scenario(load_scenario(path))[0].recording


@pytest.mark.parametrize("big", [False, True])
def test_an_fmi3_fmu_isolated_equals_it_in_this_process(tmp_path, big):
    rec, here = (_stack_scenario(tmp_path, f"s{i}", isolate, big) for i, isolate in enumerate((True, False)))
    assert np.array_equal(rec.values, here.values) and rec.names == here.names
    if not big:
        assert rec.completed and rec.column("stack.n")[-1] == 20 and rec.column("stack.y[2,1]")[-1] > 0
    else:  # the FMI 3.0 status name and the FMU's own words, through the pipe
        assert str(rec.failure) == str(here.failure) == (
            "stack: step from t = 0.2 s failed with fmi3Error: fmi3DoStep: acc exceeds 100")


def _ctrl_run(unit_of, path, exp):
    """spring (its states z1, z2 are locals) fed by a gain of time."""
    g, ctrl = unit_of(path["g"], "g"), unit_of(path["ctrl"], "ctrl")
    links = [Link(E("g", "t_out"), E("ctrl", "q_ref")), Link(E("g", "y"), E("ctrl", "q1"))]
    record = [E("ctrl", "tau1"), E("ctrl", "z1"), E("ctrl", "z2"), E("ctrl", "k")]
    s = build_schedule([UnitInterface.of(u) for u in (g, ctrl)], links, "gauss_seidel", record)
    return simulate([g, ctrl], s, exp, [{}, {"k": 3.0}])


def test_an_isolated_unit_records_locals_and_parameters(tmp_path):
    paths = {"g": build_fmu(toys.gain(), tmp_path), "ctrl": build_fmu(toys.spring(), tmp_path)}
    exp = Experiment(0.0, 0.01, 50)
    here = _ctrl_run(open_fmu, paths, exp)
    iso = _ctrl_run(lambda p, n: IsolatedUnit(p, n) if n == "ctrl" else open_fmu(p, n), paths, exp)
    assert iso.completed and iso.names == ("ctrl.tau1", "ctrl.z1", "ctrl.z2", "ctrl.k")
    assert np.array_equal(iso.values, here.values)
    assert iso.column("ctrl.z1")[-1] != 0 and set(iso.column("ctrl.k")) == {3.0}


def test_strings_through_the_pipe(foreign_fmus):
    """label: a String parameter and input set, its String output exchanged and recorded,
    read_text, and a refused start value raised as in this process."""
    def run(unit):
        s = build_schedule([UnitInterface.of(unit)], [], "gauss_seidel",
                           [E("a", "message"), E("a", "length")])
        return simulate([unit], s, Experiment(0.0, 0.1, 5), [{"prefix": "A: ", "text": "hi"}])

    iso, here = run(IsolatedUnit(foreign_fmus["label"], "a")), run(open_fmu(foreign_fmus["label"], "a"))
    assert iso.text_names == ("a.message",) and iso.text == here.text
    assert iso.text_column("a.message") == [f"A: hi#{k}" for k in range(6)]
    assert np.array_equal(iso.values, here.values)
    unit = IsolatedUnit(foreign_fmus["label"], "a")
    try:
        unit.instantiate(0.0, 1.0)
        unit.set_start({"text": "ok"})
        unit.initialize()
        assert unit.read_text(["message", "text"]) == ["n=ok#0", "ok"]
        with pytest.raises(UnitError, match=r"^a: 'text' is String; it takes a text, got 2.0$"):
            unit.set_start({"text": 2.0})
        assert unit.status_text(3) == "fmi2Error" and unit.native_fmi() is None
    finally:
        unit.close()
        unit.close()  # twice: safe
    assert unit.last_message() == "" and unit.messages() == ()
