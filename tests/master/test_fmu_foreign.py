"""FmuUnit with an FMU not built by cosim: foreign_fmu/tally.c, a hand-written FMI 2.0 CS
counter with Real, Integer and Boolean variables whose value references overlap across
types; typed exchange checked value for value, load failures as one line, and log
messages filed under the unit that logged them."""

import os
import subprocess
import zipfile
from pathlib import Path

import numpy as np
import pytest
import toys

from cosim.toolchain import find_c_compiler
from cosim.master import (
    Endpoint as E,
    Experiment,
    FmuLoadError,
    FmuUnit,
    ScheduleError,
    UnitError,
    UnitInterface,
    build_schedule,
    simulate,
)
from cosim.master.units.fmi.archive import parse_start
from cosim.scenario import ScenarioError, load_scenario, run_scenario

pytestmark = pytest.mark.needs_cc

HERE = Path(__file__).resolve().parent / "foreign_fmu"
H = 0.1


def _zip(path: Path, entries: dict) -> Path:
    with zipfile.ZipFile(path, "w") as z:
        for name, data in entries.items():
            z.writestr(name, data)
    return path


@pytest.fixture(scope="module")
def foreign(tmp_path_factory):
    """tally.fmu compiled from foreign_fmu/, and broken variants of it."""
    import fmpy

    tmp = tmp_path_factory.mktemp("foreign")
    headers = Path(fmpy.__file__).parent / "c-code"
    so = tmp / "tally.so"
    subprocess.run([find_c_compiler(), "-std=c99", "-O2", "-fPIC", "-ffp-contract=off", "-shared",
                    f"-I{headers}", str(HERE / "tally.c"), "-o", str(so), "-lm"], check=True)
    md = (HERE / "modelDescription.xml").read_text()
    lib = so.read_bytes()
    binary = {f"binaries/{fmpy.platform}/tally.so": lib}
    me = md.replace('<CoSimulation modelIdentifier="tally" canHandleVariableCommunicationStepSize="true"/>',
                    '<ModelExchange modelIdentifier="tally"/>')
    assert me != md
    return {
        "tally": _zip(tmp / "tally.fmu", {"modelDescription.xml": md, **binary}),
        "me": _zip(tmp / "me.fmu", {"modelDescription.xml": me, **binary}),
        "darwin": _zip(tmp / "darwin.fmu", {"modelDescription.xml": md, "binaries/darwin64/tally.dylib": lib}),
        "nomd": _zip(tmp / "nomd.fmu", {"readme.txt": "x", **binary}),
        "garbage": _zip(tmp / "garbage.fmu", {"modelDescription.xml": md,
                                              f"binaries/{fmpy.platform}/tally.so": b"not ELF"}),
        "badstart": _zip(tmp / "badstart.fmu", {"modelDescription.xml": md.replace(
            'name="negate" valueReference="1" causality="parameter" variability="fixed"><Boolean start="false"',
            'name="negate" valueReference="1" causality="parameter" variability="fixed"><Boolean start="maybe"'),
            **binary}),
    }


@pytest.fixture(scope="module")
def gain_fmu(tmp_path_factory):
    from cosim.build import build_fmu

    return build_fmu(toys.gain(k=0.5), tmp_path_factory.mktemp("gain"))


def test_typed_variables_and_boolean_start(foreign):
    assert [parse_start("Boolean", s) for s in ("false", "true", "0", "1", None)] == [0.0, 1.0, 0.0, 1.0, None]
    assert parse_start("Integer", "7") == 7.0 and parse_start("String", "x") == "x"
    with pytest.raises(ValueError, match="not an FMI Boolean: 'yes'"):
        parse_start("Boolean", "yes")
    v = FmuUnit(foreign["tally"], "t").variables
    assert [(v[n].type, v[n].value_reference, v[n].start) for n in ("u", "n", "flag", "negate", "k")] == [
        ("Real", 0, 0.0), ("Integer", 0, 0.0), ("Boolean", 0, 0.0), ("Boolean", 1, 0.0), ("Integer", 1, 2.0)]


SCENARIO = """\
stop_time: 1.0
step_size: 0.1
components:
  tally:
    fmu: {tally}
    parameters: {{k: 3, negate: {negate}}}
    inputs: {{inc: 2, hold: {hold}}}
  gain: {{fmu: {gain}, parameters: {{k: 0.5}}}}
connections:
  - tally.n -> gain.u
  - gain.y -> tally.u
record: [tally.y, tally.n, tally.flag, gain.y]
"""


def _expected(negate: bool, hold: bool, steps: int = 10):
    """tally.c's arithmetic in Python (the same double operations), Gauss-Seidel order
    tally then gain (gain.y = 0.5 n feeds tally.u at the next step)."""
    y, n, flag, g = 0.0, 0, 0, 0.0
    rows = [(y, n, flag, g)]
    for _ in range(steps):
        if not hold:
            y = y - H * 3 * g if negate else y + H * 3 * g
        n += 2
        flag = int(y > 0.5)
        g = 0.5 * n
        rows.append((y, n, flag, g))
    return np.array(rows, dtype=float)


@pytest.mark.parametrize("negate, hold", [(False, False), (True, False), (False, True)])
def test_foreign_fmu_with_ours_records_exact_values(foreign, gain_fmu, tmp_path, negate, hold):
    path = tmp_path / "s.yaml"
    path.write_text(SCENARIO.format(tally=foreign["tally"], gain=gain_fmu,
                                    negate=str(negate).lower(), hold=str(hold).lower()))
    (run,) = run_scenario(load_scenario(path))
    rec = run.recording
    assert rec.completed and run.order == ("tally", "gain")
    assert rec.names == ("tally.y", "tally.n", "tally.flag", "gain.y")
    expected = _expected(negate, hold)
    assert np.array_equal(rec.values, expected), np.column_stack([rec.values, expected])
    # the data is not trivial: n counts by inc, flag switches when y passes 0.5
    assert rec.column("tally.n")[-1] == 20 and set(rec.column("tally.flag")) <= {0.0, 1.0}
    if not negate and not hold:
        assert rec.column("tally.flag")[0] == 0 and rec.column("tally.flag")[-1] == 1


def test_connections_across_types(foreign, gain_fmu, tmp_path):
    """Integer -> Real is exact and allowed (above); Real -> Integer is refused."""
    text = SCENARIO.format(tally=foreign["tally"], gain=gain_fmu, negate="false", hold="false")
    text = text.replace("inputs: {inc: 2, hold: false}", "inputs: {hold: false}")
    path = tmp_path / "s.yaml"
    path.write_text(text.replace("  - gain.y -> tally.u\n", "  - gain.y -> tally.u\n  - gain.y -> tally.inc\n"))
    with pytest.raises(ScenarioError) as exc:
        run_scenario(load_scenario(path))
    assert str(exc.value) == (f"{path}:12: connections[2]: gain.y -> tally.inc: a Real output cannot "
                              "feed an Integer input (only the same type, or Integer/Boolean into Real)")
    units = [FmuUnit(foreign["tally"], "a"), FmuUnit(foreign["tally"], "b")]
    ifaces = [UnitInterface.of(u) for u in units]
    from cosim.master import Link

    with pytest.raises(ScheduleError, match="a.flag -> b.inc: a Boolean output cannot feed an Integer input"):
        build_schedule(ifaces, [Link(E("a", "flag"), E("b", "inc"))])
    s = build_schedule(ifaces, [Link(E("a", "flag"), E("b", "u")), Link(E("a", "n"), E("b", "inc"))],
                       record=[E("b", "n"), E("b", "y")])
    rec = simulate(units, s, Experiment(0.0, H, 4), [{"inc": 3, "u": 1.0}, {"k": 1}])
    # a: n = 3 k, y = 0.2 k, flag from k = 3; b sees them after a's step (Gauss-Seidel):
    # inc = a.n, u = a.flag as 0.0/1.0
    assert rec.column("b.n").tolist() == [0, 3, 9, 18, 30]
    assert rec.column("b.y").tolist() == [0.0, 0.0, 0.0, 0.1, 0.1 + 0.1]


def test_values_that_do_not_fit_the_type(foreign, gain_fmu, tmp_path):
    path = tmp_path / "s.yaml"
    text = SCENARIO.format(tally=foreign["tally"], gain=gain_fmu, negate="false", hold="false")
    path.write_text(text.replace("{k: 3, negate: false}", "{k: 2.5, negate: 2}"))
    with pytest.raises(ScenarioError) as exc:
        run_scenario(load_scenario(path))
    assert str(exc.value).splitlines() == [  # every problem, one line each
        f"{path}:6: components.tally.parameters.k: tally.k: is Integer; it takes an integer, got 2.5",
        f"{path}:6: components.tally.parameters.negate: tally.negate: is Boolean; it takes true or "
        "false (or 0, 1), got 2.0"]
    unit = FmuUnit(foreign["tally"], "t")
    unit.instantiate(0.0, 1.0)
    with pytest.raises(UnitError, match="'k' is Integer; it takes an integer, got 0.5"):
        unit.set_start({"k": 0.5})
    unit.close()


def test_fmus_that_cannot_run_here_give_one_line(foreign):
    cases = {
        "me": ": a Model Exchange FMU without Co-Simulation; the master runs Co-Simulation FMUs",
        "darwin": ": no binary for linux64; it has: darwin64",
        "nomd": ": no modelDescription.xml in the archive",
        "garbage": ": cannot load binaries/linux64/tally.so: ",
        "badstart": ": cannot read modelDescription.xml: Failed to validate modelDescription.xml: "
                    "- ERROR (line 13, column 0): Element 'Boolean', attribute 'start': 'maybe' is not",
    }
    for key, text in cases.items():
        with pytest.raises(FmuLoadError) as exc:
            FmuUnit(foreign[key], "c")
        msg = str(exc.value)
        assert msg.startswith(f"c: {foreign[key]}") and text in msg and "\n" not in msg, msg
    bad = foreign["tally"].parent / "text.fmu"
    bad.write_text("hello")
    with pytest.raises(FmuLoadError, match="not an FMU \\(not a zip archive\\)"):
        FmuUnit(bad, "c")


def test_a_library_that_does_not_load_leaves_the_cwd_and_no_folder(foreign, monkeypatch):
    from cosim.master.units.fmi.archive import FmuArchive

    made = []
    instance_folder = FmuArchive.instance_folder
    monkeypatch.setattr(FmuArchive, "instance_folder", lambda self: made.append(instance_folder(self)) or made[-1])
    monkeypatch.setattr(FmuUnit, "__del__", lambda self: None)  # the cleanup is not left to gc
    cwd = os.getcwd()
    with pytest.raises(FmuLoadError, match="cannot load binaries/"):
        FmuUnit(foreign["garbage"], "c")
    assert os.getcwd() == cwd  # fmpy left it in the library folder
    assert len(made) == 1 and not made[0].exists()


@pytest.mark.parametrize("failing", ["tally", "fuse"])
def test_log_message_goes_to_the_unit_that_failed(foreign, tmp_path, failing):
    """The failing unit is instantiated first, another FMU after it: the failure still
    carries the failing FMU's own message (fmpy's logger proxy keeps one callback per
    process; messages are routed by componentEnvironment)."""
    from cosim.build import build_fmu

    fuse = build_fmu(toys.fuse(limit=0.25), tmp_path)
    if failing == "tally":
        units = [FmuUnit(foreign["tally"], "tally"), FmuUnit(fuse, "fuse"), FmuUnit(foreign["tally"], "other")]
        start = [{"limit": 0.255, "k": 1, "u": 1.0}, {"limit": 10.0}, {"u": 1.0}]
    else:
        units = [FmuUnit(fuse, "fuse"), FmuUnit(foreign["tally"], "tally")]
        start = [{}, {"u": 1.0}]
    ifaces = [UnitInterface.of(u) for u in units]
    rec = simulate(units, build_schedule(ifaces, [], record=[E("fuse", "z"), E("tally", "y")]),
                   Experiment(0.0, 0.01, 100), start)
    f = rec.failure
    assert (f.unit, f.status) == (failing, "fmi2Error")
    if failing == "tally":  # y = t (sums of 0.01), past 0.255 after the step from 0.25 s
        assert f.time == 0.25
        assert f.detail == "y = 0.26 exceeds limit 0.255 after the step from t = 0.25 s"
    else:
        assert 0.24 <= f.time <= 0.26 and "fuse blown: z above limit" in f.detail
    assert str(f).startswith(f"{failing}: step from t = {f.time:.6g} s failed with fmi2Error: ")
    for u in units:
        if u.name != failing:
            assert u.messages() == ()


def test_no_binaries_at_all(foreign):
    md = zipfile.ZipFile(foreign["tally"]).read("modelDescription.xml")
    path = _zip(foreign["tally"].parent / "bare.fmu", {"modelDescription.xml": md, "sources/tally.c": "x"})
    with pytest.raises(FmuLoadError) as exc:
        FmuUnit(path, "c")
    assert str(exc.value) == (f"c: {path}: no binary for linux64; it has no binaries; it ships "
                              "sources/ (compile them for this platform first)")
