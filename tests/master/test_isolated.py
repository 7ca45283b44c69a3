"""Units in a child process (``isolate:``): a third-party FMU that segfaults, aborts or
hangs becomes a failure naming unit and time, with the recording kept; without faults an
isolated unit gives the same values as one in this process."""

import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

from cosim.cli import main
from cosim.toolchain import find_c_compiler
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
def test_a_crash_or_hang_is_a_failure_with_the_recording_kept(tmp_path, fault_fmu, mode, what):
    path = _scenario(tmp_path, fault_fmu, mode, "{timeout: 1}" if mode == 3 else "true")
    (run,) = run_scenario(load_scenario(path))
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
